#include "milepost/lidar_localizer/pose_scoring.hpp"

#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace milepost::lidar_localizer {
namespace {

using testing::build_tiles;
using testing::local_map_at;
using testing::scan_at;
using testing::scene_points;

const Eigen::Vector3d kUtm(512345.0, 3460123.0, 150.0);

struct Fixture {
  std::vector<testing::ScenePoint> scene = scene_points(kUtm, -80.0, 80.0, 0.1, 7);
  std::vector<mapping::Tile> tiles = build_tiles(scene);
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// A scan of the scene from `truth`, the window around it and the truth in the window's frame.
struct ScanAt {
  LocalMap map;
  BodyPoints ndt, inten;
  Eigen::Vector3d local;
};
ScanAt scan_from(const Eigen::Vector3d& truth, double yaw, double range, size_t ndt_points, size_t intensity_points,
                 uint64_t seed) {
  const auto& f = fixture();
  LocalMap map = local_map_at(f.tiles, truth.x(), truth.y(), truth.z());
  const Eigen::Vector3d local = truth - map.origin();
  return {std::move(map), scan_at(f.scene, truth, yaw, range, ndt_points, seed),
          scan_at(f.scene, truth, yaw, range, intensity_points, seed + 1), local};
}

size_t argmin(const std::vector<double>& v) { return static_cast<size_t>(std::min_element(v.begin(), v.end()) - v.begin()); }

void expect_same_costs(const CostVolume& ref, const CostVolume& fast) {
  ASSERT_EQ(ref.ndt.size(), fast.ndt.size());
  for (size_t h = 0; h < ref.ndt.size(); ++h) {
    ASSERT_NEAR(fast.ndt[h], ref.ndt[h], 1e-6 * std::abs(ref.ndt[h]) + 1e-9) << "ndt hypothesis " << h;
    ASSERT_NEAR(fast.intensity[h], ref.intensity[h], 1e-6 * std::abs(ref.intensity[h]) + 1e-9) << "intensity hypothesis " << h;
  }
  EXPECT_EQ(argmin(fast.ndt), argmin(ref.ndt));
  EXPECT_EQ(argmin(fast.intensity), argmin(ref.intensity));
}

// Both kernels (AVX-512 where the CPU has it) against the brute-force reference; returns the reference.
CostVolume expect_kernels_agree_with_reference(const LocalMap& map, const PoseGrid& grid, const Attitude& att,
                                               const BodyPoints& ndt, const BodyPoints& inten, const ScoringConfig& config) {
  CostVolume ref, portable, avx;
  score_reference(map, grid, att, ndt, inten, config, &ref);
  PoseScorer(PoseScorer::Kernel::Portable).score(map, grid, att, ndt, inten, config, &portable);
  expect_same_costs(ref, portable);
  if (PoseScorer::avx512_available()) {
    PoseScorer(PoseScorer::Kernel::Avx512).score(map, grid, att, ndt, inten, config, &avx);
    expect_same_costs(ref, avx);
  }
  return ref;
}

TEST(PoseScoring, FastKernelsAgreeWithTheBruteForceReference) {
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(3.0, 0.4, 0.0);
  const double yaw = 0.3;
  const auto [map, ndt, inten, local] = scan_from(truth, yaw, 50.0, 400, 1500, 1);
  PoseGrid grid(PoseGridConfig{}, local.head<2>() + Eigen::Vector2d(0.2, -0.1), yaw + 0.002);
  Attitude att{local.z(), 0.0, 0.0};
  ScoringConfig config;
  expect_kernels_agree_with_reference(map, grid, att, ndt, inten, config);
}

// Hypotheses that follow the attitude's plane: each point's height changes with the translation,
// so the fast kernels evaluate the height difference per hypothesis and, where the heights reach
// into the next layer, pick voxels from a two-layer block. A steep attitude makes many such points.
TEST(PoseScoring, FastKernelsAgreeWhenTheHypothesesFollowTheAttitudePlane) {
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(-6.0, 0.8, 0.0);
  const double yaw = 0.6;
  const auto [map, ndt, inten, local] = scan_from(truth, yaw, 50.0, 600, 1000, 8);
  PoseGrid grid(PoseGridConfig{}, local.head<2>() + Eigen::Vector2d(-0.1, 0.15), yaw - 0.003);
  const Attitude att{local.z() + 0.02, 0.04, -0.08};
  const ScoringConfig config;
  ASSERT_TRUE(config.follow_attitude_plane) << "the default";
  const Eigen::Vector2d slope = hypothesis_slopes(grid, att, config);
  ASSERT_GT(slope.norm(), 0.05) << "the attitude's plane is steep";
  ScoringConfig horizontal;
  horizontal.follow_attitude_plane = false;
  EXPECT_EQ(hypothesis_slopes(grid, att, horizontal), Eigen::Vector2d::Zero()) << "horizontal without the option";
  const CostVolume ref = expect_kernels_agree_with_reference(map, grid, att, ndt, inten, config);
  // The plane changes the NDT costs (and only those).
  CostVolume plane, flat;
  PoseScorer().score(map, grid, att, ndt, inten, config, &plane);
  PoseScorer().score(map, grid, att, ndt, inten, horizontal, &flat);
  EXPECT_EQ(flat.intensity, plane.intensity);
  double largest = 0.0;
  for (size_t h = 0; h < flat.ndt.size(); ++h) largest = std::max(largest, std::abs(flat.ndt[h] - ref.ndt[h]));
  EXPECT_GT(largest, 1.0);
}

// Growing a grid beyond an edge keeps the old hypotheses: the merged costs of the old grid and the
// added hypotheses are those of the combined grid scored whole, on either axis and side.
TEST(PoseScoring, AnExtendedGridKeepsItsCostsAndScoresOnlyTheAddedHypotheses) {
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(8.0, -0.6, 0.0);
  const double yaw = -0.4;
  const auto [map, ndt, inten, local] = scan_from(truth, yaw, 50.0, 300, 800, 11);
  PoseGridConfig gc;
  gc.longitudinal_steps = 8;
  gc.lateral_steps = 6;
  gc.yaw_steps = 3;
  const PoseGrid grid(gc, local.head<2>(), yaw);
  const Attitude att{local.z(), 0.01, 0.0};
  CostVolume costs;
  PoseScorer scorer;
  scorer.score(map, grid, att, ndt, inten, ScoringConfig{}, &costs);
  const int steps[3] = {8, 6, 3};
  for (int axis : {0, 1, 2}) {
    for (int side : {-1, 1}) {
      const GridExtension e = extend_grid(grid, axis, side, 3);
      ASSERT_EQ(e.combined.size(), grid.size() / steps[axis] * (steps[axis] + 3));
      ASSERT_EQ(e.added.size(), grid.size() / steps[axis] * 3);
      // The old hypotheses are the same poses in the combined grid.
      const int shift = side > 0 ? 0 : 3;
      const int a0 = axis == 0 ? shift : 0, b0 = axis == 1 ? shift : 0, k0 = axis == 2 ? shift : 0;
      EXPECT_LT((grid.center() + grid.offset(0, 0) - e.combined.center() - e.combined.offset(a0, b0)).norm(), 1e-12);
      EXPECT_NEAR(grid.yaw_offset(0), e.combined.yaw_offset(k0), 1e-15);
      EXPECT_EQ(grid.heading(), e.combined.heading());
      CostVolume added, whole, fresh;
      scorer.score(map, e.added, att, ndt, inten, ScoringConfig{}, &added);
      // Grown along longitudinal or lateral, the grid keeps its yaws: the placement is reused, and
      // gives what a placement of its own does.
      EXPECT_EQ(scorer.last_times().placement_reused, axis != 2);
      PoseScorer().score(map, e.added, att, ndt, inten, ScoringConfig{}, &fresh);
      EXPECT_EQ(added.ndt, fresh.ndt);
      EXPECT_EQ(added.intensity, fresh.intensity);
      scorer.score(map, e.combined, att, ndt, inten, ScoringConfig{}, &whole);
      const CostVolume merged = merge_extension(grid, costs, e, added);
      // Both grids place every point from the same centre with the same offsets; a point whose
      // reach fits one 4 x 4 voxel block over the smaller grid but not over the combined one is
      // evaluated by the kernels' other path, whose float arithmetic is ordered differently.
      SCOPED_TRACE("axis " + std::to_string(axis) + " side " + std::to_string(side));
      expect_same_costs(whole, merged);
    }
  }
  EXPECT_THROW(extend_grid(grid, 3, 1, 3), std::invalid_argument);
  EXPECT_THROW(extend_grid(grid, 0, 0, 3), std::invalid_argument);
}

// The placement is kept only for the same points: a scan whose points differ by one coordinate
// is placed anew.
TEST(PoseScoring, APlacementIsReusedOnlyForTheSamePoints) {
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(8.0, -0.6, 0.0);
  const auto [map, ndt, inten, local] = scan_from(truth, 0.2, 50.0, 300, 800, 11);
  PoseGridConfig gc;
  gc.longitudinal_steps = gc.lateral_steps = 6;
  gc.yaw_steps = 3;
  const PoseGrid grid(gc, local.head<2>(), 0.2);
  const Attitude att{local.z(), 0.0, 0.0};
  PoseScorer scorer;
  CostVolume first, again, other, fresh;
  scorer.score(map, grid, att, ndt, inten, ScoringConfig{}, &first);
  EXPECT_FALSE(scorer.last_times().placement_reused);
  scorer.score(map, grid, att, ndt, inten, ScoringConfig{}, &again);
  EXPECT_TRUE(scorer.last_times().placement_reused);
  EXPECT_EQ(first.ndt, again.ndt);
  EXPECT_EQ(first.intensity, again.intensity);
  BodyPoints moved = inten;
  moved.x[moved.size() / 2] += 0.3f;
  scorer.score(map, grid, att, ndt, moved, ScoringConfig{}, &other);
  EXPECT_FALSE(scorer.last_times().placement_reused);
  PoseScorer().score(map, grid, att, ndt, moved, ScoringConfig{}, &fresh);
  EXPECT_EQ(other.ndt, fresh.ndt);
  EXPECT_EQ(other.intensity, fresh.intensity);
  scorer.score(map, grid, Attitude{local.z(), 0.001, 0.0}, ndt, moved, ScoringConfig{}, &fresh);
  EXPECT_FALSE(scorer.last_times().placement_reused) << "another attitude";
}

// A window built in slices, with a pause between them (the prefetcher waits there while a scan
// is localized), is the window built at once.
TEST(PoseScoring, AWindowBuiltWithPausesIsTheSameWindow) {
  const auto& f = fixture();
  const mapping::TileGrid grid(64.0);
  std::vector<std::shared_ptr<const mapping::Tile>> ptrs;
  for (const auto& t : f.tiles) ptrs.push_back(std::make_shared<mapping::Tile>(t));
  const mapping::TileIndex center = grid.index_of(kUtm.x(), kUtm.y());
  const LocalMap whole(ptrs, grid, center, kUtm.z());
  size_t pauses = 0;
  const LocalMap sliced(ptrs, grid, center, kUtm.z(), LocalMapConfig{}, nullptr, [&] { ++pauses; });
  EXPECT_GT(pauses, 10u);
  EXPECT_EQ(sliced.voxel_count(), whole.voxel_count());
  EXPECT_EQ(sliced.cell_count(), whole.cell_count());
  const Eigen::Vector3d local = kUtm - whole.origin();
  PoseGridConfig gc;
  gc.longitudinal_steps = gc.lateral_steps = 4;
  gc.yaw_steps = 2;
  const PoseGrid g(gc, local.head<2>(), 0.1);
  const BodyPoints ndt = scan_at(f.scene, kUtm, 0.1, 50.0, 500, 3), inten = scan_at(f.scene, kUtm, 0.1, 50.0, 2000, 4);
  CostVolume a, b;
  score_reference(whole, g, Attitude{local.z(), 0.0, 0.0}, ndt, inten, ScoringConfig{}, &a);
  score_reference(sliced, g, Attitude{local.z(), 0.0, 0.0}, ndt, inten, ScoringConfig{}, &b);
  EXPECT_EQ(a.ndt, b.ndt);
  EXPECT_EQ(a.intensity, b.intensity);
}

TEST(PoseScoring, AgreementHoldsForOddGridsAndOneThread) {
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(-20.0, -1.0, 0.0);
  const double yaw = -2.5;
  const auto [map, ndt, inten, local] = scan_from(truth, yaw, 40.0, 300, 700, 3);
  PoseGridConfig gc;
  gc.longitudinal_steps = 7;
  gc.lateral_steps = 21;
  gc.yaw_steps = 3;
  gc.lateral_range_m = 0.7;
  PoseGrid grid(gc, local.head<2>(), yaw);
  Attitude att{local.z() + 0.05, 0.01, -0.02};
  ScoringConfig config;
  config.threads = 1;
  CostVolume ref, fast;
  score_reference(map, grid, att, ndt, inten, config, &ref);
  PoseScorer().score(map, grid, att, ndt, inten, config, &fast);
  expect_same_costs(ref, fast);
}

TEST(PoseScoring, TheTrueHypothesisScoresBestOnBothLikelihoods) {
  const Eigen::Vector3d truth = kUtm + Eigen::Vector3d(10.0, 1.7, 0.0);
  const auto [map, ndt, inten, local] = scan_from(truth, 0.0, 50.0, 3000, 8000, 5);
  PoseGridConfig gc;  // odd counts put a hypothesis exactly on the truth
  gc.longitudinal_steps = gc.lateral_steps = gc.yaw_steps = 21;
  PoseGrid grid(gc, local.head<2>(), 0.0);
  Attitude att{local.z(), 0.0, 0.0};
  CostVolume costs;
  PoseScorer().score(map, grid, att, ndt, inten, ScoringConfig{}, &costs);
  std::vector<double> sum(costs.ndt.size());
  for (size_t h = 0; h < sum.size(); ++h) sum[h] = costs.ndt[h] + costs.intensity[h];
  EXPECT_EQ(argmin(sum), grid.index(10, 10, 10));
  // Lateral structure: the NDT cost (rails, crossfall) must single out the lateral offset.
  const size_t best_ndt = argmin(costs.ndt);
  EXPECT_EQ(best_ndt % 21, 10u);
}

// An NDT point outside the map is in an empty voxel, at scoring.ndt_empty_cost (0: the bound); an
// intensity point there is in a cell the map never saw, at local_map.intensity_empty_cost.
TEST(PoseScoring, PointsOutsideTheMapCostTheEmptyVoxelsOrUnseenCellsCost) {
  const auto& f = fixture();
  LocalMap map = local_map_at(f.tiles, kUtm.x(), kUtm.y(), kUtm.z());
  BodyPoints far;
  far.push_back(0.0f, 0.0f, 500.0f, 10.0f);  // far above every layer
  PoseGridConfig gc;
  gc.longitudinal_steps = gc.lateral_steps = gc.yaw_steps = 2;
  const Eigen::Vector3d local = kUtm - map.origin();
  PoseGrid grid(gc, local.head<2>(), 0.0);
  ScoringConfig config;
  CostVolume costs;
  BodyPoints far_intensity;
  far_intensity.push_back(5000.0f, 0.0f, 0.0f, 10.0f);  // beyond the window
  PoseScorer().score(map, grid, Attitude{local.z(), 0, 0}, far, far_intensity, config, &costs);
  ASSERT_LT(config.ndt_empty_cost, config.ndt_bound);
  for (double c : costs.ndt) EXPECT_DOUBLE_EQ(c, config.ndt_empty_cost);
  for (double c : costs.intensity) EXPECT_NEAR(c, LocalMapConfig{}.intensity_empty_cost, 1e-3);
  config.ndt_empty_cost = 0.0;
  PoseScorer().score(map, grid, Attitude{local.z(), 0, 0}, far, far_intensity, config, &costs);
  for (double c : costs.ndt) EXPECT_DOUBLE_EQ(c, config.ndt_bound);
  CostVolume reference;
  score_reference(map, grid, Attitude{local.z(), 0, 0}, far, far_intensity, config, &reference);
  EXPECT_EQ(reference.ndt, costs.ndt);
}

// An empty voxel above a mapped one (the air over the road) is a place the mapping drive saw empty:
// a point there costs the bound. A column with nothing mapped in it (beyond the scene's end, or
// between the far rings of a one-drive map) is unseen: a point there costs scoring.ndt_empty_cost.
// The fast kernels tell the two apart as the reference does.
TEST(PoseScoring, AnEmptyVoxelAboveTheRoadIsAMismatchAndAnUnseenColumnCostsTheEmptyCost) {
  const auto& f = fixture();
  LocalMap map = local_map_at(f.tiles, kUtm.x(), kUtm.y(), kUtm.z());
  const Eigen::Vector3d local = kUtm - map.origin();
  const float x = static_cast<float>(local.x()), y = static_cast<float>(local.y()), z = static_cast<float>(local.z());
  ASSERT_GE(map.voxel_at(x, y, z + 0.05f), 0) << "the road under the vehicle";
  EXPECT_EQ(map.voxel_at(x, y, z + 3.0f), LocalMap::kSeenEmptyVoxel);
  EXPECT_EQ(map.voxel_at(x + 90.0f, y, z), LocalMap::kUnseenVoxel) << "the scene ends 80 m ahead";
  EXPECT_EQ(map.voxel_at(x + 90.0f, y, z + 3.0f), LocalMap::kUnseenVoxel);
  EXPECT_EQ(map.voxel_at(x, y, z - 3.0f), LocalMap::kUnseenVoxel) << "under the road";
  ScoringConfig config;
  EXPECT_FLOAT_EQ(ndt_point_cost(map, x, y, z + 3.0f, 16.0f, 3.0f), 16.0f);
  EXPECT_FLOAT_EQ(ndt_point_cost(map, x + 90.0f, y, z, 16.0f, 3.0f), 3.0f);

  // Points in the body frame at zero attitude: one in the air over the road, one past the scene.
  BodyPoints points;
  points.push_back(0.0f, 0.0f, 3.0f, 10.0f);
  points.push_back(90.0f, 0.0f, 0.0f, 10.0f);
  PoseGridConfig gc;
  gc.longitudinal_steps = gc.lateral_steps = gc.yaw_steps = 2;
  PoseGrid grid(gc, local.head<2>(), 0.0);
  CostVolume fast, reference;
  PoseScorer().score(map, grid, Attitude{local.z(), 0, 0}, points, points, config, &fast);
  score_reference(map, grid, Attitude{local.z(), 0, 0}, points, points, config, &reference);
  EXPECT_EQ(fast.ndt, reference.ndt);
  for (double c : fast.ndt) EXPECT_DOUBLE_EQ(c, config.ndt_bound + config.ndt_empty_cost);
}

// An intensity point in a cell the map never saw costs local_map.intensity_empty_cost whatever
// its intensity (without a branch in the kernels); 0 keeps it a mismatch at the bound.
TEST(PoseScoring, AnUnseenCellCostsTheConfiguredCostWhateverTheIntensity) {
  const auto& f = fixture();
  const mapping::TileGrid grid(64.0);
  std::vector<std::shared_ptr<const mapping::Tile>> ptrs;
  for (const auto& t : f.tiles) ptrs.push_back(std::make_shared<mapping::Tile>(t));
  LocalMapConfig config;
  config.intensity_empty_cost = 0.0;
  const LocalMap mismatch(ptrs, grid, grid.index_of(kUtm.x(), kUtm.y()), kUtm.z(), config);
  config.intensity_empty_cost = 1.0;
  const LocalMap unseen(ptrs, grid, grid.index_of(kUtm.x(), kUtm.y()), kUtm.z(), config);
  const double far = 1.0e4;  // outside the window: an empty cell
  for (float intensity : {0.0f, 37.0f, 255.0f}) {
    EXPECT_FLOAT_EQ(intensity_point_cost(mismatch.cell_at(far, far), intensity, 9.0f), 9.0f);
    EXPECT_NEAR(intensity_point_cost(unseen.cell_at(far, far), intensity, 9.0f), 1.0f, 1e-3);
  }
  // A cell the map saw keeps its cost.
  const Eigen::Vector3d local = kUtm - unseen.origin();
  const IntensityStat& seen = unseen.cell_at(local.x(), local.y());
  ASSERT_NE(seen.mean, kEmptyIntensityMean);
  EXPECT_FLOAT_EQ(intensity_point_cost(seen, seen.mean + 3.0f, 9.0f),
                  intensity_point_cost(mismatch.cell_at(local.x(), local.y()), seen.mean + 3.0f, 9.0f));
}
}  // namespace
}  // namespace milepost::lidar_localizer
