// milepost-map: builds NDT and intensity maps from recorded drives, summarizes and verifies them,
// and draws their layers.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "milepost/common/cli.hpp"
#include "milepost/common/text.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/map_diff.hpp"
#include "milepost/mapping/point_cloud_import.hpp"
#include "map_render.hpp"

namespace milepost {
namespace {

namespace fs = std::filesystem;
using namespace mapping;
using map_tool::cmd_render;
using map_tool::kProgram;
using text::fixed;
using text::json_number;
using text::json_string;

constexpr const char* kSummary =
    "Build, summarize, verify and draw NDT and intensity maps.\n"
    "\n"
    "commands:\n"
    "  build   build a map from recorded drives (MCAP with /ground_truth/pose and /sensors/lidar/points)\n"
    "  import  build a map from point-cloud files (PCD, PLY), e.g. an Autoware pointcloud_map.pcd\n"
    "  diff    list the tiles added, removed and changed between two maps\n"
    "  info    summarize a map directory; --verify checks every tile\n"
    "  render  draw the intensity and elevation layers of a map as a PNG\n"
    "\n"
    "Run 'milepost-map COMMAND --help' for the options of a command.";

std::string megabytes(uint64_t bytes) { return fixed(static_cast<double>(bytes) / 1e6, 3) + " MB"; }

// Bytes of the manifest and of every tile it lists.
uint64_t bytes_on_disk(const std::string& dir, const MapManifest& manifest) {
  uint64_t total = 0;
  std::error_code ec;
  const auto manifest_size = fs::file_size(fs::path(dir) / kManifestFileName, ec);
  if (!ec) total += manifest_size;
  for (const auto& t : manifest.tiles) {
    const auto size = fs::file_size(fs::path(dir) / t.file, ec);
    if (!ec) total += size;
  }
  return total;
}

int cmd_build(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " build",
                      "Build a map from recorded drives. Each LiDAR point is placed with the ground-truth pose at "
                      "its own measurement time (deskewed); every drive goes into one map. Where two or more "
                      "drives cover a place, a voxel only one of them saw (a parked or passing truck, traffic) is "
                      "left out of both layers: a drive covers a voxel when it observed the voxel's column at "
                      "the voxel's height or lower; a voxel stays when at least --min-drives of the drives "
                      "covering it saw it (a place covered by one drive is kept as is).");
  const DriveMapOptions d;
  args.option("drive", "FILE.mcap", "a recorded drive (repeat for several)", std::nullopt, true)
      .option("out", "DIR", "the map directory to write")
      .option("tile-size", "M", "tile edge, m", "64")
      .option("utm-zone", "Z", "UTM zone of the drives' coordinates, 1..60", "14")
      .option("build-time", "ISO", "build time written to the manifest (ISO-8601)", "unknown")
      .option("max-range", "M", "skip points farther than this from the sensor, m", fixed(d.max_range_m, 1))
      .option("max-height", "M", "skip points higher than this above the truck, m", fixed(d.max_height_m, 1))
      .option("scan-stride", "N", "use every N-th scan", std::to_string(d.scan_stride))
      .option("intensity-range", "M",
              "intensity layer: only points within this horizontal distance of the truck (base_link), m; "
              "farther points go into the NDT layer only",
              fixed(d.intensity_max_range_m, 1))
      .option("intensity-height", "M",
              "intensity layer: only points at most this high in the truck's frame (base_link on the ground), "
              "m, i.e. the road surface; higher points (walls, poles, vehicles) go into the NDT layer only",
              fixed(d.intensity_max_height_m, 1))
      .option("min-drives", "N",
              "keep a voxel seen by at least N of the drives covering it (1: keep everything; needs two or "
              "more drives to have an effect; each drive is then read twice)",
              "2")
      .flag("voxel-samples", "store every NDT voxel as its points' mean and covariance (PCL's VoxelGridCovariance), "
            "also a road voxel, which is otherwise the road's plane over the whole voxel (see README, Maps)")
      .epilog("example:\n  milepost-map build --drive clips/highway_1/mapping.mcap --out maps/highway_1");
  if (!args.parse(argv)) return 0;
  const std::vector<std::string> drives = args.get_all("drive");
  if (drives.empty()) throw cli::UsageError("--drive: at least one drive is required");
  const std::string out = args.get("out");

