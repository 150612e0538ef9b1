#include "milepost/lidar_localizer/refinement.hpp"

#include "euler_rotation.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace milepost::lidar_localizer {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Parameters: (lon, lat, yaw) offsets from the start, then z, roll, pitch.
LocalPose pose_of(const RefinementProblem& pr, const Vector6d& t) {
  const double c = std::cos(pr.heading), s = std::sin(pr.heading);
  LocalPose p;
  p.x = pr.start.x + c * t[0] - s * t[1];
  p.y = pr.start.y + s * t[0] + c * t[1];
  p.yaw = pr.start.yaw + t[2];
  p.z = t[3];
  p.roll = t[4];
  p.pitch = t[5];
  return p;
}

struct Rotations {
  Eigen::Matrix3d R, dyaw, droll, dpitch;
  explicit Rotations(const LocalPose& p) {
    const Eigen::Matrix3d Rz = euler::rz(p.yaw), Ry = euler::ry(p.pitch), Rx = euler::rx(p.roll);
    const Eigen::Matrix3d dRz = euler::drz(p.yaw), dRy = euler::dry(p.pitch), dRx = euler::drx(p.roll);
    R = Rz * Ry * Rx;
    dyaw = dRz * Ry * Rx;
    dpitch = Rz * dRy * Rx;
    droll = Rz * Ry * dRx;
  }
};

// Which voxel each point is scored against at a pose: its voxel where it fits within the bound,
// else none (-1: the point costs a constant there, the bound or the empty cost).
struct Association {
  std::vector<int32_t> voxel;
  double constant = 0.0;  // the sum of the constant costs
};

// With `assoc` the surrogate at t: the points keep the voxels of the association (no bound), a
// smooth least-squares problem, with its Gauss-Newton Hessian and gradient over all six
// parameters (the caller drops the held ones). Without it the objective itself at t, and with
// `out` its association.
double evaluate(const LocalMap& map, const RefinementProblem& pr, const BodyPoints& pts, const ScoringConfig& scoring,
                const Vector6d& t, const Association* assoc, Association* out, Matrix6d* H, Vector6d* g) {
  const LocalPose p = pose_of(pr, t);
  const Rotations rot(p);
  const float bound = static_cast<float>(scoring.ndt_bound);
  const float empty = ndt_empty_cost(scoring);
  const Eigen::Vector3d origin(p.x, p.y, p.z);
  const double c = std::cos(pr.heading), s = std::sin(pr.heading);
  Eigen::Matrix<double, 3, 6> J;
  J.setZero();
  J.col(0) << c, s, 0.0;
  J.col(1) << -s, c, 0.0;
  J.col(3) << 0.0, 0.0, 1.0;
  Matrix6d h = Matrix6d::Zero();
  Vector6d grad = Vector6d::Zero();
  double cost = assoc ? assoc->constant : 0.0;
  if (out) {
    out->voxel.assign(pts.size(), -1);
    out->constant = 0.0;
  }
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d b(pts.x[i], pts.y[i], pts.z[i]);
    const Eigen::Vector3d X = rot.R * b + origin;
    int32_t id;
    if (assoc) {
      id = assoc->voxel[i];
      if (id < 0) continue;
    } else {
      id = map.voxel_at(static_cast<float>(X.x()), static_cast<float>(X.y()), static_cast<float>(X.z()));
      if (id < 0) {
        const double e = empty_voxel_cost(id, bound, empty);
        cost += e;
        if (out) out->constant += e;
        continue;
      }
    }
    const VoxelGaussian& v = map.voxel(id);
    Eigen::Matrix3d P;
    P << v.pxx, v.pxy, v.pxz, v.pxy, v.pyy, v.pyz, v.pxz, v.pyz, v.pzz;
    const Eigen::Vector3d d = X - Eigen::Vector3d(v.mx, v.my, v.mz);
    const Eigen::Vector3d Pd = P * d;
    const double q = d.dot(Pd);
    if (!assoc && !(q < bound)) {
      cost += bound;
      if (out) out->constant += bound;
      continue;
    }
    cost += q;
    if (out) out->voxel[i] = id;
    if (H) {
      J.col(2) = rot.dyaw * b;
      J.col(4) = rot.droll * b;
      J.col(5) = rot.dpitch * b;
      h.noalias() += J.transpose() * P * J;
      grad.noalias() += J.transpose() * Pd;
    }
  }
  const double T = pr.ndt_temperature;
  const Eigen::Vector3d e = t.head<3>() - pr.intensity_mean;
  const double objective = cost / T + 0.5 * e.dot(pr.intensity_information * e);
  if (H) {
    *H = (2.0 / T) * h;
    H->topLeftCorner<3, 3>() += pr.intensity_information;
    *g = (2.0 / T) * grad;
    g->head<3>() += pr.intensity_information * e;
  }
  return objective;
}

