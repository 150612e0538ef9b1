#include "milepost/mapping/ndt_voxel.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace milepost::mapping
