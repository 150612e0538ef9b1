#include "milepost/mapping/map_builder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace milepost::mapping {

namespace {

struct CellIndexHash {
  size_t operator()(const CellIndex& c) const {
    return static_cast<size_t>(static_cast<uint32_t>(c.x) * 73856093u ^
                               static_cast<uint32_t>(c.y) * 19349669u);
  }
};

void check_multiple(double tile_size, double resolution, const char* name) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument(std::string("MapBuilder: ") + name + " must be positive and finite");
  }
  const double ratio = tile_size / resolution;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    throw std::invalid_argument("MapBuilder: tile_size " + std::to_string(tile_size) +
                                " is not a whole multiple of " + name + " " +
                                std::to_string(resolution));
  }
}

}  // namespace

struct MapBuilder::TileAccumulator {
  std::unordered_map<VoxelIndex, NdtVoxelAccumulator, VoxelIndexHash> voxels;
  std::unordered_map<CellIndex, IntensityCellAccumulator, CellIndexHash> cells;
  std::unordered_set<VoxelIndex, VoxelIndexHash> excluded;  // by the multi-drive merge
};

struct MapBuilder::TileObservations {
  std::unordered_map<VoxelIndex, uint64_t, VoxelIndexHash> seen;  // bit d: drive d saw the voxel
  // Key (x, y, drive): the lowest voxel z that drive observed in the column.
  std::unordered_map<VoxelIndex, int32_t, VoxelIndexHash> lowest;
};

MapBuilder::MapBuilder(const MapBuilderConfig& config)
    : config_(config), grid_(config.tile_size, config.origin_z) {
  check_multiple(config.tile_size, config.ndt.voxel_size, "ndt.voxel_size");
  check_multiple(config.tile_size, config.intensity.cell_size, "intensity.cell_size");
  if (!std::isfinite(config.origin_z)) throw std::invalid_argument("MapBuilder: origin_z not finite");
}

MapBuilder::~MapBuilder() = default;
MapBuilder::MapBuilder(MapBuilder&&) noexcept = default;
MapBuilder& MapBuilder::operator=(MapBuilder&&) noexcept = default;

VoxelIndex MapBuilder::voxel_of(const Eigen::Vector3d& local) const {
  VoxelIndex v = voxel_index_of(local, config_.ndt.voxel_size);
  // Rounding in local / voxel_size must not push a point in the last voxel into the next tile.
  const int32_t voxels_per_tile =
      static_cast<int32_t>(std::lround(config_.tile_size / config_.ndt.voxel_size));
  v.x = std::min(v.x, voxels_per_tile - 1);
  v.y = std::min(v.y, voxels_per_tile - 1);
  return v;
}

void MapBuilder::add_point(double x, double y, double z, float intensity) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(intensity)) {
    ++points_dropped_;
    return;
  }
  Eigen::Vector3d local;
  const TileIndex tile = grid_.locate({x, y, z}, &local);
  std::unique_ptr<TileAccumulator>& acc = tiles_[tile];
  if (!acc) acc = std::make_unique<TileAccumulator>();
  const VoxelIndex v = voxel_of(local);
  if (!acc->excluded.empty() && acc->excluded.count(v) != 0) {
    ++points_excluded_;
    return;
  }
  acc->voxels[v].add(local);
  CellIndex c = cell_index_of(local.x(), local.y(), config_.intensity.cell_size);
  const int32_t cells_per_tile =
      static_cast<int32_t>(std::lround(config_.tile_size / config_.intensity.cell_size));
  c.x = std::min(c.x, cells_per_tile - 1);
  c.y = std::min(c.y, cells_per_tile - 1);
  acc->cells[c].add(static_cast<double>(intensity));
  ++points_added_;
}

