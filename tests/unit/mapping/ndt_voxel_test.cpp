#include "milepost/mapping/ndt_voxel.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

namespace milepost::mapping {
namespace {

std::vector<Eigen::Vector3d> random_cloud(size_t n, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                          uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> out(n);
  for (auto& p : out) {
    for (int i = 0; i < 3; ++i) p(i) = std::uniform_real_distribution<double>(lo(i), hi(i))(rng);
  }
  return out;
}

// Two-pass reference: mean first, then the mean-centred outer products.
void brute_force(const std::vector<Eigen::Vector3d>& pts, Eigen::Vector3d* mean, Eigen::Matrix3d* cov) {
  *mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) *mean += p;
  *mean /= static_cast<double>(pts.size());
  *cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) *cov += (p - *mean) * (p - *mean).transpose();
  *cov /= static_cast<double>(pts.size() - 1);
}

TEST(NdtVoxelAccumulator, MatchesBruteForceMeanAndCovariance) {
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    const auto pts = random_cloud(1000 * seed, {40.0, 12.8, 1.6}, {40.8, 13.6, 2.4}, seed);
    NdtVoxelAccumulator acc;
    for (const auto& p : pts) acc.add(p);
    Eigen::Vector3d mean;
    Eigen::Matrix3d cov;
    brute_force(pts, &mean, &cov);
    EXPECT_EQ(acc.count(), pts.size());
    EXPECT_LE((acc.mean() - mean).norm(), 1e-9 * mean.norm());
    EXPECT_LE((acc.covariance() - cov).norm(), 1e-9 * cov.norm());
  }
}

