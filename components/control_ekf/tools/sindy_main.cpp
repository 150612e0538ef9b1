// milepost-sindy: identifies the Control EKF's truck model from recorded normal driving
// (DESIGN.md section 4) and writes the model file the node reads.
#include <cstdio>
#include <iostream>

#include "milepost/common/cli.hpp"
#include "milepost/control_ekf/drive_io.hpp"
#include "milepost/control_ekf/sindy.hpp"

namespace milepost::control_ekf {
namespace {

std::vector<Term> parse_library(const std::string& text, const std::string& option) {
  std::vector<Term> out;
  for (const std::string& name : cli::split(text, ',')) {
    Term t;
    if (!parse_term(name, &t)) {
      throw cli::UsageError("--" + option + ": unknown term '" + name + "'; known terms: " + term_catalog());
    }
    out.push_back(t);
  }
  if (out.empty()) throw cli::UsageError("--" + option + ": needs at least one term");
  return out;
}

std::string library_text(const std::vector<Term>& library) {
  std::string s;
  for (Term t : library) s += (s.empty() ? "" : ",") + term_name(t);
  return s;
}

void print_equation(const char* name, const EquationFit& fit) {
  std::printf("%s:\n", name);
  for (size_t j = 0; j < fit.library.size(); ++j) {
    const bool kept = fit.result.active[j];
    std::printf("  %-9s %s", term_name(fit.library[j]).c_str(), kept ? "kept   " : "removed");
    if (kept) std::printf(" %+.6g", fit.result.coefficients[static_cast<Eigen::Index>(j)]);
    std::printf("\n");
  }
  std::printf("  fit: train RMSE %.6g, R^2 %.4f (%zu samples); held-out RMSE %.6g, R^2 %.4f (%zu samples)\n",
              fit.train.rmse, fit.train.r2, fit.train.samples, fit.holdout.rmse, fit.holdout.r2,
              fit.holdout.samples);
}

int run(int argc, char** argv) {
  const SindyOptions defaults;
  cli::ArgParser args("milepost-sindy",
                      "Identifies the Control EKF truck model (r_dot, a_dot) from recorded normal driving by "
                      "sequentially thresholded least squares (SINDy) and writes the model file.");
  args.option("drive", "FILE.mcap", "a recording with the commands and the state topic (repeatable)", std::nullopt, true)
      .option("out", "MODEL.yaml", "model file to write")
      .option("state-topic", "TOPIC", "state topic: GroundTruth or Pva messages", "/ground_truth/pose")
      .option("command-topic", "TOPIC", "command topic (VehicleCommand)", "/vehicle/command")
      .option("holdout", "SHARE", "last share of every drive kept out of the fit, for scoring", "0.3")
      .option("threshold", "SHARE", "drop a term whose share of the target's RMS is below this",
              std::to_string(defaults.stlsq.threshold))
      .option("ridge", "ALPHA", "ridge weight on the normalized coefficients (0: plain least squares)",
              std::to_string(defaults.stlsq.ridge))
      .option("window", "SECONDS", "Savitzky-Golay window for the derivatives", std::to_string(defaults.derivatives.window_s))
      .option("degree", "N", "Savitzky-Golay polynomial degree (>= 2)", std::to_string(defaults.derivatives.degree))
      .option("min-speed", "MPS", "samples below this speed are not used", std::to_string(defaults.derivatives.min_speed_mps))
      .option("yaw-library", "TERMS", "candidate terms for r_dot, comma separated", library_text(defaults.yaw_rate_library))
      .option("accel-library", "TERMS", "candidate terms for a_dot, comma separated",
              library_text(defaults.acceleration_library))
      .epilog("terms: " + term_catalog() +
              "\n\nexample:\n  milepost-sindy --drive a/test.mcap --drive b/test.mcap --out truck.yaml\n"
              "  milepost-sindy --drive run.mcap --state-topic /localization/eskf --out truck.yaml");
  if (!args.parse(argc, argv)) return 0;
  const std::vector<std::string> drives = args.get_all("drive");
  if (drives.empty()) throw cli::UsageError("--drive: at least one recording is needed");
  if (!args.has("out")) throw cli::UsageError("--out: the model file to write is needed");
  SindyOptions o;
  o.holdout = args.get_double("holdout");
  if (!(o.holdout >= 0.0 && o.holdout < 1.0)) throw cli::UsageError("--holdout: must be in [0, 1)");
  o.stlsq.threshold = args.get_double("threshold");
  if (!(o.stlsq.threshold >= 0.0 && o.stlsq.threshold < 1.0)) throw cli::UsageError("--threshold: must be in [0, 1)");
  o.stlsq.ridge = args.get_double("ridge");
  if (!(o.stlsq.ridge >= 0.0 && o.stlsq.ridge <= 10.0)) throw cli::UsageError("--ridge: must be in [0, 10]");
  o.derivatives.window_s = args.get_double("window");
  if (!(o.derivatives.window_s > 0.02 && o.derivatives.window_s <= 10.0)) throw cli::UsageError("--window: must be in (0.02, 10] s");
  o.derivatives.degree = static_cast<int>(args.get_int("degree"));
  if (o.derivatives.degree < 2 || o.derivatives.degree > 6) throw cli::UsageError("--degree: must be 2 .. 6");
  o.derivatives.min_speed_mps = args.get_double("min-speed");
  if (!(o.derivatives.min_speed_mps >= 0.5)) throw cli::UsageError("--min-speed: must be >= 0.5 m/s");
  o.yaw_rate_library = parse_library(args.get("yaw-library"), "yaw-library");
  o.acceleration_library = parse_library(args.get("accel-library"), "accel-library");

  DriveReadOptions ro;
  ro.state_topic = args.get("state-topic");
  ro.command_topic = args.get("command-topic");
  std::vector<std::vector<DriveSample>> data;
  for (const std::string& f : drives) {
    data.push_back(read_drive(f, ro));
    std::printf("%s: %zu samples\n", f.c_str(), data.back().size());
  }
  Identification id;
  try {
    id = identify(data, o);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  print_equation("r_dot (yaw acceleration, rad/s^2)", id.yaw_rate);
  print_equation("a_dot (jerk, m/s^3)", id.acceleration);
  std::printf("paper weights: w1 %.6g, w2 %.6g, w3 %.6g, w4 %.6g\n", id.model.w1(), id.model.w2(), id.model.w3(),
              id.model.w4());
  save_truck_model(id.model, args.get("out"));
  std::printf("wrote %s\n", args.get("out").c_str());
  return 0;
}

}  // namespace
}  // namespace milepost::control_ekf

int main(int argc, char** argv) {
  return milepost::cli::run_main("milepost-sindy", [&] { return milepost::control_ekf::run(argc, argv); });
}
