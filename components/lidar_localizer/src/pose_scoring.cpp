#include "milepost/lidar_localizer/pose_scoring.hpp"

#include "scoring_kernels.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace milepost::lidar_localizer {
namespace {

Eigen::Vector3d place(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const BodyPoints& p, size_t i) {
  return R * Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) + t;
}

Eigen::Vector3d centre_translation(const PoseGrid& grid, const Attitude& att) {
  return {grid.center().x(), grid.center().y(), att.z};
}

void check_inputs(const BodyPoints& ndt_points, const BodyPoints& intensity_points) {
  for (const BodyPoints* p : {&ndt_points, &intensity_points}) {
    if (p->y.size() != p->x.size() || p->z.size() != p->x.size() || p->intensity.size() != p->x.size()) {
      throw std::invalid_argument("pose scoring: point arrays of different lengths");
    }
  }
}

// Per-hypothesis translation offsets as the NDT likelihood adds them: float, relative to the centre.
// The height changes with the horizontal offset by hypothesis_slopes.
void translation_offsets(const PoseGrid& grid, const Attitude& att, const ScoringConfig& config, std::vector<float>* off_x,
                         std::vector<float>* off_y, std::vector<float>* off_z) {
  const Eigen::Vector2d slope = hypothesis_slopes(grid, att, config);
  const float sx = static_cast<float>(slope.x()), sy = static_cast<float>(slope.y());
  const size_t h = static_cast<size_t>(grid.n_lon()) * grid.n_lat();
  off_x->resize(h);
  off_y->resize(h);
  off_z->resize(h);
  for (int a = 0; a < grid.n_lon(); ++a) {
    for (int b = 0; b < grid.n_lat(); ++b) {
      const Eigen::Vector2d o = grid.offset(a, b);
      const size_t j = static_cast<size_t>(a) * grid.n_lat() + b;
      (*off_x)[j] = static_cast<float>(o.x());
      (*off_y)[j] = static_cast<float>(o.y());
      (*off_z)[j] = sx * (*off_x)[j] + sy * (*off_y)[j];
    }
  }
}

// Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d attitude_rotation(double yaw, const Attitude& att) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(att.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(att.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A hash of the points' coordinates and intensities (their bits), for the placement key.
uint64_t fingerprint(const BodyPoints& a, const BodyPoints& b) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const std::vector<float>& v) {
    for (float f : v) {
      uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
  };
  for (const BodyPoints* p : {&a, &b}) {
    mix(p->x);
    mix(p->y);
    mix(p->z);
    mix(p->intensity);
  }
  return h;
}

}  // namespace

bool PoseScorer::PlacementKey::operator==(const PlacementKey& o) const {
  return cx == o.cx && cy == o.cy && heading == o.heading && yaw_first == o.yaw_first && yaw_step == o.yaw_step &&
         lon_step == o.lon_step && lat_step == o.lat_step && z == o.z && roll == o.roll && pitch == o.pitch &&
         n_yaw == o.n_yaw && n_ndt == o.n_ndt && n_int == o.n_int && fingerprint == o.fingerprint;
}

Eigen::Vector2d hypothesis_slopes(const PoseGrid& grid, const Attitude& att, const ScoringConfig& config) {
  if (!config.follow_attitude_plane) return Eigen::Vector2d::Zero();
  const Eigen::Vector3d n = attitude_rotation(grid.heading(), att).col(2);  // the body's up axis: the plane's normal
  return {-n.x() / n.z(), -n.y() / n.z()};
}

Eigen::Matrix3d hypothesis_rotation(const PoseGrid& grid, const Attitude& att, int k) {
  return attitude_rotation(grid.heading() + grid.yaw_offset(k), att);
}

float ndt_empty_cost(const ScoringConfig& config) {
  const double e = config.ndt_empty_cost > 0.0 ? std::min(config.ndt_empty_cost, config.ndt_bound) : config.ndt_bound;
  return static_cast<float>(e);
}