  MapBuilderConfig config;
  config.tile_size = args.get_double("tile-size");
  config.ndt.horizontal_surfaces = !args.has("voxel-samples");
  DriveMapOptions options;
  options.max_range_m = args.get_double("max-range");
  options.max_height_m = args.get_double("max-height");
  options.intensity_max_range_m = args.get_double("intensity-range");
  options.intensity_max_height_m = args.get_double("intensity-height");
  if (!(options.intensity_max_range_m > 0.0) || !std::isfinite(options.intensity_max_range_m)) {
    throw cli::UsageError("--intensity-range: must be positive and finite");
  }
  if (!std::isfinite(options.intensity_max_height_m)) throw cli::UsageError("--intensity-height: must be finite");
  const long long stride = args.get_int("scan-stride");
  if (stride < 1 || stride > std::numeric_limits<int>::max()) throw cli::UsageError("--scan-stride: must be >= 1");
  options.scan_stride = static_cast<int>(stride);
  const long long min_drives = args.get_int("min-drives");
  if (min_drives < 1 || min_drives > 64) throw cli::UsageError("--min-drives: must be 1..64");
  if (drives.size() > 64) throw cli::UsageError("--drive: at most 64 drives");
  const long long zone = args.get_int("utm-zone");
  if (zone < 1 || zone > 60) throw cli::UsageError("--utm-zone: must be 1..60");
  MapBuilder builder = [&] {
    try {
      return MapBuilder(config);
    } catch (const std::invalid_argument& e) {
      throw cli::UsageError(std::string("--tile-size: ") + e.what());
    }
  }();

