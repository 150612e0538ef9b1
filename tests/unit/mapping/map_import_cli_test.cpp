// `milepost-map import` and `milepost-map diff` through the executable.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "milepost/mapping/manifest.hpp"
#include "point_cloud_test_files.hpp"
#include "scratch_dir.hpp"
#include "tool_run.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;
using test::CloudPoint;
using test::FieldSpec;

using test_tools::ToolRun;
ToolRun run_tool(const std::string& args) { return test_tools::run_tool("milepost-map", args); }

const auto q = test_tools::quoted;

// A 190 m x 10 m road with a wall along its north side, in a local frame: three 64 m tiles once
// shifted to an origin that is a whole number of tiles. Coordinates are multiples of 2^-12 m, so
// they are exact in float and shift exactly in double.
std::vector<CloudPoint> road_cloud() {
  std::vector<CloudPoint> pts;
  uint32_t state = 12345;
  auto jitter = [&] {  // -0.01 .. 0.01 m
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(static_cast<int>((state >> 8) % 81) - 40) / 4096.0;
  };
  auto dyadic = [](double v) { return std::round(v * 4096.0) / 4096.0; };
  for (int i = 0; i < 760; ++i) {
    const double x = 0.125 + 0.25 * i;
    for (int j = 0; j < 40; ++j) {
      CloudPoint p;
      p.x = x + jitter();
      p.y = 0.125 + 0.25 * j + jitter();
      p.z = dyadic(0.05 * std::sin(0.1 * x)) + jitter();
      p.intensity = static_cast<float>(20 + 60 * (static_cast<int>(x / 3.0) % 2));
      pts.push_back(p);
    }
    for (int k = 0; k < 8; ++k) {
      CloudPoint p;
      p.x = x + jitter();
      p.y = 10.25 + jitter();
      p.z = 0.125 + 0.25 * k + jitter();
      p.intensity = 40.0f;
      pts.push_back(p);
    }
  }
  return pts;
}

const std::vector<FieldSpec> kXyzi = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"intensity", 'F', 4, 1}};
const std::vector<FieldSpec> kXyziDouble = {{"x", 'F', 8, 1}, {"y", 'F', 8, 1}, {"z", 'F', 8, 1}, {"intensity", 'F', 4, 1}};
constexpr const char* kOrigin = "640000,5000000,0";  // tile (10000, 78125) at 64 m

class MapImportCliTest : public ::testing::Test {
 protected:
  // Writes `pts` as a binary PCD and imports it with `extra` options.
  std::string import(const std::string& name, const std::vector<CloudPoint>& pts, const std::string& extra = std::string("--origin ") + kOrigin) {
    test::write_pcd((dir_ / (name + ".pcd")).string(), "binary", kXyzi, pts);
    const ToolRun r = run_tool("import " + q(dir_ / (name + ".pcd")) + " --out " + q(dir_ / name) + " " + extra);
    EXPECT_EQ(r.code, 0) << r.out;
    return (dir_ / name).string();
  }
  ToolRun diff(const std::string& a, const std::string& b, const std::string& extra = "") const {
    return run_tool("diff " + q(a) + " " + q(b) + " " + extra);
  }
  ::milepost::test::ScratchDir scratch_{"milepost_map_import_cli_test"};
  const fs::path dir_ = scratch_.path();
};

std::vector<Tile> tiles_of(const std::string& dir) {
  const MapManifest m = read_manifest(dir);
  std::vector<Tile> out;
  for (const auto& e : m.tiles) out.push_back(read_map_tile(dir, m, e));
  return out;
}

