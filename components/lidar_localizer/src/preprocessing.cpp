#include "milepost/lidar_localizer/preprocessing.hpp"
#include "milepost/lidar_localizer/worker_pool.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

namespace milepost::lidar_localizer {
namespace {

constexpr uint32_t kEmpty = ~0u;

// The occupied cells in the order they were first seen, each with the point it keeps (the one of
// least sampler_rank so far) and that point's rank.
struct KeptCells {
  explicit KeptCells(size_t expected_points) {
    points.reserve(expected_points);
    ranks.reserve(expected_points);
  }
  // Point i falls in cell c (c == size(): a new cell).
  void add(uint32_t c, uint32_t i, uint64_t rank) {
    if (c == points.size()) {
      points.push_back(i);
      ranks.push_back(rank);
    } else if (rank < ranks[c]) {
      points[c] = i;
      ranks[c] = rank;
    }
  }
  size_t size() const { return points.size(); }
  std::vector<uint32_t> points;
  std::vector<uint64_t> ranks;
};

// An open-addressing index of the cells over a power-of-two table of cell numbers (a sampler looks
// up every point of a scan once: std::unordered_map's node per key made it the largest part of the
// preprocessing). The table holds 4-byte numbers and the keys sit in first-seen order, where a
// point's cell is usually one seen a moment before.
class CellTable {
 public:
  explicit CellTable(size_t expected_points) {
    keys_.reserve(expected_points);
    rebuild(size_t{1} << 17);
  }
  // The number of `key`'s cell, numbered in first-seen order (a new key gets the next).
  uint32_t find_or_insert(uint64_t key) {
    for (size_t i = slot(key);; i = (i + 1) & mask_) {
      const uint32_t c = index_[i];
      if (c == kEmpty) {
        index_[i] = static_cast<uint32_t>(keys_.size());
        keys_.push_back(key);
        if (2 * keys_.size() > index_.size()) rebuild(2 * index_.size());
        return static_cast<uint32_t>(keys_.size() - 1);
      }
      if (keys_[c] == key) return c;
    }
  }

 private:
  size_t slot(uint64_t key) const { return static_cast<size_t>(key * 0x9E3779B97F4A7C15ull >> 17) & mask_; }
  // An index of n slots (a power of two) over the cells so far.
  void rebuild(size_t n) {
    index_.assign(n, kEmpty);
    mask_ = n - 1;
    for (size_t c = 0; c < keys_.size(); ++c) {
      size_t i = slot(keys_[c]);
      while (index_[i] != kEmpty) i = (i + 1) & mask_;
      index_[i] = static_cast<uint32_t>(c);
    }
  }