  ManifestInfo info;
  info.utm_zone = static_cast<int>(zone);
  info.build_time = args.get("build-time");
  info.intensity_band = IntensityBand{options.intensity_max_range_m, options.intensity_max_height_m};
  const MergedDrivesStats merged = add_drives(builder, drives, options, static_cast<uint32_t>(min_drives));
  for (size_t i = 0; i < drives.size(); ++i) {
    const DriveMapStats& stats = merged.drives[i];
    info.source_drives.push_back(fs::path(drives[i]).filename().string());
    std::cout << "drive " << (i + 1) << "/" << drives.size() << " " << drives[i] << ": " << stats.scans
              << " scans, " << stats.poses << " poses, " << stats.points_added << " points added ("
              << stats.points_ndt_only << " of them outside the intensity band, " << stats.points_out_of_range << " beyond range, " << stats.points_too_high << " too high, "
              << stats.points_outside_poses << " outside the poses, " << stats.points_excluded
              << " left out by the merge)" << std::endl;
  }
  if (merged.merged) {
    const MapBuilder::MergeStats& m = merged.merge;
    std::cout << "merge (--min-drives " << min_drives << "): " << m.voxels_excluded << " of " << m.voxels_observed
              << " voxels dropped as seen by too few of the drives covering them (" << m.voxels_excluded_single
              << " seen by one drive only; " << m.voxels_multiply_covered << " covered by two or more drives), "
              << builder.points_excluded() << " points left out" << std::endl;
  } else if (drives.size() > 1) {
    std::cout << "merge: off (--min-drives 1), every point of every drive kept" << std::endl;
  }
  const std::vector<Tile> tiles = builder.build();
  if (tiles.empty()) throw std::runtime_error("the drives gave no map content (no voxel or cell has enough points)");
  const MapManifest manifest = write_map(out, tiles, info);
  uint64_t voxels = 0, cells = 0;
  for (const auto& t : manifest.tiles) {
    voxels += t.voxel_count;
    cells += t.cell_count;
  }
  std::cout << "wrote " << out << ": " << manifest.tiles.size() << " tiles, " << voxels << " voxels, " << cells
            << " cells (intensity band: within " << fixed(options.intensity_max_range_m, 1) << " m, up to "
            << fixed(options.intensity_max_height_m, 2) << " m high), " << megabytes(bytes_on_disk(out, manifest))
            << " on disk" << std::endl;
  return 0;
}

int cmd_info(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " info", "Summarize a map directory.");
  args.positional("DIR", "the map directory (holding map.yaml)")
      .flag("verify", "check every tile against the manifest and its own checksum; exit 1 on any problem");
  if (!args.parse(argv)) return 0;
  const std::string dir = args.positionals()[0];
  const bool verify = args.has("verify");
  if (verify) {
    // A manifest that does not parse is a verification problem, not a crash of the summary.
    std::error_code ec;
    if (!fs::exists(fs::path(dir) / kManifestFileName, ec)) {
      std::cout << "problem: " << (fs::path(dir) / kManifestFileName).string() << ": no such file\n";
      return 1;
    }
  }
  MapManifest m;
  try {
    m = read_manifest(dir);
  } catch (const std::exception& e) {
    if (!verify) throw;
    std::cout << "problem: " << e.what() << "\n";
    return 1;
  }
  uint64_t voxels = 0, cells = 0;
  int32_t xmin = std::numeric_limits<int32_t>::max(), ymin = xmin;
  int32_t xmax = std::numeric_limits<int32_t>::min(), ymax = xmax;
  for (const auto& t : m.tiles) {
    voxels += t.voxel_count;
    cells += t.cell_count;
    xmin = std::min(xmin, t.index.x);
    xmax = std::max(xmax, t.index.x);
    ymin = std::min(ymin, t.index.y);
    ymax = std::max(ymax, t.index.y);
  }
  std::cout << "map:            " << dir << "\n"
            << "format:         " << m.format_version << "\n"
            << "utm zone:       " << m.info.utm_zone << (m.info.hemisphere == Hemisphere::North ? "N" : "S") << "\n"
            << "build time:     " << m.info.build_time << "\n"
            << "source drives:  ";
  for (size_t i = 0; i < m.info.source_drives.size(); ++i) std::cout << (i ? ", " : "") << m.info.source_drives[i];
  std::cout << "\n"
            << "tile size:      " << fixed(m.tile_size, 3) << " m\n"
            << "ndt voxel:      " << fixed(m.ndt_voxel_size, 3) << " m\n"
            << "intensity cell: " << fixed(m.intensity_cell_size, 3) << " m\n";
  if (m.info.intensity_band) {
    std::cout << "intensity band: within " << fixed(m.info.intensity_band->max_range_m, 1) << " m, up to "
              << fixed(m.info.intensity_band->max_height_m, 2) << " m high (base_link frame)\n";
  }
  std::cout
            << "tiles:          " << m.tiles.size() << "\n"
            << "voxels:         " << voxels << "\n"
            << "cells:          " << cells << "\n"
            << "on disk:        " << megabytes(bytes_on_disk(dir, m)) << "\n";
  if (!m.tiles.empty()) {
    std::cout << "extent (UTM):   E " << fixed(xmin * m.tile_size, 1) << " .. " << fixed((xmax + 1) * m.tile_size, 1)
              << ", N " << fixed(ymin * m.tile_size, 1) << " .. " << fixed((ymax + 1) * m.tile_size, 1) << "\n";
  }
  if (!verify) return 0;
  const std::vector<std::string> problems = verify_map(dir);
  for (const auto& p : problems) std::cout << "problem: " << p << "\n";
  if (!problems.empty()) {
    std::cout << "verify: " << problems.size() << " problem(s)\n";
    return 1;
  }
  std::cout << "verify: all " << m.tiles.size() << " tiles sound\n";
  return 0;
}

