#include "milepost/control_ekf/truck_model.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "milepost/common/config.hpp"

namespace milepost::control_ekf {
namespace {

const std::array<std::string, kTermCount>& names() {
  static const std::array<std::string, kTermCount> n = {"1",     "v",       "r",   "a",       "steer", "a_cmd-a",
                                                        "r/v",   "v*r",     "v*steer", "steer/v", "v^2"};
  return n;
}

constexpr const char* kFormat = "milepost-truck-model";
constexpr int kVersion = 1;

// 1 / max(v, min_speed) and its derivative by v.
void inverse_speed(double v, double min_speed, double* inv, double* d_inv) {
  if (v > min_speed) {
    *inv = 1.0 / v;
    *d_inv = -1.0 / (v * v);
  } else {
    *inv = 1.0 / min_speed;
    *d_inv = 0.0;
  }
}

std::string number(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

void read_equation(const YAML::Node& node, const std::string& file, const std::string& key, ModelEquation* eq) {
  if (!node.IsMap()) {
    throw config::ConfigError(file, node.Mark().line + 1, key, "must be a map of term: coefficient");
  }
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key_node = it->first;
    const YAML::Node value = it->second;
    const std::string name = key_node.Scalar();
    Term t;
    if (!parse_term(name, &t)) {
      throw config::ConfigError(file, key_node.Mark().line + 1, key + "." + name,
                                "unknown term; known terms: " + term_catalog());
    }
    double c = 0.0;
    if (!value.IsScalar() || !YAML::convert<double>::decode(value, c) || !std::isfinite(c)) {
      throw config::ConfigError(file, value.Mark().line + 1, key + "." + name, "must be a finite number");
    }
    if (eq->coefficient(t) != 0.0) {
      throw config::ConfigError(file, key_node.Mark().line + 1, key + "." + name, "term given twice");
    }
    eq->terms.push_back({t, c});
  }
}

void write_equation(std::ostringstream& o, const char* key, const char* comment, const ModelEquation& eq) {
  o << key << ":    # " << comment << "\n";
  if (eq.terms.empty()) {
    o << "  {}\n";
    return;
  }
  for (const ModelTerm& t : eq.terms) o << "  \"" << term_name(t.term) << "\": " << number(t.coefficient) << "\n";
}

}  // namespace

const std::string& term_name(Term t) { return names()[static_cast<size_t>(t)]; }

bool parse_term(const std::string& name, Term* out) {
  for (int i = 0; i < kTermCount; ++i) {
    if (names()[static_cast<size_t>(i)] == name) {
      *out = static_cast<Term>(i);
      return true;
    }
  }
  return false;
}

std::string term_catalog() {
  std::string s;
  for (const auto& n : names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

double term_value(Term t, const TermInputs& in, double min_speed) {
  double inv = 0.0, d_inv = 0.0;
  switch (t) {
    case Term::kOne: return 1.0;
    case Term::kV: return in.v;
    case Term::kR: return in.r;
    case Term::kA: return in.a;
    case Term::kSteer: return in.steer;
    case Term::kAccelError: return in.a_cmd - in.a;
    case Term::kROverV: inverse_speed(in.v, min_speed, &inv, &d_inv); return in.r * inv;
    case Term::kVR: return in.v * in.r;
    case Term::kVSteer: return in.v * in.steer;
    case Term::kSteerOverV: inverse_speed(in.v, min_speed, &inv, &d_inv); return in.steer * inv;
    case Term::kVSquared: return in.v * in.v;
    case Term::kCount: break;
  }
  return 0.0;
}

TermGradient term_gradient(Term t, const TermInputs& in, double min_speed) {
  TermGradient g;
  double inv = 0.0, d_inv = 0.0;
  switch (t) {
    case Term::kOne: break;
    case Term::kV: g.v = 1.0; break;
    case Term::kR: g.r = 1.0; break;
    case Term::kA: g.a = 1.0; break;
    case Term::kSteer: g.steer = 1.0; break;
    case Term::kAccelError: g.a_cmd = 1.0; g.a = -1.0; break;
    case Term::kROverV:
      inverse_speed(in.v, min_speed, &inv, &d_inv);
      g.r = inv;
      g.v = in.r * d_inv;
      break;
    case Term::kVR: g.v = in.r; g.r = in.v; break;
    case Term::kVSteer: g.v = in.steer; g.steer = in.v; break;
    case Term::kSteerOverV:
      inverse_speed(in.v, min_speed, &inv, &d_inv);
      g.steer = inv;
      g.v = in.steer * d_inv;
      break;
    case Term::kVSquared: g.v = 2.0 * in.v; break;
    case Term::kCount: break;
  }
  return g;
}

double ModelEquation::value(const TermInputs& in, double min_speed) const {
  double sum = 0.0;
  for (const ModelTerm& t : terms) sum += t.coefficient * term_value(t.term, in, min_speed);
  return sum;
}

double ModelEquation::value(const TermInputs& in, double min_speed, TermGradient* gradient) const {
  double sum = 0.0;
  TermGradient g;
  for (const ModelTerm& t : terms) {
    sum += t.coefficient * term_value(t.term, in, min_speed);
    const TermGradient tg = term_gradient(t.term, in, min_speed);
    g.v += t.coefficient * tg.v;
    g.r += t.coefficient * tg.r;
    g.a += t.coefficient * tg.a;
    g.steer += t.coefficient * tg.steer;
    g.a_cmd += t.coefficient * tg.a_cmd;
  }
  if (gradient) *gradient = g;
  return sum;
}

double ModelEquation::coefficient(Term t) const {
  for (const ModelTerm& m : terms) {
    if (m.term == t) return m.coefficient;
  }
  return 0.0;
}

TruckModel TruckModel::paper(double w1, double w2, double w3, double w4) {
  TruckModel m;
  m.yaw_rate.terms = {{Term::kROverV, w1}, {Term::kVR, w2}, {Term::kSteer, w3}};
  m.acceleration.terms = {{Term::kAccelError, w4}};
  return m;
}

TruckModel parse_truck_model(const std::string& text, const std::string& name) {
  const YAML::Node root = config::parse_yaml(text, name);
  if (!root.IsMap()) throw config::ConfigError(name, root.Mark().line + 1, "(top level)", "must be a map of keys");
  TruckModel m;
  bool have_format = false, have_yaw = false, have_accel = false;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const YAML::Node key_node = it->first;
    const YAML::Node v = it->second;
    const std::string key = key_node.Scalar();
    const int line = v.Mark().line + 1;
    if (key == "format") {
      if (!v.IsScalar() || v.Scalar() != kFormat) {
        throw config::ConfigError(name, line, key, std::string("must be '") + kFormat + "'");
      }
      have_format = true;
    } else if (key == "version") {
      int ver = 0;
      if (!v.IsScalar() || !YAML::convert<int>::decode(v, ver) || ver != kVersion) {
        throw config::ConfigError(name, line, key, "unsupported version, this build reads version " + std::to_string(kVersion));
      }
    } else if (key == "min_speed_mps") {
      double s = 0.0;
      if (!v.IsScalar() || !YAML::convert<double>::decode(v, s) || !(s >= 0.1 && s <= 50.0)) {
        throw config::ConfigError(name, line, key, "must be a number in 0.1 .. 50");
      }
      m.min_speed_mps = s;
    } else if (key == "command_delay_s") {
      double d = 0.0;
      if (!v.IsScalar() || !YAML::convert<double>::decode(v, d) || !(d >= 0.0 && d <= 2.0)) {
        throw config::ConfigError(name, line, key, "must be a number in 0 .. 2");
      }
      m.command_delay_s = d;
    } else if (key == "yaw_rate") {
      read_equation(v, name, key, &m.yaw_rate);
      have_yaw = true;
    } else if (key == "acceleration") {
      read_equation(v, name, key, &m.acceleration);
      have_accel = true;
    } else if (key == "fit") {
      if (!v.IsMap()) throw config::ConfigError(name, line, key, "must be a map");
      YAML::Emitter e;
      e << v;
      m.fit_yaml = e.c_str();
    } else {
      throw config::ConfigError(name, key_node.Mark().line + 1, key,
                                "unknown key; known keys: format, version, min_speed_mps, command_delay_s, yaw_rate, acceleration, fit");
    }
  }
  if (!have_format) throw config::ConfigError(name, 0, "format", std::string("missing; a model file starts with 'format: ") + kFormat + "'");
  if (!have_yaw) throw config::ConfigError(name, 0, "yaw_rate", "missing (the r_dot equation)");
  if (!have_accel) throw config::ConfigError(name, 0, "acceleration", "missing (the a_dot equation)");
  return m;
}

TruckModel load_truck_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw config::ConfigError(path, 0, "(file)", "cannot open the truck model file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_truck_model(text.str(), path);
}

std::string truck_model_yaml(const TruckModel& model) {
  std::ostringstream o;
  o << "# Control EKF truck model (DESIGN.md section 4); milepost-sindy writes it.\n";
  o << "format: " << kFormat << "\nversion: " << kVersion << "\n";
  o << "min_speed_mps: " << number(model.min_speed_mps) << "\n";
  o << "command_delay_s: " << number(model.command_delay_s) << "\n";
  write_equation(o, "yaw_rate", "r_dot = sum of coefficient * term, rad/s^2", model.yaw_rate);
  write_equation(o, "acceleration", "a_dot = sum of coefficient * term, m/s^3", model.acceleration);
  if (!model.fit_yaml.empty()) {
    const YAML::Node fit = YAML::Load(model.fit_yaml);
    YAML::Node root;
    root["fit"] = fit;
    YAML::Emitter e;
    e << root;
    o << e.c_str() << "\n";
  }
  return o.str();
}

void save_truck_model(const TruckModel& model, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  out << truck_model_yaml(model);
  if (!out) throw std::runtime_error("cannot write the truck model file " + path);
}

}  // namespace milepost::control_ekf
