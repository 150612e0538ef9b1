#include "milepost/lidar_localizer/local_map.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace milepost::lidar_localizer {
namespace {

int whole_ratio(double tile_size, double resolution, const char* what) {
  const double ratio = tile_size / resolution;
  const long rounded = std::lround(ratio);
  if (!(resolution > 0.0) || std::abs(ratio - static_cast<double>(rounded)) > 1e-9 || rounded <= 0) {
    throw std::invalid_argument(std::string("LocalMap: tile size is not a whole multiple of the ") + what);
  }
  return static_cast<int>(rounded);
}

}  // namespace

LocalMap::LocalMap(const std::vector<std::shared_ptr<const mapping::Tile>>& tiles, const mapping::TileGrid& grid,
                   const mapping::TileIndex& center, double vehicle_z, const LocalMapConfig& config, LocalMap* recycle,
                   const std::function<void()>& pause)
    : config_(config), center_(center) {
  // The empty cell's residual is about 1e6 whatever the intensity: a weight of cost / 1e12 makes
  // its squared residual that cost, without a branch in the kernels.
  if (config.intensity_empty_cost > 0.0) {
    empty_.weight = static_cast<float>(config.intensity_empty_cost / (static_cast<double>(kEmptyIntensityMean) * kEmptyIntensityMean));
  }
  if (recycle) {
    voxel_ids_.swap(recycle->voxel_ids_);
    voxels_.swap(recycle->voxels_);
    voxels_.clear();
    cells_.swap(recycle->cells_);
    // Left empty (its vectors are this one's empty ones): every lookup answers "outside".
    recycle->nx_ = recycle->ny_ = recycle->nz_ = 0;
    recycle->cells_x_ = recycle->cells_y_ = 0;
    recycle->occupied_cells_ = 0;
  }
  if (config.tile_radius < 0 || config.tile_radius > 8) throw std::invalid_argument("LocalMap: tile_radius outside 0..8");
  const int span = 2 * config.tile_radius + 1;
  const mapping::TileIndex first{center.x - config.tile_radius, center.y - config.tile_radius};
  origin_ = grid.origin_of(first);
  for (const auto& t : tiles) {  // tiles carry their own height origin
    if (t) {
      origin_.z() = t->info.origin.z();
      break;
    }
  }
  extent_ = grid.tile_size() * span;

  double voxel_size = 0.0, cell_size = 0.0;
  for (const auto& t : tiles) {
    if (!t) continue;
    if (voxel_size == 0.0) {
      voxel_size = t->info.ndt.voxel_size;
      cell_size = t->info.intensity.cell_size;
    } else if (t->info.ndt.voxel_size != voxel_size || t->info.intensity.cell_size != cell_size) {
      throw std::invalid_argument("LocalMap: tiles of different resolutions in one window");
    }
    if (t->info.tile_size != grid.tile_size()) throw std::invalid_argument("LocalMap: tile of another tile size");
  }
  if (voxel_size == 0.0) {  // no tile in the window: keep the paper's resolutions, everything empty
    voxel_size = 0.8;
    cell_size = 0.125;
  }
  voxel_size_ = static_cast<float>(voxel_size);
  inv_voxel_size_ = 1.0f / voxel_size_;
  cell_size_ = cell_size;
  const int voxels_per_tile = whole_ratio(grid.tile_size(), voxel_size, "voxel size");
  const int cells_per_tile = whole_ratio(grid.tile_size(), cell_size, "cell size");

  nx_ = ny_ = voxels_per_tile * span;
  const double vz_local = vehicle_z - origin_.z();
  iz_offset_ = static_cast<int>(std::floor((vz_local - config.z_below_m) / voxel_size));
  nz_ = static_cast<int>(std::ceil((config.z_below_m + config.z_above_m) / voxel_size)) + 1;
  z_min_ = static_cast<float>(iz_offset_ * voxel_size);
  cells_x_ = cells_y_ = cells_per_tile * span;
  // The arrays are filled in slices (tens of MB in all), like the tiles below.
  auto fill = [&pause](auto& v, size_t n, const auto& value) {
    constexpr size_t kSlice = size_t{1} << 18;
    v.clear();  // a recycled array keeps its capacity
    v.reserve(n);
    for (size_t i = 0; i < n; i += kSlice) {
      v.insert(v.end(), std::min(kSlice, n - i), value);
      if (pause) pause();
    }
  };
  fill(voxel_ids_, static_cast<size_t>(nx_) * ny_ * nz_, kUnseenVoxel);
  fill(cells_, static_cast<size_t>(cells_x_) * cells_y_, empty_);

  for (const auto& t : tiles) {
    if (t) add_tile(*t, first, pause);
  }
  mark_seen_empty_voxels(pause);
}

