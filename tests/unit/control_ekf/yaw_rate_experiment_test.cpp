// The yaw-rate experiment's measuring tools (filters, delay, noise) and the experiment itself on a
// simulated highway drive at 120 km/h; identification on simulated drives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "milepost/control_ekf/yaw_rate_experiment.hpp"
#include "milepost/sim/clip.hpp"
#include "scratch_dir.hpp"

namespace milepost::control_ekf {
namespace {

constexpr double kFs = 100.0, kDt = 0.01;

std::vector<double> band_limited(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> w(n);
  for (double& v : w) v = g(rng);
  return low_pass(low_pass(w, 0.5, kFs), 0.5, kFs);
}

TEST(Biquad, LowPassPassesDcAndStopsHighFrequencies) {
  std::vector<double> dc(500, 2.0), hf(2000);
  for (size_t i = 0; i < hf.size(); ++i) hf[i] = std::sin(2 * M_PI * 20.0 * i * kDt);
  EXPECT_NEAR(low_pass(dc, 1.0, kFs).back(), 2.0, 1e-9);
  const std::vector<double> y = low_pass(hf, 1.0, kFs);
  double peak = 0.0;
  for (size_t i = 1000; i < y.size(); ++i) peak = std::max(peak, std::abs(y[i]));
  EXPECT_LT(peak, 0.01);  // 20 Hz through a 1 Hz second-order filter: about (1/20)^2
}

TEST(CorrelationDelay, RecoversAKnownShift) {
  const std::vector<double> truth = band_limited(6000, 1);
  std::vector<double> late(truth.size());
  for (size_t i = 0; i < truth.size(); ++i) late[i] = i >= 12 ? truth[i - 12] : truth[0];
  EXPECT_NEAR(correlation_delay(late, truth, kDt, 0.5), 0.12, 0.002);
  EXPECT_NEAR(correlation_delay(truth, late, kDt, 0.5), -0.12, 0.002);
}

TEST(CorrelationDelay, LowPassDelayMatchesTheButterworthGroupDelay) {
  const std::vector<double> truth = band_limited(20000, 2);
  const double fc = 2.0;
  const double group_delay = std::sqrt(2.0) / (2 * M_PI * fc);  // second-order Butterworth at DC
  EXPECT_NEAR(correlation_delay(low_pass(truth, fc, kFs), truth, kDt, 0.5), group_delay, 0.1 * group_delay);
}

TEST(ScoreSignal, NoiseIsTheResidualAfterTheDelayIsRemoved) {
  const std::vector<double> truth = band_limited(20000, 3);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<double> s(truth.size());
  for (size_t i = 0; i < truth.size(); ++i) s[i] = (i >= 5 ? truth[i - 5] : truth[0]) + g(rng);
  const SignalScore sc = score_signal(s, truth, kDt, ScoreOptions{});
  EXPECT_NEAR(sc.delay_s, 0.05, 0.002);
  EXPECT_NEAR(sc.noise_rms, 0.01, 0.001);
  EXPECT_GT(sc.error_rms, sc.noise_rms);
}

sim::Scenario highway(double kph) {
  sim::Scenario s = sim::load_scenario(std::string(MILEPOST_SCENARIOS_DIR) + "/highway_3.yaml");
  s.speed_kph = kph;
  return s;
}

// Measured: held-out r_dot R^2 0.49 and a_dot R^2 0.11 from 2 km mapping drives at 60, 90 and
// 120 km/h (the truck's lateral-velocity and actuator dynamics are not in the model's terms).
TEST(SindyOnSimulatedDrives, HeldOutFitExplainsPartOfTheYawDynamics) {
  sim::ClipOptions co;
  co.length_m = 2000.0;
  std::vector<std::vector<DriveSample>> drives;
  for (double kph : {60.0, 90.0, 120.0}) {
    drives.push_back(drive_samples(sim::prepare_drive(highway(kph), sim::DriveKind::Mapping, co).log));
  }
  const Identification id = identify(drives, SindyOptions{});
  std::printf("held-out r_dot RMSE %.5f R^2 %.3f, a_dot RMSE %.5f R^2 %.3f\n", id.yaw_rate.holdout.rmse,
              id.yaw_rate.holdout.r2, id.acceleration.holdout.rmse, id.acceleration.holdout.r2);
  EXPECT_GT(id.yaw_rate.holdout.r2, 0.25);
  EXPECT_GT(id.acceleration.holdout.r2, 0.0);
  EXPECT_GT(id.model.w3(), 0.0);  // left steering turns left
  // Stable yaw at highway speed: r_dot's derivative by r is negative.
  TermGradient g;
  id.model.yaw_rate.value(TermInputs{33.0, 0.0, 0.0, 0.0, 0.0}, id.model.min_speed_mps, &g);
  EXPECT_LT(g.r, 0.0);
}

// The paper's experiment at 120 km/h with the model identified on other drives (the committed
// model file). Measured: raw 0.029 deg/s noise at 0 ms, low-pass matched at 0.0156 deg/s and
// 14.7 ms, Control EKF 0.0158 deg/s at 6.7 ms (it measures r by the gyro and predicts it by the
// model and the commands).
TEST(YawRateExperiment, ScoresThreeSignalsOnAHighwayDriveAt120Kph) {
  sim::ClipOptions co;
  const sim::DriveData d = sim::prepare_drive(highway(120.0), sim::DriveKind::Test, co);
  const TruckModel model = load_truck_model(std::string(MILEPOST_CONTROL_EKF_MODELS_DIR) + "/sim_truck.yaml");
  const YawRateResult r = run_yaw_rate_experiment(d.log, d.imu, model, YawRateOptions{});
  ASSERT_EQ(r.t.size(), r.truth.size());
  // The raw gyro has no delay and its white noise (0.0005 rad/s).
  EXPECT_LT(std::abs(r.raw_score.delay_s), 0.03);
  EXPECT_NEAR(r.raw_score.noise_rms, 0.0005, 0.0002);
  // The low-pass is never noisier than the raw signal and lags it.
  EXPECT_LE(r.low_pass_score.noise_rms, r.raw_score.noise_rms);
  EXPECT_GT(r.low_pass_score.delay_s, r.raw_score.delay_s);
  // The Control EKF is quieter than the raw gyro, under 30 ms late, and earlier than the
  // low-pass that is as quiet as it.
  EXPECT_LT(r.ekf_score.noise_rms, 0.7 * r.raw_score.noise_rms);
  EXPECT_LT(r.ekf_score.error_rms, r.raw_score.error_rms);
  EXPECT_LT(r.ekf_score.delay_s, 0.03);
  ASSERT_TRUE(r.low_pass_matched);
  EXPECT_LT(r.ekf_score.delay_s, r.low_pass_score.delay_s);
  const test::ScratchDir dir("milepost_yaw_rate_test");
  const std::string png = dir.file("yaw_rate.png");
  plot_yaw_rate(r, png, "test");
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
}

// The paper's regime: a raw yaw rate as noisy as a vibrating truck's IMU (1 deg/s white noise
// added), the filter told so. Measured: low-pass matched at 0.130 deg/s and 271 ms, Control EKF
// 0.130 deg/s at 68 ms, 203 ms earlier. The test holds 80 ms less delay at matched noise.
TEST(YawRateExperiment, WithANoisyGyroTheControlEkfLeadsTheMatchedLowPass) {
  sim::ClipOptions co;
  const sim::DriveData d = sim::prepare_drive(highway(120.0), sim::DriveKind::Test, co);
  const TruckModel model = load_truck_model(std::string(MILEPOST_CONTROL_EKF_MODELS_DIR) + "/sim_truck.yaml");
  YawRateOptions o;
  o.extra_gyro_noise = 1.0 * M_PI / 180.0;
  const YawRateResult r = run_yaw_rate_experiment(d.log, d.imu, model, o);
  ASSERT_TRUE(r.low_pass_matched);
  EXPECT_LE(r.low_pass_score.noise_rms, r.ekf_score.noise_rms);
  EXPECT_LE(r.ekf_score.noise_rms, 1.02 * r.low_pass_score.noise_rms);
  EXPECT_GE(r.low_pass_score.delay_s - r.ekf_score.delay_s, 0.08);
  EXPECT_LT(r.ekf_score.delay_s, 0.1);
  std::printf("vibrating gyro: low-pass %.4f deg/s at %.0f ms, Control EKF %.4f deg/s at %.0f ms\n",
              r.low_pass_score.noise_rms * 180.0 / M_PI, 1e3 * r.low_pass_score.delay_s,
              r.ekf_score.noise_rms * 180.0 / M_PI, 1e3 * r.ekf_score.delay_s);
}

}  // namespace
}  // namespace milepost::control_ekf