BodyPoints even_stride(const BodyPoints& points, uint32_t n) {
  if (n == 0 || points.size() <= n) return points;
  BodyPoints out;
  out.reserve(n);
  const double stride = static_cast<double>(points.size()) / static_cast<double>(n);
  for (uint32_t j = 0; j < n; ++j) {
    const size_t i = std::min(points.size() - 1, static_cast<size_t>(std::floor(j * stride)));
    out.push_back(points.x[i], points.y[i], points.z[i], points.intensity[i]);
  }
  return out;
}

float ndt_point_cost(const LocalMap& map, float x, float y, float z, float bound, float empty) {
  const int32_t id = map.voxel_at(x, y, z);
  if (id < 0) return empty_voxel_cost(id, bound, empty);
  const VoxelGaussian& g = map.voxel(id);
  const float dx = x - g.mx, dy = y - g.my, dz = z - g.mz;
  const float q = g.pxx * dx * dx + g.pyy * dy * dy + g.pzz * dz * dz +
                  2.0f * (g.pxy * dx * dy + g.pxz * dx * dz + g.pyz * dy * dz);
  return q < bound ? q : bound;
}

IntensityLattice::IntensityLattice(const PoseGrid& grid, double cell_size)
    : step_lon(grid.lon_step() > 0.0 ? grid.lon_step() : 0.5 * cell_size),
      step_lat(grid.lat_step() > 0.0 ? grid.lat_step() : 0.5 * cell_size) {}

Eigen::Vector2d IntensityLattice::node(const PoseGrid& grid, int m, int n) const {
  const double u = (m - grid.lon_origin()) * step_lon;
  const double v = (n - grid.lat_origin()) * step_lat;
  return grid.center() + u * grid.forward() + v * grid.left();
}

IntensityLattice::Projection IntensityLattice::projection(const PoseGrid& grid, const Eigen::Matrix3d& R) const {
  // Node m sits at (m - A) steps; hypothesis a adds (a - A) steps. So the point's hypothesis a is
  // nearest node round(d / step) + a, d the point's offset from the centre along the axis.
  const Eigen::Vector3d lon = R.transpose() * Eigen::Vector3d(grid.forward().x(), grid.forward().y(), 0.0) / step_lon;
  const Eigen::Vector3d lat = R.transpose() * Eigen::Vector3d(grid.left().x(), grid.left().y(), 0.0) / step_lat;
  return {{lon.x(), lon.y(), lon.z()}, {lat.x(), lat.y(), lat.z()}};
}

void score_reference(const LocalMap& map, const PoseGrid& grid, const Attitude& att, const BodyPoints& ndt_points,
                     const BodyPoints& intensity_points, const ScoringConfig& config, CostVolume* out) {
  check_inputs(ndt_points, intensity_points);
  out->ndt.assign(grid.size(), 0.0);
  out->intensity.assign(grid.size(), 0.0);
  std::vector<float> off_x, off_y, off_z;
  translation_offsets(grid, att, config, &off_x, &off_y, &off_z);
  const IntensityLattice lattice(grid, map.cell_size());
  const Eigen::Vector3d t = centre_translation(grid, att);
  const float ndt_bound = static_cast<float>(config.ndt_bound);
  const float ndt_empty = ndt_empty_cost(config);
  const float int_bound = static_cast<float>(config.intensity_bound);
  for (int k = 0; k < grid.n_yaw(); ++k) {
    const Eigen::Matrix3d R = hypothesis_rotation(grid, att, k);
    const IntensityLattice::Projection P = lattice.projection(grid, R);
    for (int a = 0; a < grid.n_lon(); ++a) {
      for (int b = 0; b < grid.n_lat(); ++b) {
        const size_t h = static_cast<size_t>(a) * grid.n_lat() + b;
        double ndt = 0.0, intensity = 0.0;
        for (size_t i = 0; i < ndt_points.size(); ++i) {
          const Eigen::Vector3d q = place(R, t, ndt_points, i);
          ndt += ndt_point_cost(map, static_cast<float>(q.x()) + off_x[h], static_cast<float>(q.y()) + off_y[h],
                                static_cast<float>(q.z()) + off_z[h], ndt_bound, ndt_empty);
        }
        for (size_t i = 0; i < intensity_points.size(); ++i) {
          int m = 0, n = 0;
          IntensityLattice::nearest(P, intensity_points.x[i], intensity_points.y[i], intensity_points.z[i], &m, &n);
          const Eigen::Vector2d node = lattice.node(grid, m + a, n + b);
          intensity += intensity_point_cost(map.cell_at(node.x(), node.y()), intensity_points.intensity[i], int_bound);
        }
        out->ndt[grid.index(k, a, b)] = ndt;
        out->intensity[grid.index(k, a, b)] = intensity;
      }
    }
  }
}

