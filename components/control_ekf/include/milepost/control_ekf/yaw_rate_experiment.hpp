#pragma once
// The paper's yaw-rate experiment: three yaw-rate signals for downstream control against the
// truth on a simulated highway drive,
//   raw       the ESKF's yaw rate: the IMU's bias-corrected gyro z (here the simulated gyro with
//             its true bias removed, i.e. a perfect bias estimate),
//   low-pass  a second-order Butterworth low-pass of the raw signal, its cutoff tuned so that its
//             noise equals the Control EKF's,
//   Control EKF  fed the commands and an ESKF stand-in: the true position, speed and heading plus
//             noise at the ESKF's levels (first-order Gauss-Markov, correlated over a LiDAR period),
// each scored by its effective delay (lag of the cross-correlation peak with the truth) and its
// noise (RMS of the signal minus the truth shifted by that delay).
#include <cstdint>
#include <string>
#include <vector>

#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/sindy.hpp"
#include "milepost/control_ekf/truck_model.hpp"

namespace milepost::sim {
struct DriveLog;
struct ImuSample;
}  // namespace milepost::sim

namespace milepost::control_ekf {

// Direct form II transposed biquad, Butterworth (Q = 1/sqrt(2)), bilinear transform with
// pre-warping.
class Biquad {
 public:
  static Biquad low_pass(double cutoff_hz, double sample_hz);
  static Biquad high_pass(double cutoff_hz, double sample_hz);
  double step(double x);
  void reset(double x);  // steady state at a constant input x

 private:
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  double z1_ = 0, z2_ = 0;
};

std::vector<double> low_pass(const std::vector<double>& x, double cutoff_hz, double sample_hz);
// Forward then backward: no phase shift.
std::vector<double> zero_phase_high_pass(const std::vector<double>& x, double cutoff_hz, double sample_hz);

// Lag (s, positive: the signal comes later) of the peak of the cross-correlation of the
// mean-removed signals over |lag| <= max_lag_s, refined to a fraction of a sample by a parabola.
double correlation_delay(const std::vector<double>& signal, const std::vector<double>& truth, double dt,
                         double max_lag_s);

struct SignalScore {
  double delay_s = 0.0;
  double noise_rms = 0.0;     // RMS of signal(t) - truth(t - delay)
  double hf_noise_rms = 0.0;  // the same residual above high_pass_hz (zero-phase high-pass)
  double error_rms = 0.0;     // RMS of signal(t) - truth(t): what control sees
};

struct ScoreOptions {
  double max_lag_s = 0.5;
  double high_pass_hz = 0.5;
  double skip_start_s = 5.0;  // filters settle
  double skip_end_s = 1.0;
};

// Scores a signal sampled on the truth's uniform grid (spacing dt).
SignalScore score_signal(const std::vector<double>& signal, const std::vector<double>& truth, double dt,
                         const ScoreOptions& options);

struct EskfNoise {
  double position_sigma_m = 0.03;
  double speed_sigma_mps = 0.02;
  double heading_sigma_rad = 0.05 * M_PI / 180.0;
  double correlation_s = 0.1;  // Gauss-Markov time constant
};

struct YawRateOptions {
  EskfNoise eskf_noise;
  ControlEkfConfig ekf;
  ScoreOptions score;
  uint64_t seed = 1;
  // White noise added to the raw yaw rate (rad/s): vibration of a real truck's IMU mount, which
  // the simulated IMU does not have. The Control EKF measures r by the raw yaw rate and is told
  // so: its yaw_rate_sigma_radps grows by this noise, and its position, speed, heading and course
  // noises are eskf_noise's (see run_yaw_rate_experiment).
  double extra_gyro_noise = 0.0;
  // Low-pass cutoffs searched (log-spaced) for the one that matches the Control EKF's noise.
  double min_cutoff_hz = 0.05, max_cutoff_hz = 20.0;
  int cutoff_steps = 240;
};

struct YawRateResult {
  std::vector<double> t;  // s from the start
  std::vector<double> truth, raw, low_pass, ekf;
  SignalScore raw_score, low_pass_score, ekf_score;
  double low_pass_cutoff_hz = 0.0;
  bool low_pass_matched = false;  // false: no cutoff reached the Control EKF's noise (the quietest was taken)
};

// A simulated drive as identification data: speed and yaw rate from the truth (body frame), the
// VCU commands held to each truth stamp.
std::vector<DriveSample> drive_samples(const sim::DriveLog& log);

// Runs the three signals over a drive: `log` from sim::simulate_drive, `imu` from
// sim::simulate_imu of the same truth.
YawRateResult run_yaw_rate_experiment(const sim::DriveLog& log, const std::vector<sim::ImuSample>& imu,
                                      const TruckModel& model, const YawRateOptions& options);

// The four traces over time (whole drive above, a zoom on the largest yaw-rate change below).
// Throws std::runtime_error when the PNG cannot be written.
void plot_yaw_rate(const YawRateResult& result, const std::string& png_path, const std::string& title);

}  // namespace milepost::control_ekf
