// milepost-yaw-rate-experiment: the paper's yaw-rate comparison (raw ESKF yaw rate, a low-pass
// of it tuned to the Control EKF's noise, the Control EKF) on a simulated highway drive.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "milepost/common/cli.hpp"
#include "milepost/common/config.hpp"
#include "milepost/control_ekf/yaw_rate_experiment.hpp"
#include "milepost/sim/clip.hpp"

namespace milepost::control_ekf {
namespace {

std::string scenario_path(const std::string& name) {
  if (std::filesystem::exists(name)) return name;
  return std::string(MILEPOST_SCENARIOS_DIR) + "/" + name + ".yaml";
}

void row(const char* name, const SignalScore& s) {
  std::printf("| %-22s | %9.4f | %12.4f | %9.4f | %8.1f |\n", name, s.noise_rms * 180.0 / M_PI,
              s.hf_noise_rms * 180.0 / M_PI, s.error_rms * 180.0 / M_PI, s.delay_s * 1e3);
}

int run(int argc, char** argv) {
  cli::ArgParser args("milepost-yaw-rate-experiment",
                      "Compares three yaw-rate signals against the truth on a simulated highway drive: the raw "
                      "ESKF yaw rate (bias-corrected gyro z), a second-order low-pass of it tuned to the Control "
                      "EKF's noise, and the Control EKF. Prints noise and delay, writes a plot.");
  args.option("scenario", "NAME|FILE", "scenario of the catalog or a scenario file", "highway_3")
      .option("speed-kph", "KPH", "target speed", "120")
      .option("length", "M", "drive length, m (0: the scenario's)", "0")
      .option("seed", "N", "simulation and noise seed", "1")
      .option("imu-grade", "GRADE", "navigation, tactical or automotive", "tactical")
      .option("model", "FILE",
              "truck model file; without it the model is identified (SINDy) from drives of the scenario at "
              "--train-speeds with another seed (lane changes included), not the evaluated drive")
      .option("train-speeds", "KPH,...", "speeds of the identification drives", "60,90,110")
      .option("write-model", "FILE", "write the identified model here")
      .option("sindy-window", "S", "Savitzky-Golay window of the identification", "0.4")
      .flag("paper-terms", "identify with the paper's terms only (r/v, v*r, steer; a_cmd-a and a constant)")
      .option("ekf-config", "FILE", "Control EKF settings (the node's 'filter' section keys)")
      .option("set", "KEY=VALUE",
              "override a Control EKF setting (its measurement noises are the ESKF stand-in's, its yaw-rate noise "
              "grows by --extra-gyro-noise)",
              std::nullopt, true)
      .option("plot", "PNG", "plot to write", "yaw_rate_experiment.png")
      .option("extra-gyro-noise", "DEG_S", "white noise added to the raw yaw rate (IMU mount vibration), deg/s", "0")
      .option("high-pass", "HZ", "cutoff of the high-frequency noise figure", "0.5")
      .flag("require-target", "exit 1 unless the Control EKF is >= 80 ms earlier than the low-pass at matched noise");
  if (!args.parse(argc, argv)) return 0;

  sim::Scenario scenario = sim::load_scenario(scenario_path(args.get("scenario")));
  const double kph = args.get_double("speed-kph");
  if (!(kph >= 10.0 && kph <= 120.0)) throw cli::UsageError("--speed-kph: allowed 10 .. 120");
  scenario.speed_kph = kph;
  sim::ClipOptions co;
  co.seed = static_cast<uint64_t>(args.get_int("seed"));
  co.length_m = args.get_double("length");
  if (co.length_m < 0.0) throw cli::UsageError("--length: must be >= 0");
  co.imu_grade = args.get("imu-grade");
  if (co.imu_grade != "navigation" && co.imu_grade != "tactical" && co.imu_grade != "automotive") {
    throw cli::UsageError("--imu-grade: allowed navigation, tactical, automotive");
  }
  YawRateOptions o;
  o.seed = co.seed;
  o.score.high_pass_hz = args.get_double("high-pass");
  if (!(o.score.high_pass_hz > 0.0 && o.score.high_pass_hz < 50.0)) throw cli::UsageError("--high-pass: allowed (0, 50) Hz");
  o.extra_gyro_noise = args.get_double("extra-gyro-noise") * M_PI / 180.0;
  if (!(o.extra_gyro_noise >= 0.0 && o.extra_gyro_noise < 0.5)) throw cli::UsageError("--extra-gyro-noise: allowed 0 .. 28 deg/s");
  o.ekf = config::load<ControlEkfConfig>(args.get_optional("ekf-config").value_or(""), args.get_all("set"));
  TruckModel model;
  if (args.has("model")) {
    model = load_truck_model(args.get("model"));
  } else {
    std::vector<std::vector<DriveSample>> train;
    for (const std::string& text : cli::split(args.get("train-speeds"), ',')) {
      const double v = cli::parse_double(text, "--train-speeds");
      if (!(v >= 20.0 && v <= 120.0)) throw cli::UsageError("--train-speeds: each allowed 20 .. 120");
      sim::Scenario s = scenario;
      s.speed_kph = v;
      sim::ClipOptions tco = co;
      tco.seed = co.seed + 1000;
      const sim::DriveData d = sim::prepare_drive(s, sim::DriveKind::Test, tco);
      train.push_back(drive_samples(d.log));
    }
    SindyOptions so;
    so.derivatives.window_s = args.get_double("sindy-window");
    if (args.has("paper-terms")) {
      so.yaw_rate_library = {Term::kROverV, Term::kVR, Term::kSteer};
      so.acceleration_library = {Term::kAccelError, Term::kOne};
    }
    so.command_delays_s.clear();
    for (int i = 0; i <= 20; ++i) so.command_delays_s.push_back(0.02 * i);
    const Identification id = identify(train, so);
    std::printf("command delay %.2f s\n", id.command_delay_s);
    model = id.model;
    std::printf("identified from %zu drives (%s km/h), %zu samples; held-out: r_dot RMSE %.5f R^2 %.3f, "
                "a_dot RMSE %.5f R^2 %.3f\n",
                train.size(), args.get("train-speeds").c_str(), id.train_rows + id.holdout_rows, id.yaw_rate.holdout.rmse,
                id.yaw_rate.holdout.r2, id.acceleration.holdout.rmse, id.acceleration.holdout.r2);
    for (const ModelTerm& t : model.yaw_rate.terms) std::printf("  r_dot += %+.6g * %s\n", t.coefficient, term_name(t.term).c_str());
    for (const ModelTerm& t : model.acceleration.terms) std::printf("  a_dot += %+.6g * %s\n", t.coefficient, term_name(t.term).c_str());
  }
  if (args.has("write-model")) save_truck_model(model, args.get("write-model"));

  // The test drive: it changes lanes twice; the road's curves do the rest.
  const sim::DriveData drive = sim::prepare_drive(scenario, sim::DriveKind::Test, co);
  const YawRateResult r = run_yaw_rate_experiment(drive.log, drive.imu, model, o);

  std::printf("scenario %s at %.0f km/h, %.0f s, IMU %s, seed %llu\n", scenario.name.c_str(), kph, r.t.back(),
              co.imu_grade.c_str(), static_cast<unsigned long long>(co.seed));
  std::printf("ESKF stand-in noise (Gauss-Markov, tau %.2f s): position %.3f m, speed %.3f m/s, heading %.3f deg\n",
              o.eskf_noise.correlation_s, o.eskf_noise.position_sigma_m, o.eskf_noise.speed_sigma_mps,
              o.eskf_noise.heading_sigma_rad * 180.0 / M_PI);
  if (o.extra_gyro_noise > 0.0) std::printf("raw yaw rate with %.3f deg/s extra white noise\n", o.extra_gyro_noise * 180.0 / M_PI);
  std::printf("low-pass cutoff %.3f Hz (%s)\n", r.low_pass_cutoff_hz,
              r.low_pass_matched ? "matched to the Control EKF's noise" : "no cutoff reached the Control EKF's noise; the quietest");
  std::printf("| signal                 | noise RMS | HF noise RMS | error RMS | delay ms |\n");
  std::printf("|------------------------|-----------|--------------|-----------|----------|\n");
  row("raw ESKF (gyro z)", r.raw_score);
  row("2nd-order low-pass", r.low_pass_score);
  row("Control EKF", r.ekf_score);
  std::printf("(deg/s; noise = signal minus the truth shifted by the delay; HF = its part above %.2f Hz; error = "
              "signal minus the truth unshifted; delay = lag of the cross-correlation peak)\n",
              o.score.high_pass_hz);
  // The low-pass is tuned to the Control EKF's noise (the highest cutoff of the grid whose noise is
  // at most the Control EKF's), so "no noisier" means matched to within the grid's step (2%).
  const double gain_ms = (r.low_pass_score.delay_s - r.ekf_score.delay_s) * 1e3;
  const bool matched = r.low_pass_matched && r.ekf_score.noise_rms <= 1.02 * r.low_pass_score.noise_rms;
  const bool met = matched && gain_ms >= 80.0;
  std::printf("Control EKF delay %.1f ms less than the low-pass; noise %s the low-pass's: target (>= 80 ms at matched "
              "noise) %s\n",
              gain_ms, matched ? "matched to" : "above, even at the highest cutoff, that of", met ? "met" : "NOT met");
  const std::string plot = args.get("plot");
  if (!plot.empty()) {
    plot_yaw_rate(r, plot,
                  "yaw rate at " + cli::split(std::to_string(kph), '.')[0] + " km/h, " + scenario.name + " (test drive)");
    std::printf("wrote %s\n", plot.c_str());
  }
  return (args.has("require-target") && !met) ? 1 : 0;
}

}  // namespace
}  // namespace milepost::control_ekf

int main(int argc, char** argv) {
  return milepost::cli::run_main("milepost-yaw-rate-experiment",
                                 [&] { return milepost::control_ekf::run(argc, argv); });
}