int cmd_import(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " import",
                      "Build a map from point-cloud files (PCD v0.7 ascii/binary/binary_compressed, PLY ascii/binary). "
                      "Every file is streamed into one map; a file's intensity field (intensity, i, reflectivity; "
                      "PLY intensity, scalar_intensity, reflectance) feeds the intensity layer, and without one the "
                      "map has an NDT layer only.");
  args.positional("FILE", "a .pcd or .ply point cloud (several are merged into one map)", true, true)
      .option("out", "DIR", "the map directory to write")
      .option("origin", "E,N,U",
              "the files' coordinates are local to a frame with this UTM origin (as an Autoware map); "
              "without it they are taken as UTM")
      .option("utm-zone", "Z", "UTM zone of the coordinates, 1..60", "14")
      .option("tile-size", "M", "tile edge, m", "64")
      .option("build-time", "ISO", "build time written to the manifest (ISO-8601)", "unknown")
      .flag("voxel-samples", "store every NDT voxel as its points' mean and covariance (PCL's VoxelGridCovariance), "
            "also a road voxel, which is otherwise the road's plane over the whole voxel (see README, Maps)")
      .epilog("example:\n"
              "  milepost-map import autoware_map/pointcloud_map.pcd --origin 333546.0,4136398.0,0 --utm-zone 54 \\\n"
              "      --out maps/autoware --build-time 2026-01-01T00:00:00Z");
  if (!args.parse(argv)) return 0;
  const std::vector<std::string> files = args.positionals();
  const std::string out = args.get("out");
  const long long zone = args.get_int("utm-zone");
  if (zone < 1 || zone > 60) throw cli::UsageError("--utm-zone: must be 1..60");

  PointCloudImportConfig config;
  config.map.tile_size = args.get_double("tile-size");
  config.map.ndt.horizontal_surfaces = !args.has("voxel-samples");
  if (const auto origin = args.get_optional("origin")) {
    const std::vector<std::string> parts = cli::split(*origin, ',');
    if (parts.size() != 3) throw cli::UsageError("--origin: expected E,N,U (three numbers), got '" + *origin + "'");
    for (int i = 0; i < 3; ++i) config.origin(i) = cli::parse_double(parts[static_cast<size_t>(i)], "--origin");
    if (!config.origin.allFinite()) throw cli::UsageError("--origin: values must be finite");
  }
  try {
    MapBuilder check(config.map);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--tile-size: ") + e.what());
  }

  const auto start = std::chrono::steady_clock::now();
  const uint64_t progress_every = 5'000'000;
  const PointCloudImportResult result =
      import_point_clouds(files, config, progress_every, [&](const PointCloudImportProgress& p) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cout << "  file " << (p.file + 1) << "/" << files.size() << ": " << p.file_points << " points read ("
                  << p.points_total << " in all), " << p.tiles << " tiles so far, " << fixed(s, 1) << " s" << std::endl;
      });
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  ManifestInfo info;
  info.utm_zone = static_cast<int>(zone);
  info.build_time = args.get("build-time");
  uint64_t read_total = 0;
  for (size_t i = 0; i < result.files.size(); ++i) {
    const PointCloudFileImport& f = result.files[i];
    info.source_drives.push_back(fs::path(f.path).filename().string());
    read_total += f.read.points_read;
    std::cout << "file " << (i + 1) << "/" << result.files.size() << " " << f.path << ": "
              << (f.header.format == PointCloudFormat::Pcd ? "PCD " : "PLY ") << f.header.encoding << ", "
              << f.read.points_read << " points read, " << f.read.points_dropped << " dropped (NaN or infinite), "
              << (f.header.has_intensity ? "intensity from '" + f.header.intensity_field + "'" : std::string("no intensity"))
              << std::endl;
  }
  if (result.tiles.empty()) {
    throw std::runtime_error("the files gave no map content (no voxel has enough points)");
  }
  const MapManifest manifest = write_map(out, result.tiles, info);
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  uint64_t voxels = 0, cells = 0;
  for (const auto& t : manifest.tiles) {
    voxels += t.voxel_count;
    cells += t.cell_count;
  }
  std::cout << "wrote " << out << ": " << manifest.tiles.size() << " tiles, " << voxels << " voxels, " << cells
            << " cells, " << megabytes(bytes_on_disk(out, manifest)) << " on disk\n";
  if (!result.intensity_layer) std::cout << "intensity layer: empty (no file has an intensity field)\n";
  std::cout << "imported " << read_total << " points from " << files.size() << " file(s) in " << fixed(total_s, 3)
            << " s (reading and voxelizing " << fixed(read_s, 3) << " s, "
            << fixed(read_s > 0 ? static_cast<double>(read_total) / read_s : 0.0, 0) << " points/s)" << std::endl;
  return 0;
}

