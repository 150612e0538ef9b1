#include "milepost/mapping/tile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

namespace {

constexpr int64_t kMaxColumnSpan = 4096;  // voxels

int32_t whole_per_side(double tile_size, double resolution) {
  if (!(tile_size > 0.0) || !(resolution > 0.0) || !std::isfinite(tile_size) || !std::isfinite(resolution)) return 0;
  const double ratio = tile_size / resolution;
  const double n = std::round(ratio);
  if (!(n >= 1.0 && n <= 65535.0) || std::abs(ratio - n) > 1e-9 * ratio) return 0;
  return static_cast<int32_t>(n);
}

}  // namespace

TileLookup TileLookup::build(const TileInfo& info, const std::vector<NdtVoxel>& voxels,
                             const std::vector<IntensityCell>& cells) {
  TileLookup t;
  const int32_t nv = whole_per_side(info.tile_size, info.ndt.voxel_size);
  const int32_t nc = whole_per_side(info.tile_size, info.intensity.cell_size);
  if (nv > 0 && !voxels.empty() && voxels.size() < UINT32_MAX) {
    bool inside = true;
    for (const NdtVoxel& v : voxels) inside = inside && v.index.x >= 0 && v.index.y >= 0 && v.index.x < nv && v.index.y < nv;
    if (inside) {
      t.voxels_per_side_ = nv;
      t.columns_.assign(static_cast<size_t>(nv) * static_cast<size_t>(nv), Span{});
      for (size_t i = 0; i < voxels.size();) {
        size_t j = i;
        while (j < voxels.size() && voxels[j].index.x == voxels[i].index.x && voxels[j].index.y == voxels[i].index.y) ++j;
        const int64_t z0 = voxels[i].index.z, z1 = voxels[j - 1].index.z;
        // A column spanning kilometres (not a map of a road) would make the table huge: such a
        // tile keeps the binary search.
        if (z1 - z0 >= kMaxColumnSpan) {
          t.voxels_per_side_ = 0;
          t.columns_.clear();
          t.voxel_slots_.clear();
          break;
        }
        Span& span = t.columns_[static_cast<size_t>(voxels[i].index.x) * static_cast<size_t>(nv) +
                                static_cast<size_t>(voxels[i].index.y)];
        span.first_slot = static_cast<uint32_t>(t.voxel_slots_.size());
        span.begin = static_cast<int32_t>(z0);
        span.size = static_cast<uint32_t>(z1 - z0 + 1);
        t.voxel_slots_.resize(t.voxel_slots_.size() + span.size, 0u);
        for (size_t k = i; k < j; ++k) {
          t.voxel_slots_[span.first_slot + static_cast<uint32_t>(voxels[k].index.z - z0)] = static_cast<uint32_t>(k + 1);
        }
        i = j;
      }
      if (t.voxels_per_side_ > 0) t.voxel_entries_ = voxels.size();
    }
  }
  if (nc > 0 && !cells.empty() && cells.size() < UINT32_MAX) {
    bool inside = true;
    for (const IntensityCell& c : cells) inside = inside && c.index.x >= 0 && c.index.y >= 0 && c.index.x < nc && c.index.y < nc;
    if (inside) {
      t.cells_per_side_ = nc;
      t.rows_.assign(static_cast<size_t>(nc), Span{});
      for (size_t i = 0; i < cells.size();) {
        size_t j = i;
        while (j < cells.size() && cells[j].index.y == cells[i].index.y) ++j;
        const int32_t x0 = cells[i].index.x, x1 = cells[j - 1].index.x;
        Span& span = t.rows_[static_cast<size_t>(cells[i].index.y)];
        span.first_slot = static_cast<uint32_t>(t.cell_slots_.size());
        span.begin = x0;
        span.size = static_cast<uint32_t>(x1 - x0 + 1);
        t.cell_slots_.resize(t.cell_slots_.size() + span.size, 0u);
        for (size_t k = i; k < j; ++k) {
          t.cell_slots_[span.first_slot + static_cast<uint32_t>(cells[k].index.x - x0)] = static_cast<uint32_t>(k + 1);
        }
        i = j;
      }
      t.cell_entries_ = cells.size();
    }
  }
  return t;
}

int64_t TileLookup::voxel(const VoxelIndex& index) const {
  if (index.x < 0 || index.y < 0 || index.x >= voxels_per_side_ || index.y >= voxels_per_side_) return -1;
  const Span& span = columns_[static_cast<size_t>(index.x) * static_cast<size_t>(voxels_per_side_) +
                              static_cast<size_t>(index.y)];
  const uint32_t dz = static_cast<uint32_t>(index.z) - static_cast<uint32_t>(span.begin);
  if (dz >= span.size) return -1;
  return static_cast<int64_t>(voxel_slots_[span.first_slot + dz]) - 1;
}

int64_t TileLookup::cell(const CellIndex& index) const {
  if (index.y < 0 || index.y >= cells_per_side_) return -1;
  const Span& span = rows_[static_cast<size_t>(index.y)];
  const uint32_t dx = static_cast<uint32_t>(index.x) - static_cast<uint32_t>(span.begin);
  if (dx >= span.size) return -1;
  return static_cast<int64_t>(cell_slots_[span.first_slot + dx]) - 1;
}

const NdtVoxel* Tile::find_voxel(const VoxelIndex& index) const {
  if (lookup.voxel_entries() != voxels.size() || !lookup.has_voxels()) return find_voxel_sorted(index);
  const int64_t i = lookup.voxel(index);
  return i >= 0 ? &voxels[static_cast<size_t>(i)] : nullptr;
}

const IntensityCell* Tile::find_cell(const CellIndex& index) const {
  if (lookup.cell_entries() != cells.size() || !lookup.has_cells()) return find_cell_sorted(index);
  const int64_t i = lookup.cell(index);
  return i >= 0 ? &cells[static_cast<size_t>(i)] : nullptr;
}

const NdtVoxel* Tile::find_voxel_sorted(const VoxelIndex& index) const {
  auto it = std::lower_bound(voxels.begin(), voxels.end(), index,
                             [](const NdtVoxel& v, const VoxelIndex& i) { return v.index < i; });
  return it != voxels.end() && it->index == index ? &*it : nullptr;
}

const IntensityCell* Tile::find_cell_sorted(const CellIndex& index) const {
  auto it = std::lower_bound(cells.begin(), cells.end(), index,
                             [](const IntensityCell& c, const CellIndex& i) { return c.index < i; });
  return it != cells.end() && it->index == index ? &*it : nullptr;
}

}  // namespace milepost::mapping
