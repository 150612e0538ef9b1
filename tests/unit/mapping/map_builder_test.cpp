#include "milepost/mapping/map_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace milepost::mapping {
namespace {

struct Point {
  Eigen::Vector3d p;
  float intensity;
};

std::vector<Point> local_cloud(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> out(n);
  for (auto& pt : out) {
    pt.p = {20.0 + 6.0 * u(rng), 30.0 + 4.0 * u(rng), 1.0 + 2.0 * u(rng)};
    pt.intensity = static_cast<float>(200.0 * u(rng));
  }
  return out;
}

Tile build_at(const std::vector<Point>& cloud, const Eigen::Vector3d& offset) {
  MapBuilder builder;
  for (const auto& pt : cloud) {
    const Eigen::Vector3d w = offset + pt.p;
    builder.add_point(w.x(), w.y(), w.z(), pt.intensity);
  }
  const std::vector<Tile> tiles = builder.build();
  EXPECT_EQ(tiles.size(), 1u);
  return tiles.front();
}

TEST(MapBuilder, SameLocalStatisticsAtUtmScaleAsAtTheOrigin) {
  const auto cloud = local_cloud(30000, 5);
  // Tile (9687, 54062) of 64 m: easting 619,968 m, northing 3,459,968 m.
  const TileGrid grid(64.0);
  const TileIndex far = grid.index_of(620000.0, 3460000.0);
  const Eigen::Vector3d far_origin = grid.origin_of(far);
  const Tile at_origin = build_at(cloud, Eigen::Vector3d::Zero());
  const Tile at_utm = build_at(cloud, far_origin);
  EXPECT_EQ(at_utm.info.index, far);
  EXPECT_EQ(at_utm.info.origin, far_origin);
  ASSERT_EQ(at_origin.voxels.size(), at_utm.voxels.size());
  ASSERT_GT(at_origin.voxels.size(), 50u);
  for (size_t i = 0; i < at_origin.voxels.size(); ++i) {
    const NdtVoxel& a = at_origin.voxels[i];
    const NdtVoxel& b = at_utm.voxels[i];
    ASSERT_EQ(a.index, b.index);
    EXPECT_EQ(a.count, b.count);
    EXPECT_LE((a.mean - b.mean).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LE((a.covariance - b.covariance).cwiseAbs().maxCoeff(), 1e-6);
  }
  ASSERT_EQ(at_origin.cells.size(), at_utm.cells.size());
  for (size_t i = 0; i < at_origin.cells.size(); ++i) {
    EXPECT_EQ(at_origin.cells[i].index, at_utm.cells[i].index);
    EXPECT_EQ(at_origin.cells[i].count, at_utm.cells[i].count);
  }
}

TEST(MapBuilder, VoxelsAndCellsMatchBruteForceGrouping) {
  MapBuilderConfig config;
  config.ndt.min_points = 1;
  config.ndt.horizontal_surfaces = false;  // the points' statistics
  MapBuilder builder(config);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> ux(620000.0 - 10.0, 620000.0 + 70.0);
  std::uniform_real_distribution<double> uy(3460000.0 - 5.0, 3460000.0 + 5.0);
  std::uniform_real_distribution<double> uz(-1.0, 1.0);
  // Reference: group by (tile, voxel) with the definition's floors, then two-pass statistics.
  std::map<std::tuple<int, int, int, int, int>, std::vector<Eigen::Vector3d>> groups;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d w(ux(rng), uy(rng), uz(rng));
    builder.add_point(w.x(), w.y(), w.z(), 1.0f);
    const int tx = static_cast<int>(std::floor(w.x() / 64.0));
    const int ty = static_cast<int>(std::floor(w.y() / 64.0));
    const Eigen::Vector3d local = w - Eigen::Vector3d(tx * 64.0, ty * 64.0, 0.0);
    groups[{tx, ty, static_cast<int>(std::floor(local.x() / 0.8)),
            static_cast<int>(std::floor(local.y() / 0.8)), static_cast<int>(std::floor(local.z() / 0.8))}]
        .push_back(local);
  }
  size_t voxels = 0;
  for (const Tile& tile : builder.build()) {
    for (const NdtVoxel& v : tile.voxels) {
      ++voxels;
      const auto it = groups.find({tile.info.index.x, tile.info.index.y, v.index.x, v.index.y, v.index.z});
      ASSERT_NE(it, groups.end());
      const auto& pts = it->second;
      ASSERT_EQ(v.count, pts.size());
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& p : pts) mean += p;
      mean /= static_cast<double>(pts.size());
      EXPECT_LE((v.mean - mean).norm(), 1e-9 * mean.norm());
    }
  }
  EXPECT_EQ(voxels, groups.size());
}

