// milepost-bench-point-cloud: reading speed of each point-cloud encoding `milepost-map import`
// accepts (PCD ascii / binary / binary_compressed, PLY ascii / binary), and the speed of the whole
// import (reading plus voxelizing into NDT and intensity tiles), on a synthetic scan-like cloud of
// x y z intensity float32 points, the layout of an Autoware pointcloud_map.pcd.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "milepost/common/cli.hpp"
#include "milepost/mapping/point_cloud_file.hpp"
#include "milepost/mapping/point_cloud_import.hpp"
#include "point_cloud_test_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace milepost;
using namespace milepost::mapping;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Points on a 160 m x 40 m stretch of ground with some structure above it.
std::vector<test::CloudPoint> make_points(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> along(0.0, 160.0), across(-20.0, 20.0), up(0.0, 4.0), noise(-0.02, 0.02);
  std::uniform_int_distribution<int> intensity(0, 255), kind(0, 9);
  std::vector<test::CloudPoint> pts(n);
  for (auto& p : pts) {
    p.x = static_cast<float>(along(rng));
    p.y = static_cast<float>(across(rng));
    p.z = static_cast<float>(kind(rng) < 8 ? noise(rng) : up(rng));
    p.intensity = static_cast<float>(intensity(rng));
  }
  return pts;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("milepost-bench-point-cloud", [&]() -> int {
    cli::ArgParser a("milepost-bench-point-cloud",
                     "Reading speed of PCD (ascii, binary, binary_compressed) and PLY (ascii, binary) point clouds, "
                     "and the speed of milepost-map import (reading and voxelizing).");
    a.option("points", "N", "points in the cloud", "2000000")
        .option("seed", "S", "seed of the synthetic cloud", "1")
        .option("dir", "DIR", "where the temporary files go", fs::temp_directory_path().string());
    if (!a.parse(argc, argv)) return 0;
    const long long n = a.get_int("points");
    if (n < 1) throw cli::UsageError("--points: must be >= 1");
    const fs::path dir = fs::path(a.get("dir")) / ("milepost_bench_point_cloud_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::vector<test::CloudPoint> pts = make_points(static_cast<size_t>(n), static_cast<uint64_t>(a.get_int("seed")));
    const std::vector<test::FieldSpec> fields = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"intensity", 'F', 4, 1}};

    struct Case {
      const char* name;
      std::string file;
    };
    const std::vector<Case> cases = {{"pcd ascii", "a.pcd"},         {"pcd binary", "b.pcd"},
                                     {"pcd binary_compressed", "c.pcd"}, {"ply ascii", "a.ply"},
                                     {"ply binary_little_endian", "b.ply"}};
    test::write_pcd((dir / "a.pcd").string(), "ascii", fields, pts);
    test::write_pcd((dir / "b.pcd").string(), "binary", fields, pts);
    test::write_pcd((dir / "c.pcd").string(), "binary_compressed", fields, pts);
    test::write_ply((dir / "a.ply").string(), "ascii", fields, pts);
    test::write_ply((dir / "b.ply").string(), "binary_little_endian", fields, pts);

    std::printf("%lld points (x y z intensity, float32)\n", n);
    std::printf("%-26s %10s %12s %10s\n", "read", "MB", "Mpoints/s", "MB/s");
    for (const Case& c : cases) {
      const std::string path = (dir / c.file).string();
      const double bytes = static_cast<double>(fs::file_size(path));
      uint64_t got = 0;
      const auto t0 = Clock::now();
      read_point_cloud(path, size_t{1} << 16, [&](const PointChunk& chunk) { got += chunk.size(); });
      const double s = seconds_since(t0);
      if (got != static_cast<uint64_t>(n)) throw std::runtime_error(c.file + ": read " + std::to_string(got) + " points");
      std::printf("%-26s %10.1f %12.2f %10.1f\n", c.name, bytes / 1e6, static_cast<double>(n) / s / 1e6, bytes / 1e6 / s);
    }

    PointCloudImportConfig config;
    const auto t0 = Clock::now();
    const PointCloudImportResult r = import_point_clouds({(dir / "b.pcd").string()}, config);
    const double s = seconds_since(t0);
    size_t voxels = 0, cells = 0;
    for (const auto& t : r.tiles) voxels += t.voxels.size(), cells += t.cells.size();
    std::printf("import (pcd binary, read + voxelize into %zu tiles, %zu voxels, %zu cells): %.3f s, %.2f Mpoints/s\n",
                r.tiles.size(), voxels, cells, s, static_cast<double>(n) / s / 1e6);
    fs::remove_all(dir);
    return 0;
  });
}
