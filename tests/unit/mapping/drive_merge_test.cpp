// Several drives into one map: what only one of the drives covering a place saw is left out.
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/tile_format.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <tuple>

#include "scratch_dir.hpp"
#include "synthetic_drive.hpp"

namespace milepost::mapping {
namespace {

namespace fs = std::filesystem;

class DriveMergeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Drive A passes a parked truck; drive B, 40 m further east, finds the shoulder empty. The
    // ground east of 500160 up to 500222 and the wall are seen by both.
    test::SyntheticDrive a;
    a.truck = true;
    test::SyntheticDrive b;
    b.start_east = 500190.0;
    write_synthetic_drive(path("a.mcap"), a);
    write_synthetic_drive(path("b.mcap"), b);
    truck_ = a;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  struct Built {
    std::vector<Tile> tiles;
    MergedDrivesStats stats;
  };
  Built build(const std::vector<std::string>& drives, uint32_t min_drives) const {
    MapBuilder builder;
    Built out;
    std::vector<std::string> paths;
    for (const auto& d : drives) paths.push_back(path(d));
    out.stats = add_drives(builder, paths, DriveMapOptions{}, min_drives);
    out.tiles = builder.build();
    return out;
  }
  bool in_truck(const Eigen::Vector3d& w, double margin) const {
    return w.x() > truck_.truck_east0 - margin && w.x() < truck_.truck_east1 + margin &&
           w.y() > truck_.truck_north0 - margin && w.y() < truck_.truck_north1 + margin &&
           w.z() > truck_.truck_bottom - margin && w.z() < truck_.truck_top + margin;
  }
  ::milepost::test::ScratchDir scratch_{"milepost_drive_merge_test"};
  const fs::path dir_ = scratch_.path();
  test::SyntheticDrive truck_;
};

using VoxelKey = std::tuple<int32_t, int32_t, int32_t, int32_t, int32_t>;
std::map<VoxelKey, const NdtVoxel*> by_key(const std::vector<Tile>& tiles) {
  std::map<VoxelKey, const NdtVoxel*> out;
  for (const Tile& t : tiles) {
    for (const NdtVoxel& v : t.voxels) out[{t.info.index.x, t.info.index.y, v.index.x, v.index.y, v.index.z}] = &v;
  }
  return out;
}

TEST_F(DriveMergeTest, TruckSeenByOneOfTwoCoveringDrivesIsLeftOutOfBothLayers) {
  const Built merged = build({"a.mcap", "b.mcap"}, 2);
  const Built plain = build({"a.mcap", "b.mcap"}, 1);
  EXPECT_TRUE(merged.stats.merged);
  EXPECT_FALSE(plain.stats.merged);

  int truck_in_plain = 0;
  for (const Tile& t : plain.tiles) {
    for (const NdtVoxel& v : t.voxels) truck_in_plain += in_truck(t.info.origin + v.mean, 0.05);
  }
  ASSERT_GT(truck_in_plain, 20) << "the reference map must show the truck";
  for (const Tile& t : merged.tiles) {
    for (const NdtVoxel& v : t.voxels) {
      const Eigen::Vector3d w = t.info.origin + v.mean;
      EXPECT_FALSE(in_truck(w, 0.8)) << "voxel at " << w.transpose();
    }
  }
  EXPECT_GT(merged.stats.merge.voxels_excluded, 20u);
  EXPECT_EQ(merged.stats.merge.voxels_excluded, merged.stats.merge.voxels_excluded_single);
  uint64_t excluded_points = 0;
  for (const DriveMapStats& s : merged.stats.drives) excluded_points += s.points_excluded;
  EXPECT_GT(excluded_points, 1000u);
  EXPECT_EQ(merged.stats.drives[1].points_excluded, 0u) << "drive B saw nothing the merge dropped";

  // The cells under the truck keep only the ground's intensity (40): the truck's points (200)
  // did not enter the statistics.
  int footprint_cells = 0, bright_in_plain = 0;
  auto footprint = [&](const Tile& t, const IntensityCell& c) {
    const double cs = t.info.intensity.cell_size;
    const double x = t.info.origin.x() + (c.index.x + 0.5) * cs, y = t.info.origin.y() + (c.index.y + 0.5) * cs;
    return x > truck_.truck_east0 && x < truck_.truck_east1 && y > truck_.truck_north0 && y < truck_.truck_north1;
  };
  for (const Tile& t : merged.tiles) {
    for (const IntensityCell& c : t.cells) {
      if (!footprint(t, c)) continue;
      ++footprint_cells;
      EXPECT_EQ(c.mean_q, quantize_intensity(40.0));
    }
  }
  for (const Tile& t : plain.tiles) {
    for (const IntensityCell& c : t.cells) bright_in_plain += footprint(t, c) && c.mean() > 41.0;
  }
  EXPECT_GT(footprint_cells, 10);
  EXPECT_GT(bright_in_plain, 10);
}

TEST_F(DriveMergeTest, StaticStructureKeepsBothDrivesPointsAndSingleDrivePlacesAreKept) {
  const Built merged_map = build({"a.mcap", "b.mcap"}, 2);
  const Built a_map = build({"a.mcap"}, 2);
  const Built b_map = build({"b.mcap"}, 2);
  const auto merged = by_key(merged_map.tiles);
  const auto only_a = by_key(a_map.tiles);
  const auto only_b = by_key(b_map.tiles);
  int both = 0, a_only_kept = 0, b_only_kept = 0, wall = 0;
  for (const auto& [key, va] : only_a) {
    auto vb = only_b.find(key);
    auto vm = merged.find(key);
    if (vb != only_b.end()) {
      ASSERT_NE(vm, merged.end()) << "a voxel both drives saw is missing";
      EXPECT_EQ(vm->second->count, va->count + vb->second->count);
      ++both;
      wall += va->mean.z() > 98.6;  // above the ground (98 m): the wall
    } else {
      // Seen by A alone: kept with A's points unless it is the truck (which B covers).
      if (vm != merged.end()) {
        EXPECT_GE(vm->second->count, va->count);  // plus B's, when B had too few for a voxel
        ++a_only_kept;
      }
    }
  }
  for (const auto& [key, vb] : only_b) {
    if (only_a.count(key) == 0 && merged.count(key) != 0) {
      EXPECT_GE(merged.at(key)->count, vb->count);
      ++b_only_kept;
    }
  }
  EXPECT_GT(both, 200);
  EXPECT_GT(wall, 20);
  EXPECT_GT(a_only_kept, 200) << "the ground west of drive B's start is A's alone";
  EXPECT_GT(b_only_kept, 200) << "the ground east of drive A's end is B's alone";
}

TEST_F(DriveMergeTest, ASingleDriveIsKeptAsIs) {
  const Built merged = build({"a.mcap"}, 2);
  EXPECT_FALSE(merged.stats.merged);
  MapBuilder builder;
  add_drive(builder, path("a.mcap"), DriveMapOptions{});
  const std::vector<Tile> plain = builder.build();
  ASSERT_EQ(merged.tiles.size(), plain.size());
  for (size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(encode_tile(merged.tiles[i]), encode_tile(plain[i]));
}

TEST_F(DriveMergeTest, MergeIsDeterministic) {
  const Built one = build({"a.mcap", "b.mcap"}, 2);
  const Built two = build({"a.mcap", "b.mcap"}, 2);
  ASSERT_EQ(one.tiles.size(), two.tiles.size());
  for (size_t i = 0; i < one.tiles.size(); ++i) EXPECT_EQ(encode_tile(one.tiles[i]), encode_tile(two.tiles[i]));
  EXPECT_EQ(one.stats.merge.voxels_excluded, two.stats.merge.voxels_excluded);
}

TEST(MapBuilderMerge, RefusesBadArguments) {
  MapBuilder builder;
  EXPECT_THROW(builder.observe(64, 0.0, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(builder.exclude_unconfirmed(0), std::invalid_argument);
  builder.add_point(1.0, 1.0, 1.0, 1.0f);
  EXPECT_THROW(builder.exclude_unconfirmed(2), std::logic_error);
}

TEST(MapBuilderMerge, CoverageCountsOnlyDrivesThatReachedDownToTheVoxel) {
  // Drive 0 saw a column from z 0 up to 4 m; drive 1 saw the same column only from 2.4 m up
  // (something hid its lower part). The low voxels are covered by drive 0 alone and stay; the
  // top voxel, seen by drive 0 only but covered by both, goes.
  MapBuilderConfig config;
  config.ndt.min_points = 1;
  MapBuilder builder(config);
  for (double z = 0.1; z < 4.0; z += 0.8) builder.observe(0, 10.1, 10.1, z);
  for (double z = 2.5; z < 3.3; z += 0.8) builder.observe(1, 10.1, 10.1, z);
  const MapBuilder::MergeStats s = builder.exclude_unconfirmed(2);
  EXPECT_EQ(s.drives, 2u);
  EXPECT_EQ(s.voxels_observed, 5u);
  EXPECT_EQ(s.voxels_excluded, 1u);
  for (double z = 0.1; z < 4.0; z += 0.8) builder.add_point(10.1, 10.1, z, 1.0f);
  EXPECT_EQ(builder.points_excluded(), 1u);
  const std::vector<Tile> tiles = builder.build();
  ASSERT_EQ(tiles.size(), 1u);
  ASSERT_EQ(tiles[0].voxels.size(), 4u);
  EXPECT_EQ(tiles[0].voxels.back().index.z, 3);  // 2.4..3.2 m; the one above is gone
}

}  // namespace
}  // namespace milepost::mapping
