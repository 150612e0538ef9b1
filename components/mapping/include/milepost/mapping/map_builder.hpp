#pragma once
// Builds NDT and intensity tiles from points in world coordinates (DESIGN.md section 4, "Mapping":
// the aligned dense cloud is voxelized into the map tiles). Deterministic: the same points in the
// same order give bit-identical tiles.
#include "milepost/mapping/tile.hpp"

#include <cstdint>
#include <map>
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
  // intensity are dropped and counted.
  void add_point(double x, double y, double z, float intensity);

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
  MapBuilderConfig config_;
  TileGrid grid_;
  std::map<TileIndex, std::unique_ptr<TileAccumulator>> tiles_;
  uint64_t points_added_ = 0;
  uint64_t points_dropped_ = 0;
};

}  // namespace milepost::mapping