void MapBuilder::observe(uint32_t drive, double x, double y, double z) {
  if (drive >= 64) throw std::invalid_argument("MapBuilder::observe: at most 64 drives (0..63)");
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;
  Eigen::Vector3d local;
  const TileIndex tile = grid_.locate({x, y, z}, &local);
  std::unique_ptr<TileObservations>& obs = observations_[tile];
  if (!obs) obs = std::make_unique<TileObservations>();
  const VoxelIndex v = voxel_of(local);
  obs->seen[v] |= uint64_t{1} << drive;
  auto [it, inserted] = obs->lowest.try_emplace(VoxelIndex{v.x, v.y, static_cast<int32_t>(drive)}, v.z);
  if (!inserted) it->second = std::min(it->second, v.z);
  observed_drives_ = std::max(observed_drives_, drive + 1);
}

MapBuilder::MergeStats MapBuilder::exclude_unconfirmed(uint32_t min_drives) {
  if (min_drives < 1) throw std::invalid_argument("MapBuilder::exclude_unconfirmed: min_drives must be >= 1");
  if (points_added_ > 0 || points_excluded_ > 0) {
    throw std::logic_error("MapBuilder::exclude_unconfirmed: call it before adding points");
  }
  MergeStats stats;
  stats.drives = observed_drives_;
  for (const auto& [tile, obs] : observations_) {
    for (const auto& [v, mask] : obs->seen) {
      ++stats.voxels_observed;
      const uint32_t seen = static_cast<uint32_t>(__builtin_popcountll(mask));
      uint32_t covering = 0;
      for (uint32_t d = 0; d < observed_drives_; ++d) {
        auto it = obs->lowest.find(VoxelIndex{v.x, v.y, static_cast<int32_t>(d)});
        if (it != obs->lowest.end() && it->second <= v.z) ++covering;
      }
      if (covering >= 2) ++stats.voxels_multiply_covered;
      if (seen >= std::min(min_drives, covering)) continue;
      std::unique_ptr<TileAccumulator>& acc = tiles_[tile];
      if (!acc) acc = std::make_unique<TileAccumulator>();
      acc->excluded.insert(v);
      ++stats.voxels_excluded;
      if (seen == 1) ++stats.voxels_excluded_single;
    }
  }
  observations_.clear();
  return stats;
}

std::vector<TileIndex> MapBuilder::tile_indices() const {
  std::vector<TileIndex> out;
  out.reserve(tiles_.size());
  for (const auto& [index, acc] : tiles_) {
    if (!acc->voxels.empty() || !acc->cells.empty()) out.push_back(index);
  }
  return out;
}

Tile MapBuilder::build_tile(const TileIndex& index) const {
  Tile tile;
  tile.info.index = index;
  tile.info.origin = grid_.origin_of(index);
  tile.info.tile_size = config_.tile_size;
  tile.info.ndt = config_.ndt;
  tile.info.intensity = config_.intensity;
  auto it = tiles_.find(index);
  if (it == tiles_.end()) return tile;
  const TileAccumulator& acc = *it->second;
  for (const auto& [vi, va] : acc.voxels) {
    if (va.count() >= config_.ndt.min_points) tile.voxels.push_back(make_ndt_voxel(vi, va, config_.ndt));
  }
  for (const auto& [ci, ca] : acc.cells) {
    if (ca.count() >= config_.intensity.min_points) tile.cells.push_back(make_intensity_cell(ci, ca));
  }
  // Hash-map order is not part of the result: sort into the stored order.
  std::sort(tile.voxels.begin(), tile.voxels.end(),
            [](const NdtVoxel& a, const NdtVoxel& b) { return a.index < b.index; });
  std::sort(tile.cells.begin(), tile.cells.end(),
            [](const IntensityCell& a, const IntensityCell& b) { return a.index < b.index; });
  tile.build_index();
  return tile;
}

std::vector<Tile> MapBuilder::build() const {
  std::vector<Tile> out;
  for (const auto& entry : tiles_) {
    Tile tile = build_tile(entry.first);
    if (!tile.voxels.empty() || !tile.cells.empty()) out.push_back(std::move(tile));
  }
  return out;
}

}  // namespace milepost::mapping
