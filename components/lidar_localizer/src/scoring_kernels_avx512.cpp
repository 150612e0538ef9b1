// AVX-512 builds of the scoring loops (this file alone is compiled with -mavx512f -mavx512dq; it
// runs only where PoseScorer found the CPU to have them). Same arithmetic as the portable loops:
// the voxel and cell each hypothesis reads are the same, the costs agree to float rounding.
#include "scoring_kernels.hpp"

#if defined(__x86_64__)

#include "milepost/lidar_localizer/pose_scoring.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace milepost::lidar_localizer::kernels {
namespace {

void fold(float* acc, double* out, size_t n) {
  size_t h = 0;
  for (; h + 16 <= n; h += 16) {
    const __m512 a = _mm512_loadu_ps(acc + h);
    _mm512_storeu_pd(out + h, _mm512_add_pd(_mm512_loadu_pd(out + h), _mm512_cvtps_pd(_mm512_castps512_ps256(a))));
    _mm512_storeu_pd(out + h + 8,
                     _mm512_add_pd(_mm512_loadu_pd(out + h + 8), _mm512_cvtps_pd(_mm512_extractf32x8_ps(a, 1))));
    _mm512_storeu_ps(acc + h, _mm512_setzero_ps());
  }
  for (; h < n; ++h) {
    out[h] += acc[h];
    acc[h] = 0.0f;
  }
}

}  // namespace

namespace {

// One block's slot tables in registers: 16 slots (one layer), or 32 (two) picked with a two-table
// permute by the 5-bit slot index.
template <int Layers>
struct Table {
  __m512 lo, hi;
  explicit Table(const float* t) : lo(_mm512_loadu_ps(t)), hi(Layers == 2 ? _mm512_loadu_ps(t + 16) : lo) {}
  __m512 pick(__m512i s) const {
    if constexpr (Layers == 2) return _mm512_permutex2var_ps(lo, s, hi);
    return _mm512_permutexvar_ps(s, lo);
  }
};

template <int Layers>
void ndt_block_avx512(const NdtYawInput& in, const VoxelBlock& block, float bx, float by, float bz, int first_floor,
                      float* acc) {
  const __m512 inv = _mm512_set1_ps(in.map->inv_voxel_size());
  const __m512 bound = _mm512_set1_ps(in.bound);
  const __m512i four = _mm512_set1_epi32(4);
  const __m512 vbx = _mm512_set1_ps(bx), vby = _mm512_set1_ps(by), vbz = _mm512_set1_ps(bz);
  const __m512i ix0 = _mm512_set1_epi32(block.ix0), iy0 = _mm512_set1_epi32(block.iy0);
  const __m512i iz0 = _mm512_set1_epi32(first_floor), sixteen = _mm512_set1_epi32(16);
  const Table<Layers> tmx(block.mx), tmy(block.my), tmz(block.mz), txx(block.pxx), txy(block.pxy2), tyy(block.pyy),
      txz(block.pxz2), tyz(block.pyz2), tzz(block.pzz), tg(block.g);
  constexpr int kFloor = _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC;
  for (size_t h = 0; h < in.padded; h += 16) {
    const __m512 x = _mm512_add_ps(vbx, _mm512_loadu_ps(in.off_x + h));
    const __m512 y = _mm512_add_ps(vby, _mm512_loadu_ps(in.off_y + h));
    const __m512 z = _mm512_add_ps(vbz, _mm512_loadu_ps(in.off_z + h));
    const __m512i cx = _mm512_cvttps_epi32(_mm512_roundscale_ps(_mm512_mul_ps(x, inv), kFloor));
    const __m512i cy = _mm512_cvttps_epi32(_mm512_roundscale_ps(_mm512_mul_ps(y, inv), kFloor));
    __m512i s = _mm512_add_epi32(_mm512_sub_epi32(cx, ix0), _mm512_mullo_epi32(_mm512_sub_epi32(cy, iy0), four));
    if constexpr (Layers == 2) {
      const __m512i cz = _mm512_cvttps_epi32(_mm512_roundscale_ps(_mm512_mul_ps(z, inv), kFloor));
      s = _mm512_add_epi32(s, _mm512_mullo_epi32(_mm512_sub_epi32(cz, iz0), sixteen));
    }
    const __m512 dx = _mm512_sub_ps(x, tmx.pick(s));
    const __m512 dy = _mm512_sub_ps(y, tmy.pick(s));
    const __m512 dz = _mm512_sub_ps(z, tmz.pick(s));
    __m512 u = _mm512_mul_ps(txz.pick(s), dz);
    u = _mm512_fmadd_ps(txy.pick(s), dy, u);
    u = _mm512_fmadd_ps(txx.pick(s), dx, u);
    const __m512 w = _mm512_fmadd_ps(tyy.pick(s), dy, _mm512_mul_ps(tyz.pick(s), dz));
    const __m512 zz = _mm512_fmadd_ps(_mm512_mul_ps(tzz.pick(s), dz), dz, tg.pick(s));
    const __m512 q = _mm512_fmadd_ps(u, dx, _mm512_fmadd_ps(w, dy, zz));
    _mm512_storeu_ps(acc + h, _mm512_add_ps(_mm512_loadu_ps(acc + h), _mm512_min_ps(q, bound)));
  }
}

}  // namespace