GridExtension extend_grid(const PoseGrid& grid, int axis, int side, int extra) {
  if ((side != -1 && side != 1) || extra < 1) throw std::invalid_argument("extend_grid: side -1 or +1, extra >= 1");
  const int n = grid.steps(axis);
  const int first = side > 0 ? 0 : -extra;
  return {grid.span(axis, first, n + extra), grid.span(axis, side > 0 ? n : -extra, extra), axis, side, extra};
}

CostVolume merge_extension(const PoseGrid& grid, const CostVolume& costs, const GridExtension& e, const CostVolume& added) {
  const PoseGrid& c = e.combined;
  CostVolume out;
  out.ndt.resize(c.size());
  out.intensity.resize(c.size());
  const int n = grid.steps(e.axis);
  for (int k = 0; k < c.n_yaw(); ++k) {
    for (int a = 0; a < c.n_lon(); ++a) {
      for (int b = 0; b < c.n_lat(); ++b) {
        int idx[3] = {a, b, k};
        int& i = idx[e.axis];  // along the extended axis, from the combined numbering to its source's
        const bool old = e.side > 0 ? i < n : i >= e.extra;
        i -= old ? (e.side > 0 ? 0 : e.extra) : (e.side > 0 ? n : 0);
        const size_t from = old ? grid.index(idx[2], idx[0], idx[1]) : e.added.index(idx[2], idx[0], idx[1]);
        const CostVolume& src = old ? costs : added;
        out.ndt[c.index(k, a, b)] = src.ndt[from];
        out.intensity[c.index(k, a, b)] = src.intensity[from];
      }
    }
  }
  return out;
}

UnmatchedCounts count_unmatched(const LocalMap& map, const PoseGrid& grid, const Attitude& att, const ScoringConfig& config,
                                int k, int a, int b,
                                const BodyPoints& ndt_points, const BodyPoints& intensity_points) {
  UnmatchedCounts c;
  const Eigen::Matrix3d R = hypothesis_rotation(grid, att, k);
  const Eigen::Vector3d t = centre_translation(grid, att);
  std::vector<float> off_x, off_y, off_z;
  translation_offsets(grid, att, config, &off_x, &off_y, &off_z);
  const size_t j = static_cast<size_t>(a) * grid.n_lat() + b;
  const float ox = off_x[j], oy = off_y[j], oz = off_z[j];
  for (size_t i = 0; i < ndt_points.size(); ++i) {
    const Eigen::Vector3d q = place(R, t, ndt_points, i);
    if (map.voxel_at(static_cast<float>(q.x()) + ox, static_cast<float>(q.y()) + oy, static_cast<float>(q.z()) + oz) < 0) ++c.ndt;
  }
  const IntensityLattice lattice(grid, map.cell_size());
  const IntensityLattice::Projection P = lattice.projection(grid, R);
  for (size_t i = 0; i < intensity_points.size(); ++i) {
    int m = 0, n = 0;
    IntensityLattice::nearest(P, intensity_points.x[i], intensity_points.y[i], intensity_points.z[i], &m, &n);
    const Eigen::Vector2d node = lattice.node(grid, m + a, n + b);
    if (map.cell_at(node.x(), node.y()).mean == kEmptyIntensityMean) ++c.intensity;
  }
  return c;
}

bool PoseScorer::avx512_available() {
#if defined(__x86_64__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#else
  return false;
#endif
}

PoseScorer::Kernel PoseScorer::kernel_named(const std::string& name) {
  if (name == "auto") return Kernel::Auto;
  if (name == "portable") return Kernel::Portable;
  if (name == "avx512") return Kernel::Avx512;
  throw std::invalid_argument("PoseScorer: unknown kernel '" + name + "' (auto, portable or avx512)");
}