  std::vector<uint64_t> keys_;  // per cell, in first-seen order
  std::vector<uint32_t> index_;
  size_t mask_ = 0;
};

// std::floor for |v| < 2^63, inline: the library call took a tenth of a sampler's time.
inline int64_t floor_int(double v) {
  const int64_t t = static_cast<int64_t>(v);
  return t - (v < static_cast<double>(t) ? 1 : 0);
}

// A cell's integer coordinates: floor(coordinate / size) per axis, z 0 for the 2D grid.
struct CellCoords {
  int64_t x, y, z;
};
inline CellCoords cell_coords(const BodyPoints& p, size_t i, double inv, bool use_z) {
  return {floor_int(p.x[i] * inv), floor_int(p.y[i] * inv), use_z ? floor_int(p.z[i] * inv) : 0};
}

// Cells of +-2^20 per axis: 21 bits each in a hash key.
constexpr int64_t kCellLimit = int64_t{1} << 20;
uint64_t cell_key(const CellCoords& q) {
  auto b = [](int64_t v) { return static_cast<uint64_t>(v + kCellLimit) & 0x1FFFFF; };
  return b(q.x) | (b(q.y) << 21) | (b(q.z) << 42);
}

// The cells through the hash table: any extent.
KeptCells cells_hashed(const BodyPoints& points, double inv, bool use_z, uint64_t seed) {
  // Room for every point's cell from the start: arrays that grew only when a scan first had more
  // points took their pages fresh on that scan (the intensity band passes 2^17 points now and
  // then). The index starts at 2^17 slots (512 KB) and doubles at half load: a scan's voxels are
  // a tenth of its points, and a small index stays in cache.
  const size_t expected = std::max<size_t>(points.size(), size_t{1} << 18);
  CellTable table(expected);
  KeptCells cells(expected);
  for (size_t i = 0; i < points.size(); ++i) {
    const uint32_t c = table.find_or_insert(cell_key(cell_coords(points, i, inv, use_z)));
    cells.add(c, static_cast<uint32_t>(i), sampler_rank(seed, i));
  }
  return cells;
}

// The points' cells span at most this many (4 MB of index) for the dense index: a scan's 120 m x
// 15 m crop window in 1 m voxels is 216,000, its road band's 24 m square in 0.1 m cells 57,600.
constexpr int64_t kDenseCells = int64_t{1} << 20;

// The box of the points' cells, and whether a dense index over it stays within kDenseCells (and
// every cell within the hash key's range, so both indexes see the same cells).
struct CellBox {
  CellCoords min{0, 0, 0};
  int64_t nx = 0, ny = 0, nz = 0;
  bool dense = false;
};
CellBox cell_box(const BodyPoints& points, double inv, bool use_z) {
  CellBox b;
  if (points.size() == 0) return b;
  // floor(v * inv) is monotonic in v: the box's cells are those of the coordinates' extremes.
  auto extremes = [](const std::vector<float>& v) {
    float lo = v[0], hi = v[0];
    for (const float f : v) {
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
    return std::make_pair(lo, hi);
  };
  const auto [x0, x1] = extremes(points.x);
  const auto [y0, y1] = extremes(points.y);
  const auto [z0, z1] = use_z ? extremes(points.z) : std::make_pair(0.0f, 0.0f);
  const double limit = static_cast<double>(kCellLimit - 1);
  for (const float v : {x0, x1, y0, y1, z0, z1}) {
    if (!(std::abs(v * inv) < limit)) return b;  // beyond the hash key's range, or not finite
  }
  const CellCoords lo{floor_int(x0 * inv), floor_int(y0 * inv), floor_int(z0 * inv)};
  const CellCoords hi{floor_int(x1 * inv), floor_int(y1 * inv), floor_int(z1 * inv)};
  b.min = lo;
  b.nx = hi.x - lo.x + 1;
  b.ny = hi.y - lo.y + 1;
  b.nz = hi.z - lo.z + 1;
  b.dense = b.nx * b.ny <= kDenseCells && b.nx * b.ny * b.nz <= kDenseCells;
  return b;
}

// The same cells in the same order through an array over the box: one read per point, from an
// index that fits the caches, where the hash table's probes missed them.
KeptCells cells_dense(const BodyPoints& points, double inv, bool use_z, uint64_t seed, const CellBox& box) {
  std::vector<uint32_t> index(static_cast<size_t>(box.nx * box.ny * box.nz), kEmpty);
  KeptCells cells(std::min(points.size(), index.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    const CellCoords q = cell_coords(points, i, inv, use_z);
    uint32_t& c = index[static_cast<size_t>((q.x - box.min.x) + box.nx * ((q.y - box.min.y) + box.ny * (q.z - box.min.z)))];
    if (c == kEmpty) c = static_cast<uint32_t>(cells.size());
    cells.add(c, static_cast<uint32_t>(i), sampler_rank(seed, i));
  }
  return cells;
}

BodyPoints subsample(const BodyPoints& points, std::vector<uint32_t> picked, uint32_t count, uint64_t seed) {
  if (picked.size() > count) {
    std::mt19937_64 rng(seed);
    // Partial Fisher-Yates: the first `count` entries become a uniform sample without replacement.
    for (uint32_t i = 0; i < count; ++i) {
      std::uniform_int_distribution<size_t> pick(i, picked.size() - 1);
      std::swap(picked[i], picked[pick(rng)]);
    }
    picked.resize(count);
  }
  // Scoring reads the map around each point for every hypothesis: points in spatial order (1 m
  // strips along x, then y, then index) keep consecutive points' map reads in cache. The order as
  // one integer key per point: the strip's offset bits, then y's bits made unsigned in order.
  auto y_bits = [](float y) {
    uint32_t u = 0;
    const float v = y == 0.0f ? 0.0f : y;  // -0 and +0 compare equal
    std::memcpy(&u, &v, sizeof u);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
  };
  struct Order {
    uint64_t key;
    uint32_t index;
  };
  std::vector<Order> order(picked.size());
  for (size_t j = 0; j < picked.size(); ++j) {
    const uint32_t i = picked[j];
    const uint32_t strip = static_cast<uint32_t>(static_cast<int>(std::floor(points.x[i]))) ^ 0x80000000u;
    order[j] = {(static_cast<uint64_t>(strip) << 32) | y_bits(points.y[i]), i};
  }
  std::sort(order.begin(), order.end(),
            [](const Order& a, const Order& b) { return a.key != b.key ? a.key < b.key : a.index < b.index; });
  for (size_t j = 0; j < order.size(); ++j) picked[j] = order[j].index;
  BodyPoints out;
  out.reserve(picked.size());
  for (uint32_t i : picked) out.push_back(points.x[i], points.y[i], points.z[i], points.intensity[i]);
  return out;
}

BodyPoints sample_grid(const BodyPoints& points, double size_m, bool use_z, uint32_t count, uint64_t seed, CellIndex index) {
  if (!(size_m > 0.0)) throw std::invalid_argument("sampler: grid size must be positive");
  const double inv = 1.0 / size_m;
  const CellBox box = index == CellIndex::Hashed ? CellBox{} : cell_box(points, inv, use_z);
  if (index == CellIndex::Dense && !box.dense) {
    throw std::invalid_argument("sampler: the points span more cells than a dense index holds");
  }
  KeptCells cells = box.dense ? cells_dense(points, inv, use_z, seed, box) : cells_hashed(points, inv, use_z, seed);
  return subsample(points, std::move(cells.points), count, seed);
}

void deskew_range(const Eigen::Vector3d& velocity, const Eigen::Vector3d& angular_velocity, RawScan* scan, size_t begin,
                  size_t end) {
  BodyPoints& p = scan->points;
  // Points come in firing order, so neighbours share a time offset: one rotation per distinct offset.
  float last_dt = std::numeric_limits<float>::quiet_NaN();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (size_t i = begin; i < end; ++i) {
    if (!(scan->time_offset[i] == last_dt)) {
      last_dt = scan->time_offset[i];
      const double dt = last_dt;
      const Eigen::Vector3d rot = angular_velocity * dt;
      const double angle = rot.norm();
      R = angle > 1e-12 ? Eigen::AngleAxisd(angle, rot / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
      shift = velocity * dt;
    }
    const Eigen::Vector3d moved = R * Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) + shift;
    p.x[i] = static_cast<float>(moved.x());
    p.y[i] = static_cast<float>(moved.y());
    p.z[i] = static_cast<float>(moved.z());
  }
}

void crop_range(const BodyPoints& points, const CropConfig& c, size_t begin, size_t end, BodyPoints* out, PreprocessStats* s) {
  out->reserve(end - begin);
  const double r_min2 = c.min_range_m * c.min_range_m, r_max2 = c.max_range_m * c.max_range_m;
  for (size_t i = begin; i < end; ++i) {
    const float x = points.x[i], y = points.y[i], z = points.z[i], in = points.intensity[i];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(in)) {
      ++s->non_finite;
      continue;
    }
    const double r2 = static_cast<double>(x) * x + static_cast<double>(y) * y + static_cast<double>(z) * z;
    if (r2 < r_min2 || r2 > r_max2 || z < c.min_z_m || z > c.max_z_m) {
      ++s->cropped;
      continue;
    }
    if (x >= c.ego_rear_m && x <= c.ego_front_m && std::abs(y) <= c.ego_half_width_m && z <= c.ego_top_m) {
      ++s->ego;
      continue;
    }
    out->push_back(x, y, z, in);
  }
}

void check_time_offsets(const RawScan& scan) {
  if (!scan.deskewed && scan.time_offset.size() != scan.points.size()) {
    throw std::invalid_argument("deskew: time offsets and points differ in count");
  }
}

}  // namespace

uint64_t splitmix(uint64_t a, uint64_t b) {
  uint64_t z = a + 0x9E3779B97F4A7C15ull * (b + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

uint64_t sampler_rank(uint64_t seed, size_t index) { return splitmix(seed ^ 0xD1B54A32D192ED03ull, index); }

void deskew(const Eigen::Vector3d& velocity, const Eigen::Vector3d& angular_velocity, RawScan* scan) {
  if (scan->deskewed) return;
  check_time_offsets(*scan);
  deskew_range(velocity, angular_velocity, scan, 0, scan->points.size());
  scan->deskewed = true;
}

BodyPoints crop(const BodyPoints& points, const CropConfig& c, PreprocessStats* stats) {
  PreprocessStats s;
  s.input = static_cast<uint32_t>(points.size());
  BodyPoints out;
  crop_range(points, c, 0, points.size(), &out, &s);
  s.kept = static_cast<uint32_t>(out.size());
  if (stats) *stats = s;
  return out;
}

BodyPoints deskew_and_crop(RawScan* scan, const Eigen::Vector3d& velocity, const Eigen::Vector3d& angular_velocity,
                           const CropConfig& config, PreprocessStats* stats, int threads, WorkerPool* pool) {
  check_time_offsets(*scan);
  const size_t n = scan->points.size();
  if (threads < 2 || n < 4096) {
    deskew(velocity, angular_velocity, scan);
    return crop(scan->points, config, stats);
  }
  // Two halves; each point's result depends on nothing but itself, and the halves keep the order.
  const size_t half = n / 2;
  PreprocessStats first, second;
  BodyPoints tail;
  const bool moved = !scan->deskewed;
  BodyPoints out;
  std::optional<WorkerPool> own;
  if (!pool) pool = &own.emplace();
  pool->run(2, [&](int half_index) {
    if (half_index == 1) {
      if (moved) deskew_range(velocity, angular_velocity, scan, half, n);
      crop_range(scan->points, config, half, n, &tail, &second);
    } else {
      if (moved) deskew_range(velocity, angular_velocity, scan, 0, half);
      crop_range(scan->points, config, 0, half, &out, &first);
    }
  });
  scan->deskewed = true;
  out.x.insert(out.x.end(), tail.x.begin(), tail.x.end());
  out.y.insert(out.y.end(), tail.y.begin(), tail.y.end());
  out.z.insert(out.z.end(), tail.z.begin(), tail.z.end());
  out.intensity.insert(out.intensity.end(), tail.intensity.begin(), tail.intensity.end());
  if (stats) {
    stats->input = static_cast<uint32_t>(n);
    stats->non_finite = first.non_finite + second.non_finite;
    stats->cropped = first.cropped + second.cropped;
    stats->ego = first.ego + second.ego;
    stats->kept = static_cast<uint32_t>(out.size());
  }
  return out;
}

BodyPoints road_band(const BodyPoints& points, double max_range_m, double max_z_m) {
  BodyPoints out;
  // Room for every point: grown by doubling, the arrays took fresh pages on the first scan whose
  // band passed a power of two.
  out.reserve(points.size());
  const double r2 = max_range_m * max_range_m;
  for (size_t i = 0; i < points.size(); ++i) {
    const double x = points.x[i], y = points.y[i];
    if (x * x + y * y <= r2 && points.z[i] <= max_z_m) out.push_back(points.x[i], points.y[i], points.z[i], points.intensity[i]);
  }
  return out;
}

BodyPoints sample_voxel_grid(const BodyPoints& points, double voxel_m, uint32_t count, uint64_t seed, CellIndex index) {
  return sample_grid(points, voxel_m, true, count, seed, index);
}

BodyPoints sample_grid_2d(const BodyPoints& points, double cell_m, uint32_t count, uint64_t seed, CellIndex index) {
  return sample_grid(points, cell_m, false, count, seed, index);
}

}  // namespace milepost::lidar_localizer
