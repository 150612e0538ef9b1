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

// Constant-time lookup tables over a tile's sorted voxels and cells. The voxels of one (x, y)
// column are contiguous in the sorted order and so are the cells of one row: each column (row)
// keeps the span of z (x) it occupies and a slot per index of that span holding the entry's
// position + 1 (0 = empty), so a lookup is two array reads.
class TileLookup {
 public:
  // Empty tables unless the tile's sizes give a whole number of voxels and cells per side.
  static TileLookup build(const TileInfo& info, const std::vector<NdtVoxel>& voxels,
                          const std::vector<IntensityCell>& cells);

  bool has_voxels() const { return voxel_entries_ > 0; }
  bool has_cells() const { return cell_entries_ > 0; }
  size_t voxel_entries() const { return voxel_entries_; }
  size_t cell_entries() const { return cell_entries_; }
  // Position in the sorted vector, or -1 when empty.
  int64_t voxel(const VoxelIndex& index) const;
  int64_t cell(const CellIndex& index) const;

 private:
  struct Span {
    uint32_t first_slot = 0;
    int32_t begin = 0;  // first z (x) of the span
    uint32_t size = 0;  // 0: nothing in this column (row)
  };
  int32_t voxels_per_side_ = 0;
  int32_t cells_per_side_ = 0;
  size_t voxel_entries_ = 0;  // voxels.size() when built: a stale table is not used
  size_t cell_entries_ = 0;
  std::vector<Span> columns_;  // x * voxels_per_side + y
  std::vector<uint32_t> voxel_slots_;
  std::vector<Span> rows_;     // y
  std::vector<uint32_t> cell_slots_;
};

struct Tile {
  TileInfo info;
  std::vector<NdtVoxel> voxels;       // sorted by VoxelIndex, each voxel once
  std::vector<IntensityCell> cells;   // sorted by CellIndex, each cell once
  // Built by build_index (decode_tile and MapBuilder::build_tile call it); rebuild after
  // changing voxels or cells. Without it (or when the vectors' sizes changed) the lookups fall
  // back to the binary search.
  TileLookup lookup = {};

  void build_index() { lookup = TileLookup::build(info, voxels, cells); }

  // Lookups by tile-local index, O(1) through `lookup`; nullptr when the voxel or cell is empty.
  const NdtVoxel* find_voxel(const VoxelIndex& index) const;
  const IntensityCell* find_cell(const CellIndex& index) const;
  // The reference: binary search over the sorted vectors.
  const NdtVoxel* find_voxel_sorted(const VoxelIndex& index) const;
  const IntensityCell* find_cell_sorted(const CellIndex& index) const;
};

}  // namespace milepost::mapping
