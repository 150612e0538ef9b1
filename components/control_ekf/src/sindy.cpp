#include "milepost/control_ekf/sindy.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace milepost::control_ekf {

SavitzkyGolay savitzky_golay(const std::vector<double>& t, const std::vector<double>& y, double window_s, int degree) {
  const size_t n = t.size();
  SavitzkyGolay out;
  out.value.assign(n, 0.0);
  out.d1.assign(n, 0.0);
  out.d2.assign(n, 0.0);
  const double half = 0.5 * window_s;
  const int terms = degree + 1;
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < n; ++i) {
    while (lo < i && t[lo] < t[i] - half) ++lo;
    if (hi < i) hi = i;
    while (hi + 1 < n && t[hi + 1] <= t[i] + half) ++hi;
    const int count = static_cast<int>(hi - lo + 1);
    if (count < terms) {
      out.value[i] = y[i];
      continue;
    }
    // Time scaled to the half window keeps the normal equations well conditioned.
    Eigen::MatrixXd A(count, terms);
    Eigen::VectorXd b(count);
    for (int k = 0; k < count; ++k) {
      const double s = (t[lo + static_cast<size_t>(k)] - t[i]) / half;
      double p = 1.0;
      for (int j = 0; j < terms; ++j, p *= s) A(k, j) = p;
      b[k] = y[lo + static_cast<size_t>(k)];
    }
    const Eigen::VectorXd c = (A.transpose() * A).ldlt().solve(A.transpose() * b);
    out.value[i] = c[0];
    out.d1[i] = terms > 1 ? c[1] / half : 0.0;
    out.d2[i] = terms > 2 ? 2.0 * c[2] / (half * half) : 0.0;
  }
  return out;
}

std::vector<RegressionRow> regression_rows(const std::vector<DriveSample>& drive, const DerivativeOptions& options,
                                           double command_delay_s) {
  if (options.degree < 2) throw std::invalid_argument("Savitzky-Golay degree must be >= 2 (a_dot is a second derivative)");
  std::vector<RegressionRow> rows;
  if (drive.size() < 3) return rows;
  std::vector<double> t(drive.size()), v(drive.size()), r(drive.size());
  for (size_t i = 0; i < drive.size(); ++i) {
    t[i] = drive[i].t;
    v[i] = drive[i].v;
    r[i] = drive[i].r;
  }
  const SavitzkyGolay sv = savitzky_golay(t, v, options.window_s, options.degree);
  const SavitzkyGolay sr = savitzky_golay(t, r, options.window_s, options.degree);
  // The commands pass through the same filter as the states, so the regression relates filtered
  // signals on both sides (a linear relation survives the filter; the driver's jitter does not
  // dominate r_dot).
  std::vector<double> steer(drive.size()), a_cmd(drive.size());
  {
    size_t c = 0;
    for (size_t i = 0; i < drive.size(); ++i) {
      while (c + 1 < drive.size() && t[c + 1] <= t[i] - command_delay_s + 1e-9) ++c;
      steer[i] = drive[c].steer;
      a_cmd[i] = drive[c].a_cmd;
    }
  }
  const std::vector<double> steer_s = savitzky_golay(t, steer, options.window_s, options.degree).value;
  const std::vector<double> a_cmd_s = savitzky_golay(t, a_cmd, options.window_s, options.degree).value;
  const double half = 0.5 * options.window_s;
  for (size_t i = 0; i < drive.size(); ++i) {
    if (t[i] < t.front() + std::max(half, command_delay_s) || t[i] > t.back() - half) continue;
    if (sv.value[i] < options.min_speed_mps) continue;
    RegressionRow row;
    row.t = t[i];
    row.in.v = sv.value[i];
    row.in.r = sr.value[i];
    row.in.a = sv.d1[i];
    row.in.steer = steer_s[i];
    row.in.a_cmd = a_cmd_s[i];
    row.r_dot = sr.d1[i];
    row.a_dot = sv.d2[i];
    rows.push_back(row);
  }
  return rows;
}

