#pragma once
// Builds NDT and intensity tiles from points in world coordinates (DESIGN.md section 4, "Mapping":
// the aligned dense cloud is voxelized into the map tiles). Deterministic: the same points in the
// same order give bit-identical tiles.
#include "milepost/mapping/tile.hpp"

#include <cstdint>
#include <map>
#include <unordered_set>
#include <memory>
#include <vector>

namespace milepost::mapping {

struct MapBuilderConfig {
  double tile_size = 64.0;   // m; must be a whole multiple of both resolutions
  double origin_z = 0.0;     // m, the up coordinate of every tile origin
  NdtVoxelConfig ndt;
  IntensityCellConfig intensity;
};

class MapBuilder {
 public:
  // Throws std::invalid_argument on a non-positive size or a tile size that is not a whole
  // multiple of the voxel and cell sizes (a voxel or cell would straddle two tiles).
  explicit MapBuilder(const MapBuilderConfig& config = {});
  ~MapBuilder();
  MapBuilder(MapBuilder&&) noexcept;
  MapBuilder& operator=(MapBuilder&&) noexcept;

  // A point in world (UTM, ENU) coordinates. Points with a NaN or infinite coordinate or
  // intensity are dropped and counted; points in a voxel the multi-drive merge left out
  // (exclude_unconfirmed) are counted and enter neither layer.
  void add_point(double x, double y, double z, float intensity);

  // Multi-drive merge that keeps out what only one drive saw (parked or moving trucks, traffic).
  // First every drive's points go through observe(drive, ...), drives numbered from 0 (< 64);
  // then exclude_unconfirmed(min_drives) decides, and the points are added with add_point.
  //   seen by d:    d put at least one point in the voxel;
  //   covered by d: d observed the voxel's (x, y) column at the voxel's height or lower, i.e. its
  //                 rays reached that place (a drive only observes within its sensor range, so
  //                 its trajectory passed close enough);
  //   kept:         seen by at least min(min_drives, drives covering it), so a place covered by a
  //                 single drive is kept as is.
  // A point enters the intensity layer only if its voxel is kept. Deterministic: the decision
  // does not depend on the order of the points.
  void observe(uint32_t drive, double x, double y, double z);
  struct MergeStats {
    uint32_t drives = 0;                 // drives observed
    uint64_t voxels_observed = 0;        // voxels seen by any drive
    uint64_t voxels_multiply_covered = 0;  // of those, covered by two or more drives
    uint64_t voxels_excluded = 0;        // left out
    uint64_t voxels_excluded_single = 0;  // of those, seen by one drive only
  };
  // Throws std::invalid_argument on min_drives < 1; std::logic_error after points were added.
  MergeStats exclude_unconfirmed(uint32_t min_drives);
  uint64_t points_excluded() const { return points_excluded_; }

  uint64_t points_added() const { return points_added_; }
  uint64_t points_dropped() const { return points_dropped_; }
  const TileGrid& grid() const { return grid_; }
  const MapBuilderConfig& config() const { return config_; }

  // The tiles that received points, in TileIndex order.
  std::vector<TileIndex> tile_indices() const;
  // One tile (empty layers if it received no points): voxels with at least ndt.min_points points,
  // cells with at least intensity.min_points.
  Tile build_tile(const TileIndex& index) const;
  // Every tile that has at least one voxel or cell, in TileIndex order.
  std::vector<Tile> build() const;

 private:
  struct TileAccumulator;
  struct TileObservations;
  VoxelIndex voxel_of(const Eigen::Vector3d& local) const;
  MapBuilderConfig config_;
  TileGrid grid_;
  std::map<TileIndex, std::unique_ptr<TileAccumulator>> tiles_;
  std::map<TileIndex, std::unique_ptr<TileObservations>> observations_;
  uint32_t observed_drives_ = 0;
  uint64_t points_added_ = 0;
  uint64_t points_dropped_ = 0;
  uint64_t points_excluded_ = 0;
};

}  // namespace milepost::mapping
