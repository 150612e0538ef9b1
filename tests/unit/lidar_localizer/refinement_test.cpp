#include "milepost/lidar_localizer/refinement.hpp"

#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace milepost::lidar_localizer {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Eigen::Vector3d kUtm(512345.0, 3460123.0, 150.0);

// A stretch of the synthetic highway (points off its sampling lattice), its map window and a scan
// at a known body pose.
struct Fixture {
  std::vector<testing::ScenePoint> points = testing::scene_points(kUtm, -60.0, 60.0, 0.1, 5, 0.05);
  std::vector<mapping::Tile> tiles = testing::build_tiles(points);
  LocalMap map = testing::local_map_at(tiles, kUtm.x(), kUtm.y(), kUtm.z());
  // The body pose in the map window's frame: on the road, with its crossfall and grade.
  LocalPose truth;
  BodyPoints scan;
  Fixture() {
    const Eigen::Vector3d world = kUtm + Eigen::Vector3d(4.0, 1.8, 0.02 * 1.8 + 0.001 * 4.0);
    const Eigen::Vector3d local = world - map.origin();
    truth = {local.x(), local.y(), local.z(), 0.0, 0.0, 0.02};
    scan = testing::scan_at(points, world, truth.yaw, 40.0, 1000000, 7);
  }
  RefinementProblem problem_from(double lon, double lat, double yaw_deg) const {
    RefinementProblem p;
    p.heading = truth.yaw;
    p.start = truth;
    p.start.x += lon * std::cos(p.heading) - lat * std::sin(p.heading);
    p.start.y += lon * std::sin(p.heading) + lat * std::cos(p.heading);
    p.start.yaw += yaw_deg * kDeg;
    p.ndt_temperature = 1.0;
    return p;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// From a start a fraction of a grid step off on every axis (the paper's grid: 10.5 cm, 5.3 cm,
// 0.05 deg), the refinement lands on the scan's pose within a few millimetres and 0.01 deg.
TEST(Refinement, FindsThePoseBetweenTheGridsHypotheses) {
  const Fixture& f = fixture();
  const ScoringConfig scoring;
  for (const auto& [lon, lat, yaw_deg] : {std::tuple{0.05, -0.025, 0.025}, std::tuple{-0.04, 0.02, -0.03}}) {
    const RefinementProblem p = f.problem_from(lon, lat, yaw_deg);
    RefinementConfig config;
    config.points = 0;
    const RefinementResult r = refine_pose(f.map, p, f.scan, scoring, config);
    const double c = std::cos(f.truth.yaw), s = std::sin(f.truth.yaw);
    const double dx = r.pose.x - f.truth.x, dy = r.pose.y - f.truth.y;
    const double e_lon = c * dx + s * dy, e_lat = -s * dx + c * dy, e_yaw = (r.pose.yaw - f.truth.yaw) / kDeg;
    std::printf("start %+.3f %+.3f m %+.3f deg: error %+.4f %+.4f m %+.4f deg after %d iterations (%.1f -> %.1f)\n", lon,
                lat, yaw_deg, e_lon, e_lat, e_yaw, r.iterations, r.initial_objective, r.final_objective);
    EXPECT_LT(r.final_objective, r.initial_objective);
    EXPECT_LT(std::abs(e_lon), 0.005);
    EXPECT_LT(std::abs(e_lat), 0.005);
    EXPECT_LT(std::abs(e_yaw), 0.01);
    // The offset is the move from the start, along the start's axes.
    EXPECT_NEAR(r.offset.x(), -lon + e_lon, 1e-9);
    EXPECT_NEAR(r.offset.z(), (-yaw_deg + e_yaw) * kDeg, 1e-12);
  }
}

// The objective is the bounded NDT cost the pose sampling scores, over the temperature, plus the
// intensity Gaussian's exponent: at a hypothesis of a grid it equals score_reference's NDT cost.
TEST(Refinement, TheObjectiveIsThePoseSamplingsNdtCost) {
  const Fixture& f = fixture();
  ScoringConfig scoring;
  scoring.follow_attitude_plane = false;  // the hypotheses at the attitude's height
  PoseGridConfig gc{5, 5, 5, 0.2, 0.1, 0.2};
  const PoseGrid grid(gc, Eigen::Vector2d(f.truth.x, f.truth.y), f.truth.yaw);
  const Attitude att{f.truth.z, 0.01, -0.005};
  CostVolume costs;
  score_reference(f.map, grid, att, f.scan, BodyPoints{}, scoring, &costs);
  RefinementProblem p;
  p.start = {f.truth.x, f.truth.y, att.z, att.roll, att.pitch, f.truth.yaw};
  p.heading = f.truth.yaw;
  p.ndt_temperature = 4.0;
  p.intensity_mean = Eigen::Vector3d(0.05, 0.0, 0.0);
  p.intensity_information = Eigen::Vector3d(100.0, 0.0, 0.0).asDiagonal();
  for (size_t h = 0; h < grid.size(); h += 7) {
    const auto [k, a, b] = grid.indices(h);
    LocalPose at = p.start;
    at.x += grid.lon_offset(a) * grid.forward().x() + grid.lat_offset(b) * grid.left().x();
    at.y += grid.lon_offset(a) * grid.forward().y() + grid.lat_offset(b) * grid.left().y();
    at.yaw += grid.yaw_offset(k);
    const double gauss = 0.5 * 100.0 * std::pow(grid.lon_offset(a) - 0.05, 2);
    EXPECT_NEAR(refinement_objective(f.map, p, f.scan, scoring, at), costs.ndt[h] / 4.0 + gauss,
                1e-4 * costs.ndt[h]) << "hypothesis " << h;
  }
}

// A held axis stays at the start; the intensity Gaussian decides an axis the NDT cost barely
// sees (here made negligible by its temperature).
TEST(Refinement, HeldAxesStayAndTheIntensityGaussianPulls) {
  const Fixture& f = fixture();
  const ScoringConfig scoring;
  RefinementProblem p = f.problem_from(0.05, -0.02, 0.02);
  p.free = {false, true, true};
  const RefinementResult held = refine_pose(f.map, p, f.scan, scoring, RefinementConfig{});
  EXPECT_EQ(held.offset.x(), 0.0);
  EXPECT_NE(held.offset.y(), 0.0);

  p.free = {true, true, true};
  p.ndt_temperature = 1e9;
  p.intensity_mean = Eigen::Vector3d(0.03, -0.01, 0.0);
  p.intensity_information = Eigen::Vector3d(1e4, 1e4, 1e6).asDiagonal();
  const RefinementResult pulled = refine_pose(f.map, p, f.scan, scoring, RefinementConfig{});
  EXPECT_NEAR(pulled.offset.x(), 0.03, 1e-4);
  EXPECT_NEAR(pulled.offset.y(), -0.01, 1e-4);
  EXPECT_NEAR(pulled.offset.z(), 0.0, 1e-5);
}

TEST(Refinement, AnEvenStrideKeepsTheSpreadOfTheSample) {
  BodyPoints pts;
  for (int i = 0; i < 10; ++i) pts.push_back(static_cast<float>(i), 0.0f, 0.0f, 0.0f);
  const BodyPoints three = even_stride(pts, 3);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_EQ(three.x[0], 0.0f);
  EXPECT_EQ(three.x[1], 3.0f);
  EXPECT_EQ(three.x[2], 6.0f);
  EXPECT_EQ(even_stride(pts, 0).size(), 10u);
  EXPECT_EQ(even_stride(pts, 20).size(), 10u);
}

}  // namespace
}  // namespace milepost::lidar_localizer
