#include "milepost/mapping/map_diff.hpp"

#include "milepost/mapping/manifest.hpp"

#include <algorithm>
#include <cmath>

namespace milepost::mapping {

namespace {

std::string num(double v) {
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

void check_same(double a, double b, const std::string& what) {
  if (std::abs(a - b) > 1e-9 * std::max(std::abs(a), std::abs(b))) {
    throw MapDiffMismatch("the maps differ in " + what + " (" + num(a) + " m vs " + num(b) +
                          " m); only maps on the same grid can be compared");
  }
}

}  // namespace

TileDiff diff_tiles(const Tile& old_tile, const Tile& new_tile, const MapDiffThresholds& th) {
  TileDiff d;
  d.index = new_tile.info.index;
  const Eigen::Vector3d origin_shift = new_tile.info.origin - old_tile.info.origin;

  // Both voxel lists are sorted by index: one merge pass.
  double shift_sq = 0.0, cov_sum = 0.0;
  auto a = old_tile.voxels.begin(), b = new_tile.voxels.begin();
  while (a != old_tile.voxels.end() || b != new_tile.voxels.end()) {
    if (b == new_tile.voxels.end() || (a != old_tile.voxels.end() && a->index < b->index)) {
      ++d.ndt.voxels_removed;
      ++a;
    } else if (a == old_tile.voxels.end() || b->index < a->index) {
      ++d.ndt.voxels_added;
      ++b;
    } else {
      ++d.ndt.voxels_common;
      const double shift = (b->mean + origin_shift - a->mean).norm();
      const double old_norm = a->covariance.norm();
      const double cov = (b->covariance - a->covariance).norm() / std::max(old_norm, 1e-12);
      shift_sq += shift * shift;
      cov_sum += cov;
      d.ndt.mean_shift_max = std::max(d.ndt.mean_shift_max, shift);
      d.ndt.covariance_change_max = std::max(d.ndt.covariance_change_max, cov);
      if (shift > th.mean_shift_m || cov > th.covariance_change) ++d.ndt.voxels_changed;
      ++a;
      ++b;
    }
  }
  if (d.ndt.voxels_common > 0) {
    d.ndt.mean_shift_rms = std::sqrt(shift_sq / static_cast<double>(d.ndt.voxels_common));
    d.ndt.covariance_change_mean = cov_sum / static_cast<double>(d.ndt.voxels_common);
  }

  double abs_sum = 0.0;
  auto c = old_tile.cells.begin(), e = new_tile.cells.begin();
  while (c != old_tile.cells.end() || e != new_tile.cells.end()) {
    if (e == new_tile.cells.end() || (c != old_tile.cells.end() && c->index < e->index)) {
      ++d.intensity.cells_removed;
      ++c;
    } else if (c == old_tile.cells.end() || e->index < c->index) {
      ++d.intensity.cells_added;
      ++e;
    } else {
      ++d.intensity.cells_common;
      const double change = std::abs(e->mean() - c->mean());
      abs_sum += change;
      d.intensity.max_abs_change = std::max(d.intensity.max_abs_change, change);
      if (change > th.intensity_change) ++d.intensity.cells_changed;
      ++c;
      ++e;
    }
  }
  if (d.intensity.cells_common > 0) d.intensity.mean_abs_change = abs_sum / static_cast<double>(d.intensity.cells_common);

  const uint64_t voxel_union = d.ndt.voxels_added + d.ndt.voxels_removed + d.ndt.voxels_common;
  const uint64_t cell_union = d.intensity.cells_added + d.intensity.cells_removed + d.intensity.cells_common;
  if (voxel_union > 0) {
    d.change += static_cast<double>(d.ndt.voxels_added + d.ndt.voxels_removed + d.ndt.voxels_changed) /
                static_cast<double>(voxel_union);
  }
  if (cell_union > 0) {
    d.change += static_cast<double>(d.intensity.cells_added + d.intensity.cells_removed + d.intensity.cells_changed) /
                static_cast<double>(cell_union);
  }
  return d;
}

MapDiff diff_maps(const std::string& old_dir, const std::string& new_dir, const MapDiffThresholds& thresholds) {
  const MapManifest old_map = read_manifest(old_dir);
  const MapManifest new_map = read_manifest(new_dir);
  check_same(old_map.tile_size, new_map.tile_size, "tile size");
  check_same(old_map.ndt_voxel_size, new_map.ndt_voxel_size, "NDT voxel size");
  check_same(old_map.intensity_cell_size, new_map.intensity_cell_size, "intensity cell size");
  MapDiff diff;
  diff.tile_size = new_map.tile_size;
  diff.ndt_voxel_size = new_map.ndt_voxel_size;
  diff.intensity_cell_size = new_map.intensity_cell_size;

  // Manifests list their tiles in TileIndex order.
  auto a = old_map.tiles.begin(), b = new_map.tiles.begin();
  while (a != old_map.tiles.end() || b != new_map.tiles.end()) {
    if (b == new_map.tiles.end() || (a != old_map.tiles.end() && a->index < b->index)) {
      diff.removed.push_back({a->index, a->voxel_count, a->cell_count});
      ++a;
    } else if (a == old_map.tiles.end() || b->index < a->index) {
      diff.added.push_back({b->index, b->voxel_count, b->cell_count});
      ++b;
    } else {
      const Tile old_tile = read_map_tile(old_dir, old_map, *a);
      const Tile new_tile = read_map_tile(new_dir, new_map, *b);
      TileDiff d = diff_tiles(old_tile, new_tile, thresholds);
      if (d.changed()) {
        diff.changed.push_back(d);
      } else {
        ++diff.tiles_unchanged;
      }
      ++a;
      ++b;
    }
  }
  std::stable_sort(diff.changed.begin(), diff.changed.end(),
                   [](const TileDiff& x, const TileDiff& y) { return x.change > y.change; });
  return diff;
}

}  // namespace milepost::mapping
