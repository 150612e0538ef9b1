// milepost-bench-map: the map of a simulated 1 km highway mapping drive: bytes on disk per km for
// each layer (before and after zstd), build time per km, tile load time, and the lookup rate of
// each layer through Tile::find_voxel / find_cell and through TileCache::tile_at + find.
// Target: <= 10 MB/km on disk for both layers together at 0.8 m NDT and 0.125 m intensity.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <thread>
#include <vector>

#include "milepost/common/cli.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/tile_cache.hpp"
#include "milepost/mapping/tile_format.hpp"
#include "milepost/sim/clip.hpp"

namespace {

namespace fs = std::filesystem;
using namespace milepost;
using namespace milepost::mapping;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
double mb(uint64_t bytes) { return static_cast<double>(bytes) / 1e6; }

struct Query {
  Eigen::Vector3d world;
};

// Positions near the road: around random voxels of the map (which holds only what the drive saw
// within the LiDAR range), jittered by up to 4 m across and 2 m up or down, so the queries hit
// occupied and empty voxels and cells and cross tile borders.
std::vector<Query> make_queries(const std::vector<Tile>& tiles, size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<size_t> with_voxels;
  for (size_t i = 0; i < tiles.size(); ++i) {
    if (!tiles[i].voxels.empty()) with_voxels.push_back(i);
  }
  std::uniform_real_distribution<double> dxy(-4.0, 4.0), dz(-2.0, 2.0);
  std::vector<Query> out(n);
  for (Query& q : out) {
    const Tile& t = tiles[with_voxels[rng() % with_voxels.size()]];
    const NdtVoxel& v = t.voxels[rng() % t.voxels.size()];
    q.world = t.info.origin + v.mean + Eigen::Vector3d(dxy(rng), dxy(rng), dz(rng));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("milepost-bench-map", [&]() -> int {
    cli::ArgParser a("milepost-bench-map",
                     "Map size per km (per layer, before and after zstd), build time, tile load time and lookup "
                     "rates for the map of a simulated highway mapping drive.");
    a.option("scenario", "S", "scenario name in the catalog or path", std::string("highway_1"));
    a.option("length-m", "L", "mapping drive length, m", std::string("1000"));
    a.option("rig", "PRESET", "LiDAR rig preset (default, paper)", std::string("default"));
    a.option("seed", "N", "seed of the drive and of the lookup positions", std::string("1"));
    a.option("lookups", "N", "random lookups per measurement", std::string("2000000"));
    a.option("drive", "FILE.mcap", "use this recorded mapping drive instead of simulating one", std::string(""));
    a.option("out", "DIR", "scratch directory for the drive and the map", std::string(""));
    a.flag("keep", "keep the simulated drive and the map in the scratch directory");
    if (!a.parse(argc, argv)) return 0;
    const fs::path out =
        a.get("out").empty() ? fs::temp_directory_path() / "milepost_bench_map" : fs::path(a.get("out"));
    fs::create_directories(out);
    const uint64_t seed = static_cast<uint64_t>(a.get_int("seed"));
    const long long lookups_arg = a.get_int("lookups");
    if (lookups_arg < 1) throw cli::UsageError("--lookups: must be >= 1");
    const size_t lookups = static_cast<size_t>(lookups_arg);

    std::string drive_file = a.get("drive");
    std::string drive_desc = drive_file;
    double sim_s = 0.0;
    if (drive_file.empty()) {
      const std::string which = a.get("scenario");
      const fs::path file =
          fs::is_regular_file(which) ? fs::path(which) : fs::path(MILEPOST_SCENARIOS_DIR) / (which + ".yaml");
      if (!fs::exists(file)) throw cli::UsageError("unknown scenario '" + which + "'");
      const sim::Scenario scenario = sim::load_scenario(file.string());
      sim::ClipOptions o;
      o.seed = seed;
      o.length_m = a.get_double("length-m");
      o.rig_preset = a.get("rig");
      const sim::LidarRig rig = [&] {
        try {
          return sim::LidarRig::preset(o.rig_preset);
        } catch (const std::exception& e) {
          throw cli::UsageError(std::string("--rig: ") + e.what());
        }
      }();
      std::fprintf(stderr, "simulating the %s mapping drive, %.0f m, %s rig\n", scenario.name.c_str(), o.length_m,
                   o.rig_preset.c_str());
      const auto t0 = Clock::now();
      sim::DriveData drive = sim::prepare_drive(scenario, sim::DriveKind::Mapping, o, rig.rate_hz);
      drive_file = (out / "mapping.mcap").string();
      sim::record_drive(drive, rig, drive_file, "mapping", [](const sim::ClipProgress& p) {
        if (p.scan % 50 == 0) std::fprintf(stderr, "\r  scan %d/%d", p.scan, p.scans);
      });
      std::fprintf(stderr, "\n");
      sim_s = seconds_since(t0);
      drive_desc = scenario.name + " mapping drive, " + o.rig_preset + " rig, seed " + std::to_string(seed);
    }

    // Build: deskew and voxelize, then encode and write the tiles.
    MapBuilder builder;
    DriveMapStats ds;
    const auto t_build = Clock::now();
    add_drive(builder, drive_file, DriveMapOptions{}, &ds);
    const double accumulate_s = seconds_since(t_build);
    const auto t_tiles = Clock::now();
    const std::vector<Tile> tiles = builder.build();
    const double tiles_s = seconds_since(t_tiles);
    const fs::path map_dir = out / "map";
    fs::remove_all(map_dir);
    ManifestInfo info;
    info.utm_zone = 14;
    info.build_time = "bench";
    info.source_drives = {fs::path(drive_file).filename().string()};
    const auto t_write = Clock::now();
    const MapManifest manifest = write_map(map_dir.string(), tiles, info);
    const double write_s = seconds_since(t_write);

    const double km = ds.distance_m / 1000.0;
    if (!(km > 0.0)) throw std::runtime_error(drive_file + ": the drive does not move");

    // Where the bytes go.
    TileEncodingSizes sizes;
    for (const Tile& t : tiles) {
      const TileEncodingSizes s = tile_encoding_sizes(t);
      sizes.header += s.header;
      sizes.ndt_raw += s.ndt_raw;
      sizes.ndt_compressed += s.ndt_compressed;
      sizes.intensity_raw += s.intensity_raw;
      sizes.intensity_compressed += s.intensity_compressed;
    }
    // For comparison only: the intensity layer without its one-point cells (33% of the cells of
    // a highway drive, mostly far from the sensor), as intensity.min_points = 2 would build it.
    uint64_t intensity_min2 = 0, cells_min2 = 0;
    for (const Tile& t : tiles) {
      Tile thinned{t.info, {}, {}};
      for (const IntensityCell& c : t.cells) {
        if (c.count >= 2) thinned.cells.push_back(c);
      }
      cells_min2 += thinned.cells.size();
      intensity_min2 += tile_encoding_sizes(thinned).intensity_compressed;
    }
    uint64_t on_disk = fs::file_size(map_dir / kManifestFileName);
    uint64_t voxels = 0, cells = 0;
    for (const ManifestTile& t : manifest.tiles) {
      on_disk += fs::file_size(map_dir / t.file);
      voxels += t.voxel_count;
      cells += t.cell_count;
    }

    // Tile load: read, check, decompress, decode (and index) each tile.
    std::vector<Tile> loaded;
    double load_total = 0.0, load_max = 0.0;
    for (const ManifestTile& entry : manifest.tiles) {
      const auto t0 = Clock::now();
      loaded.push_back(read_map_tile(map_dir.string(), manifest, entry));
      const double s = seconds_since(t0);
      load_total += s;
      load_max = std::max(load_max, s);
    }
    const double load_mean = load_total / static_cast<double>(manifest.tiles.size());

    // Lookups on one core. The tile and the local index of each query are found first, so the
    // direct figures time find_voxel / find_cell alone.
    const std::vector<Query> queries = make_queries(loaded, lookups, seed + 1);
    std::map<TileIndex, const Tile*> by_index;
    for (const Tile& t : loaded) by_index[t.info.index] = &t;
    const TileGrid grid(manifest.tile_size);
    struct Local {
      const Tile* tile;
      VoxelIndex voxel;
      CellIndex cell;
    };
    std::vector<Local> locals;
    locals.reserve(queries.size());
    for (const Query& q : queries) {
      Eigen::Vector3d l;
      const TileIndex ti = grid.locate(q.world, &l);
      auto it = by_index.find(ti);
      locals.push_back({it == by_index.end() ? nullptr : it->second, voxel_index_of(l, manifest.ndt_voxel_size),
                        cell_index_of(l.x(), l.y(), manifest.intensity_cell_size)});
    }
    auto rate = [&](auto&& one) {
      size_t hits = 0;
      const auto t0 = Clock::now();
      for (size_t i = 0; i < locals.size(); ++i) hits += one(i) ? 1 : 0;
      const double s = seconds_since(t0);
      return std::pair<double, double>(static_cast<double>(locals.size()) / s,
                                       static_cast<double>(hits) / static_cast<double>(locals.size()));
    };
    const auto voxel_direct = rate([&](size_t i) { return locals[i].tile && locals[i].tile->find_voxel(locals[i].voxel); });
    const auto cell_direct = rate([&](size_t i) { return locals[i].tile && locals[i].tile->find_cell(locals[i].cell); });

    TileCacheOptions co;
    co.radius_m = 1e6;
    co.max_tiles = manifest.tiles.size() + 1;
    TileCache cache(map_dir.string(), co);
    {
      const ManifestTile& mid = manifest.tiles[manifest.tiles.size() / 2];
      const Eigen::Vector3d c = grid.origin_of(mid.index);
      cache.update(c.x(), c.y());
      const auto t0 = Clock::now();
      while (cache.stats().loads + cache.stats().load_failures < manifest.tiles.size()) {
        if (seconds_since(t0) > 120.0) throw std::runtime_error("the tile cache did not load the map in 120 s");
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    auto through_cache = [&](size_t i, bool voxel) {
      const Eigen::Vector3d& w = queries[i].world;
      const std::shared_ptr<const Tile> t = cache.tile_at(w.x(), w.y());
      if (!t) return false;
      const Eigen::Vector3d l = w - t->info.origin;
      return voxel ? t->find_voxel(voxel_index_of(l, t->info.ndt.voxel_size)) != nullptr
                   : t->find_cell(cell_index_of(l.x(), l.y(), t->info.intensity.cell_size)) != nullptr;
    };
    const auto voxel_cache = rate([&](size_t i) { return through_cache(i, true); });
    const auto cell_cache = rate([&](size_t i) { return through_cache(i, false); });

    const double build_s = accumulate_s + tiles_s + write_s;
    std::printf("drive: %s, %.3f km, %llu scans, %llu points; format version %u, zstd level 3\n", drive_desc.c_str(),
                km, static_cast<unsigned long long>(ds.scans), static_cast<unsigned long long>(ds.points_added),
                kTileFormatVersion);
    if (sim_s > 0) std::printf("simulation: %.1f s\n", sim_s);
    std::printf("map: %zu tiles of %.0f m, %llu voxels (%.1f/m), %llu cells (%.0f/m)\n", manifest.tiles.size(),
                manifest.tile_size, static_cast<unsigned long long>(voxels), static_cast<double>(voxels) / (km * 1000),
                static_cast<unsigned long long>(cells), static_cast<double>(cells) / (km * 1000));
    std::printf("%-34s %12s %12s %12s\n", "size, MB/km", "raw", "stored", "target");
    std::printf("%-34s %12.2f %12.2f %12s\n", "NDT layer (0.8 m voxels)", mb(sizes.ndt_raw) / km,
                mb(sizes.ndt_compressed) / km, "");
    std::printf("%-34s %12.2f %12.2f %12s\n", "intensity layer (0.125 m cells)", mb(sizes.intensity_raw) / km,
                mb(sizes.intensity_compressed) / km, "");
    std::printf("%-34s %12.2f %12.2f %12s\n", "tile headers", mb(sizes.header) / km, mb(sizes.header) / km, "");
    const double total_mb_km = mb(on_disk) / km;
    std::printf("%-34s %12s %12.2f %12s  %s\n", "total on disk (tiles + manifest)", "", total_mb_km, "<= 10",
                total_mb_km <= 10.0 ? "met" : "NOT met");
    std::printf("for comparison, cells of >= 2 points only (intensity.min_points 2): %llu cells, intensity %.2f MB/km, "
                "total %.2f MB/km\n",
                static_cast<unsigned long long>(cells_min2), mb(intensity_min2) / km,
                total_mb_km - mb(sizes.intensity_compressed) / km + mb(intensity_min2) / km);
    std::printf("bytes per voxel stored %.1f, per cell stored %.2f\n",
                static_cast<double>(sizes.ndt_compressed) / std::max<uint64_t>(voxels, 1),
                static_cast<double>(sizes.intensity_compressed) / std::max<uint64_t>(cells, 1));
    std::printf("build: %.1f s per km (deskew and accumulate %.1f s, tiles %.1f s, encode and write %.1f s)\n",
                build_s / km, accumulate_s, tiles_s, write_s);
    std::printf("tile load (read, CRC, zstd, decode, index): mean %.2f ms, max %.2f ms per tile\n", load_mean * 1e3,
                load_max * 1e3);
    std::printf("lookups on one core, %zu random positions near the road:\n", locals.size());
    std::printf("  %-40s %10.1f M/s (%.0f%% occupied)\n", "Tile::find_voxel", voxel_direct.first / 1e6,
                voxel_direct.second * 100);
    std::printf("  %-40s %10.1f M/s (%.0f%% occupied)\n", "Tile::find_cell", cell_direct.first / 1e6,
                cell_direct.second * 100);
    std::printf("  %-40s %10.1f M/s\n", "TileCache::tile_at + find_voxel", voxel_cache.first / 1e6);
    std::printf("  %-40s %10.1f M/s\n", "TileCache::tile_at + find_cell", cell_cache.first / 1e6);
    if (!a.has("keep")) {
      fs::remove_all(map_dir);
      if (a.get("drive").empty()) fs::remove(drive_file);
    }
    return 0;
  });
}
