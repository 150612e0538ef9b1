#pragma once
// The two likelihoods of the pose-sampling MLE (DESIGN.md section 4, step 4), evaluated for every
// hypothesis of a PoseGrid: the NDT cost (bounded Mahalanobis distance of each point to the
// Gaussian of the voxel it falls in) and the intensity cost (bounded normalized squared difference
// of each point's intensity to the mean of its cell).
//
// The intensity likelihood evaluates each point at the node of the hypothesis lattice nearest to
// it (the lattice: the grid's translations, repeated over the window). Translating a hypothesis
// then moves every intensity lookup by whole lattice steps, which is what lets PoseScorer read the
// intensity layer contiguously instead of scattering 240 million lookups per scan; the snapping
// moves a point by at most half a step (5 cm along, 2.6 cm across at the paper's grid), below the
// 12.5 cm cell. The NDT likelihood uses the exact point positions.
//
// score_reference is the plain evaluation, hypothesis by hypothesis and point by point;
// PoseScorer is the fast one and must agree with it (tests/unit/lidar_localizer).
#include "milepost/lidar_localizer/local_map.hpp"
#include "milepost/lidar_localizer/pose_grid.hpp"
#include "milepost/lidar_localizer/worker_pool.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace milepost::lidar_localizer {

// Points in the body frame (base_link, deskewed), structure of arrays.
struct BodyPoints {
  std::vector<float> x, y, z, intensity;
  size_t size() const { return x.size(); }
  void clear() { x.clear(); y.clear(); z.clear(); intensity.clear(); }
  void reserve(size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
    intensity.reserve(n);
  }
  void push_back(float px, float py, float pz, float pi) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    intensity.push_back(pi);
  }
};

// The even stride of at most n of the points (all for n = 0): the samplers return points in
// spatial order, so the first n would all lie behind the vehicle.
BodyPoints even_stride(const BodyPoints& points, uint32_t n);

struct ScoringConfig {
  double ndt_bound = 16.0;        // the most one point costs
  // What an NDT point in an unseen voxel costs (LocalMap::kUnseenVoxel, defined there: a gap at the
  // ground's height, or nothing mapped near; 0: the bound, as a mismatch). A map from one drive
  // holds the far road and verges only along its scans' ring circles (every 3 m at highway speed):
  // were such a voxel a mismatch, the hypothesis whose rings fall on the mapping drive's (where it
  // took a scan, not where the vehicle is) would win, and the estimate would slide along the road
  // with the two drives' phase. 3 is what a point costs on average where the map is right (the mean
  // squared Mahalanobis distance in three dimensions). An empty voxel the map saw
  // (LocalMap::kSeenEmptyVoxel: the air over the road, beside a pole or a rail) is a mismatch: it
  // costs the bound.
  double ndt_empty_cost = 3.0;
  double intensity_bound = 9.0;   // likewise for a cell
  int threads = 2;                // PoseScorer's worker threads (the caller's thread is one of them)
  // Translate the hypotheses along the plane of the attitude (hypothesis_slopes) instead of
  // horizontally at the optimized height, as the paper's sampling does.
  bool follow_attitude_plane = true;
  // The cost kernels: "auto" (AVX-512 where the CPU has it), "portable" (the same results on
  // every x86-64 CPU, for runs compared byte for byte across machines) or "avx512".
  std::string kernel = "auto";

  template <typename S>
  static void describe(S& s) {
    using C = ScoringConfig;
    s.field("ndt_bound", &C::ndt_bound, "the most an NDT point costs").range(0.1, 1000.0);
    s.field("ndt_empty_cost", &C::ndt_empty_cost,
            "cost of an NDT point in an empty voxel the map did not see (a gap at the ground's height, or "
            "nothing mapped near; 0: ndt_bound)").range(0.0, 1000.0);
    s.field("intensity_bound", &C::intensity_bound, "likewise for an intensity point").range(0.1, 1000.0);
    s.field("threads", &C::threads, "threads of the pose sampling").range(1, 64);
    s.field("follow_attitude_plane", &C::follow_attitude_plane,
            "hypotheses move along the plane of the optimized roll and pitch, not horizontally");
    s.field("kernel", &C::kernel, "cost kernels: auto (AVX-512 where available), portable or avx512")
        .one_of({"auto", "portable", "avx512"});
  }
};