Eigen::VectorXd least_squares(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y, double ridge) {
  if (ridge <= 0.0) return theta.colPivHouseholderQr().solve(y);
  const Eigen::Index n = theta.rows(), k = theta.cols();
  Eigen::MatrixXd a(n + k, k);
  a.topRows(n) = theta;
  a.bottomRows(k) = std::sqrt(ridge * static_cast<double>(n)) * Eigen::MatrixXd::Identity(k, k);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + k);
  b.head(n) = y;
  return a.colPivHouseholderQr().solve(b);
}

Eigen::VectorXd least_squares_normal_equations(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y) {
  const Eigen::MatrixXd normal = theta.transpose() * theta;
  return normal.ldlt().solve(theta.transpose() * y);
}

StlsqResult stlsq(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y, const StlsqOptions& options) {
  const Eigen::Index k = theta.cols();
  const double rows = static_cast<double>(std::max<Eigen::Index>(theta.rows(), 1));
  const double y_rms = std::sqrt(y.squaredNorm() / rows);
  Eigen::VectorXd scale(k);
  StlsqResult out;
  out.active.assign(static_cast<size_t>(k), true);
  for (Eigen::Index j = 0; j < k; ++j) {
    scale[j] = std::sqrt(theta.col(j).squaredNorm() / rows);
    if (!(scale[j] > 0.0)) out.active[static_cast<size_t>(j)] = false;
  }
  out.coefficients = Eigen::VectorXd::Zero(k);
  for (int it = 0; it < std::max(options.max_iterations, 1); ++it) {
    out.iterations = it + 1;
    std::vector<Eigen::Index> cols;
    for (Eigen::Index j = 0; j < k; ++j) {
      if (out.active[static_cast<size_t>(j)]) cols.push_back(j);
    }
    out.coefficients.setZero();
    if (cols.empty()) break;
    Eigen::MatrixXd sub(theta.rows(), static_cast<Eigen::Index>(cols.size()));
    for (size_t c = 0; c < cols.size(); ++c) sub.col(static_cast<Eigen::Index>(c)) = theta.col(cols[c]) / scale[cols[c]];
    const Eigen::VectorXd xi = least_squares(sub, y, options.ridge);
    bool changed = false;
    for (size_t c = 0; c < cols.size(); ++c) {
      const double coefficient = xi[static_cast<Eigen::Index>(c)] / scale[cols[c]];
      out.coefficients[cols[c]] = coefficient;
      const double share = y_rms > 0.0 ? std::abs(xi[static_cast<Eigen::Index>(c)]) / y_rms : 0.0;
      if (share < options.threshold) {
        out.active[static_cast<size_t>(cols[c])] = false;
        changed = true;
      }
    }
    if (!changed) break;
  }
  for (Eigen::Index j = 0; j < k; ++j) {
    if (!out.active[static_cast<size_t>(j)]) out.coefficients[j] = 0.0;
  }
  return out;
}

FitMetrics fit_metrics(const Eigen::VectorXd& predicted, const Eigen::VectorXd& actual) {
  FitMetrics m;
  m.samples = static_cast<size_t>(actual.size());
  if (actual.size() == 0) return m;
  const double n = static_cast<double>(actual.size());
  const double ss_res = (predicted - actual).squaredNorm();
  const double mean = actual.mean();
  const double ss_tot = (actual.array() - mean).square().sum();
  m.rmse = std::sqrt(ss_res / n);
  m.r2 = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : 0.0;
  return m;
}