TEST_F(MapImportCliTest, OriginGivesTheSameMapAsPreShiftedPoints) {
  const std::vector<CloudPoint> local = road_cloud();
  const Eigen::Vector3d origin(640000.5, 5000000.25, 101.75);
  std::vector<CloudPoint> shifted = local;
  for (auto& p : shifted) p.x += origin.x(), p.y += origin.y(), p.z += origin.z();
  test::write_pcd((dir_ / "local.pcd").string(), "binary", kXyzi, local);
  test::write_pcd((dir_ / "utm.pcd").string(), "binary", kXyziDouble, shifted);
  const ToolRun a = run_tool("import " + q(dir_ / "local.pcd") + " --out " + q(dir_ / "a") +
                             " --origin 640000.5,5000000.25,101.75 --utm-zone 32");
  ASSERT_EQ(a.code, 0) << a.out;
  EXPECT_NE(a.out.find("points/s"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find(std::to_string(local.size()) + " points read"), std::string::npos) << a.out;
  const ToolRun b = run_tool("import " + q(dir_ / "utm.pcd") + " --out " + q(dir_ / "b") + " --utm-zone 32");
  ASSERT_EQ(b.code, 0) << b.out;

  const std::vector<Tile> ta = tiles_of((dir_ / "a").string()), tb = tiles_of((dir_ / "b").string());
  ASSERT_EQ(ta.size(), 3u);
  ASSERT_EQ(ta.size(), tb.size());
  for (size_t t = 0; t < ta.size(); ++t) {
    ASSERT_EQ(ta[t].info.index, tb[t].info.index);
    ASSERT_EQ(ta[t].voxels.size(), tb[t].voxels.size());
    for (size_t v = 0; v < ta[t].voxels.size(); ++v) {
      EXPECT_EQ(ta[t].voxels[v].index, tb[t].voxels[v].index);
      EXPECT_EQ(ta[t].voxels[v].count, tb[t].voxels[v].count);
      EXPECT_EQ(ta[t].voxels[v].mean, tb[t].voxels[v].mean);
      EXPECT_EQ(ta[t].voxels[v].covariance, tb[t].voxels[v].covariance);
    }
    ASSERT_EQ(ta[t].cells.size(), tb[t].cells.size());
    for (size_t c = 0; c < ta[t].cells.size(); ++c) {
      ASSERT_TRUE(ta[t].cells[c] == tb[t].cells[c])
          << "tile " << t << " cell " << c << ": (" << ta[t].cells[c].index.x << ", " << ta[t].cells[c].index.y << ") n "
          << ta[t].cells[c].count << " mean " << ta[t].cells[c].mean() << " vs (" << tb[t].cells[c].index.x << ", "
          << tb[t].cells[c].index.y << ") n " << tb[t].cells[c].count << " mean " << tb[t].cells[c].mean();
    }
  }
  EXPECT_EQ(read_manifest((dir_ / "a").string()).info.utm_zone, 32);
}

// By default a road voxel is the road's plane over the voxel (mean at the voxel's centre), a wall's
// keeps its points' statistics; with --voxel-samples every voxel is its points' statistics.
TEST_F(MapImportCliTest, RoadVoxelsAreTheRoadsPlaneAndWallsKeepTheirPointsUnlessVoxelSamples) {
  std::vector<CloudPoint> pts = road_cloud();
  for (auto& p : pts) {
    if (p.y < 10.0) p.x = std::floor(p.x / 0.8) * 0.8 + 0.1 + 0.02 * (p.x - std::floor(p.x / 0.8) * 0.8);  // road: thin arcs near each voxel's start
  }
  const std::string planes = import("planes", pts), samples = import("samples", pts, std::string("--origin ") + kOrigin + " --voxel-samples");
  const std::vector<Tile> a = tiles_of(samples), b = tiles_of(planes);
  ASSERT_EQ(a.size(), b.size());
  size_t road = 0, wall = 0;
  for (size_t t = 0; t < a.size(); ++t) {
    ASSERT_EQ(a[t].voxels.size(), b[t].voxels.size());
    const double s = a[t].info.ndt.voxel_size;
    for (size_t v = 0; v < a[t].voxels.size(); ++v) {
      const NdtVoxel& va = a[t].voxels[v];
      const NdtVoxel& vb = b[t].voxels[v];
      const double centre_x = (va.index.x + 0.5) * s;
      if (va.index.z >= 1 || std::abs(va.mean.z()) > 0.3) {  // the wall, 0.125 .. 1.875 m high
        if (va.covariance(1, 1) < 1e-3) {
          EXPECT_LT((va.mean - vb.mean).norm(), 1e-9);
          ++wall;
        }
        continue;
      }
      if (va.covariance(2, 2) > 1e-3) continue;  // the road's foot at the wall
      EXPECT_LT(va.mean.x() - va.index.x * s, 0.2) << "the samples' mean lies where the points are";
      EXPECT_NEAR(vb.mean.x(), centre_x, 1e-6) << "the plane's at the voxel's centre";
      EXPECT_NEAR(vb.covariance(0, 0), s * s / 12.0, 1e-3);
      ++road;
    }
  }
  EXPECT_GT(road, 100u);
  EXPECT_GT(wall, 10u);
}

TEST_F(MapImportCliTest, FileWithoutIntensityGivesAnNdtOnlyMap) {
  const std::vector<FieldSpec> xyz = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}};
  test::write_ply((dir_ / "road.ply").string(), "binary_little_endian", xyz, road_cloud());
  const ToolRun r = run_tool("import " + q(dir_ / "road.ply") + " --out " + q(dir_ / "map") + " --origin " + kOrigin);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("no intensity"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("intensity layer: empty"), std::string::npos) << r.out;
  const MapManifest m = read_manifest((dir_ / "map").string());
  ASSERT_EQ(m.tiles.size(), 3u);
  for (const auto& t : m.tiles) {
    EXPECT_GT(t.voxel_count, 100u);
    EXPECT_EQ(t.cell_count, 0u);
  }
  const ToolRun i = run_tool("info " + q(dir_ / "map") + " --verify");
  EXPECT_EQ(i.code, 0) << i.out;
  EXPECT_NE(i.out.find("cells:          0\n"), std::string::npos) << i.out;
}