// What the sampling holds fixed: height, roll and pitch (from the initial optimization), in the
// local map frame.
struct Attitude {
  double z = 0.0;
  double roll = 0.0;
  double pitch = 0.0;
};

// Negative log-likelihoods per hypothesis, in PoseGrid index order.
struct CostVolume {
  std::vector<double> ndt;
  std::vector<double> intensity;
};

// The height change of a hypothesis per metre of horizontal offset (local x, y): zero, as in the
// paper (the hypotheses translate horizontally at the optimized height), or with
// follow_attitude_plane the slopes of the plane of the attitude at the grid's heading, so the
// hypotheses translate along the road the vehicle stands on. Horizontally, on a 2.5 % grade a 1 m
// step lifts the scan 2.5 cm off the road, which the road's flat voxels (a few cm thick) charge as
// a wrong pose: the NDT likelihood then favours the grid's centre (the prior) along the grade.
Eigen::Vector2d hypothesis_slopes(const PoseGrid& grid, const Attitude& att, const ScoringConfig& config);

// The rotation of yaw hypothesis k: Rz(heading + yaw_offset(k)) Ry(pitch) Rx(roll).
Eigen::Matrix3d hypothesis_rotation(const PoseGrid& grid, const Attitude& att, int k);

// One NDT point's cost at a local position (`bound` in a seen empty voxel, `empty` in an unseen one
// or outside the window), and one intensity point's cost in a cell.
float ndt_point_cost(const LocalMap& map, float x, float y, float z, float bound, float empty);
// The cost of an NDT point in an unseen voxel under `config` (ndt_empty_cost, or the bound for 0).
float ndt_empty_cost(const ScoringConfig& config);
// The cost of a point in the empty voxel `id` (< 0): the bound where the map saw it empty, `empty`
// where it did not (LocalMap::kSeenEmptyVoxel, kUnseenVoxel). The reference and the kernels use it.
inline float empty_voxel_cost(int32_t id, float bound, float empty) {
  return id == LocalMap::kSeenEmptyVoxel ? bound : empty;
}
inline float intensity_point_cost(const IntensityStat& cell, float intensity, float bound) {
  const float d = intensity - cell.mean;
  const float c = d * d * cell.weight;
  return c < bound ? c : bound;
}

// The intensity lattice: node (m, n) sits at center + (m - A) * step_lon * forward +
// (n - B) * step_lat * left, A and B the grid's centre indices (lon_origin, lat_origin);
// hypothesis (a, b) of a point whose nearest node at zero offset is (m, n) evaluates node
// (m + a, n + b).
struct IntensityLattice {
  double step_lon, step_lat;  // the grid's steps, or half a cell along an axis with one step
  explicit IntensityLattice(const PoseGrid& grid, double cell_size);
  Eigen::Vector2d node(const PoseGrid& grid, int m, int n) const;

  // A body point p placed by a yaw's rotation R lies R p from the grid's centre (the centre
  // hypothesis adds the centre's x, y and the attitude's height). Its nearest node at zero offset
  // is that offset along the grid's axes in steps, rounded: the rows of Projection are those axes
  // turned back by R and divided by the steps.
  struct Projection {
    double lon[3], lat[3];
  };
  Projection projection(const PoseGrid& grid, const Eigen::Matrix3d& R) const;
  static void nearest(const Projection& P, double x, double y, double z, int* m, int* n) {
    *m = round_half_away(P.lon[0] * x + P.lon[1] * y + P.lon[2] * z);
    *n = round_half_away(P.lat[0] * x + P.lat[1] * y + P.lat[2] * z);
  }
  // std::lround for |v| < 2^31, inline: the truncation and v - t are exact, so the result is
  // lround's, without a library call per point and axis.
  static int round_half_away(double v) {
    const int t = static_cast<int>(v);
    const double f = v - static_cast<double>(t);
    return t + (f >= 0.5 ? 1 : 0) - (f <= -0.5 ? 1 : 0);
  }
};

void score_reference(const LocalMap& map, const PoseGrid& grid, const Attitude& att, const BodyPoints& ndt_points,
                     const BodyPoints& intensity_points, const ScoringConfig& config, CostVolume* out);