Vector6d start_parameters(const RefinementProblem& pr) {
  Vector6d t;
  t << 0.0, 0.0, 0.0, pr.start.z, pr.start.roll, pr.start.pitch;
  return t;
}

}  // namespace

double refinement_objective(const LocalMap& map, const RefinementProblem& problem, const BodyPoints& points,
                            const ScoringConfig& scoring, const LocalPose& pose) {
  // The parameters of `pose` around the start: the offsets along the heading's axes.
  const double c = std::cos(problem.heading), s = std::sin(problem.heading);
  const double dx = pose.x - problem.start.x, dy = pose.y - problem.start.y;
  Vector6d t;
  t << c * dx + s * dy, -s * dx + c * dy, pose.yaw - problem.start.yaw, pose.z, pose.roll, pose.pitch;
  return evaluate(map, problem, points, scoring, t, nullptr, nullptr, nullptr, nullptr);
}

RefinementResult refine_pose(const LocalMap& map, const RefinementProblem& problem, const BodyPoints& ndt_points,
                             const ScoringConfig& scoring, const RefinementConfig& config) {
  RefinementResult result;
  result.pose = problem.start;
  const BodyPoints pts = even_stride(ndt_points, config.points);
  result.points = static_cast<uint32_t>(pts.size());
  if (pts.size() < 6) return result;
  // The free parameters: the unheld offsets, then z, roll and pitch where they are free.
  std::vector<int> free;
  for (int a = 0; a < 3; ++a) {
    if (problem.free[a]) free.push_back(a);
  }
  if (problem.free_attitude) {
    for (int a = 3; a < 6; ++a) free.push_back(a);
  }
  const int n = static_cast<int>(free.size());
  if (n == 0) return result;

  // The cost is piecewise smooth: a point that crosses into another voxel jumps. So, as ICP
  // does, each iteration holds the association of the current pose (its voxels and its inliers)
  // and takes the Gauss-Newton step of that smooth problem, then associates again. The pose kept
  // is the one with the lowest objective seen, so the refinement never makes it worse.
  Vector6d t = start_parameters(problem);
  Association assoc;
  double f = evaluate(map, problem, pts, scoring, t, nullptr, &assoc, nullptr, nullptr);
  result.initial_objective = f;
  Vector6d best = t;
  double best_f = f;
  for (int it = 0; it < config.max_iterations; ++it) {
    result.iterations = it + 1;
    Matrix6d H;
    Vector6d g;
    evaluate(map, problem, pts, scoring, t, &assoc, nullptr, &H, &g);
    Eigen::MatrixXd A(n, n);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      b[i] = -g[free[i]];
      for (int j = 0; j < n; ++j) A(i, j) = H(free[i], free[j]);
      A(i, i) += 1e-9 * std::max(1.0, A(i, i));  // a direction no point constrains stays put
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    if (ldlt.info() != Eigen::Success) break;
    Eigen::VectorXd step = ldlt.solve(b);
    // The held association's Hessian also counts the points of surfaces that slide along
    // themselves (the road, a wall: their cost is periodic in the voxels, the association
    // resets it), so the step is right in direction and short in length: it is stretched by
    // doubling while the objective falls.
    auto moved = [&](double alpha) {
      Vector6d u = t;
      for (int i = 0; i < n; ++i) u[free[i]] += alpha * step[i];
      return u;
    };
    double alpha = 1.0;
    Association next;
    f = evaluate(map, problem, pts, scoring, moved(alpha), nullptr, &next, nullptr, nullptr);
    for (int k = 0; k < config.line_search_doublings; ++k) {
      Association longer;
      const double f2 = evaluate(map, problem, pts, scoring, moved(2.0 * alpha), nullptr, &longer, nullptr, nullptr);
      if (!(f2 < f)) break;
      f = f2;
      alpha *= 2.0;
      next = std::move(longer);
    }
    t = moved(alpha);
    step *= alpha;
    assoc = std::move(next);
    if (f < best_f) {
      best_f = f;
      best = t;
    }
    // Converged when the step is below 0.1 mm and 1e-6 rad.
    double largest = 0.0;
    for (int i = 0; i < n; ++i) largest = std::max(largest, std::abs(step[i]) / (free[i] == 2 || free[i] > 3 ? 0.01 : 1.0));
    if (largest < 1e-4) {
      result.converged = true;
      break;
    }
  }
  result.final_objective = best_f;
  result.pose = pose_of(problem, best);
  result.offset = best.head<3>();
  return result;
}

}  // namespace milepost::lidar_localizer