TEST_F(MapImportCliTest, DiffOfAMapWithItselfReportsNoChange) {
  const std::string map = import("road", road_cloud());
  const ToolRun t = diff(map, map);
  EXPECT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("summary: 0 tiles added, 0 removed, 0 changed, 3 unchanged"), std::string::npos) << t.out;
  const ToolRun j = diff(map, map, "--json");
  EXPECT_EQ(j.code, 0) << j.out;
  EXPECT_EQ(j.out.front(), '{') << j.out;
  EXPECT_NE(j.out.find("\"summary\":{\"added\":0,\"removed\":0,\"changed\":0,\"unchanged\":3}"), std::string::npos)
      << j.out;
}

TEST_F(MapImportCliTest, DiffReportsExactlyTheTilesAMovedBlockAndRepaintedAreaTouch) {
  const std::vector<CloudPoint> before = road_cloud();
  std::vector<CloudPoint> after = before;
  for (auto& p : after) {
    // A block of road in the second tile raised by 0.3 m; the stripes in the third tile repainted.
    if (p.x > 70 && p.x < 80 && p.y > 2 && p.y < 6) p.z += 0.3;
    if (p.x > 140 && p.x < 150 && p.y < 10) p.intensity += 30.0f;
  }
  const std::string old_map = import("before", before), new_map = import("after", after);
  const ToolRun t = diff(old_map, new_map);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("summary: 0 tiles added, 0 removed, 2 changed, 1 unchanged"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("changed tile (10001, 78125)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("changed tile (10002, 78125)"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("tile (10000, 78125)"), std::string::npos) << t.out;

  const ToolRun j = diff(old_map, new_map, "--json");
  ASSERT_EQ(j.code, 0) << j.out;
  // The repainted tile changed in texture only: no voxel moved.
  const size_t painted = j.out.find("{\"x\":10002");
  ASSERT_NE(painted, std::string::npos) << j.out;
  const std::string entry = j.out.substr(painted, j.out.find("}}", painted) - painted);
  EXPECT_NE(entry.find("\"voxels_added\":0,\"voxels_removed\":0"), std::string::npos) << entry;
  EXPECT_NE(entry.find("\"voxels_changed\":0"), std::string::npos) << entry;
  EXPECT_NE(entry.find("\"max_abs_change\":30"), std::string::npos) << entry;
  // The raised block changed geometry only: the same points fall in the same cells.
  const size_t raised = j.out.find("{\"x\":10001");
  ASSERT_NE(raised, std::string::npos) << j.out;
  const std::string moved = j.out.substr(raised, j.out.find("}}", raised) - raised);
  EXPECT_EQ(moved.find("\"voxels_changed\":0,"), std::string::npos) << moved;
  EXPECT_NE(moved.find("\"mean_shift_max\":0.3"), std::string::npos) << moved;
  EXPECT_NE(moved.find("\"cells_changed\":0,"), std::string::npos) << moved;

  // Thresholds above the repaint's 30 units leave only the raised block.
  const ToolRun hi = diff(old_map, new_map, "--min-change intensity=40");
  EXPECT_NE(hi.out.find("summary: 0 tiles added, 0 removed, 1 changed, 2 unchanged"), std::string::npos) << hi.out;
}

TEST_F(MapImportCliTest, DiffListsAddedAndRemovedTiles) {
  std::vector<CloudPoint> west, east;
  for (const auto& p : road_cloud()) {
    if (p.x < 120) west.push_back(p);
    if (p.x > 70) east.push_back(p);
  }
  const ToolRun t = diff(import("west", west), import("east", east));
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("removed tile (10000, 78125)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("added   tile (10002, 78125)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("summary: 1 tiles added, 1 removed, 1 changed, 0 unchanged"), std::string::npos) << t.out;
}

TEST_F(MapImportCliTest, DiffOfDifferentGridsOrMissingMapsExitsTwo) {
  const std::vector<CloudPoint> pts = road_cloud();
  const std::string a = import("a", pts), b = import("b", pts, std::string("--origin ") + kOrigin + " --tile-size 32");
  const ToolRun t = diff(a, b);
  EXPECT_EQ(t.code, 2) << t.out;
  EXPECT_NE(t.out.find("the maps differ in tile size (64 m vs 32 m)"), std::string::npos) << t.out;
  const ToolRun missing = diff(a, (dir_ / "nope").string());
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("nope"), std::string::npos) << missing.out;
  EXPECT_EQ(diff(a, a, "--min-change speed=3").code, 2);
}

TEST_F(MapImportCliTest, ImportUsageAndInputErrors) {
  for (const char* cmd : {"import", "diff"}) {
    const ToolRun h = run_tool(std::string(cmd) + " --help");
    EXPECT_EQ(h.code, 0) << h.out;
    EXPECT_NE(h.out.find("usage: milepost-map " + std::string(cmd)), std::string::npos) << h.out;
    EXPECT_NE(h.out.find("example:"), std::string::npos) << h.out;
  }
  test::write_pcd((dir_ / "road.pcd").string(), "binary", kXyzi, road_cloud());
  EXPECT_EQ(run_tool("import " + q(dir_ / "road.pcd") + " --out " + q(dir_ / "m") + " --origin 1,2").code, 2);
  EXPECT_EQ(run_tool("import " + q(dir_ / "road.pcd") + " --out " + q(dir_ / "m") + " --tile-size 1.3").code, 2);
  EXPECT_EQ(run_tool("import --out " + q(dir_ / "m")).code, 2);
  fs::resize_file(dir_ / "road.pcd", fs::file_size(dir_ / "road.pcd") - 100);
  const ToolRun cut = run_tool("import " + q(dir_ / "road.pcd") + " --out " + q(dir_ / "m"));
  EXPECT_EQ(cut.code, 1) << cut.out;
  EXPECT_NE(cut.out.find("road.pcd: truncated data at point"), std::string::npos) << cut.out;
  EXPECT_FALSE(fs::exists(dir_ / "m" / "map.yaml"));
}

}  // namespace
}  // namespace milepost::mapping
