#include "milepost/lidar_localizer/initial_optimization.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace milepost::lidar_localizer {
namespace {

// The NDT residual of one point: L^T (x - mu) with L L^T = Sigma^-1, so |r|^2 is the Mahalanobis
// distance. The voxel is chosen at the current estimate (the association is piecewise constant);
// a point in an empty voxel contributes a zero residual.
class NdtPointResidual final : public ceres::SizedCostFunction<3, 3> {
 public:
  NdtPointResidual(const LocalMap& map, const LocalPose& prior, const Eigen::Vector3d& p) : map_(map), prior_(prior), p_(p) {
    const double cy = std::cos(prior.yaw), sy = std::sin(prior.yaw);
    Rz_ << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double z = parameters[0][0], roll = parameters[0][1], pitch = parameters[0][2];
    const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
    Eigen::Matrix3d Rx, Ry, dRx, dRy;
    Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
    Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
    dRx << 0, 0, 0, 0, -sr, -cr, 0, cr, -sr;
    dRy << -sp, 0, cp, 0, 0, 0, -cp, 0, -sp;
    const Eigen::Vector3d X = Rz_ * Ry * Rx * p_ + Eigen::Vector3d(prior_.x, prior_.y, z);
    const int32_t id = map_.voxel_at(static_cast<float>(X.x()), static_cast<float>(X.y()), static_cast<float>(X.z()));
    Eigen::Map<Eigen::Vector3d> r(residuals);
    if (id < 0) {
      r.setZero();
      if (jacobians && jacobians[0]) std::fill(jacobians[0], jacobians[0] + 9, 0.0);
      return true;
    }
    const VoxelGaussian& g = map_.voxel(id);
    Eigen::Matrix3d info;
    info << g.pxx, g.pxy, g.pxz, g.pxy, g.pyy, g.pyz, g.pxz, g.pyz, g.pzz;
    const Eigen::Matrix3d Lt = Eigen::LLT<Eigen::Matrix3d>(info).matrixU();  // Lt^T Lt = info
    r = Lt * (X - Eigen::Vector3d(g.mx, g.my, g.mz));
    if (jacobians && jacobians[0]) {
      Eigen::Matrix3d dX;
      dX.col(0) = Eigen::Vector3d::UnitZ();
      dX.col(1) = Rz_ * Ry * dRx * p_;
      dX.col(2) = Rz_ * dRy * Rx * p_;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = Lt * dX;
    }
    return true;
  }

 private:
  const LocalMap& map_;
  LocalPose prior_;
  Eigen::Vector3d p_;
  Eigen::Matrix3d Rz_;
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
  // An even stride over the sample: the samplers return points in spatial order, so the first n
  // would all lie behind the truck.
  std::vector<size_t> near;
  near.reserve(points.size());
  const double r2 = config.max_range_m * config.max_range_m;
  for (size_t i = 0; i < points.size(); ++i) {
    if (double(points.x[i]) * points.x[i] + double(points.y[i]) * points.y[i] <= r2) near.push_back(i);
  }
  const size_t n = std::min<size_t>(near.size(), config.points);
  const double stride = n > 0 ? static_cast<double>(near.size()) / static_cast<double>(n) : 1.0;
  std::vector<size_t> used(n);
  for (size_t j = 0; j < n; ++j) used[j] = near[std::min(near.size() - 1, static_cast<size_t>(std::floor(j * stride)))];
  for (size_t i : used) {
    problem.AddResidualBlock(new NdtPointResidual(map, prior, Eigen::Vector3d(points.x[i], points.y[i], points.z[i])), &loss,
                             params);
  }
  result.attitude = {prior.z, prior.roll, prior.pitch};
  if (n == 0) return result;
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = config.max_iterations;
  options.num_threads = 1;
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
  for (size_t i : used) {
    NdtPointResidual res(map, prior, Eigen::Vector3d(points.x[i], points.y[i], points.z[i]));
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
