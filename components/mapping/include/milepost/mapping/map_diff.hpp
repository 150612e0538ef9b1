#pragma once
// What changed between two maps of the same grid: tiles added and removed, and for the tiles both
// have, how their NDT geometry and intensity texture moved. Used to check a rebuilt map against the
// one in service (a repaved stretch should show up as exactly the tiles it touches).
#include "milepost/mapping/tile.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace milepost::mapping {

// Below these a voxel or cell present in both maps counts as unchanged.
struct MapDiffThresholds {
  double mean_shift_m = 1e-3;       // |mean_new - mean_old| of a voxel, m
  double covariance_change = 1e-2;  // ||C_new - C_old||_F / ||C_old||_F of a voxel
  double intensity_change = 0.5;    // |mean_new - mean_old| of a cell, intensity units
};

struct NdtTileDiff {
  uint64_t voxels_added = 0, voxels_removed = 0, voxels_common = 0;
  uint64_t voxels_changed = 0;      // common voxels above a threshold
  double mean_shift_rms = 0.0;      // m, over the common voxels
  double mean_shift_max = 0.0;      // m
  double covariance_change_mean = 0.0;  // relative Frobenius norm, over the common voxels
  double covariance_change_max = 0.0;
};

struct IntensityTileDiff {
  uint64_t cells_added = 0, cells_removed = 0, cells_common = 0;
  uint64_t cells_changed = 0;       // common cells above the threshold
  double mean_abs_change = 0.0;     // |mean intensity change|, over the common cells
  double max_abs_change = 0.0;
};

struct TileDiff {
  TileIndex index;
  NdtTileDiff ndt;
  IntensityTileDiff intensity;
  // Share of the tile's voxels that were added, removed or changed, plus the same share of its
  // cells (0..2): the order tiles are listed in.
  double change = 0.0;
  bool changed() const {
    return ndt.voxels_added + ndt.voxels_removed + ndt.voxels_changed + intensity.cells_added +
               intensity.cells_removed + intensity.cells_changed > 0;
  }
};

// Two tiles at the same index. Means are compared in world coordinates (origin + mean), so tiles
// whose origins differ only in height still compare correctly.
TileDiff diff_tiles(const Tile& old_tile, const Tile& new_tile, const MapDiffThresholds& thresholds);

struct TileCounts {
  TileIndex index;
  uint64_t voxels = 0, cells = 0;
};

struct MapDiff {
  double tile_size = 0.0, ndt_voxel_size = 0.0, intensity_cell_size = 0.0;
  std::vector<TileCounts> added, removed;  // in TileIndex order
  std::vector<TileDiff> changed;           // largest change first
  uint64_t tiles_unchanged = 0;
};

// Thrown when two maps cannot be compared (different grids or resolutions).
class MapDiffMismatch : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Reads both map directories (every common tile is decoded and checked). Throws MapDiffMismatch
// on different tile sizes or resolutions, std::runtime_error when a map cannot be read.
MapDiff diff_maps(const std::string& old_dir, const std::string& new_dir, const MapDiffThresholds& thresholds);

}  // namespace milepost::mapping
