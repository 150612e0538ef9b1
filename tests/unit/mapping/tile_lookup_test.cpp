// The constant-time voxel and cell lookups against the binary search they replace.
#include "milepost/mapping/tile.hpp"

#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/tile_format.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace milepost::mapping {
namespace {

// A tile with sparse voxels over several heights (gaps inside columns) and cells in patches
// (gaps inside rows), touching the tile's borders.
Tile sparse_tile(uint32_t seed) {
  MapBuilderConfig config;
  config.ndt.min_points = 1;
  MapBuilder builder(config);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double e0 = 620032.0 - 64.0 * 0.5, n0 = 3459968.0;  // tile (9687, 54062)
  const TileGrid grid(64.0);
  const Eigen::Vector3d o = grid.origin_of(grid.index_of(e0 + 1.0, n0 + 1.0));
  for (int i = 0; i < 40000; ++i) {
    double x = 64.0 * u(rng), y = 64.0 * u(rng);
    if (i % 7 == 0) x = (i % 2) ? 0.01 : 63.99;  // the borders
    if (u(rng) < 0.5 && x > 20.0 && x < 40.0) continue;  // a patchy band
    const double z = (i % 3 == 0) ? 15.0 * u(rng) : 0.3 * u(rng);
    builder.add_point(o.x() + x, o.y() + y, o.z() + z, static_cast<float>(255.0 * u(rng)));
  }
  const std::vector<Tile> tiles = builder.build();
  EXPECT_EQ(tiles.size(), 1u);
  return tiles.front();
}

void expect_lookups_agree(const Tile& tile, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int32_t> vxy(-3, 83), vz(-5, 25), cxy(-3, 515);
  size_t voxel_hits = 0, cell_hits = 0;
  for (int i = 0; i < 200000; ++i) {
    const VoxelIndex v{vxy(rng), vxy(rng), vz(rng)};
    const NdtVoxel* fast = tile.find_voxel(v);
    ASSERT_EQ(fast, tile.find_voxel_sorted(v)) << v.x << " " << v.y << " " << v.z;
    voxel_hits += fast != nullptr;
    const CellIndex c{cxy(rng), cxy(rng)};
    const IntensityCell* fast_cell = tile.find_cell(c);
    ASSERT_EQ(fast_cell, tile.find_cell_sorted(c)) << c.x << " " << c.y;
    cell_hits += fast_cell != nullptr;
  }
  // Every stored entry is found where it is.
  for (const NdtVoxel& v : tile.voxels) ASSERT_EQ(tile.find_voxel(v.index), &v);
  for (const IntensityCell& c : tile.cells) ASSERT_EQ(tile.find_cell(c.index), &c);
  EXPECT_GT(voxel_hits, 1000u);
  EXPECT_GT(cell_hits, 1000u);
  // and the extreme indices are misses, not out-of-bounds reads.
  for (int32_t big : {INT32_MIN, -1, 80, 512, INT32_MAX}) {
    EXPECT_EQ(tile.find_voxel({big, 0, 0}), tile.find_voxel_sorted({big, 0, 0}));
    EXPECT_EQ(tile.find_voxel({0, 0, big}), tile.find_voxel_sorted({0, 0, big}));
    EXPECT_EQ(tile.find_cell({big, 3}), tile.find_cell_sorted({big, 3}));
    EXPECT_EQ(tile.find_cell({3, big}), tile.find_cell_sorted({3, big}));
  }
}

TEST(TileLookup, ConstantTimeLookupsAgreeWithTheBinarySearchOnRandomQueries) {
  const Tile tile = sparse_tile(3);
  ASSERT_TRUE(tile.lookup.has_voxels());
  ASSERT_TRUE(tile.lookup.has_cells());
  expect_lookups_agree(tile, 17);
}

TEST(TileLookup, ADecodedTileHasItsTablesAndTheyAgree) {
  const Tile built = sparse_tile(4);
  const std::vector<uint8_t> bytes = encode_tile(built);
  const Tile tile = decode_tile(bytes.data(), bytes.size(), "mem");
  EXPECT_TRUE(tile.lookup.has_voxels());
  EXPECT_TRUE(tile.lookup.has_cells());
  expect_lookups_agree(tile, 18);
}

TEST(TileLookup, ATileWhoseVectorsChangedFallsBackToTheBinarySearch) {
  Tile tile = sparse_tile(5);
  NdtVoxel extra;
  extra.index = {79, 79, 40};
  ASSERT_LT(tile.voxels.back().index, extra.index);
  tile.voxels.push_back(extra);
  EXPECT_EQ(tile.find_voxel(extra.index), &tile.voxels.back());
  tile.build_index();
  EXPECT_EQ(tile.find_voxel(extra.index), &tile.voxels.back());
  expect_lookups_agree(tile, 19);
}

TEST(TileLookup, ATileBuiltByHandWithoutTablesUsesTheBinarySearch) {
  Tile tile;
  tile.voxels.resize(2);
  tile.voxels[0].index = {1, 2, 3};
  tile.voxels[1].index = {1, 2, 5};
  EXPECT_FALSE(tile.lookup.has_voxels());
  EXPECT_EQ(tile.find_voxel({1, 2, 5}), &tile.voxels[1]);
  EXPECT_EQ(tile.find_voxel({1, 2, 4}), nullptr);
}

}  // namespace
}  // namespace milepost::mapping