PoseScorer::PoseScorer(Kernel kernel) : kernel_(kernel) {
  if (kernel_ == Kernel::Auto) kernel_ = avx512_available() ? Kernel::Avx512 : Kernel::Portable;
  if (kernel_ == Kernel::Avx512 && !avx512_available()) {
    throw std::invalid_argument("PoseScorer: this CPU has no AVX-512");
  }
}

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
}  // namespace

// The hypotheses' translations from the centre, padded to a multiple of 16 with the last, and
// their bounds (the kernels' early exits).
struct HypothesisOffsets {
  std::vector<float> x, y, z;
  float x_min = 0, x_max = 0, y_min = 0, y_max = 0, z_min = 0, z_max = 0;
  size_t hyp = 0, padded = 0;
};

namespace {

HypothesisOffsets hypothesis_offsets(const PoseGrid& grid, const Attitude& att, const ScoringConfig& config) {
  HypothesisOffsets o;
  o.hyp = static_cast<size_t>(grid.n_lon()) * grid.n_lat();
  o.padded = (o.hyp + 15) / 16 * 16;
  translation_offsets(grid, att, config, &o.x, &o.y, &o.z);
  const auto [x_min, x_max] = std::minmax_element(o.x.begin(), o.x.end());
  const auto [y_min, y_max] = std::minmax_element(o.y.begin(), o.y.end());
  const auto [z_min, z_max] = std::minmax_element(o.z.begin(), o.z.end());
  o.x_min = *x_min, o.x_max = *x_max, o.y_min = *y_min, o.y_max = *y_max, o.z_min = *z_min, o.z_max = *z_max;
  o.x.resize(o.padded, o.x.back());
  o.y.resize(o.padded, o.y.back());
  o.z.resize(o.padded, o.z.back());
  return o;
}

// The lattice's first row and column: no point lands farther from the centre than its range, so
// the nodes are numbered from that bound and no pass over the placed points has to find them.
std::pair<int, int> lattice_base(const BodyPoints& intensity_points, const IntensityLattice& lattice) {
  double r_max = 0.0;
  for (size_t i = 0; i < intensity_points.size(); ++i) {
    const double x = intensity_points.x[i], y = intensity_points.y[i], z = intensity_points.z[i];
    r_max = std::max(r_max, x * x + y * y + z * z);
  }
  r_max = std::sqrt(r_max);
  return {-static_cast<int>(std::ceil(r_max / lattice.step_lon)) - 1, -static_cast<int>(std::ceil(r_max / lattice.step_lat)) - 1};
}

// Only the nodes some hypothesis reads: per row, the span [lo, hi] of columns of the points whose
// first row is within n_lon rows above, widened by n_lat.
void lattice_spans(const std::vector<int32_t>& row, const std::vector<int32_t>& col, size_t rows, size_t cols,
                   const PoseGrid& grid, std::vector<int>* lo, std::vector<int>* hi) {
  lo->assign(rows, std::numeric_limits<int>::max());
  hi->assign(rows, std::numeric_limits<int>::min());
  std::vector<int> first_lo(rows, std::numeric_limits<int>::max()), first_hi(rows, std::numeric_limits<int>::min());
  for (size_t j = 0; j < row.size(); ++j) {
    const size_t r = static_cast<size_t>(row[j]);
    if (r >= rows || static_cast<size_t>(col[j]) >= cols) throw std::logic_error("pose scoring: a point beyond the lattice");
    first_lo[r] = std::min(first_lo[r], col[j]);
    first_hi[r] = std::max(first_hi[r], col[j] + grid.n_lat() - 1);
  }
  for (size_t r = 0; r < rows; ++r) {
    if (first_lo[r] > first_hi[r]) continue;
    for (size_t q = r; q < std::min(rows, r + static_cast<size_t>(grid.n_lon())); ++q) {
      (*lo)[q] = std::min((*lo)[q], first_lo[r]);
      (*hi)[q] = std::max((*hi)[q], first_hi[r]);
    }
  }
}

}  // namespace

