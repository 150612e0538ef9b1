#pragma once
// The inner loops of PoseScorer for one yaw hypothesis, in a portable and an AVX-512 build. Inputs
// are float positions already placed by the centre hypothesis of that yaw (the double-precision
// placement stays in pose_scoring.cpp, so every kernel sees the same numbers as the reference).
#include "milepost/lidar_localizer/local_map.hpp"

#include <cstddef>
#include <cstdint>

namespace milepost::lidar_localizer::kernels {

struct NdtYawInput {
  const LocalMap* map;
  const float* bx;  // per point: local position at zero translation
  const float* by;
  const float* bz;
  size_t points;
  const float* off_x;  // per hypothesis (a, b), padded to a multiple of 16 with copies of the last
  const float* off_y;
  const float* off_z;        // slope_x * off_x + slope_y * off_y (the attitude's plane)
  size_t hypotheses;         // n_lon * n_lat
  size_t padded;             // multiple of 16
  float off_x_min, off_x_max, off_y_min, off_y_max, off_z_min, off_z_max;
  float bound;
  float empty;  // cost of a point in an unseen voxel (ndt_empty_cost)
  double* out;  // hypotheses costs of this yaw, accumulated into
};

struct IntensityYawInput {
  const float* lattice_mean;  // rows x cols, row-major
  const float* lattice_weight;
  size_t cols;
  const int32_t* row;  // per point: lattice row of hypothesis a = 0, relative to the lattice's first row
  const int32_t* col;  // per point: lattice column of hypothesis b = 0
  const float* intensity;
  size_t points;
  int n_lon, n_lat;
  float bound;
  double* out;
};

// The voxels a point can reach over all translations of one yaw, when they fit a 4 x 4 block of
// columns in one or two neighbouring layers (the point's height follows the hypothesis along the
// attitude's plane): each hypothesis then picks its voxel's coefficients by a 4- or 5-bit index,
// column + 4 row + 16 (layer - first layer).
struct VoxelBlock {
  int ix0, iy0;
  int layers;  // 1 or 2
  // per block slot: mean and inverse covariance (off-diagonals doubled); an empty voxel has zero
  // coefficients and g = its cost (ndt_point_cost). q = (pxx dx + pxy2 dy + pxz2 dz) dx + (pyy dy + pyz2 dz) dy +
  // pzz dz^2 + g, with d = (x, y, z) - mean and z = bz + off_z, rounded as the reference rounds it.
  float mx[32], my[32], mz[32], pxx[32], pxy2[32], pyy[32], pxz2[32], pyz2[32], pzz[32], g[32];
};

// Which block a point needs: its first column, row and layer and the number of layers. The
// block's content depends on nothing else, so a point whose next yaw needs the same block keeps it.
struct BlockKey {
  int ix0 = 0, iy0 = 0, layer = 0, layers = 0;  // layers 0: does not fit (see fill_voxel_block)
  bool operator==(const BlockKey& o) const {
    return ix0 == o.ix0 && iy0 == o.iy0 && layer == o.layer && layers == o.layers;
  }
};
BlockKey block_key(const NdtYawInput& in, float bx, float by, float bz);
void fill_block(const NdtYawInput& in, const BlockKey& key, VoxelBlock* block);

// Fills `block` for one point (its first layer in *layer); false when the reachable columns do
// not fit 4 x 4 or the heights span more than two layers (the caller then looks every hypothesis
// up on its own).
bool fill_voxel_block(const NdtYawInput& in, float bx, float by, float bz, int* layer, VoxelBlock* block);

void ndt_yaw_portable(const NdtYawInput& in);
void intensity_yaw_portable(const IntensityYawInput& in);
#if defined(__x86_64__)
// Several yaws of one thread, point by point, so consecutive yaws of a point share its voxel
// block (a yaw step turns a point 50 m out by 4.6 cm, a block spans 3.2 m). Same costs as
// ndt_yaw_portable per yaw.
void ndt_yaws_avx512(const NdtYawInput* yaws, size_t count);
void intensity_yaw_avx512(const IntensityYawInput& in);
#endif

// Points accumulated in float before folding into the double totals: few enough that the float
// sums keep ~1e-7 relative accuracy, many enough that folding costs little.
constexpr size_t kFoldEvery = 32;

}  // namespace milepost::lidar_localizer::kernels