TEST(MapBuilder, PointsSpanningTileBordersLandInTheRightTiles) {
  MapBuilderConfig config;
  config.ndt.min_points = 1;
  MapBuilder builder(config);
  const double border_e = 9688 * 64.0;  // 620,032 m
  const double border_n = 54063 * 64.0; // 3,460,032 m
  const double below_e = std::nextafter(border_e, 0.0);
  const double below_n = std::nextafter(border_n, 0.0);
  builder.add_point(below_e, below_n, 0.0, 1.0f);   // last representable point of tile (9687, 54062)
  builder.add_point(border_e, below_n, 0.0, 2.0f);  // first point of (9688, 54062)
  builder.add_point(below_e, border_n, 0.0, 3.0f);  // (9687, 54063)
  builder.add_point(border_e, border_n, 0.0, 4.0f); // (9688, 54063)
  builder.add_point(border_e - 0.9, border_n + 0.01, 0.0, 5.0f);  // (9687, 54063), voxel 78
  const std::vector<Tile> tiles = builder.build();
  ASSERT_EQ(tiles.size(), 4u);
  // TileIndex order is row-major, south row first.
  EXPECT_EQ(tiles[0].info.index, (TileIndex{9687, 54062}));
  EXPECT_EQ(tiles[1].info.index, (TileIndex{9688, 54062}));
  EXPECT_EQ(tiles[2].info.index, (TileIndex{9687, 54063}));
  EXPECT_EQ(tiles[3].info.index, (TileIndex{9688, 54063}));
  EXPECT_EQ(tiles[0].voxels.size(), 1u);
  EXPECT_EQ(tiles[0].voxels[0].index, (VoxelIndex{79, 79, 0}));
  EXPECT_EQ(tiles[0].cells[0].index, (CellIndex{511, 511}));
  EXPECT_EQ(tiles[1].voxels[0].index, (VoxelIndex{0, 79, 0}));
  EXPECT_EQ(tiles[2].voxels.size(), 2u);
  EXPECT_EQ(tiles[2].cells.size(), 2u);
  EXPECT_EQ(tiles[3].voxels[0].index, (VoxelIndex{0, 0, 0}));
  for (const Tile& t : tiles) {
    for (const NdtVoxel& v : t.voxels) {
      EXPECT_GE(v.mean.x(), 0.0);
      EXPECT_LT(v.mean.x(), 64.0);
      EXPECT_GE(v.mean.y(), 0.0);
      EXPECT_LT(v.mean.y(), 64.0);
    }
  }
}

TEST(TileGrid, LocateKeepsLocalCoordinatesInsideTheTile) {
  const TileGrid grid(64.0);
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> k(-100000, 100000);
  for (int i = 0; i < 10000; ++i) {
    const double x = std::nextafter(k(rng) * 64.0, (i % 2) ? 1e9 : -1e9);
    const double y = std::nextafter(k(rng) * 64.0, (i % 3) ? 1e9 : -1e9);
    Eigen::Vector3d local;
    const TileIndex t = grid.locate({x, y, 0.0}, &local);
    ASSERT_GE(local.x(), 0.0);
    ASSERT_LT(local.x(), 64.0);
    ASSERT_GE(local.y(), 0.0);
    ASSERT_LT(local.y(), 64.0);
    ASSERT_LE(std::abs(grid.origin_of(t).x() + local.x() - x), 1e-9);
    ASSERT_LE(std::abs(grid.origin_of(t).y() + local.y() - y), 1e-9);
  }
}

TEST(MapBuilder, VoxelsBelowMinimumPointsAreLeftOut) {
  MapBuilder builder;  // min_points 5
  for (int i = 0; i < 4; ++i) builder.add_point(0.1 + 0.001 * i, 0.1, 0.1, 1.0f);
  for (int i = 0; i < 5; ++i) builder.add_point(2.1 + 0.001 * i, 0.1, 0.1, 1.0f);
  const Tile tile = builder.build_tile({0, 0});
  ASSERT_EQ(tile.voxels.size(), 1u);
  EXPECT_EQ(tile.voxels[0].index, (VoxelIndex{2, 0, 0}));
  EXPECT_EQ(tile.cells.size(), 2u);  // intensity min_points 1
  EXPECT_NE(tile.find_voxel({2, 0, 0}), nullptr);
  EXPECT_EQ(tile.find_voxel({0, 0, 0}), nullptr);
}

