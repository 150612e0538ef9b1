// milepost-bench-eskf: the ESKF's cost per IMU prediction, per LiDAR pose update, and per delayed
// update that re-propagates 100 ms of IMU (median and p99; targets 20 us, 20 us, and none for
// the delayed update beyond fitting well inside the 10 ms IMU period), then the accuracy with the
// bias states on and off for each simulated IMU grade, the measurement behind the default.
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>

#include "eskf_test_drive.hpp"
#include "milepost/common/cli.hpp"

namespace {

using namespace milepost;
using namespace milepost::eskf;
using namespace milepost::eskf::testing;
using Clock = std::chrono::steady_clock;

double micros(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }

struct Figures {
  double median = 0, p99 = 0;
  size_t n = 0;
};

Figures figures(std::vector<double> v) {
  Figures f;
  f.n = v.size();
  if (v.empty()) return f;
  std::sort(v.begin(), v.end());
  f.median = v[v.size() / 2];
  f.p99 = v[std::min(v.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(v.size())))];
  return f;
}

void print(const char* what, const Figures& f, const char* target) {
  std::printf("  %-44s median %7.2f us   p99 %7.2f us   (n=%zu)   target %s\n", what, f.median, f.p99, f.n, target);
}

void bench_costs(int drives, uint64_t seed) {
  std::vector<double> predict, update, delayed, speed, speed_late;
  for (int d = 0; d < drives; ++d) {
    const sim::DriveLog log = drive(90.0, 25.0, seed + static_cast<uint64_t>(d));
    const sim::ImuSpec imu;
    // Poses exactly 100 ms late: each one rewinds the history and replays 10 IMU steps.
    Stream s = make_stream(log, imu, seed + static_cast<uint64_t>(d), 0.1, 0.1);
    add_speeds(s, log);  // at their stamps, after the IMU sample of the same stamp: one step back
    Eskf f(config_for(imu));
    start_at_truth(f, log, s.imu.front());
    for (const Event& e : s.events) {
      if (e.is_imu && from_msg_time(e.imu.header().stamp()) == f.time()) continue;
      if (e.is_imu) {
        const auto t0 = Clock::now();
        on_message(f, e.imu);
        predict.push_back(micros(t0, Clock::now()));
        continue;
      }
      if (e.is_speed) {
        NominalState x = f.state();
        ErrorCovariance P = f.covariance();
        const auto t1 = Clock::now();
        const double y = update_speed(x, P, e.speed, f.config().speed.std_mps);
        speed.push_back(micros(t1, Clock::now()));
        if (!std::isfinite(y)) std::printf("impossible\n");
        const auto t2 = Clock::now();
        f.on_speed(e.stamp, e.speed);
        speed_late.push_back(micros(t2, Clock::now()));
        continue;
      }
      // The update alone, on a copy of the newest state, with this pose's covariance.
      NominalState x = f.state();
      ErrorCovariance P = f.covariance();
      const auto& q = e.pose.pose().orientation();
      const Eigen::Matrix3d R = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
      const Eigen::Vector3d p(e.pose.pose().position().x(), e.pose.pose().position().y(), e.pose.pose().position().z());
      Matrix6d cov = Matrix6d::Zero();
      for (int i = 0; i < 6; ++i) cov(i, i) = e.pose.covariance()[static_cast<size_t>(i * 7)];
      // With the persistent along-road share split off as the filter does.
      const Eigen::Vector2d a = split_persistent(cov, R, f.config().lidar.correlated_fraction, &cov);
      const auto t1 = Clock::now();
      const PoseUpdateResult r = update_pose(x, P, p, R, cov, f.gate_nis(), a);
      update.push_back(micros(t1, Clock::now()));
      if (r.nis < 0) std::printf("impossible\n");  // keeps the result alive
      const auto t2 = Clock::now();
      on_message(f, e.pose);
      delayed.push_back(micros(t2, Clock::now()));
    }
  }
  std::printf("ESKF cost (%d error states, biases, persistent LiDAR error and wheel speed on; %d simulated drives of 90 s)\n", kErrorDim, drives);
  print("IMU prediction (Eskf::on_imu)", figures(predict), "<= 20 us");
  print("LiDAR pose update (update_pose)", figures(update), "<= 20 us");
  print("delayed update, 100 ms re-propagation", figures(delayed), "(10 steps; well under 10 ms)");
  print("wheel-speed update (update_speed)", figures(speed), "<= 20 us");
  print("wheel speed one IMU step late (Eskf::on_speed)", figures(speed_late), "(1 step)");
}

struct Accuracy {
  double rms_horizontal = 0, rms_yaw_deg = 0, nees = 0;
  double outage_horizontal = 0, outage_yaw_deg = 0;
  double rejected = 0;  // poses the gate refused, per drive
};

