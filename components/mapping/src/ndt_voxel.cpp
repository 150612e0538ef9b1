#include "milepost/mapping/ndt_voxel.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <optional>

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
  const Eigen::Matrix3d covariance = acc.covariance();
  const std::optional<HorizontalSurface> surface =
      config.horizontal_surfaces && acc.count() >= 2 ? horizontal_surface(covariance, config.horizontal_normal_min_z)
                                                     : std::nullopt;
  if (!surface) {
    voxel.covariance = clamp_covariance(covariance, config.min_eigenvalue_ratio, config.min_eigenvalue);
    return voxel;
  }
  // The plane through the points' mean, at the voxel's centre; both terms are symmetric as built.
  const Eigen::Vector3d& n = surface->normal;
  const double s = config.voxel_size;
  const Eigen::Vector3d m = acc.mean();
  const double cx = (index.x + 0.5) * s, cy = (index.y + 0.5) * s;
  voxel.mean = Eigen::Vector3d(cx, cy, m.z() - (n.x() * (cx - m.x()) + n.y() * (cy - m.y())) / n.z());
  const double in_plane = s * s / 12.0;
  const double along_normal =
      std::max(surface->normal_variance, std::max(config.min_eigenvalue_ratio * in_plane, config.min_eigenvalue));
  voxel.covariance = in_plane * (Eigen::Matrix3d::Identity() - n * n.transpose()) + along_normal * n * n.transpose();
  return voxel;
}

std::optional<HorizontalSurface> horizontal_surface(const Eigen::Matrix3d& covariance, double normal_min_z) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Eigen::Vector3d l = solver.eigenvalues();  // ascending
  const Eigen::Vector3d d = solver.eigenvectors().col(2);
  HorizontalSurface out{solver.eigenvectors().col(0), l(0)};
  // A line (one arc, thin across: a spread below a tenth of its length's; a rail's beam, tens of
  // cm tall, is not one): the plane that holds it and the horizontal across it; its normal is the
  // vertical's part orthogonal to the line.
  constexpr double kLineRatio = 0.01;
  constexpr double kPlaneRatio = 0.05;
  if (l(1) < kLineRatio * l(2)) {
    if (std::abs(d.z()) >= 0.5) return std::nullopt;  // a pole or a post: not a surface
    out.normal = (Eigen::Vector3d::UnitZ() - d.z() * d).normalized();
    out.normal_variance = l(0) + l(1);
  } else if (l(0) > kPlaneRatio * l(1)) {
    return std::nullopt;  // not thin: a voxel of grass, or of the road and a rail's foot
  }
  if (out.normal.z() < 0.0) out.normal = -out.normal;
  if (out.normal.z() < normal_min_z) return std::nullopt;
  return out;
}

}  // namespace milepost::mapping