TEST(MapBuilder, NonFinitePointsAreDroppedAndCounted) {
  MapBuilder builder;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  builder.add_point(nan, 0.0, 0.0, 1.0f);
  builder.add_point(0.0, std::numeric_limits<double>::infinity(), 0.0, 1.0f);
  builder.add_point(0.0, 0.0, 0.0, std::numeric_limits<float>::quiet_NaN());
  builder.add_point(1.0, 1.0, 1.0, 1.0f);
  EXPECT_EQ(builder.points_dropped(), 3u);
  EXPECT_EQ(builder.points_added(), 1u);
}

TEST(MapBuilder, NdtOnlyPointsEnterTheVoxelButNoCell) {
  MapBuilderConfig config;
  config.ndt.min_points = 1;
  MapBuilder builder(config);
  // A road point, and a wall point above it the intensity band leaves out (its NaN intensity is
  // not used).
  builder.add_point(10.05, 20.05, 0.1, 40.0f);
  builder.add_point(10.30, 20.30, 0.3, std::numeric_limits<float>::quiet_NaN(), false);
  builder.add_point(30.05, 20.05, 3.0, 90.0f, false);
  EXPECT_EQ(builder.points_added(), 3u);
  EXPECT_EQ(builder.points_ndt_only(), 2u);
  EXPECT_EQ(builder.points_dropped(), 0u);
  const Tile tile = builder.build_tile({0, 0});
  ASSERT_EQ(tile.voxels.size(), 2u);
  EXPECT_EQ(tile.voxels[0].count, 2u);  // voxel (12, 25, 0): both the road and the wall point
  EXPECT_EQ(tile.voxels[1].count, 1u);  // voxel (37, 25, 3): the wall point alone
  ASSERT_EQ(tile.cells.size(), 1u);
  EXPECT_EQ(tile.cells[0].index, (CellIndex{80, 160}));
  EXPECT_EQ(tile.cells[0].count, 1u);
  EXPECT_EQ(tile.cells[0].mean_q, quantize_intensity(40.0));
}

TEST(MapBuilder, MergeLeavesNdtOnlyPointsOutToo) {
  MapBuilderConfig config;
  config.ndt.min_points = 1;
  MapBuilder builder(config);
  // Both drives cover the column from the ground up; only drive 0 saw something at 1.6..2.4 m.
  for (uint32_t d = 0; d < 2; ++d) builder.observe(d, 10.1, 20.1, 0.1);
  builder.observe(0, 10.1, 20.1, 2.0);
  const MapBuilder::MergeStats m = builder.exclude_unconfirmed(2);
  EXPECT_EQ(m.voxels_excluded, 1u);
  builder.add_point(10.1, 20.1, 0.1, 40.0f);
  builder.add_point(10.1, 20.1, 2.0, 90.0f, false);
  builder.add_point(10.1, 20.1, 2.0, 90.0f, true);
  EXPECT_EQ(builder.points_excluded(), 2u);
  EXPECT_EQ(builder.points_added(), 1u);
  EXPECT_EQ(builder.points_ndt_only(), 0u);
  const Tile tile = builder.build_tile({0, 0});
  ASSERT_EQ(tile.voxels.size(), 1u);
  EXPECT_EQ(tile.voxels[0].index.z, 0);
  ASSERT_EQ(tile.cells.size(), 1u);
  EXPECT_EQ(tile.cells[0].mean_q, quantize_intensity(40.0));
}

TEST(MapBuilder, IsDeterministic) {
  const auto cloud = local_cloud(5000, 9);
  const Tile a = build_at(cloud, {640.0, 1280.0, 0.0});
  const Tile b = build_at(cloud, {640.0, 1280.0, 0.0});
  ASSERT_EQ(a.voxels.size(), b.voxels.size());
  for (size_t i = 0; i < a.voxels.size(); ++i) {
    EXPECT_EQ(a.voxels[i].index, b.voxels[i].index);
    EXPECT_EQ(a.voxels[i].mean, b.voxels[i].mean);
    EXPECT_EQ(a.voxels[i].covariance, b.voxels[i].covariance);
  }
  EXPECT_EQ(a.cells, b.cells);
}

TEST(MapBuilder, RejectsTileSizeNotAMultipleOfTheResolutions) {
  MapBuilderConfig config;
  config.tile_size = 50.0;  // 62.5 voxels of 0.8 m
  EXPECT_THROW(MapBuilder{config}, std::invalid_argument);
  config.tile_size = 100.0;
  EXPECT_NO_THROW(MapBuilder{config});
  config.ndt.voxel_size = 0.0;
  EXPECT_THROW(MapBuilder{config}, std::invalid_argument);
}

}  // namespace
}  // namespace milepost::mapping
