#pragma once
// SINDy identification of the truck model (DESIGN.md section 4): from normal driving, build the
// derivatives r_dot and a_dot, evaluate a library of candidate terms (truck_model.hpp's catalog)
// on every sample, and keep the few terms that explain the derivatives by sequentially
// thresholded least squares (STLSQ, Brunton et al. 2016).
//
// Differentiation: a Savitzky-Golay filter (a local least-squares polynomial over a centred
// window, evaluated at the window's centre), so the derivatives are smooth and have no lag. The
// speed is differentiated once for the model's a (= v_dot) and twice for a_dot; the yaw rate once
// for r_dot. Samples closer than half a window to a drive's ends or below min_speed_mps are not
// used.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "milepost/control_ekf/truck_model.hpp"

namespace milepost::control_ekf {

// One state sample of a drive with the command in force at its time (zero-order hold).
struct DriveSample {
  double t = 0.0;      // s
  double v = 0.0;      // speed, m/s
  double r = 0.0;      // yaw rate, rad/s
  double steer = 0.0;  // steering command, rad
  double a_cmd = 0.0;  // acceleration command, m/s^2
};

struct DerivativeOptions {
  double window_s = 0.4;   // full Savitzky-Golay window
  int degree = 3;          // its polynomial degree (>= 2: a_dot is a second derivative)
  double min_speed_mps = 5.0;
};

// What the regression sees at one sample.
struct RegressionRow {
  TermInputs in;  // v, r, a smoothed; the commands as recorded
  double r_dot = 0.0;
  double a_dot = 0.0;
  double t = 0.0;
};

// Smoothed value and first two derivatives of y(t) at every sample (local polynomial fit over the
// samples within +-window/2; non-uniform stamps are fine). Ends: the fit is off-centre there.
struct SavitzkyGolay {
  std::vector<double> value, d1, d2;
};
SavitzkyGolay savitzky_golay(const std::vector<double>& t, const std::vector<double>& y, double window_s, int degree);

// `command_delay_s`: each row takes the command in force that long before its time.
std::vector<RegressionRow> regression_rows(const std::vector<DriveSample>& drive, const DerivativeOptions& options,
                                           double command_delay_s = 0.0);

struct StlsqOptions {
  // A term is dropped when its share of the target, |coefficient| * rms(term) / rms(target),
  // is below this (the columns are compared on the same scale whatever their units).
  double threshold = 0.02;
  // Ridge weight on the normalized coefficients (PySINDy's STLSQ alpha): keeps nearly collinear
  // terms (r, r/v and v*r at an almost constant speed) from cancelling each other with huge
  // opposite coefficients. 0 gives plain least squares in each round.
  double ridge = 1e-3;
  int max_iterations = 20;
};

struct StlsqResult {
  Eigen::VectorXd coefficients;  // zero for dropped terms
  std::vector<bool> active;
  int iterations = 0;
};

// Plain least squares (column-pivoting QR); with ridge > 0, min |y - theta x|^2 + ridge * rows * |x|^2
// (solved as an augmented least-squares problem).
Eigen::VectorXd least_squares(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y, double ridge = 0.0);
// The reference: the normal equations solved directly (theta^T theta) x = theta^T y.
Eigen::VectorXd least_squares_normal_equations(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y);
StlsqResult stlsq(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y, const StlsqOptions& options);

struct FitMetrics {
  double rmse = 0.0;
  double r2 = 0.0;
  size_t samples = 0;
};
FitMetrics fit_metrics(const Eigen::VectorXd& predicted, const Eigen::VectorXd& actual);

struct SindyOptions {
  DerivativeOptions derivatives;
  StlsqOptions stlsq;
  // The last `holdout` share of every drive is kept out of the fit and scores it.
  double holdout = 0.3;
  std::vector<Term> yaw_rate_library = {Term::kOne, Term::kV,      Term::kR,       Term::kA,      Term::kSteer,
                                        Term::kROverV, Term::kVR, Term::kVSteer, Term::kSteerOverV};
  std::vector<Term> acceleration_library = {Term::kOne, Term::kV, Term::kVSquared, Term::kA,
                                            Term::kAccelError, Term::kR, Term::kSteer};
  double min_speed_mps = 1.0;  // the model's guard for the 1/v terms
  // Command delays tried (s); the one whose yaw-rate fit has the least training error is kept
  // (the truck's steering dead time and lag, which the model's equations cannot express).
  std::vector<double> command_delays_s = {0.0};
};

struct EquationFit {
  std::vector<Term> library;
  StlsqResult result;
  FitMetrics train, holdout;
};

struct Identification {
  TruckModel model;
  EquationFit yaw_rate, acceleration;
  double command_delay_s = 0.0;
  size_t train_rows = 0, holdout_rows = 0;
};

// Evaluates the library on rows: one column per term.
Eigen::MatrixXd library_matrix(const std::vector<RegressionRow>& rows, const std::vector<Term>& library,
                               double min_speed);

// Throws std::invalid_argument when there are too few usable samples.
Identification identify(const std::vector<std::vector<DriveSample>>& drives, const SindyOptions& options);

}  // namespace milepost::control_ekf
