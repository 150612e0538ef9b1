#include "milepost/evaluation/clip_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "milepost/common/chi_square.hpp"

namespace milepost::evaluation {
namespace {

// The estimate's error in the convention of its covariance (true minus estimated), x / y / yaw.
Eigen::Vector3d covariance_error(const TruthSample& truth, const EstimateSample& est) {
  const Eigen::Matrix3d r_est = est.orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d dp = truth.position - est.position;
  const Eigen::AngleAxisd dr(est.orientation.normalized().conjugate() * truth.orientation.normalized());
  const double right_yaw = (dr.axis() * wrap_angle(dr.angle())).z();
  switch (est.frame) {
    case CovarianceFrame::BodyRightPerturbation: {
      const Eigen::Vector3d body = r_est.transpose() * dp;
      return {body.x(), body.y(), right_yaw};
    }
    case CovarianceFrame::WorldPositionRightAttitude:
      return {dp.x(), dp.y(), right_yaw};
    case CovarianceFrame::WorldHeading:
      return {dp.x(), dp.y(), wrap_angle(yaw_of(truth.orientation) - yaw_of(est.orientation))};
  }
  return Eigen::Vector3d::Zero();
}

// NEES over the dimensions whose variance is reported; dof 0 when none or not positive definite.
void nees_of(const Eigen::Vector3d& error, const Eigen::Matrix3d& cov, double& nees, int& dof) {
  nees = 0.0;
  dof = 0;
  int idx[3];
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::isfinite(cov(i, i)) && cov(i, i) > 0.0) idx[n++] = i;
  }
  if (n == 0) return;
  Eigen::MatrixXd s(n, n);
  Eigen::VectorXd e(n);
  for (int r = 0; r < n; ++r) {
    e(r) = error(idx[r]);
    for (int c = 0; c < n; ++c) s(r, c) = cov(idx[r], idx[c]);
  }
  if (!s.allFinite()) return;
  const Eigen::LLT<Eigen::MatrixXd> llt(s);
  if (llt.info() != Eigen::Success) return;
  nees = e.dot(llt.solve(e));
  dof = n;
}

// The reported std along the truth's body axes (longitudinal, lateral, yaw); 0 where none.
Eigen::Vector3d body_sigmas(const TruthSample& truth, const EstimateSample& est) {
  const Eigen::Matrix3d& c = est.covariance;
  auto root = [](double v) { return std::isfinite(v) && v > 0.0 ? std::sqrt(v) : 0.0; };
  if (!c.allFinite()) return Eigen::Vector3d::Zero();
  Eigen::Matrix2d xy = c.topLeftCorner<2, 2>();
  if (est.frame != CovarianceFrame::BodyRightPerturbation) {
    const double yaw = yaw_of(truth.orientation);
    Eigen::Matrix2d r;
    r << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
    xy = r.transpose() * xy * r;
  }
  return {root(xy(0, 0)), root(xy(1, 1)), root(c(2, 2))};
}

AxisMetrics axis_metrics(const ErrorStats& e) {
  AxisMetrics m;
  m.rmse = e.rmse();
  m.mean = e.mean();
  m.max_abs = e.max_abs;
  m.failed = e.failed;
  return m;
}

bool finite(const EstimateSample& s) {
  return s.position.allFinite() && s.orientation.coeffs().allFinite() && s.orientation.norm() > 1e-9;
}

}  // namespace

void EvaluationConfig::describe(config::Schema<EvaluationConfig>& s) {
  s.section("thresholds", &EvaluationConfig::thresholds, "the paper's pass/fail thresholds");
  s.field("max_truth_gap_s", &EvaluationConfig::max_truth_gap_s,
          "truth samples further apart than this are not interpolated between, s")
      .range(1e-6, 3600.0);
  s.field("nees_confidence", &EvaluationConfig::nees_confidence,
          "probability of the per-frame NEES chi-square bound")
      .range(0.5, 0.9999);
  s.field("from_first_ok", &EvaluationConfig::from_first_ok, "score from the first estimate with status OK on");
}

FrameError frame_error(const TruthSample& truth, const EstimateSample& estimate, const Thresholds& thresholds) {
  FrameError f;
  static_cast<PoseError&>(f) =
      pose_error(truth.position, truth.orientation, estimate.position, yaw_of(estimate.orientation), thresholds);
  f.stamp = estimate.stamp;
  f.distance_m = truth.odometer;
  f.status = estimate.status;
  nees_of(covariance_error(truth, estimate), estimate.covariance, f.nees, f.nees_dof);
  const Eigen::Vector3d sigma = body_sigmas(truth, estimate);
  f.sigma_longitudinal_m = sigma.x();
  f.sigma_lateral_m = sigma.y();
  f.sigma_yaw_rad = sigma.z();
  return f;
}