void PoseScorer::score(const LocalMap& map, const PoseGrid& grid, const Attitude& att, const BodyPoints& ndt_points,
                       const BodyPoints& intensity_points, const ScoringConfig& config, CostVolume* out) {
  check_inputs(ndt_points, intensity_points);
  out->ndt.assign(grid.size(), 0.0);
  out->intensity.assign(grid.size(), 0.0);
  const HypothesisOffsets off = hypothesis_offsets(grid, att, config);
  const IntensityLattice lattice(grid, map.cell_size());
  const int threads = std::max(1, std::min(config.threads, grid.n_yaw()));
  const auto [m_base, n_base] = lattice_base(intensity_points, lattice);
  place_points(grid, att, lattice, ndt_points, intensity_points, m_base, n_base, threads);

  auto t0 = Clock::now();
  const int m_max = -m_base + grid.n_lon() - 1, n_max = -n_base + grid.n_lat() - 1;
  const size_t rows = static_cast<size_t>(m_max - m_base + 1), cols = static_cast<size_t>(n_max - n_base + 1);
  resample_lattice(map, grid, lattice, m_base, n_base, rows, cols, threads);
  times_.lattice_ms = ms_since(t0);

  t0 = Clock::now();
  run_kernels(map, grid, off, ndt_points.size(), intensity_points, cols, config, threads, out);
  times_.kernels_ms = ms_since(t0);
}

// Every point placed for every yaw (double, as the reference): the NDT points in the map frame
// about the centre, the intensity points as lattice nodes counted from (m_base, n_base). Kept in
// members, so a scan reuses the last one's pages (6 MB at the paper configuration) instead of
// faulting in new ones, and skipped when the last call placed the same points the same way.
void PoseScorer::place_points(const PoseGrid& grid, const Attitude& att, const IntensityLattice& lattice,
                              const BodyPoints& ndt_points, const BodyPoints& intensity_points, int m_base, int n_base,
                              int threads) {
  const int n_yaw = grid.n_yaw();
  const size_t n_ndt = ndt_points.size(), n_int = intensity_points.size();
  const PlacementKey key{grid.center().x(), grid.center().y(), grid.heading(), grid.yaw_offset(0), grid.yaw_step(),
                         lattice.step_lon, lattice.step_lat, att.z, att.roll, att.pitch, n_yaw, n_ndt, n_int,
                         fingerprint(ndt_points, intensity_points)};
  const auto t0 = Clock::now();  // placement_ms: the placement itself, 0 when reused
  times_.placement_reused = placed_ && *placed_ == key;
  times_.placement_ms = 0.0;
  if (times_.placement_reused) return;
  placed_.reset();
  for (auto* v : {&place_x_, &place_y_, &place_z_}) v->resize(n_ndt * n_yaw);
  for (auto* v : {&place_row_, &place_col_}) v->resize(n_int * n_yaw);
  const Eigen::Vector3d t = centre_translation(grid, att);
  pool_->run(threads, [&](int first) {
    for (int k = first; k < n_yaw; k += threads) {
      const Eigen::Matrix3d R = hypothesis_rotation(grid, att, k);
      const size_t o = static_cast<size_t>(k) * n_ndt;
      for (size_t i = 0; i < n_ndt; ++i) {
        const Eigen::Vector3d q = place(R, t, ndt_points, i);
        place_x_[o + i] = static_cast<float>(q.x());
        place_y_[o + i] = static_cast<float>(q.y());
        place_z_[o + i] = static_cast<float>(q.z());
      }
      const size_t oi = static_cast<size_t>(k) * n_int;
      const IntensityLattice::Projection P = lattice.projection(grid, R);
      const float* px = intensity_points.x.data();
      const float* py = intensity_points.y.data();
      const float* pz = intensity_points.z.data();
      for (size_t i = 0; i < n_int; ++i) {
        int m = 0, n = 0;
        IntensityLattice::nearest(P, px[i], py[i], pz[i], &m, &n);
        place_row_[oi + i] = m - m_base;
        place_col_[oi + i] = n - n_base;
      }
    }
  });
  placed_ = key;
  times_.placement_ms = ms_since(t0);
}

