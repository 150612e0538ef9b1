#include "milepost/lidar_localizer/initial_optimization.hpp"

#include "euler_rotation.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace milepost::lidar_localizer {
namespace {

// The rotation at one roll and pitch (the prior's yaw held) and its two derivatives, shared by
// every point's residual: Ceres evaluates them one after another (one thread) at the same
// parameters, so each evaluation pass computes them once instead of once per point.
class AttitudeRotations {
 public:
  explicit AttitudeRotations(double yaw) : Rz_(euler::rz(yaw)) {}
  struct At {
    Eigen::Matrix3d R, dR_droll, dR_dpitch;
  };
  const At& at(double roll, double pitch) const {
    if (roll != roll_ || pitch != pitch_) {
      const Eigen::Matrix3d Rx = euler::rx(roll), Ry = euler::ry(pitch), dRx = euler::drx(roll), dRy = euler::dry(pitch);
      at_.R = Rz_ * Ry * Rx;
      at_.dR_droll = Rz_ * Ry * dRx;
      at_.dR_dpitch = Rz_ * dRy * Rx;
      roll_ = roll;
      pitch_ = pitch;
    }
    return at_;
  }

 private:
  Eigen::Matrix3d Rz_;
  mutable double roll_ = std::nan(""), pitch_ = std::nan("");
  mutable At at_;
};

// The NDT residual of one point: L^T (x - mu) with L L^T = Sigma^-1, so |r|^2 is the Mahalanobis
// distance. The voxel is chosen at the current estimate (the association is piecewise constant);
// a point in an empty voxel contributes a zero residual. The factor of the voxel last used is
// kept: between iterations a point mostly stays in its voxel.
class NdtPointResidual final : public ceres::SizedCostFunction<3, 3> {
 public:
  NdtPointResidual(const LocalMap& map, const AttitudeRotations& rotations, const LocalPose& prior, const Eigen::Vector3d& p)
      : map_(map), rotations_(rotations), prior_(prior), p_(p) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double z = parameters[0][0];
    const AttitudeRotations::At& a = rotations_.at(parameters[0][1], parameters[0][2]);
    const Eigen::Vector3d X = a.R * p_ + Eigen::Vector3d(prior_.x, prior_.y, z);
    const int32_t id = map_.voxel_at(static_cast<float>(X.x()), static_cast<float>(X.y()), static_cast<float>(X.z()));
    Eigen::Map<Eigen::Vector3d> r(residuals);
    if (id < 0) {
      r.setZero();
      if (jacobians && jacobians[0]) std::fill(jacobians[0], jacobians[0] + 9, 0.0);
      return true;
    }
    const VoxelGaussian& g = map_.voxel(id);
    if (id != voxel_) {
      Eigen::Matrix3d info;
      info << g.pxx, g.pxy, g.pxz, g.pxy, g.pyy, g.pyz, g.pxz, g.pyz, g.pzz;
      Lt_ = Eigen::LLT<Eigen::Matrix3d>(info).matrixU();  // Lt^T Lt = info
      voxel_ = id;
    }
    r = Lt_ * (X - Eigen::Vector3d(g.mx, g.my, g.mz));
    if (jacobians && jacobians[0]) {
      Eigen::Matrix3d dX;
      dX.col(0) = Eigen::Vector3d::UnitZ();
      dX.col(1) = a.dR_droll * p_;
      dX.col(2) = a.dR_dpitch * p_;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = Lt_ * dX;
    }
    return true;
  }

 private:
  const LocalMap& map_;
  const AttitudeRotations& rotations_;
  LocalPose prior_;
  Eigen::Vector3d p_;
  mutable int32_t voxel_ = -1;
  mutable Eigen::Matrix3d Lt_;
};

}  // namespace

InitialOptimizationResult optimize_height_attitude(const LocalMap& map, const LocalPose& prior, const BodyPoints& points,
                                                   const InitialOptimizationConfig& config) {
  InitialOptimizationResult result;
  double params[3] = {prior.z, prior.roll, prior.pitch};
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.disable_all_safety_checks = true;
  ceres::Problem problem(po);
  ceres::CauchyLoss loss(config.loss_scale);
  const AttitudeRotations rotations(prior.yaw);
  // The points within range, an even stride of them (even_stride: the samplers return points in
  // spatial order, so the first n would all lie behind the truck).
  BodyPoints near;
  near.reserve(points.size());
  const double r2 = config.max_range_m * config.max_range_m;
  for (size_t i = 0; i < points.size(); ++i) {
    if (double(points.x[i]) * points.x[i] + double(points.y[i]) * points.y[i] <= r2) {
      near.push_back(points.x[i], points.y[i], points.z[i], points.intensity[i]);
    }
  }
  const BodyPoints used = even_stride(near, config.points);
  const size_t n = used.size();
  for (size_t i = 0; i < n; ++i) {
    problem.AddResidualBlock(new NdtPointResidual(map, rotations, prior, Eigen::Vector3d(used.x[i], used.y[i], used.z[i])),
                             &loss, params);
  }
  result.attitude = {prior.z, prior.roll, prior.pitch};
  if (n == 0) return result;
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = config.max_iterations;
  options.num_threads = 1;  // the residuals share their rotations (AttitudeRotations)
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.attitude = {params[0], params[1], params[2]};
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.converged = summary.termination_type == ceres::CONVERGENCE;

  // Gauss-Newton covariance at the solution, J^T J from the residual Jacobians.
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  double r_sq = 0.0;
  const double* blocks[1] = {params};
  for (size_t i = 0; i < n; ++i) {
    NdtPointResidual res(map, rotations, prior, Eigen::Vector3d(used.x[i], used.y[i], used.z[i]));
    double r[3], J[9];
    double* jac[1] = {J};
    res.Evaluate(blocks, r, jac);
    const Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Jm(J);
    if (Jm.isZero(0.0)) continue;
    ++result.matched_points;
    JtJ += Jm.transpose() * Jm;
    r_sq += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  }
  if (result.matched_points > 3 && JtJ.determinant() > 0.0) {
    const double sigma2 = std::max(1.0, r_sq / (3.0 * result.matched_points - 3.0));
    result.covariance = config.covariance_scale * sigma2 * JtJ.inverse();
  } else {
    result.covariance = Eigen::Matrix3d::Identity();  // unobservable: 1 m / 1 rad
  }
  return result;
}

}  // namespace milepost::lidar_localizer
