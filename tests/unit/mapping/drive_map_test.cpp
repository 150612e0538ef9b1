// Building a map from a drive: deskewed world positions of the points and the drive's filters.
#include "milepost/mapping/drive_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>

#include "scratch_dir.hpp"
#include "synthetic_drive.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;

class DriveMapTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  ::milepost::test::ScratchDir scratch_{"milepost_drive_map_test"};
  const fs::path dir_ = scratch_.path();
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

TEST_F(DriveMapTest, IntensityBandDefaultsAreTheRoadSurfaceWithinTwelveMetres) {
  // The LiDAR localizer restricts its intensity points to the same band.
  const DriveMapOptions d;
  EXPECT_EQ(d.intensity_max_range_m, 12.0);
  EXPECT_EQ(d.intensity_max_height_m, 0.5);
}

uint64_t cell_points(const std::vector<Tile>& tiles) {
  uint64_t n = 0;
  for (const Tile& t : tiles) {
    for (const IntensityCell& c : t.cells) n += c.count;
  }
  return n;
}

TEST_F(DriveMapTest, WallAboveTheIntensityBandGoesIntoVoxelsButNotCells) {
  const test::SyntheticDrive drive;
  write_synthetic_drive(path("drive.mcap"), drive);
  // Between the ground (body z -2) and the foot of the wall (body z -1): cells see the ground only.
  DriveMapOptions ground_only;
  ground_only.intensity_max_height_m = -1.5;
  ground_only.intensity_max_range_m = 100.0;  // the height alone decides here
  MapBuilder builder;
  DriveMapStats stats;
  add_drive(builder, path("drive.mcap"), ground_only, &stats);
  const std::vector<Tile> tiles = builder.build();
  int wall_voxels = 0;
  for (const WorldVoxel& v : world_voxels(builder)) wall_voxels += v.mean.z() > drive.up - 1.4;
  EXPECT_GT(wall_voxels, 50);
  int cells = 0;
  for (const Tile& t : tiles) {
    for (const IntensityCell& c : t.cells) {
      ++cells;
      EXPECT_EQ(c.mean_q, quantize_intensity(40.0)) << "a wall point (intensity 100) entered a cell";
    }
  }
  EXPECT_GT(cells, 1000);
  // Every wall point is outside the band: 101 x 21 per scan.
  EXPECT_EQ(stats.points_ndt_only, 101u * 21u * static_cast<uint64_t>(drive.scans));
  EXPECT_EQ(cell_points(tiles), stats.points_added - stats.points_ndt_only);

  // The default height (body z <= 0.5) keeps the foot of the wall, the rest goes to the NDT layer only.
  MapBuilder with_defaults;
  DriveMapStats default_stats;
  DriveMapOptions default_height;
  default_height.intensity_max_range_m = 100.0;
  add_drive(with_defaults, path("drive.mcap"), default_height, &default_stats);
  EXPECT_EQ(default_stats.points_added, stats.points_added);
  EXPECT_GT(default_stats.points_ndt_only, 0u);
  EXPECT_LT(default_stats.points_ndt_only, stats.points_ndt_only);
  EXPECT_EQ(cell_points(with_defaults.build()), default_stats.points_added - default_stats.points_ndt_only);
}

TEST_F(DriveMapTest, GroundBeyondTheIntensityRangeGoesIntoVoxelsButNotCells) {
  test::SyntheticDrive drive;
  drive.add_filtered_points = false;
  write_synthetic_drive(path("drive.mcap"), drive);
  DriveMapOptions options;
  options.intensity_max_range_m = 15.0;
  options.intensity_max_height_m = -1.5;  // the ground only, so the extent is the ground's
  MapBuilder builder;
  DriveMapStats stats;
  add_drive(builder, path("drive.mcap"), options, &stats);
  // The ground reaches 30 m ahead and behind; cells only 15 m from the truck's path.
  const double first = drive.east_at(drive.stamp(0) - from_seconds(drive.sweep_s));
  const double last = drive.east_at(drive.stamp(drive.scans - 1));
  double cell_min = 1e18, cell_max = -1e18, voxel_min = 1e18, voxel_max = -1e18;
  for (const Tile& t : builder.build()) {
    const double cs = t.info.intensity.cell_size;
    for (const IntensityCell& c : t.cells) {
      const double x = t.info.origin.x() + (c.index.x + 0.5) * cs;
      cell_min = std::min(cell_min, x);
      cell_max = std::max(cell_max, x);
    }
    for (const NdtVoxel& v : t.voxels) {
      if (v.mean.z() + t.info.origin.z() > drive.up - 1.4) continue;
      voxel_min = std::min(voxel_min, t.info.origin.x() + v.mean.x());
      voxel_max = std::max(voxel_max, t.info.origin.x() + v.mean.x());
    }
  }
  EXPECT_GE(cell_min, first - 15.0 - 0.2);
  EXPECT_LE(cell_max, last + 15.0 + 0.2);
  EXPECT_LT(voxel_min, first - 25.0);
  EXPECT_GT(voxel_max, last + 25.0);
  EXPECT_GT(stats.points_ndt_only, 0u);
  EXPECT_EQ(cell_points(builder.build()), stats.points_added - stats.points_ndt_only);
}

TEST_F(DriveMapTest, IntensityBandOutOfRangeIsRefused) {
  const test::SyntheticDrive drive;
  write_synthetic_drive(path("drive.mcap"), drive);
  MapBuilder builder;
  DriveMapOptions zero_range;
  zero_range.intensity_max_range_m = 0.0;
  EXPECT_THROW(add_drive(builder, path("drive.mcap"), zero_range), std::invalid_argument);
  DriveMapOptions nan_height;
  nan_height.intensity_max_height_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(add_drive(builder, path("drive.mcap"), nan_height), std::invalid_argument);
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
