#pragma once
// The localizer's window onto the map: the tiles around the vehicle copied into dense arrays in a
// local frame (double-precision origin, float coordinates inside), so a lookup is an index
// computation and one load, with no search and no tile boundaries. Both likelihoods of DESIGN.md
// section 4 read the map only through this class.
#include "milepost/mapping/tile.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace milepost::lidar_localizer {

// Cost of one NDT point in a voxel: the Mahalanobis distance (x - mu)^T Sigma^-1 (x - mu) of the
// voxel's Gaussian, bounded. Stored as the mean and the upper triangle of the inverse covariance.
struct VoxelGaussian {
  float mx, my, mz;
  float pxx, pxy, pxz, pyy, pyz, pzz;
};

// Intensity of one cell as the cost needs it: mean and weight 1 / (variance + sensor variance).
// An empty cell has mean kEmptyIntensityMean and weight 1, so its squared residual is far above any
// bound and the bounded cost applies without a branch.
struct IntensityStat {
  float mean;
  float weight;
};
constexpr float kEmptyIntensityMean = -1.0e6f;

struct LocalMapConfig {
  int tile_radius = 1;              // tiles on each side of the vehicle's tile: 1 gives a 3 x 3 window
  double intensity_noise = 4.0;     // intensity units: the sensor's own noise, added to the cell's spread
  // What an intensity point in a cell the map never saw costs (0: the bound, as a mismatch). A map
  // from one drive holds the road only along its scans' ring circles; were an unseen cell a
  // mismatch, the hypothesis whose rings fall on the mapping drive's (where it took a scan, not
  // where the vehicle is) would win. 1 is what a point costs on average where the map is right
  // (its squared residual over the cell's variance): an unseen cell then says nothing.
  double intensity_empty_cost = 1.0;
  double z_below_m = 10.0;          // NDT layers kept below and above the vehicle's height
  double z_above_m = 20.0;
  // The next window is built on a background thread when the vehicle's position this far ahead
  // (at its current velocity) lies in another tile, so entering the tile swaps windows instead of
  // building one on the scan's path. 0 builds on entry.
  double prefetch_lookahead_s = 2.0;

  template <typename S>
  static void describe(S& s) {
    using C = LocalMapConfig;
    s.field("tile_radius", &C::tile_radius, "tiles on each side of the vehicle's tile").range(1, 8);
    s.field("intensity_noise", &C::intensity_noise, "sensor intensity noise added to each cell's spread").range(0.01, 100.0);
    s.field("intensity_empty_cost", &C::intensity_empty_cost,
            "cost of an intensity point in a cell the map never saw (0: scoring.intensity_bound)").range(0.0, 1000.0);
    s.field("z_below_m", &C::z_below_m, "NDT layers kept below the vehicle, m").range(1.0, 100.0);
    s.field("z_above_m", &C::z_above_m, "NDT layers kept above the vehicle, m").range(1.0, 200.0);
    s.field("prefetch_lookahead_s", &C::prefetch_lookahead_s,
            "build the next window in the background when the position this far ahead is in another tile, s (0: off)")
        .range(0.0, 30.0);
  }
};

class LocalMap {
 public:
  // The window of (2 r + 1)^2 tiles centred on `center`; `tiles` are those of the window that the
  // map has (any order; missing tiles are empty). All tiles must share the grid's resolutions.
  // Throws std::invalid_argument when a tile disagrees with the others or a size is not a multiple.
  // `recycle`: a window no longer in use whose arrays this one takes over (tens of MB written in
  // place instead of freshly faulted in); it is left empty. `pause`, when given, is called between
  // slices of the build (a few thousand voxels or cells each), so a background build can wait there.
  LocalMap(const std::vector<std::shared_ptr<const mapping::Tile>>& tiles, const mapping::TileGrid& grid,
           const mapping::TileIndex& center, double vehicle_z, const LocalMapConfig& config = {},
           LocalMap* recycle = nullptr, const std::function<void()>& pause = {});

  const Eigen::Vector3d& origin() const { return origin_; }  // world (UTM) of local (0, 0, 0)
  const mapping::TileIndex& center() const { return center_; }
  double extent() const { return extent_; }                  // m, the window's edge
  size_t voxel_count() const { return voxels_.size(); }
  size_t cell_count() const { return occupied_cells_; }

  // NDT layer, local coordinates. voxel_at returns a voxel's id, or for an empty voxel
  // kSeenEmptyVoxel when a voxel of its column lies below it (the mapping drive saw the ground there
  // and the space above it: the air beside a pole or over the road), or when its column is empty
  // and it lies more than one layer above the lowest voxel of the neighbouring columns; else
  // kUnseenVoxel (also outside the window): a gap at the ground's height between the mapping
  // drive's rings, or a place nothing was mapped near.
  static constexpr int32_t kUnseenVoxel = -1;
  static constexpr int32_t kSeenEmptyVoxel = -2;
  float voxel_size() const { return voxel_size_; }
  float inv_voxel_size() const { return inv_voxel_size_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  float z_min() const { return z_min_; }  // local z of the bottom of layer 0
  int32_t voxel_id(int ix, int iy, int iz) const {
    if (ix < 0 || iy < 0 || iz < 0 || ix >= nx_ || iy >= ny_ || iz >= nz_) return kUnseenVoxel;
    return voxel_ids_[(static_cast<size_t>(iz) * ny_ + iy) * nx_ + ix];
  }
  int layer_of(float z) const;  // may be outside [0, nz)
  int column_of(float xy) const { return static_cast<int>(std::floor(xy * inv_voxel_size_)); }
  int32_t voxel_at(float x, float y, float z) const { return voxel_id(column_of(x), column_of(y), layer_of(z)); }
  const VoxelGaussian& voxel(int32_t id) const { return voxels_[static_cast<size_t>(id)]; }
  // The road's height near local (x, y): the median over the columns within `radius` of the mean
  // height of each column's lowest voxel. False when no column there has a voxel.
  bool ground_height(float x, float y, float radius, double* z) const;

  // Intensity layer, local coordinates (x, y in double: the lattice of the pose sampler computes its
  // node positions in double).
  double cell_size() const { return cell_size_; }
  const IntensityStat& cell_at(double x, double y) const;

 private:
  void add_tile(const mapping::Tile& tile, const mapping::TileIndex& first, const std::function<void()>& pause);
  void mark_seen_empty_voxels(const std::function<void()>& pause);

  LocalMapConfig config_;
  mapping::TileIndex center_;
  Eigen::Vector3d origin_;
  double extent_ = 0.0;
  float voxel_size_ = 0.8f;
  float inv_voxel_size_ = 1.25f;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  int iz_offset_ = 0;  // tile voxel z index of layer 0
  float z_min_ = 0.0f;
  std::vector<int32_t> voxel_ids_;
  std::vector<VoxelGaussian> voxels_;
  double cell_size_ = 0.125;
  int cells_x_ = 0, cells_y_ = 0;
  size_t occupied_cells_ = 0;
  std::vector<IntensityStat> cells_;
  IntensityStat empty_{kEmptyIntensityMean, 1.0f};
};

}  // namespace milepost::lidar_localizer
