#include "milepost/mapping/ndt_voxel.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace milepost::mapping {

VoxelIndex voxel_index_of(const Eigen::Vector3d& local, double voxel_size) {
  return {static_cast<int32_t>(std::floor(local.x() / voxel_size)),
          static_cast<int32_t>(std::floor(local.y() / voxel_size)),
          static_cast<int32_t>(std::floor(local.z() / voxel_size))};
}

void NdtVoxelAccumulator::add(const Eigen::Vector3d& local) {
  ++count_;
  const Eigen::Vector3d delta_before = local - mean_;
  mean_ += delta_before / static_cast<double>(count_);
  const Eigen::Vector3d delta_after = local - mean_;
  // Welford's co-moment update; symmetric in exact arithmetic, symmetrized in covariance().
  comoment_ += delta_before * delta_after.transpose();
}

Eigen::Matrix3d NdtVoxelAccumulator::covariance() const {
  if (count_ < 2) return Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d c = comoment_ / static_cast<double>(count_ - 1);
  return 0.5 * (c + c.transpose());
}

Eigen::Matrix3d clamp_covariance(const Eigen::Matrix3d& covariance, double min_eigenvalue_ratio,
                                 double min_eigenvalue) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Vector3d eigenvalues = solver.eigenvalues();  // ascending
  const double floor = std::max(min_eigenvalue_ratio * eigenvalues(2), min_eigenvalue);
  for (int i = 0; i < 3; ++i) eigenvalues(i) = std::max(eigenvalues(i), floor);
  const Eigen::Matrix3d& v = solver.eigenvectors();
  const Eigen::Matrix3d c = v * eigenvalues.asDiagonal() * v.transpose();
  return 0.5 * (c + c.transpose());
}

NdtVoxel make_ndt_voxel(const VoxelIndex& index, const NdtVoxelAccumulator& acc,
                        const NdtVoxelConfig& config) {
  NdtVoxel voxel;
  voxel.index = index;
  voxel.count = acc.count();
  voxel.mean = acc.mean();
  voxel.covariance =
      clamp_covariance(acc.covariance(), config.min_eigenvalue_ratio, config.min_eigenvalue);
  return voxel;
}

}  // namespace milepost::mapping
