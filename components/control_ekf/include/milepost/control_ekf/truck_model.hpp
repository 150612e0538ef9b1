#pragma once
// The Control EKF's truck model (DESIGN.md section 4, the paper's model in our frame, yaw
// counter-clockwise from east):
//
//   r_dot = (w1 / v + w2 v) r + w3 steer          a_dot = w4 (a_cmd - a)
//
// Each of the two equations is a sum of terms from one catalog (the SINDy library), so a model
// identified with extra terms (a constant, a v*steer term, ...) runs in the filter unchanged; the
// paper's four weights are the coefficients of "r/v", "v*r", "steer" and "a_cmd-a".
//
// Model file (YAML, written by milepost-sindy):
//
//   format: milepost-truck-model
//   version: 1
//   min_speed_mps: 1.0     # below this the 1/v terms use this speed (they are singular at 0)
//   command_delay_s: 0.2   # the commands act this long after their stamp
//   yaw_rate:              # r_dot = sum of coefficient * term
//     r/v: -48.2
//     steer: 4.1
//   acceleration:          # a_dot = sum of coefficient * term
//     a_cmd-a: 1.9
//   fit: {...}             # optional: how the model was identified (kept, not used)
#include <array>
#include <string>
#include <vector>

namespace milepost::control_ekf {

// What a term is built from: the filter's speed, yaw rate and acceleration, and the inputs.
struct TermInputs {
  double v = 0.0;      // m/s
  double r = 0.0;      // rad/s
  double a = 0.0;      // m/s^2
  double steer = 0.0;  // steering command, rad (road wheel, left positive)
  double a_cmd = 0.0;  // acceleration command, m/s^2
};

// Partial derivatives of a term (or of a whole equation) by v, r, a, steer and a_cmd.
struct TermGradient {
  double v = 0.0, r = 0.0, a = 0.0, steer = 0.0, a_cmd = 0.0;
};

enum class Term {
  kOne,
  kV,
  kR,
  kA,
  kSteer,
  kAccelError,  // a_cmd - a
  kROverV,      // r / v  (w1)
  kVR,          // v * r  (w2)
  kVSteer,
  kSteerOverV,
  kVSquared,
  kCount
};

constexpr int kTermCount = static_cast<int>(Term::kCount);

// "1", "v", "r", "a", "steer", "a_cmd-a", "r/v", "v*r", "v*steer", "steer/v", "v^2".
const std::string& term_name(Term t);
// false when `name` is not in the catalog.
bool parse_term(const std::string& name, Term* out);
std::string term_catalog();  // the names, comma separated

// Value of a term; `min_speed` guards the 1/v terms (v below it is taken as min_speed there).
double term_value(Term t, const TermInputs& in, double min_speed);
TermGradient term_gradient(Term t, const TermInputs& in, double min_speed);

struct ModelTerm {
  Term term = Term::kOne;
  double coefficient = 0.0;
};

// One equation: x_dot = sum of coefficient * term.
struct ModelEquation {
  std::vector<ModelTerm> terms;
  double value(const TermInputs& in, double min_speed) const;
  // Value and gradient in one pass (the filter's Jacobian).
  double value(const TermInputs& in, double min_speed, TermGradient* gradient) const;
  double coefficient(Term t) const;  // 0 when the term is absent
};

struct TruckModel {
  ModelEquation yaw_rate;      // r_dot
  ModelEquation acceleration;  // a_dot
  double min_speed_mps = 1.0;
  // The commands act this long after their stamp (the truck's steering dead time and actuator
  // lag, seen as one delay); the filter holds each command back by it.
  double command_delay_s = 0.0;
  // Free-form record of how the model was identified (written and read back verbatim as YAML).
  std::string fit_yaml;

  // The paper's four-weight model.
  static TruckModel paper(double w1, double w2, double w3, double w4);
  double w1() const { return yaw_rate.coefficient(Term::kROverV); }
  double w2() const { return yaw_rate.coefficient(Term::kVR); }
  double w3() const { return yaw_rate.coefficient(Term::kSteer); }
  double w4() const { return acceleration.coefficient(Term::kAccelError); }

  double r_dot(const TermInputs& in) const { return yaw_rate.value(in, min_speed_mps); }
  double a_dot(const TermInputs& in) const { return acceleration.value(in, min_speed_mps); }
};

// Reads a model file; throws config::ConfigError naming the file, the line and the key for a
// missing file, bad YAML, an unknown key or term, or a value that is not a finite number.
TruckModel load_truck_model(const std::string& path);
// Parses model YAML text; `name` is used in error messages.
TruckModel parse_truck_model(const std::string& text, const std::string& name);
std::string truck_model_yaml(const TruckModel& model);
// Writes the file; throws std::runtime_error when it cannot.
void save_truck_model(const TruckModel& model, const std::string& path);

}  // namespace milepost::control_ekf