bool FrameError::flagged() const {
  return status != msg::STATUS_OK || (fails() && covered(sigma_longitudinal_m, sigma_lateral_m, sigma_yaw_rad));
}

ClipEvaluation evaluate_clip(const TruthTrajectory& truth, std::vector<EstimateSample> estimates,
                             const EvaluationConfig& config) {
  ClipEvaluation out;
  ClipMetrics& m = out.metrics;
  m.estimates = estimates.size();
  if (truth.samples().size() < 2) {
    throw InputError("the truth has " + std::to_string(truth.samples().size()) +
                     " usable samples; at least 2 are needed to interpolate");
  }
  std::stable_sort(estimates.begin(), estimates.end(),
                   [](const EstimateSample& a, const EstimateSample& b) { return a.stamp < b.stamp; });
  if (config.from_first_ok) {
    const auto first_ok = std::find_if(estimates.begin(), estimates.end(),
                                       [](const EstimateSample& e) { return e.status == msg::STATUS_OK; });
    m.before_first_ok = static_cast<uint64_t>(first_ok - estimates.begin());
    estimates.erase(estimates.begin(), first_ok);
  }
  std::map<int, double> bounds;  // dof -> chi-square quantile
  uint64_t within = 0;
  double normalized = 0.0, dof_sum = 0.0;
  ErrorStats lateral, longitudinal, vertical, yaw_deg;
  bool have_previous = false;
  TimeNs previous = 0;
  for (const EstimateSample& est : estimates) {
    if (!finite(est) || (have_previous && est.stamp == previous)) {
      ++m.rejected;
      continue;
    }
    have_previous = true;
    previous = est.stamp;
    const TruthLookup look = truth.at(est.stamp);
    if (look.coverage == TruthCoverage::Outside) {
      ++m.outside_truth;
      continue;
    }
    if (look.coverage == TruthCoverage::Gap) {
      ++m.in_truth_gap;
      continue;
    }
    FrameError f = frame_error(look.sample, est, config.thresholds);
    f.time_s = to_seconds(est.stamp - truth.start());
    lateral.add(f.lateral_m, f.fails_lateral);
    longitudinal.add(f.longitudinal_m, f.fails_longitudinal);
    vertical.add(f.vertical_m);
    yaw_deg.add(f.yaw_rad * kDegPerRad, f.fails_yaw);
    if (f.fails()) {
      ++m.failed_frames;
      ++m.integrity.failed;
      if (f.flagged()) ++m.integrity.failed_flagged;
    } else {
      ++m.integrity.good;
      if (f.flagged()) ++m.integrity.good_flagged;
    }
    switch (f.status) {
      case msg::STATUS_OK:
        ++m.status.ok;
        break;
      case msg::STATUS_DEGRADED:
        ++m.status.degraded;
        break;
      case msg::STATUS_LOST:
        ++m.status.lost;
        break;
    }
    if (f.nees_dof > 0) {
      auto b = bounds.find(f.nees_dof);
      if (b == bounds.end()) {
        b = bounds.emplace(f.nees_dof, chi_square_quantile(config.nees_confidence, f.nees_dof)).first;
      }
      ++m.nees.frames;
      m.nees.mean += f.nees;
      dof_sum += f.nees_dof;
      normalized += f.nees / f.nees_dof;
      if (f.nees <= b->second) ++within;
    } else {
      ++m.nees.skipped;
    }
    out.frames.push_back(f);
  }
  if (out.frames.empty()) {
    throw InputError("no estimate lies within the truth's time span (" + std::to_string(m.estimates) +
                     " estimates: " + std::to_string(m.outside_truth) + " outside the truth, " +
                     std::to_string(m.in_truth_gap) + " in truth gaps, " + std::to_string(m.rejected) +
                     " rejected, " + std::to_string(m.before_first_ok) + " before the first OK)");
  }
  m.frames = out.frames.size();
  m.lateral = axis_metrics(lateral);
  m.longitudinal = axis_metrics(longitudinal);
  m.vertical = axis_metrics(vertical);
  m.yaw = axis_metrics(yaw_deg);
  m.fail_percent = 100.0 * static_cast<double>(m.failed_frames) / static_cast<double>(m.frames);
  m.availability = static_cast<double>(m.status.ok) / static_cast<double>(m.frames);
  m.nees.confidence = config.nees_confidence;
  if (m.nees.frames > 0) {
    const double n = static_cast<double>(m.nees.frames);
    m.nees.mean /= n;
    m.nees.expected = dof_sum / n;
    m.nees.normalized_mean = normalized / n;
    m.nees.within_bound_share = static_cast<double>(within) / n;
  }
  m.distance_m = out.frames.back().distance_m - out.frames.front().distance_m;
  m.duration_s = to_seconds(out.frames.back().stamp - out.frames.front().stamp);
  m.passed = m.failed_frames == 0;
  return out;
}

}  // namespace milepost::evaluation