// A grid grown beyond one end of an axis by `extra` hypotheses at the same step
// (PoseGrid::span): `combined` holds the old hypotheses and the new ones, `added` the new ones
// alone, so the old costs are kept and only the added hypotheses are scored. Both keep the old
// centre, so every point is placed as before and the merged costs equal the combined grid's.
// Throws std::invalid_argument on an axis with one hypothesis, a side other than -1 / +1 or extra < 1.
struct GridExtension {
  PoseGrid combined;
  PoseGrid added;
  int axis;   // 0 longitudinal, 1 lateral, 2 yaw
  int side;   // -1: before the first hypothesis, +1: after the last
  int extra;
};
GridExtension extend_grid(const PoseGrid& grid, int axis, int side, int extra);
// The combined grid's costs from the old grid's and the added hypotheses'.
CostVolume merge_extension(const PoseGrid& grid, const CostVolume& costs, const GridExtension& extension,
                           const CostVolume& added);

// Points of one hypothesis that fell in an empty voxel / cell.
struct UnmatchedCounts {
  uint32_t ndt = 0;
  uint32_t intensity = 0;
};
UnmatchedCounts count_unmatched(const LocalMap& map, const PoseGrid& grid, const Attitude& att, const ScoringConfig& config,
                                int k, int a, int b,
                                const BodyPoints& ndt_points, const BodyPoints& intensity_points);

struct HypothesisOffsets;  // pose_scoring.cpp

class PoseScorer {
 public:
  enum class Kernel { Auto, Portable, Avx512 };
  explicit PoseScorer(Kernel kernel = Kernel::Auto);
  // "auto", "portable" or "avx512" (ScoringConfig::kernel); throws std::invalid_argument otherwise.
  static Kernel kernel_named(const std::string& name);
  // Which kernel runs (Auto resolves to Avx512 where the CPU has it).
  Kernel kernel() const { return kernel_; }
  static bool avx512_available();

  // The placement of the points (one rotation per yaw) is kept: a call with the same points,
  // attitude, centre, heading, yaws and steps as the last (a grid grown along longitudinal or
  // lateral, extend_grid) reuses it.
  void score(const LocalMap& map, const PoseGrid& grid, const Attitude& att, const BodyPoints& ndt_points,
             const BodyPoints& intensity_points, const ScoringConfig& config, CostVolume* out);

  // Wall time of the phases of the last score() call, ms.
  struct PhaseTimes {
    double placement_ms = 0.0, lattice_ms = 0.0, kernels_ms = 0.0;
    size_t lattice_nodes = 0;
    bool placement_reused = false;
  };
  const PhaseTimes& last_times() const { return times_; }

  // The threads of score() (ScoringConfig::threads), also lent to the localizer's other steps.
  WorkerPool& pool() { return *pool_; }

 private:
  Kernel kernel_;
  PhaseTimes times_;
  std::unique_ptr<WorkerPool> pool_ = std::make_unique<WorkerPool>();
  // The steps of score(): the points placed for every yaw, the intensity lattice resampled, the
  // kernels over every hypothesis.
  void place_points(const PoseGrid& grid, const Attitude& att, const IntensityLattice& lattice, const BodyPoints& ndt_points,
                    const BodyPoints& intensity_points, int m_base, int n_base, int threads);
  void resample_lattice(const LocalMap& map, const PoseGrid& grid, const IntensityLattice& lattice, int m_base, int n_base,
                        size_t rows, size_t cols, int threads);
  void run_kernels(const LocalMap& map, const PoseGrid& grid, const HypothesisOffsets& off, size_t n_ndt,
                   const BodyPoints& intensity_points, size_t cols, const ScoringConfig& config, int threads,
                   CostVolume* out);
  // The intensity layer resampled at the lattice nodes the points can reach, row by row.
  std::vector<float> lattice_mean_, lattice_weight_;
  std::vector<float> place_x_, place_y_, place_z_;   // NDT points placed, per yaw
  std::vector<int32_t> place_row_, place_col_;       // intensity points' lattice nodes, per yaw
  // What the placement above was made for (rows and columns count from the lattice's first node).
  struct PlacementKey {
    double cx = 0.0, cy = 0.0, heading = 0.0, yaw_first = 0.0, yaw_step = 0.0, lon_step = 0.0, lat_step = 0.0;
    double z = 0.0, roll = 0.0, pitch = 0.0;
    int n_yaw = 0;
    size_t n_ndt = 0, n_int = 0;
    uint64_t fingerprint = 0;
    bool operator==(const PlacementKey& o) const;
  };
  std::optional<PlacementKey> placed_;
};

}  // namespace milepost::lidar_localizer