// The intensity layer's mean and weight at the lattice nodes some hypothesis reads, row by row.
void PoseScorer::resample_lattice(const LocalMap& map, const PoseGrid& grid, const IntensityLattice& lattice, int m_base,
                                  int n_base, size_t rows, size_t cols, int threads) {
  std::vector<int> lo, hi;
  lattice_spans(place_row_, place_col_, rows, cols, grid, &lo, &hi);
  lattice_mean_.resize(rows * cols);
  lattice_weight_.resize(rows * cols);
  times_.lattice_nodes = 0;
  for (size_t r = 0; r < rows; ++r) times_.lattice_nodes += lo[r] <= hi[r] ? static_cast<size_t>(hi[r] - lo[r] + 1) : 0;
  pool_->run(threads, [&](int first) {
    for (size_t r = static_cast<size_t>(first); r < rows; r += static_cast<size_t>(threads)) {
      for (int c = lo[r]; c <= hi[r]; ++c) {
        const Eigen::Vector2d node = lattice.node(grid, m_base + static_cast<int>(r), n_base + c);
        const IntensityStat& s = map.cell_at(node.x(), node.y());
        lattice_mean_[r * cols + static_cast<size_t>(c)] = s.mean;
        lattice_weight_[r * cols + static_cast<size_t>(c)] = s.weight;
      }
    }
  });
}

// The costs of every hypothesis. Each thread scores all its yaws with one likelihood, then with the
// other: interleaved per yaw, the voxel layer and the intensity lattice evict each other from the
// caches (measured in four alternating benchmark runs: kernels 25.7 ms mean split, 28.6 ms
// interleaved).
void PoseScorer::run_kernels(const LocalMap& map, const PoseGrid& grid, const HypothesisOffsets& off, size_t n_ndt,
                             const BodyPoints& intensity_points, size_t cols, const ScoringConfig& config, int threads,
                             CostVolume* out) {
  const int n_yaw = grid.n_yaw();
  const size_t n_int = intensity_points.size();
  const bool avx = kernel_ == Kernel::Avx512;
  pool_->run(threads, [&](int first) {
    std::vector<kernels::NdtYawInput> ndt_yaws;
    for (int k = first; k < n_yaw; k += threads) {
      kernels::NdtYawInput ni{&map,
                              place_x_.data() + static_cast<size_t>(k) * n_ndt,
                              place_y_.data() + static_cast<size_t>(k) * n_ndt,
                              place_z_.data() + static_cast<size_t>(k) * n_ndt,
                              n_ndt,
                              off.x.data(),
                              off.y.data(),
                              off.z.data(),
                              off.hyp,
                              off.padded,
                              off.x_min,
                              off.x_max,
                              off.y_min,
                              off.y_max,
                              off.z_min,
                              off.z_max,
                              static_cast<float>(config.ndt_bound),
                              ndt_empty_cost(config),
                              out->ndt.data() + grid.index(k, 0, 0)};
      if (avx) {
        ndt_yaws.push_back(ni);
        continue;
      }
      kernels::ndt_yaw_portable(ni);
    }
#if defined(__x86_64__)
    kernels::ndt_yaws_avx512(ndt_yaws.data(), ndt_yaws.size());
#endif
    for (int k = first; k < n_yaw; k += threads) {
      kernels::IntensityYawInput ii{lattice_mean_.data(),
                                    lattice_weight_.data(),
                                    cols,
                                    place_row_.data() + static_cast<size_t>(k) * n_int,
                                    place_col_.data() + static_cast<size_t>(k) * n_int,
                                    intensity_points.intensity.data(),
                                    n_int,
                                    grid.n_lon(),
                                    grid.n_lat(),
                                    static_cast<float>(config.intensity_bound),
                                    out->intensity.data() + grid.index(k, 0, 0)};
#if defined(__x86_64__)
      if (avx) {
        kernels::intensity_yaw_avx512(ii);
        continue;
      }
#endif
      kernels::intensity_yaw_portable(ii);
    }
  });
  (void)avx;
}

}  // namespace milepost::lidar_localizer
