// Building a map from a drive: deskewed world positions of the points and the drive's filters.
#include "milepost/mapping/drive_map.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "synthetic_drive.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;

class DriveMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("milepost_drive_map_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

struct WorldVoxel {
  Eigen::Vector3d mean;
  uint32_t count;
};

std::vector<WorldVoxel> world_voxels(const MapBuilder& builder) {
  std::vector<WorldVoxel> out;
  for (const Tile& tile : builder.build()) {
    for (const NdtVoxel& v : tile.voxels) out.push_back({tile.info.origin + v.mean, v.count});
  }
  return out;
}

TEST_F(DriveMapTest, DeskewPutsGroundAtWorldHeightAndWallAtWorldEasting) {
  const test::SyntheticDrive drive;
  write_synthetic_drive(path("drive.mcap"), drive);
  MapBuilder builder;
  DriveMapStats stats;
  add_drive(builder, path("drive.mcap"), DriveMapOptions{}, &stats);
  EXPECT_EQ(stats.scans, static_cast<uint64_t>(drive.scans));
  EXPECT_EQ(stats.points_outside_poses, 0u);

  int ground = 0, wall = 0;
  for (const WorldVoxel& v : world_voxels(builder)) {
    if (v.mean.z() < drive.up - 1.4) {
      ++ground;
      EXPECT_NEAR(v.mean.z(), drive.up - 2.0, 1e-3) << "ground voxel at x " << v.mean.x();
    } else {
      ++wall;
      EXPECT_NEAR(v.mean.x(), drive.wall_east, 0.05) << "wall voxel at y " << v.mean.y() << " z " << v.mean.z();
    }
  }
  EXPECT_GT(ground, 100);
  EXPECT_GT(wall, 50);
}

TEST_F(DriveMapTest, WithoutTimeOffsetsTheWallSmearsByTheTruckMotion) {
  // The reference for the test above: the same body points placed at the scan pose spread the wall
  // over the 3 m the truck drives during a sweep.
  test::SyntheticDrive drive;
  drive.zero_time_offsets = true;
  write_synthetic_drive(path("drive.mcap"), drive);
  MapBuilder builder;
  add_drive(builder, path("drive.mcap"), DriveMapOptions{});
  double worst = 0.0;
  for (const WorldVoxel& v : world_voxels(builder)) {
    if (v.mean.z() >= drive.up - 1.4) worst = std::max(worst, std::abs(v.mean.x() - drive.wall_east));
  }
  EXPECT_GT(worst, 1.0);
}

TEST_F(DriveMapTest, SkipsPointsBeyondRangeAndAboveTheTruck) {
  const test::SyntheticDrive drive;
  write_synthetic_drive(path("drive.mcap"), drive);
  MapBuilder builder;
  DriveMapStats stats;
  add_drive(builder, path("drive.mcap"), DriveMapOptions{}, &stats);
  EXPECT_EQ(stats.points_too_high, static_cast<uint64_t>(drive.scans));
  EXPECT_EQ(stats.points_out_of_range, static_cast<uint64_t>(drive.scans));
  EXPECT_EQ(builder.points_added(), stats.points_added);

  DriveMapOptions loose;
  loose.max_range_m = 100.0;
  loose.max_height_m = 20.0;
  MapBuilder all;
  DriveMapStats all_stats;
  add_drive(all, path("drive.mcap"), loose, &all_stats);
  EXPECT_EQ(all_stats.points_added, stats.points_added + 2u * static_cast<uint64_t>(drive.scans));
}

TEST_F(DriveMapTest, ScanStrideUsesEveryNthScan) {
  const test::SyntheticDrive drive;
  write_synthetic_drive(path("drive.mcap"), drive);
  MapBuilder builder;
  DriveMapOptions options;
  options.scan_stride = 4;
  DriveMapStats stats;
  add_drive(builder, path("drive.mcap"), options, &stats);
  EXPECT_EQ(stats.scans, 4u);  // scans 0, 4, 8, 12 of 15
}

TEST_F(DriveMapTest, FileWithoutLidarOrPosesIsAClearError) {
  test::SyntheticDrive no_lidar;
  no_lidar.write_lidar = false;
  write_synthetic_drive(path("no_lidar.mcap"), no_lidar);
  test::SyntheticDrive no_poses;
  no_poses.write_poses = false;
  write_synthetic_drive(path("no_poses.mcap"), no_poses);
  MapBuilder builder;
  for (const auto& [file, topic] : {std::pair<std::string, std::string>{"no_lidar.mcap", topics::kLidarPoints},
                                    {"no_poses.mcap", topics::kGroundTruth}}) {
    try {
      add_drive(builder, path(file), DriveMapOptions{});
      ADD_FAILURE() << file << " was accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file), std::string::npos) << what;
      EXPECT_NE(what.find("no " + topic + " topic"), std::string::npos) << what;
    }
  }
  EXPECT_EQ(builder.points_added(), 0u);
}

}  // namespace
}  // namespace milepost::mapping