// 60 s with 10 Hz poses (50-100 ms late), then a 10 s outage.
// Bias states off, and optionally the white-noise densities inflated to cover the bias
// (q^2 + sigma_b^2 * 1 s: the bias as if it decorrelated within a second).
Accuracy measure(const std::string& grade, bool biases, bool inflated, int seeds) {
  Accuracy a;
  size_t n = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const sim::DriveLog log = drive(70.0, 25.0, static_cast<uint64_t>(seed));
    const sim::ImuSpec imu = sim::ImuSpec::grade(grade);
    EskfConfig cfg = config_for(imu);
    cfg.estimate_gyro_bias = cfg.estimate_accel_bias = biases;
    if (inflated) {
      cfg.imu.gyro_noise_density = std::hypot(cfg.imu.gyro_noise_density, cfg.imu.gyro_bias_init_std);
      cfg.imu.accel_noise_density = std::hypot(cfg.imu.accel_noise_density, cfg.imu.accel_bias_init_std);
    }
    Eskf f(cfg);
    const Stream s = make_stream(log, imu, static_cast<uint64_t>(seed) * 101, 0.05, 0.1, 60.0);
    start_at_truth(f, log, s.imu.front());
    const TimeNs t0 = s.imu.front().t;
    for (const Event& e : s.events) {
      if (e.is_imu && from_msg_time(e.imu.header().stamp()) == t0) continue;
      feed(f, e);
      const double t = to_seconds(f.time() - t0);
      if (!e.is_imu || t < 10.0 || t > 60.0) continue;
      const sim::TruthState truth = sim::interpolate(log.truth, f.time());
      const Eigen::Matrix<double, 9, 1> err = error9(f.state(), truth);
      const Eigen::Matrix<double, 9, 9> P = f.covariance().topLeftCorner<9, 9>();
      a.rms_horizontal += err.head<2>().squaredNorm();
      a.rms_yaw_deg += std::pow(yaw_error_deg(f.state(), truth), 2);
      a.nees += err.dot(P.ldlt().solve(err));
      ++n;
    }
    a.rejected += static_cast<double>(f.counters().lidar_rejected()) / seeds;
    const sim::TruthState truth = sim::interpolate(log.truth, f.time());
    a.outage_horizontal += error9(f.state(), truth).head<2>().norm() / seeds;
    a.outage_yaw_deg += std::abs(yaw_error_deg(f.state(), truth)) / seeds;
  }
  a.rms_horizontal = std::sqrt(a.rms_horizontal / static_cast<double>(n));
  a.rms_yaw_deg = std::sqrt(a.rms_yaw_deg / static_cast<double>(n));
  a.nees /= static_cast<double>(n);
  return a;
}

void bias_study(int seeds) {
  std::printf("\nBias states on/off by IMU grade (%d seeds; 60 s of 10 Hz LiDAR poses 50-100 ms late, then 10 s without;\n"
              "off+q: off, with the noise densities inflated by the bias spread)\n",
              seeds);
  std::printf("  %-11s %-9s %14s %14s %10s %10s %17s %17s\n", "grade", "biases", "rms horiz (m)", "rms yaw (deg)",
              "NEES (9)", "rejected", "outage horiz (m)", "outage yaw (deg)");
  for (const char* grade : {"navigation", "tactical", "automotive"}) {
    for (int mode = 0; mode < 3; ++mode) {
      const bool biases = mode == 2, inflated = mode == 1;
      const Accuracy a = measure(grade, biases, inflated, seeds);
      std::printf("  %-11s %-9s %14.4f %14.4f %10.2f %10.1f %17.3f %17.3f\n", grade,
                  biases ? "on" : inflated ? "off+q" : "off",
                  a.rms_horizontal, a.rms_yaw_deg, a.nees, a.rejected, a.outage_horizontal, a.outage_yaw_deg);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("milepost-bench-eskf", [&]() -> int {
    cli::ArgParser a("milepost-bench-eskf",
                     "ESKF cost per IMU prediction, per LiDAR update and per delayed update (median, p99), and the "
                     "accuracy with and without the bias states for each simulated IMU grade.");
    a.option("drives", "N", "simulated 90 s drives for the cost figures", "3");
    a.option("seeds", "N", "seeds per grade for the bias study (0 skips it)", "5");
    a.option("seed", "N", "first seed of the cost drives", "1");
    if (!a.parse(argc, argv)) return 0;
    const long long drives = a.get_int("drives"), seeds = a.get_int("seeds"), seed = a.get_int("seed");
    if (drives < 1 || drives > 100) throw cli::UsageError("--drives: allowed 1 .. 100");
    if (seeds < 0 || seeds > 100) throw cli::UsageError("--seeds: allowed 0 .. 100");
    if (seed < 0) throw cli::UsageError("--seed: must be >= 0");
    bench_costs(static_cast<int>(drives), static_cast<uint64_t>(seed));
    if (seeds > 0) bias_study(static_cast<int>(seeds));
    return 0;
  });
}