void LocalMap::mark_seen_empty_voxels(const std::function<void()>& pause) {
  const size_t layer = static_cast<size_t>(nx_) * ny_;
  // Per column, the lowest layer that holds a voxel (nz_: none).
  std::vector<int> lowest(layer, nz_);
  for (int iz = nz_ - 1; iz >= 0; --iz) {
    const int32_t* ids = voxel_ids_.data() + static_cast<size_t>(iz) * layer;
    for (size_t c = 0; c < layer; ++c) {
      if (ids[c] >= 0) lowest[c] = iz;
    }
  }
  if (pause) pause();
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      const size_t c = static_cast<size_t>(iy) * nx_ + ix;
      // A column with a voxel saw the space above it; an empty one beside mapped ground is a gap
      // between the mapping drive's rings at the ground's height (its neighbours' lowest layer,
      // one up or down), and seen above that (the air beside a pole or over the road).
      int ground = lowest[c];
      const bool empty_column = ground == nz_;
      if (empty_column) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int jx = ix + dx, jy = iy + dy;
            if (jx < 0 || jy < 0 || jx >= nx_ || jy >= ny_) continue;
            ground = std::min(ground, lowest[static_cast<size_t>(jy) * nx_ + jx]);
          }
        }
        if (ground == nz_) continue;  // nothing mapped around it: unseen
      }
      const int from = empty_column ? ground + 2 : ground + 1;
      for (int iz = from; iz < nz_; ++iz) {
        int32_t& id = voxel_ids_[static_cast<size_t>(iz) * layer + c];
        if (id < 0) id = kSeenEmptyVoxel;
      }
    }
  }
  if (pause) pause();
}

void LocalMap::add_tile(const mapping::Tile& tile, const mapping::TileIndex& first, const std::function<void()>& pause) {
  constexpr size_t kSlice = 8192;
  const int span = 2 * config_.tile_radius + 1;
  const int tx = tile.info.index.x - first.x;
  const int ty = tile.info.index.y - first.y;
  if (tx < 0 || ty < 0 || tx >= span || ty >= span) return;  // not part of this window
  const int vpt = nx_ / span;
  const Eigen::Vector3d shift = tile.info.origin - origin_;  // whole tiles in x, y; 0 in z
  size_t done = 0;
  for (const auto& v : tile.voxels) {
    if (pause && ++done % kSlice == 0) pause();
    const int ix = tx * vpt + v.index.x;
    const int iy = ty * vpt + v.index.y;
    const int iz = v.index.z - iz_offset_;
    if (ix < 0 || iy < 0 || iz < 0 || ix >= nx_ || iy >= ny_ || iz >= nz_) continue;
    const Eigen::Matrix3d info = v.covariance.inverse();
    const Eigen::Vector3d m = v.mean + shift;
    VoxelGaussian g;
    g.mx = static_cast<float>(m.x());
    g.my = static_cast<float>(m.y());
    g.mz = static_cast<float>(m.z());
    g.pxx = static_cast<float>(info(0, 0));
    g.pxy = static_cast<float>(info(0, 1));
    g.pxz = static_cast<float>(info(0, 2));
    g.pyy = static_cast<float>(info(1, 1));
    g.pyz = static_cast<float>(info(1, 2));
    g.pzz = static_cast<float>(info(2, 2));
    voxel_ids_[(static_cast<size_t>(iz) * ny_ + iy) * nx_ + ix] = static_cast<int32_t>(voxels_.size());
    voxels_.push_back(g);
  }
  const int cpt = cells_x_ / span;
  const double noise_var = config_.intensity_noise * config_.intensity_noise;
  for (const auto& c : tile.cells) {
    if (pause && ++done % kSlice == 0) pause();
    const int cx = tx * cpt + c.index.x;
    const int cy = ty * cpt + c.index.y;
    if (cx < 0 || cy < 0 || cx >= cells_x_ || cy >= cells_y_) continue;
    IntensityStat& s = cells_[static_cast<size_t>(cy) * cells_x_ + cx];
    if (s.mean == kEmptyIntensityMean) ++occupied_cells_;
    s.mean = static_cast<float>(c.mean());
    s.weight = static_cast<float>(1.0 / (c.variance() + noise_var));
  }
}

bool LocalMap::ground_height(float x, float y, float radius, double* z) const {
  std::vector<float> lowest;
  const int r = static_cast<int>(std::ceil(radius * inv_voxel_size_));
  const int cx = column_of(x), cy = column_of(y);
  for (int iy = cy - r; iy <= cy + r; ++iy) {
    for (int ix = cx - r; ix <= cx + r; ++ix) {
      for (int iz = 0; iz < nz_; ++iz) {
        const int32_t id = voxel_id(ix, iy, iz);
        if (id >= 0) {
          lowest.push_back(voxels_[static_cast<size_t>(id)].mz);
          break;
        }
      }
    }
  }
  if (lowest.empty()) return false;
  std::nth_element(lowest.begin(), lowest.begin() + lowest.size() / 2, lowest.end());
  *z = lowest[lowest.size() / 2];
  return true;
}

int LocalMap::layer_of(float z) const {
  return static_cast<int>(std::floor(z * inv_voxel_size_)) - iz_offset_;
}

const IntensityStat& LocalMap::cell_at(double x, double y) const {
  const double cx = std::floor(x / cell_size_);
  const double cy = std::floor(y / cell_size_);
  if (!(cx >= 0.0 && cy >= 0.0 && cx < cells_x_ && cy < cells_y_)) return empty_;
  return cells_[static_cast<size_t>(cy) * cells_x_ + static_cast<size_t>(cx)];
}

}  // namespace milepost::lidar_localizer
