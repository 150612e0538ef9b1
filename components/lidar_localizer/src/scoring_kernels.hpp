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
  size_t hypotheses;         // n_lon * n_lat
  size_t padded;             // multiple of 16
  float off_x_min, off_x_max, off_y_min, off_y_max;
  float bound;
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
// columns: each hypothesis then picks its voxel's coefficients by a 4-bit index.
struct VoxelBlock {
  int ix0, iy0;
  // per block slot: the cost as a quadratic in (dx, dy) = (x - mx, y - my), the point's z fixed:
  // q = pxx dx^2 + pxy2 dx dy + pyy dy^2 + e dx + f dy + g
  float mx[16], my[16], pxx[16], pxy2[16], pyy[16], e[16], f[16], g[16];
};

// Fills `block` for one point; false when the reachable columns do not fit 4 x 4 (the caller then
// looks every hypothesis up on its own).
bool fill_voxel_block(const NdtYawInput& in, float bx, float by, float bz, int* layer, VoxelBlock* block);

void ndt_yaw_portable(const NdtYawInput& in);
void intensity_yaw_portable(const IntensityYawInput& in);
#if defined(__x86_64__)
void ndt_yaw_avx512(const NdtYawInput& in);
void intensity_yaw_avx512(const IntensityYawInput& in);
#endif

// Points accumulated in float before folding into the double totals: few enough that the float
// sums keep ~1e-7 relative accuracy, many enough that folding costs little.
constexpr size_t kFoldEvery = 32;

}  // namespace milepost::lidar_localizer::kernels