TEST(NdtVoxelAccumulator, FewerThanTwoPointsHaveZeroCovariance) {
  NdtVoxelAccumulator acc;
  EXPECT_EQ(acc.covariance(), Eigen::Matrix3d::Zero());
  acc.add({1.0, 2.0, 3.0});
  EXPECT_EQ(acc.count(), 1u);
  EXPECT_EQ(acc.mean(), Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(acc.covariance(), Eigen::Matrix3d::Zero());
}

TEST(ClampCovariance, PlanarVoxelBecomesInvertibleWithDocumentedMinimumEigenvalue) {
  NdtVoxelConfig config;
  config.horizontal_surfaces = false;  // the clamped statistics of the points
  // A road patch: points on the plane z = 0.3 x + 0.1 (exactly planar, rank 2).
  NdtVoxelAccumulator acc;
  for (const auto& p : random_cloud(500, {0.0, 0.0, 0.0}, {0.8, 0.8, 0.0}, 7)) {
    acc.add({p.x(), p.y(), 0.3 * p.x() + 0.1});
  }
  const Eigen::Matrix3d raw = acc.covariance();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> raw_eig(raw);
  ASSERT_LT(raw_eig.eigenvalues()(0), 1e-12);  // singular before clamping

  const NdtVoxel voxel = make_ndt_voxel({0, 0, 0}, acc, config);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(voxel.covariance);
  const double largest = raw_eig.eigenvalues()(2);
  const double expected_min = std::max(config.min_eigenvalue_ratio * largest, config.min_eigenvalue);
  EXPECT_NEAR(eig.eigenvalues()(0), expected_min, 1e-12);
  EXPECT_NEAR(eig.eigenvalues()(2), largest, 1e-12);  // the largest is never changed
  const Eigen::Matrix3d product = voxel.covariance * voxel.covariance.inverse();
  EXPECT_LE((product - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_LE(eig.eigenvalues()(2) / eig.eigenvalues()(0), 1.0 / config.min_eigenvalue_ratio + 1e-6);
}

TEST(ClampCovariance, CoincidentPointsGetTheAbsoluteFloor) {
  const Eigen::Matrix3d c = clamp_covariance(Eigen::Matrix3d::Zero(), 0.01, 1e-4);
  EXPECT_LE((c - 1e-4 * Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(ClampCovariance, WellConditionedCovarianceIsUnchanged) {
  Eigen::Matrix3d c;
  c << 0.05, 0.01, 0.0, 0.01, 0.04, 0.005, 0.0, 0.005, 0.03;
  EXPECT_LE((clamp_covariance(c, 0.01, 1e-4) - c).norm(), 1e-15);
}

TEST(VoxelIndexOf, FloorsTowardsNegativeInfinity) {
  const VoxelIndex v = voxel_index_of({0.79, -0.01, 1.6}, 0.8);
  EXPECT_EQ(v, (VoxelIndex{0, -1, 2}));
}

// The road as the surface, not as its samples (NdtVoxelConfig::horizontal_surfaces): one ring's
// arc across a road voxel, wherever in the voxel it lies, gives the same stored voxel, whose mean
// is on the road's plane at the voxel's centre and whose spread covers the voxel in the plane.
TEST(HorizontalSurfaces, AnArcAnywhereInARoadVoxelGivesTheSameVoxel) {
  NdtVoxelConfig config;
  ASSERT_TRUE(config.horizontal_surfaces) << "on by default";
  const VoxelIndex index{3, -2, 0};
  const double s = config.voxel_size;
  auto road_z = [](double x, double y) { return 0.1 + 0.01 * x + 0.02 * y; };  // grade and crossfall
  auto arc_at = [&](double x_in_voxel) {
    NdtVoxelAccumulator acc;
    for (int k = 0; k < 40; ++k) {
      const double y = (index.y + (k + 0.5) / 40.0) * s;
      const double x = (index.x + x_in_voxel) * s + 0.002 * std::sin(k);  // a slightly wavy arc
      acc.add({x, y, road_z(x, y)});
    }
    return make_ndt_voxel(index, acc, config);
  };
  const NdtVoxel near = arc_at(0.15), far = arc_at(0.8);
  const Eigen::Vector3d centre((index.x + 0.5) * s, (index.y + 0.5) * s, road_z((index.x + 0.5) * s, (index.y + 0.5) * s));
  for (const NdtVoxel* v : {&near, &far}) {
    EXPECT_NEAR(v->mean.x(), centre.x(), 1e-9);
    EXPECT_NEAR(v->mean.y(), centre.y(), 1e-9);
    // One arc holds the crossfall along it, not the grade across it (1 % over at most 0.4 m).
    EXPECT_NEAR(v->mean.z(), centre.z(), 0.005);
    EXPECT_NEAR(v->covariance(0, 0), s * s / 12.0, 1e-4);  // across the arc: the whole voxel
    EXPECT_NEAR(v->covariance(1, 1), s * s / 12.0, 1e-4);
    const Eigen::Vector3d n = Eigen::Vector3d(0.0, -0.02, 1.0).normalized();
    EXPECT_LT(n.dot(v->covariance * n), 1e-3);  // thin along the normal
  }
  EXPECT_LT((near.covariance - far.covariance).norm(), 1e-4);

  config.horizontal_surfaces = false;
  NdtVoxelAccumulator acc;
  for (int k = 0; k < 40; ++k) acc.add({(index.x + 0.15) * s, (index.y + (k + 0.5) / 40.0) * s, 0.1});
  EXPECT_NEAR(make_ndt_voxel(index, acc, config).mean.x(), (index.x + 0.15) * s, 1e-9) << "the samples' mean";
}

// Walls, poles and thick voxels (grass, the road with a rail's foot) keep their points' statistics.
TEST(HorizontalSurfaces, WallsPolesAndThickVoxelsKeepTheirStatistics) {
  NdtVoxelConfig config;
  NdtVoxelConfig plain = config;
  plain.horizontal_surfaces = false;
  auto same = [&](const std::vector<Eigen::Vector3d>& points) {
    NdtVoxelAccumulator acc;
    for (const auto& p : points) acc.add(p);
    const NdtVoxel a = make_ndt_voxel({0, 0, 0}, acc, config), b = make_ndt_voxel({0, 0, 0}, acc, plain);
    return (a.mean - b.mean).norm() < 1e-12 && (a.covariance - b.covariance).norm() < 1e-12;
  };
  std::vector<Eigen::Vector3d> wall, pole, grass;
  for (const auto& p : random_cloud(300, {0.0, 0.0, 0.0}, {0.8, 0.0, 0.8}, 3)) wall.push_back({p.x(), 0.4, p.z()});
  for (const auto& p : random_cloud(100, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.8}, 4)) pole.push_back({0.4, 0.4, p.z()});
  grass = random_cloud(300, {0.0, 0.0, 0.0}, {0.8, 0.8, 0.45}, 5);
  EXPECT_TRUE(same(wall));
  EXPECT_TRUE(same(pole));
  EXPECT_TRUE(same(grass));
  NdtVoxelAccumulator road;
  for (const auto& p : random_cloud(300, {0.0, 0.0, 0.0}, {0.8, 0.8, 0.0}, 6)) road.add({p.x(), p.y(), 0.05 * p.x()});
  const std::optional<HorizontalSurface> surface = horizontal_surface(road.covariance(), config.horizontal_normal_min_z);
  ASSERT_TRUE(surface.has_value());
  EXPECT_NEAR(surface->normal.dot(Eigen::Vector3d(-0.05, 0.0, 1.0).normalized()), 1.0, 1e-9);
}

}  // namespace
}  // namespace milepost::mapping