Eigen::MatrixXd library_matrix(const std::vector<RegressionRow>& rows, const std::vector<Term>& library,
                               double min_speed) {
  Eigen::MatrixXd theta(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(library.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < library.size(); ++j) {
      theta(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = term_value(library[j], rows[i].in, min_speed);
    }
  }
  return theta;
}

namespace {

EquationFit fit_equation(const std::vector<RegressionRow>& train, const std::vector<RegressionRow>& holdout,
                         const std::vector<Term>& library, double RegressionRow::*target, const SindyOptions& o,
                         ModelEquation* equation) {
  EquationFit fit;
  fit.library = library;
  const Eigen::MatrixXd theta = library_matrix(train, library, o.min_speed_mps);
  Eigen::VectorXd y(static_cast<Eigen::Index>(train.size()));
  for (size_t i = 0; i < train.size(); ++i) y[static_cast<Eigen::Index>(i)] = train[i].*target;
  fit.result = stlsq(theta, y, o.stlsq);
  fit.train = fit_metrics(theta * fit.result.coefficients, y);
  if (!holdout.empty()) {
    const Eigen::MatrixXd th = library_matrix(holdout, library, o.min_speed_mps);
    Eigen::VectorXd yh(static_cast<Eigen::Index>(holdout.size()));
    for (size_t i = 0; i < holdout.size(); ++i) yh[static_cast<Eigen::Index>(i)] = holdout[i].*target;
    fit.holdout = fit_metrics(th * fit.result.coefficients, yh);
  }
  equation->terms.clear();
  for (size_t j = 0; j < library.size(); ++j) {
    if (fit.result.active[j]) equation->terms.push_back({library[j], fit.result.coefficients[static_cast<Eigen::Index>(j)]});
  }
  return fit;
}

}  // namespace

namespace {

void split_rows(const std::vector<std::vector<DriveSample>>& drives, const SindyOptions& options, double delay,
                std::vector<RegressionRow>* train, std::vector<RegressionRow>* holdout) {
  train->clear();
  holdout->clear();
  for (const auto& drive : drives) {
    const std::vector<RegressionRow> rows = regression_rows(drive, options.derivatives, delay);
    const size_t split = static_cast<size_t>(std::floor(static_cast<double>(rows.size()) * (1.0 - options.holdout)));
    train->insert(train->end(), rows.begin(), rows.begin() + static_cast<long>(split));
    holdout->insert(holdout->end(), rows.begin() + static_cast<long>(split), rows.end());
  }
}

}  // namespace

Identification identify(const std::vector<std::vector<DriveSample>>& drives, const SindyOptions& options) {
  if (!(options.holdout >= 0.0 && options.holdout < 1.0)) throw std::invalid_argument("holdout must be in [0, 1)");
  if (options.command_delays_s.empty()) throw std::invalid_argument("no command delay to try");
  std::vector<RegressionRow> train, holdout;
  double best_delay = options.command_delays_s.front(), best_rmse = 1e300;
  if (options.command_delays_s.size() > 1) {
    for (double d : options.command_delays_s) {
      split_rows(drives, options, d, &train, &holdout);
      if (train.empty()) continue;
      ModelEquation scratch;
      const EquationFit f = fit_equation(train, {}, options.yaw_rate_library, &RegressionRow::r_dot, options, &scratch);
      if (f.train.rmse < best_rmse) best_rmse = f.train.rmse, best_delay = d;
    }
  }
  split_rows(drives, options, best_delay, &train, &holdout);
  const size_t needed = 10 * std::max(options.yaw_rate_library.size(), options.acceleration_library.size());
  if (train.size() < needed) {
    throw std::invalid_argument("too few usable samples to identify the model: " + std::to_string(train.size()) +
                                " (need " + std::to_string(needed) + " above " +
                                std::to_string(options.derivatives.min_speed_mps) + " m/s)");
  }
  Identification id;
  id.train_rows = train.size();
  id.holdout_rows = holdout.size();
  id.model.min_speed_mps = options.min_speed_mps;
  id.model.command_delay_s = best_delay;
  id.command_delay_s = best_delay;
  id.yaw_rate = fit_equation(train, holdout, options.yaw_rate_library, &RegressionRow::r_dot, options, &id.model.yaw_rate);
  id.acceleration =
      fit_equation(train, holdout, options.acceleration_library, &RegressionRow::a_dot, options, &id.model.acceleration);
  std::ostringstream fit;
  fit.precision(6);
  fit << "{method: STLSQ, threshold: " << options.stlsq.threshold << ", ridge: " << options.stlsq.ridge << ", sg_window_s: " << options.derivatives.window_s
      << ", sg_degree: " << options.derivatives.degree << ", command_delay_s: " << best_delay << ", train_samples: " << id.train_rows
      << ", holdout_samples: " << id.holdout_rows << ", yaw_rate_holdout_rmse: " << id.yaw_rate.holdout.rmse
      << ", yaw_rate_holdout_r2: " << id.yaw_rate.holdout.r2
      << ", acceleration_holdout_rmse: " << id.acceleration.holdout.rmse
      << ", acceleration_holdout_r2: " << id.acceleration.holdout.r2 << "}";
  id.model.fit_yaml = fit.str();
  return id;
}

}  // namespace milepost::control_ekf
