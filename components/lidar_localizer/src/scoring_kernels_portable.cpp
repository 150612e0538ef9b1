#include "scoring_kernels.hpp"

#include "milepost/lidar_localizer/pose_scoring.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace milepost::lidar_localizer::kernels {
BlockKey block_key(const NdtYawInput& in, float bx, float by, float bz) {
  const LocalMap& map = *in.map;
  BlockKey k;
  k.layer = map.layer_of(bz + in.off_z_min);
  const int layers = map.layer_of(bz + in.off_z_max) - k.layer + 1;
  k.ix0 = map.column_of(bx + in.off_x_min);
  k.iy0 = map.column_of(by + in.off_y_min);
  const int ix1 = map.column_of(bx + in.off_x_max), iy1 = map.column_of(by + in.off_y_max);
  k.layers = layers <= 2 && ix1 - k.ix0 <= 3 && iy1 - k.iy0 <= 3 ? layers : 0;
  return k;
}

void fill_block(const NdtYawInput& in, const BlockKey& key, VoxelBlock* block) {
  const LocalMap& map = *in.map;
  block->ix0 = key.ix0;
  block->iy0 = key.iy0;
  block->layers = key.layers;
  for (int s = 0; s < 16 * key.layers; ++s) {
    const int32_t id = map.voxel_id(key.ix0 + (s & 3), key.iy0 + ((s >> 2) & 3), key.layer + (s >> 4));
    if (id < 0) {
      block->mx[s] = block->my[s] = block->mz[s] = 0.0f;
      block->pxx[s] = block->pxy2[s] = block->pyy[s] = block->pxz2[s] = block->pyz2[s] = block->pzz[s] = 0.0f;
      block->g[s] = empty_voxel_cost(id, in.bound, in.empty);
      continue;
    }
    const VoxelGaussian& v = map.voxel(id);
    block->mx[s] = v.mx;
    block->my[s] = v.my;
    block->mz[s] = v.mz;
    block->pxx[s] = v.pxx;
    block->pxy2[s] = 2.0f * v.pxy;
    block->pyy[s] = v.pyy;
    block->pxz2[s] = 2.0f * v.pxz;
    block->pyz2[s] = 2.0f * v.pyz;
    block->pzz[s] = v.pzz;
    block->g[s] = 0.0f;
  }
}

bool fill_voxel_block(const NdtYawInput& in, float bx, float by, float bz, int* layer, VoxelBlock* block) {
  const BlockKey key = block_key(in, bx, by, bz);
  *layer = key.layer;
  if (key.layers == 0) return false;
  fill_block(in, key, block);
  return true;
}

void ndt_yaw_portable(const NdtYawInput& in) {
  const LocalMap& map = *in.map;
  std::vector<float> acc(in.padded, 0.0f);
  VoxelBlock block;
  for (size_t i = 0; i < in.points; ++i) {
    const float bx = in.bx[i], by = in.by[i], bz = in.bz[i];
    int layer = 0;
    if (fill_voxel_block(in, bx, by, bz, &layer, &block)) {
      for (size_t h = 0; h < in.hypotheses; ++h) {
        const float x = bx + in.off_x[h], y = by + in.off_y[h], z = bz + in.off_z[h];
        const int s = (map.column_of(x) - block.ix0) + 4 * (map.column_of(y) - block.iy0) + 16 * (map.layer_of(z) - layer);
        const float dx = x - block.mx[s], dy = y - block.my[s], dz = z - block.mz[s];
        const float q = (block.pxx[s] * dx + block.pxy2[s] * dy + block.pxz2[s] * dz) * dx +
                        (block.pyy[s] * dy + block.pyz2[s] * dz) * dy + block.pzz[s] * dz * dz + block.g[s];
        acc[h] += std::min(q, in.bound);
      }
    } else {
      for (size_t h = 0; h < in.hypotheses; ++h) {
        acc[h] += ndt_point_cost(map, bx + in.off_x[h], by + in.off_y[h], bz + in.off_z[h], in.bound, in.empty);
      }
    }
    if ((i + 1) % kFoldEvery == 0 || i + 1 == in.points) {
      for (size_t h = 0; h < in.hypotheses; ++h) {
        in.out[h] += acc[h];
        acc[h] = 0.0f;
      }
    }
  }
}

void intensity_yaw_portable(const IntensityYawInput& in) {
  const size_t hyp = static_cast<size_t>(in.n_lon) * in.n_lat;
  std::vector<float> acc(hyp, 0.0f);
  for (size_t i = 0; i < in.points; ++i) {
    const float intensity = in.intensity[i];
    for (int a = 0; a < in.n_lon; ++a) {
      const size_t base = static_cast<size_t>(in.row[i] + a) * in.cols + static_cast<size_t>(in.col[i]);
      const float* mean = in.lattice_mean + base;
      const float* weight = in.lattice_weight + base;
      float* row_acc = acc.data() + static_cast<size_t>(a) * in.n_lat;
      for (int b = 0; b < in.n_lat; ++b) {
        row_acc[b] += intensity_point_cost(IntensityStat{mean[b], weight[b]}, intensity, in.bound);
      }
    }
    if ((i + 1) % kFoldEvery == 0 || i + 1 == in.points) {
      for (size_t h = 0; h < hyp; ++h) {
        in.out[h] += acc[h];
        acc[h] = 0.0f;
      }
    }
  }
}

}  // namespace milepost::lidar_localizer::kernels
