#pragma once
// Map tiles: square tiles of the world (UTM, ENU) frame addressed by integer tile index, each with
// a double-precision origin at its south-west corner, so everything inside a tile is stored
// relative to that origin and float32 never loses precision however far the route runs.
#include "milepost/mapping/intensity_cell.hpp"
#include "milepost/mapping/ndt_voxel.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace milepost::mapping {

struct TileIndex {
  int32_t x = 0;  // easting / tile_size, floored
  int32_t y = 0;  // northing / tile_size, floored

  friend bool operator==(const TileIndex& a, const TileIndex& b) { return a.x == b.x && a.y == b.y; }
  friend bool operator!=(const TileIndex& a, const TileIndex& b) { return !(a == b); }
  friend bool operator<(const TileIndex& a, const TileIndex& b) {
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  }
};

// The partition of the world x-y plane into tiles. Tile (i, j) covers
// [i, i + 1) * tile_size east and [j, j + 1) * tile_size north; its origin is
// (i * tile_size, j * tile_size, origin_z).
class TileGrid {
 public:
  // Throws std::invalid_argument unless tile_size > 0 and finite.
  explicit TileGrid(double tile_size, double origin_z = 0.0);

  double tile_size() const { return tile_size_; }
  double origin_z() const { return origin_z_; }

  TileIndex index_of(double x, double y) const;
  Eigen::Vector3d origin_of(const TileIndex& index) const;
  // The tile holding a world point and the point relative to that tile's origin; the local x and
  // y are guaranteed to lie in [0, tile_size) even where rounding puts the point on a border.
  TileIndex locate(const Eigen::Vector3d& world, Eigen::Vector3d* local) const;

 private:
  double tile_size_;
  double origin_z_;
};

// Everything a tile stores besides its contents; written in the tile file header.
struct TileInfo {
  TileIndex index;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // UTM, m: the tile's south-west corner
  double tile_size = 64.0;
  NdtVoxelConfig ndt;
  IntensityCellConfig intensity;
};

struct Tile {
  TileInfo info;
  std::vector<NdtVoxel> voxels;       // sorted by VoxelIndex, each voxel once
  std::vector<IntensityCell> cells;   // sorted by CellIndex, each cell once

  // Lookups by tile-local index (binary search); nullptr when the voxel or cell is empty.
  const NdtVoxel* find_voxel(const VoxelIndex& index) const;
  const IntensityCell* find_cell(const CellIndex& index) const;
};

}  // namespace milepost::mapping