// --min-change shift=M,cov=R,intensity=I (any subset).
MapDiffThresholds parse_min_change(const std::string& text) {
  MapDiffThresholds th;
  for (const std::string& item : cli::split(text, ',')) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw cli::UsageError("--min-change: expected KEY=VALUE, got '" + item + "'");
    const std::string key = item.substr(0, eq);
    const double v = cli::parse_double(item.substr(eq + 1), "--min-change " + key);
    if (!(v >= 0.0) || !std::isfinite(v)) throw cli::UsageError("--min-change " + key + ": must be >= 0");
    if (key == "shift") {
      th.mean_shift_m = v;
    } else if (key == "cov") {
      th.covariance_change = v;
    } else if (key == "intensity") {
      th.intensity_change = v;
    } else {
      throw cli::UsageError("--min-change: unknown key '" + key + "' (shift, cov, intensity)");
    }
  }
  return th;
}

int cmd_diff(const std::vector<std::string>& argv) {
  cli::ArgParser args(std::string(kProgram) + " diff",
                      "List the tiles added, removed and changed between two maps of the same grid, and for each "
                      "changed tile how much its NDT geometry (voxels added/removed, shift of the voxel means, "
                      "covariance change) and intensity texture (cells added/removed, change of the mean "
                      "intensity) moved, largest change first. Exit 0 when compared, 2 when the maps cannot be "
                      "read or compared.");
  args.positional("OLD", "the reference map directory")
      .positional("NEW", "the map directory compared with it")
      .flag("json", "print one JSON object instead of text")
      .option("min-change", "shift=M,cov=R,intensity=I",
              "a voxel or cell in both maps counts as changed above these: mean shift (m), relative Frobenius "
              "change of the covariance, change of the mean intensity",
              "shift=0.001,cov=0.01,intensity=0.5")
      .epilog("example:\n  milepost-map diff maps/highway_1 maps/highway_1_resurveyed --min-change shift=0.05");
  if (!args.parse(argv)) return 0;
  const std::string old_dir = args.positionals()[0], new_dir = args.positionals()[1];
  const MapDiffThresholds th = parse_min_change(args.get("min-change"));
  MapDiff d;
  try {
    d = diff_maps(old_dir, new_dir, th);
  } catch (const std::exception& e) {
    std::cerr << kProgram << " diff: " << e.what() << "\n";
    return 2;
  }
  if (args.has("json")) {
    auto counts = [](const std::vector<TileCounts>& v) {
      std::string s = "[";
      for (size_t i = 0; i < v.size(); ++i) {
        s += std::string(i ? "," : "") + "{\"x\":" + std::to_string(v[i].index.x) + ",\"y\":" +
             std::to_string(v[i].index.y) + ",\"voxels\":" + std::to_string(v[i].voxels) + ",\"cells\":" +
             std::to_string(v[i].cells) + "}";
      }
      return s + "]";
    };
    std::cout << "{\"old\":" << json_string(old_dir) << ",\"new\":" << json_string(new_dir)
              << ",\"tile_size\":" << json_number(d.tile_size) << ",\"thresholds\":{\"shift\":"
              << json_number(th.mean_shift_m) << ",\"cov\":" << json_number(th.covariance_change)
              << ",\"intensity\":" << json_number(th.intensity_change) << "},\"tiles_added\":" << counts(d.added)
              << ",\"tiles_removed\":" << counts(d.removed) << ",\"tiles_changed\":[";
    for (size_t i = 0; i < d.changed.size(); ++i) {
      const TileDiff& t = d.changed[i];
      std::cout << (i ? "," : "") << "{\"x\":" << t.index.x << ",\"y\":" << t.index.y
                << ",\"change\":" << json_number(t.change) << ",\"ndt\":{\"voxels_added\":" << t.ndt.voxels_added
                << ",\"voxels_removed\":" << t.ndt.voxels_removed << ",\"voxels_common\":" << t.ndt.voxels_common
                << ",\"voxels_changed\":" << t.ndt.voxels_changed
                << ",\"mean_shift_rms\":" << json_number(t.ndt.mean_shift_rms)
                << ",\"mean_shift_max\":" << json_number(t.ndt.mean_shift_max)
                << ",\"covariance_change_mean\":" << json_number(t.ndt.covariance_change_mean)
                << ",\"covariance_change_max\":" << json_number(t.ndt.covariance_change_max)
                << "},\"intensity\":{\"cells_added\":" << t.intensity.cells_added
                << ",\"cells_removed\":" << t.intensity.cells_removed << ",\"cells_common\":" << t.intensity.cells_common
                << ",\"cells_changed\":" << t.intensity.cells_changed
                << ",\"mean_abs_change\":" << json_number(t.intensity.mean_abs_change)
                << ",\"max_abs_change\":" << json_number(t.intensity.max_abs_change) << "}}";
    }
    std::cout << "],\"summary\":{\"added\":" << d.added.size() << ",\"removed\":" << d.removed.size()
              << ",\"changed\":" << d.changed.size() << ",\"unchanged\":" << d.tiles_unchanged << "}}\n";
    return 0;
  }
  auto tile = [](const TileIndex& i) { return "tile (" + std::to_string(i.x) + ", " + std::to_string(i.y) + ")"; };
  for (const auto& t : d.added) {
    std::cout << "added   " << tile(t.index) << ": " << t.voxels << " voxels, " << t.cells << " cells\n";
  }
  for (const auto& t : d.removed) {
    std::cout << "removed " << tile(t.index) << ": " << t.voxels << " voxels, " << t.cells << " cells\n";
  }
  for (const auto& t : d.changed) {
    std::cout << "changed " << tile(t.index) << ": change " << fixed(t.change, 3) << "\n"
              << "    ndt:       +" << t.ndt.voxels_added << " -" << t.ndt.voxels_removed << " voxels, "
              << t.ndt.voxels_changed << " of " << t.ndt.voxels_common << " common changed; mean shift rms "
              << fixed(t.ndt.mean_shift_rms, 4) << " m, max " << fixed(t.ndt.mean_shift_max, 4)
              << " m; covariance change mean " << fixed(t.ndt.covariance_change_mean, 4) << ", max "
              << fixed(t.ndt.covariance_change_max, 4) << "\n"
              << "    intensity: +" << t.intensity.cells_added << " -" << t.intensity.cells_removed << " cells, "
              << t.intensity.cells_changed << " of " << t.intensity.cells_common << " common changed; |mean change| "
              << fixed(t.intensity.mean_abs_change, 3) << " mean, " << fixed(t.intensity.max_abs_change, 3) << " max\n";
  }
  std::cout << "summary: " << d.added.size() << " tiles added, " << d.removed.size() << " removed, " << d.changed.size()
            << " changed, " << d.tiles_unchanged << " unchanged" << std::endl;
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main(kProgram, [&]() -> int {
    if (argc < 2) throw cli::UsageError("missing COMMAND (build, import, info, diff, render)");
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << "usage: " << kProgram << " COMMAND [options]\n\n" << kSummary << "\n";
      return 0;
    }
    const std::vector<std::string> args(argv + 2, argv + argc);
    if (cmd == "build") return cmd_build(args);
    if (cmd == "info") return cmd_info(args);
    if (cmd == "render") return cmd_render(args);
    if (cmd == "import") return cmd_import(args);
    if (cmd == "diff") return cmd_diff(args);
    throw cli::UsageError("unknown command '" + cmd + "' (build, import, info, diff, render)");
  });
}
