// The milepost-map executable: build and info --verify on a synthetic drive, exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "milepost/mapping/manifest.hpp"
#include "scratch_dir.hpp"
#include "synthetic_drive.hpp"
#include "tool_run.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;

using test_tools::ToolRun;
ToolRun run_tool(const std::string& args) { return test_tools::run_tool("milepost-map", args); }

const auto q = test_tools::quoted;

class MapCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    write_synthetic_drive((dir_ / "drive.mcap").string(), test::SyntheticDrive{});
  }
  ToolRun build() const {
    return run_tool("build --drive " + q(dir_ / "drive.mcap") + " --out " + q(dir_ / "map") +
                    " --build-time 2026-01-01T00:00:00Z");
  }
  ::milepost::test::ScratchDir scratch_{"milepost_map_cli_test"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(MapCliTest, BuildThenInfoVerifyExitsZero) {
  const ToolRun b = build();
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("drive 1/1"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find(" tiles, "), std::string::npos) << b.out;
  EXPECT_NE(b.out.find(" MB on disk"), std::string::npos) << b.out;

  const ToolRun i = run_tool("info " + q(dir_ / "map") + " --verify");
  EXPECT_EQ(i.code, 0) << i.out;
  EXPECT_NE(i.out.find("utm zone:       14N"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("source drives:  drive.mcap"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("verify: all"), std::string::npos) << i.out;

  const MapManifest m = read_manifest((dir_ / "map").string());
  EXPECT_EQ(m.info.build_time, "2026-01-01T00:00:00Z");
  EXPECT_EQ(m.info.utm_zone, 14);
  ASSERT_TRUE(m.info.intensity_band.has_value());
  EXPECT_EQ(m.info.intensity_band->max_range_m, 12.0);
  EXPECT_EQ(m.info.intensity_band->max_height_m, 0.5);
  EXPECT_NE(i.out.find("intensity band: within 12.0 m, up to 0.50 m high"), std::string::npos) << i.out;
}

TEST_F(MapCliTest, IntensityBandOptionsReachTheCellsAndTheManifest) {
  const ToolRun narrow = run_tool("build --drive " + q(dir_ / "drive.mcap") + " --out " + q(dir_ / "narrow") +
                                  " --intensity-range 10 --intensity-height -1.5");
  ASSERT_EQ(narrow.code, 0) << narrow.out;
  EXPECT_NE(narrow.out.find("outside the intensity band"), std::string::npos) << narrow.out;
  ASSERT_EQ(build().code, 0);
  const MapManifest n = read_manifest((dir_ / "narrow").string());
  const MapManifest d = read_manifest((dir_ / "map").string());
  ASSERT_TRUE(n.info.intensity_band.has_value());
  EXPECT_EQ(n.info.intensity_band->max_range_m, 10.0);
  EXPECT_EQ(n.info.intensity_band->max_height_m, -1.5);
  uint64_t narrow_cells = 0, default_cells = 0, narrow_voxels = 0, default_voxels = 0;
  for (const ManifestTile& t : n.tiles) narrow_cells += t.cell_count, narrow_voxels += t.voxel_count;
  for (const ManifestTile& t : d.tiles) default_cells += t.cell_count, default_voxels += t.voxel_count;
  EXPECT_LT(narrow_cells, default_cells);
  EXPECT_EQ(narrow_voxels, default_voxels) << "the band must not change the NDT layer";
  const std::string base = "build --drive " + q(dir_ / "drive.mcap") + " --out " + q(dir_ / "bad");
  EXPECT_EQ(run_tool(base + " --intensity-range 0").code, 2);
  EXPECT_EQ(run_tool(base + " --intensity-height nan").code, 2);
}

TEST_F(MapCliTest, InfoVerifyOnACorruptedTileExitsOneNamingIt) {
  ASSERT_EQ(build().code, 0);
  const MapManifest m = read_manifest((dir_ / "map").string());
  ASSERT_FALSE(m.tiles.empty());
  const fs::path tile = dir_ / "map" / m.tiles.front().file;
  {
    std::fstream f(tile, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(-5, std::ios::end);
    char c = 0;
    f.read(&c, 1);
    f.seekp(-5, std::ios::end);
    c = static_cast<char>(c ^ 0x5a);
    f.write(&c, 1);
  }
  const ToolRun i = run_tool("info " + q(dir_ / "map") + " --verify");
  EXPECT_EQ(i.code, 1) << i.out;
  EXPECT_NE(i.out.find(m.tiles.front().file), std::string::npos) << i.out;
  // Without --verify the summary still reads the manifest alone.
  EXPECT_EQ(run_tool("info " + q(dir_ / "map")).code, 0);
}

TEST_F(MapCliTest, RenderWritesAPicture) {
  ASSERT_EQ(build().code, 0);
  const ToolRun r = run_tool("render " + q(dir_ / "map") + " --out " + q(dir_ / "map.png") + " --resolution 0.5");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_GT(fs::file_size(dir_ / "map.png"), 100u);
}

TEST_F(MapCliTest, UsageErrorsExitTwoAndHelpExitsZero) {
  EXPECT_EQ(run_tool("build --out " + q(dir_ / "map")).code, 2);
  EXPECT_EQ(run_tool("frobnicate").code, 2);
  EXPECT_EQ(run_tool("build --drive " + q(dir_ / "drive.mcap") + " --out " + q(dir_ / "map") + " --utm-zone 99").code, 2);
  for (const char* cmd : {"build", "info", "render"}) {
    const ToolRun h = run_tool(std::string(cmd) + " --help");
    EXPECT_EQ(h.code, 0) << h.out;
    EXPECT_NE(h.out.find("usage: milepost-map " + std::string(cmd)), std::string::npos) << h.out;
  }
}

TEST_F(MapCliTest, MissingDriveExitsOne) {
  const ToolRun r = run_tool("build --drive " + q(dir_ / "nope.mcap") + " --out " + q(dir_ / "map"));
  EXPECT_EQ(r.code, 1) << r.out;
}

TEST_F(MapCliTest, BuildFromTwoDrivesLeavesOutATruckOnlyOneSawAndCountsIt) {
  test::SyntheticDrive with_truck;
  with_truck.truck = true;
  test::SyntheticDrive empty_shoulder;
  empty_shoulder.start_east = 500190.0;
  write_synthetic_drive((dir_ / "a.mcap").string(), with_truck);
  write_synthetic_drive((dir_ / "b.mcap").string(), empty_shoulder);
  const std::string drives = "build --drive " + q(dir_ / "a.mcap") + " --drive " + q(dir_ / "b.mcap");
  auto truck_voxels = [&](const fs::path& map) {
    const MapManifest m = read_manifest(map.string());
    int n = 0;
    for (const ManifestTile& e : m.tiles) {
      const Tile t = read_map_tile(map.string(), m, e);
      for (const NdtVoxel& v : t.voxels) {
        const Eigen::Vector3d w = t.info.origin + v.mean;
        n += w.x() > with_truck.truck_east0 && w.x() < with_truck.truck_east1 && w.y() > with_truck.truck_north0 &&
             w.y() < with_truck.truck_north1 + 0.1 && w.z() > with_truck.truck_bottom - 0.1;
      }
    }
    return n;
  };

  const ToolRun merged = run_tool(drives + " --out " + q(dir_ / "merged"));
  ASSERT_EQ(merged.code, 0) << merged.out;
  EXPECT_NE(merged.out.find("merge (--min-drives 2): "), std::string::npos) << merged.out;
  EXPECT_EQ(merged.out.find("merge (--min-drives 2): 0 of"), std::string::npos) << merged.out;
  EXPECT_NE(merged.out.find(" seen by one drive only"), std::string::npos) << merged.out;
  EXPECT_EQ(truck_voxels(dir_ / "merged"), 0);

  const ToolRun plain = run_tool(drives + " --min-drives 1 --out " + q(dir_ / "plain"));
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_NE(plain.out.find("merge: off"), std::string::npos) << plain.out;
  EXPECT_GT(truck_voxels(dir_ / "plain"), 20);

  EXPECT_EQ(run_tool(drives + " --min-drives 0 --out " + q(dir_ / "bad")).code, 2);
  const ToolRun help = run_tool("build --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--min-drives"), std::string::npos) << help.out;
}

}  // namespace
}  // namespace milepost::mapping