void ndt_yaws_avx512(const NdtYawInput* yaws, size_t count) {
  if (count == 0) return;
  const LocalMap& map = *yaws[0].map;
  const size_t padded = yaws[0].padded;
  std::vector<float> acc(count * padded, 0.0f);
  VoxelBlock block;
  BlockKey held;  // layers 0: nothing held
  const size_t points = yaws[0].points;
  for (size_t i = 0; i < points; ++i) {
    for (size_t j = 0; j < count; ++j) {
      const NdtYawInput& in = yaws[j];
      float* a = acc.data() + j * padded;
      const float bx = in.bx[i], by = in.by[i], bz = in.bz[i];
      const BlockKey key = block_key(in, bx, by, bz);
      if (key.layers == 0) {
        for (size_t h = 0; h < in.hypotheses; ++h) {
          a[h] += ndt_point_cost(map, bx + in.off_x[h], by + in.off_y[h], bz + in.off_z[h], in.bound, in.empty);
        }
      } else {
        if (!(key == held)) {
          fill_block(in, key, &block);
          held = key;
        }
        // floor(z / voxel) of the first layer, computed as LocalMap::layer_of computes it.
        const int first_floor = static_cast<int>(std::floor((bz + in.off_z_min) * map.inv_voxel_size()));
        if (key.layers == 2) {
          ndt_block_avx512<2>(in, block, bx, by, bz, first_floor, a);
        } else {
          ndt_block_avx512<1>(in, block, bx, by, bz, first_floor, a);
        }
      }
    }
    if ((i + 1) % kFoldEvery == 0 || i + 1 == points) {
      for (size_t j = 0; j < count; ++j) fold(acc.data() + j * padded, yaws[j].out, yaws[j].hypotheses);
    }
  }
}

// The rows of a hypothesis block are n_lat wide (20 at the paper's grid). They are scored in 8-
// and 4-wide pieces: a 16-wide register with a masked tail spent 32 lanes on a 20-wide row, and
// on CPUs that split 512-bit work in two 256-bit halves (AMD Zen 4) that is what it costs.
void intensity_yaw_avx512(const IntensityYawInput& in) {
  const size_t hyp = static_cast<size_t>(in.n_lon) * in.n_lat;
  std::vector<float> acc(hyp + 16, 0.0f);
  const __m256 bound8 = _mm256_set1_ps(in.bound);
  const __m128 bound4 = _mm_set1_ps(in.bound);
  const int n8 = in.n_lat / 8 * 8, n4 = in.n_lat / 4 * 4;
  // Points in groups of kGroup: their costs for one hypothesis row are summed before the row's
  // accumulator is read and written once (the fold boundary, every kFoldEvery points, is a
  // multiple of the group). Measured on the paper rig's 28k points: kernels 33 ms per point,
  // 24 ms in groups of 4, 23 ms in groups of 8.
  constexpr size_t kGroup = 8;
  static_assert(kFoldEvery % kGroup == 0, "groups must not straddle a fold");
  for (size_t i0 = 0; i0 < in.points; i0 += kGroup) {
    const size_t g = std::min(kGroup, in.points - i0);
    const float* mean[kGroup];
    const float* weight[kGroup];
    __m256 v8[kGroup];
    __m128 v4[kGroup];
    float v1[kGroup];
    for (size_t j = 0; j < g; ++j) {
      const size_t i = i0 + j;
      const size_t base = static_cast<size_t>(in.row[i]) * in.cols + static_cast<size_t>(in.col[i]);
      mean[j] = in.lattice_mean + base;
      weight[j] = in.lattice_weight + base;
      v1[j] = in.intensity[i];
      v8[j] = _mm256_set1_ps(v1[j]);
      v4[j] = _mm_set1_ps(v1[j]);
    }
    for (int a = 0; a < in.n_lon; ++a) {
      const size_t row = static_cast<size_t>(a) * in.cols;
      float* row_acc = acc.data() + static_cast<size_t>(a) * in.n_lat;
      int c = 0;
      for (; c < n8; c += 8) {
        __m256 sum = _mm256_setzero_ps();
        for (size_t j = 0; j < g; ++j) {
          const __m256 d = _mm256_sub_ps(v8[j], _mm256_loadu_ps(mean[j] + row + c));
          sum = _mm256_add_ps(sum, _mm256_min_ps(_mm256_mul_ps(_mm256_mul_ps(d, d), _mm256_loadu_ps(weight[j] + row + c)), bound8));
        }
        _mm256_storeu_ps(row_acc + c, _mm256_add_ps(_mm256_loadu_ps(row_acc + c), sum));
      }
      for (; c < n4; c += 4) {
        __m128 sum = _mm_setzero_ps();
        for (size_t j = 0; j < g; ++j) {
          const __m128 d = _mm_sub_ps(v4[j], _mm_loadu_ps(mean[j] + row + c));
          sum = _mm_add_ps(sum, _mm_min_ps(_mm_mul_ps(_mm_mul_ps(d, d), _mm_loadu_ps(weight[j] + row + c)), bound4));
        }
        _mm_storeu_ps(row_acc + c, _mm_add_ps(_mm_loadu_ps(row_acc + c), sum));
      }
      for (; c < in.n_lat; ++c) {
        float sum = 0.0f;
        for (size_t j = 0; j < g; ++j) {
          sum += intensity_point_cost(IntensityStat{mean[j][row + c], weight[j][row + c]}, v1[j], in.bound);
        }
        row_acc[c] += sum;
      }
    }
    if ((i0 + g) % kFoldEvery == 0 || i0 + g == in.points) fold(acc.data(), in.out, hyp);
  }
}

}  // namespace milepost::lidar_localizer::kernels
#endif  // __x86_64__
