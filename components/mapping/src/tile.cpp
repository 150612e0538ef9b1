#include "milepost/mapping/tile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace milepost::mapping {

TileGrid::TileGrid(double tile_size, double origin_z) : tile_size_(tile_size), origin_z_(origin_z) {
  if (!(tile_size > 0.0) || !std::isfinite(tile_size)) {
    throw std::invalid_argument("TileGrid: tile_size must be positive and finite");
  }
}

TileIndex TileGrid::index_of(double x, double y) const {
  return {static_cast<int32_t>(std::floor(x / tile_size_)),
          static_cast<int32_t>(std::floor(y / tile_size_))};
}

Eigen::Vector3d TileGrid::origin_of(const TileIndex& index) const {
  return {static_cast<double>(index.x) * tile_size_, static_cast<double>(index.y) * tile_size_,
          origin_z_};
}

namespace {
// x / size can round to the next integer for x just below a border; move the point to the tile
// whose half-open interval really contains it.
void settle(int32_t* index, double* local, double size) {
  if (*local < 0.0) {
    --*index;
    *local += size;
  } else if (*local >= size) {
    ++*index;
    *local -= size;
  }
  // A tiny negative local plus size can round to exactly size.
  if (*local >= size) *local = std::nextafter(size, 0.0);
}
}  // namespace

TileIndex TileGrid::locate(const Eigen::Vector3d& world, Eigen::Vector3d* local) const {
  TileIndex index = index_of(world.x(), world.y());
  Eigen::Vector3d l = world - origin_of(index);
  settle(&index.x, &l.x(), tile_size_);
  settle(&index.y, &l.y(), tile_size_);
  if (local) *local = l;
  return index;
}

const NdtVoxel* Tile::find_voxel(const VoxelIndex& index) const {
  auto it = std::lower_bound(voxels.begin(), voxels.end(), index,
                             [](const NdtVoxel& v, const VoxelIndex& i) { return v.index < i; });
  return it != voxels.end() && it->index == index ? &*it : nullptr;
}

const IntensityCell* Tile::find_cell(const CellIndex& index) const {
  auto it = std::lower_bound(cells.begin(), cells.end(), index,
                             [](const IntensityCell& c, const CellIndex& i) { return c.index < i; });
  return it != cells.end() && it->index == index ? &*it : nullptr;
}

}  // namespace milepost::mapping
