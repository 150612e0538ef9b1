#include "milepost/control_ekf/yaw_rate_experiment.hpp"

#include <milepost/msg/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "milepost/common/noise.hpp"
#include "milepost/common/time.hpp"
#include "milepost/control_ekf/messages.hpp"
#include "milepost/sim/sensors.hpp"
#include "milepost/sim/truck.hpp"

namespace milepost::control_ekf {
namespace {

double rms(const std::vector<double>& x, size_t lo, size_t hi) {
  double s = 0.0;
  for (size_t i = lo; i < hi; ++i) s += x[i] * x[i];
  return hi > lo ? std::sqrt(s / static_cast<double>(hi - lo)) : 0.0;
}

// x(i - lag) with linear interpolation; clamps at the ends.
double shifted(const std::vector<double>& x, double index) {
  if (index <= 0.0) return x.front();
  const double last = static_cast<double>(x.size() - 1);
  if (index >= last) return x.back();
  const size_t i = static_cast<size_t>(index);
  const double w = index - static_cast<double>(i);
  return (1.0 - w) * x[i] + w * x[i + 1];
}

msg::Header header(sim::TimeNs t, uint64_t seq) {
  msg::Header h;
  h.stamp(to_msg_time(t));
  h.frame_id("utm");
  h.seq(seq);
  return h;
}

}  // namespace

Biquad Biquad::low_pass(double cutoff_hz, double sample_hz) {
  const double k = std::tan(M_PI * std::min(cutoff_hz, 0.49 * sample_hz) / sample_hz);
  const double q = 1.0 / std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  Biquad f;
  f.b0_ = k * k * norm;
  f.b1_ = 2.0 * f.b0_;
  f.b2_ = f.b0_;
  f.a1_ = 2.0 * (k * k - 1.0) * norm;
  f.a2_ = (1.0 - k / q + k * k) * norm;
  return f;
}

Biquad Biquad::high_pass(double cutoff_hz, double sample_hz) {
  const double k = std::tan(M_PI * std::min(cutoff_hz, 0.49 * sample_hz) / sample_hz);
  const double q = 1.0 / std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  Biquad f;
  f.b0_ = norm;
  f.b1_ = -2.0 * norm;
  f.b2_ = norm;
  f.a1_ = 2.0 * (k * k - 1.0) * norm;
  f.a2_ = (1.0 - k / q + k * k) * norm;
  return f;
}

double Biquad::step(double x) {
  const double y = b0_ * x + z1_;
  z1_ = b1_ * x - a1_ * y + z2_;
  z2_ = b2_ * x - a2_ * y;
  return y;
}

void Biquad::reset(double x) {
  // Steady state: y = x * gain, gain = (b0 + b1 + b2) / (1 + a1 + a2).
  const double y = x * (b0_ + b1_ + b2_) / (1.0 + a1_ + a2_);
  z2_ = b2_ * x - a2_ * y;
  z1_ = y - b0_ * x;
}

std::vector<double> low_pass(const std::vector<double>& x, double cutoff_hz, double sample_hz) {
  std::vector<double> y(x.size());
  Biquad f = Biquad::low_pass(cutoff_hz, sample_hz);
  if (!x.empty()) f.reset(x.front());
  for (size_t i = 0; i < x.size(); ++i) y[i] = f.step(x[i]);
  return y;
}

std::vector<double> zero_phase_high_pass(const std::vector<double>& x, double cutoff_hz, double sample_hz) {
  std::vector<double> y(x.size());
  Biquad f = Biquad::high_pass(cutoff_hz, sample_hz);
  if (!x.empty()) f.reset(x.front());
  for (size_t i = 0; i < x.size(); ++i) y[i] = f.step(x[i]);
  Biquad b = Biquad::high_pass(cutoff_hz, sample_hz);
  if (!y.empty()) b.reset(y.back());
  for (size_t i = y.size(); i-- > 0;) y[i] = b.step(y[i]);
  return y;
}

double correlation_delay(const std::vector<double>& signal, const std::vector<double>& truth, double dt,
                         double max_lag_s) {
  const size_t n = std::min(signal.size(), truth.size());
  if (n < 3) return 0.0;
  double ms = 0.0, mt = 0.0;
  for (size_t i = 0; i < n; ++i) {
    ms += signal[i];
    mt += truth[i];
  }
  ms /= static_cast<double>(n);
  mt /= static_cast<double>(n);
  const int max_lag = std::max(1, static_cast<int>(std::lround(max_lag_s / dt)));
  if (n <= static_cast<size_t>(2 * max_lag + 2)) return 0.0;
  // The same signal samples at every lag, and the truth's window normalized (Cauchy-Schwarz: a
  // pure shift peaks exactly at its lag however broad the autocorrelation is).
  const size_t lo = static_cast<size_t>(max_lag), hi = n - static_cast<size_t>(max_lag);
  std::vector<double> c(static_cast<size_t>(2 * max_lag + 1), 0.0);
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    double sum = 0.0, energy = 0.0;
    for (size_t i = lo; i < hi; ++i) {
      const double tv = truth[static_cast<size_t>(static_cast<long>(i) - lag)] - mt;
      sum += (signal[i] - ms) * tv;
      energy += tv * tv;
    }
    c[static_cast<size_t>(lag + max_lag)] = energy > 0.0 ? sum / std::sqrt(energy) : 0.0;
  }
  const size_t best = static_cast<size_t>(std::max_element(c.begin(), c.end()) - c.begin());
  double frac = 0.0;
  if (best > 0 && best + 1 < c.size()) {
    const double l = c[best - 1], m = c[best], r = c[best + 1];
    const double den = l - 2.0 * m + r;
    if (den < 0.0) frac = 0.5 * (l - r) / den;
  }
  return (static_cast<double>(best) - max_lag + frac) * dt;
}

SignalScore score_signal(const std::vector<double>& signal, const std::vector<double>& truth, double dt,
                         const ScoreOptions& o) {
  const size_t n = std::min(signal.size(), truth.size());
  const size_t lo = std::min(n, static_cast<size_t>(std::lround(o.skip_start_s / dt)));
  const size_t hi = n - std::min(n - lo, static_cast<size_t>(std::lround(o.skip_end_s / dt)));
  SignalScore s;
  if (hi <= lo + 3) return s;
  const std::vector<double> sig(signal.begin() + static_cast<long>(lo), signal.begin() + static_cast<long>(hi));
  const std::vector<double> tru(truth.begin() + static_cast<long>(lo), truth.begin() + static_cast<long>(hi));
  s.delay_s = correlation_delay(sig, tru, dt, o.max_lag_s);
  const double lag = s.delay_s / dt;
  std::vector<double> residual(n), error(n);
  for (size_t i = 0; i < n; ++i) {
    residual[i] = signal[i] - shifted(truth, static_cast<double>(i) - lag);
    error[i] = signal[i] - truth[i];
  }
  s.noise_rms = rms(residual, lo, hi);
  s.error_rms = rms(error, lo, hi);
  s.hf_noise_rms = rms(zero_phase_high_pass(residual, o.high_pass_hz, 1.0 / dt), lo, hi);
  return s;
}

std::vector<DriveSample> drive_samples(const sim::DriveLog& log) {
  std::vector<DriveSample> out;
  size_t c = 0;
  for (const sim::TruthState& s : log.truth) {
    while (c + 1 < log.commands.size() && log.commands[c + 1].t <= s.t) ++c;
    if (log.commands.empty() || log.commands[c].t > s.t) continue;
    DriveSample d;
    d.t = static_cast<double>(s.t - log.truth.front().t) * 1e-9;
    d.v = std::hypot(s.velocity_body.x(), s.velocity_body.y());
    d.r = s.angular_velocity_body.z();
    d.steer = log.commands[c].steering_command;
    d.a_cmd = log.commands[c].acceleration_command;
    out.push_back(d);
  }
  return out;
}

YawRateResult run_yaw_rate_experiment(const sim::DriveLog& log, const std::vector<sim::ImuSample>& imu,
                                      const TruckModel& model, const YawRateOptions& options) {
  if (log.truth.size() < 100 || imu.empty()) throw std::invalid_argument("yaw-rate experiment: drive too short");
  YawRateResult res;
  const sim::TimeNs t0 = log.truth.front().t;
  const double dt = static_cast<double>(log.truth[1].t - log.truth[0].t) * 1e-9;
  GaussianNoise rng(options.seed);
  const EskfNoise& en = options.eskf_noise;
  const GaussMarkov::Start start = GaussMarkov::Start::Stationary;
  GaussMarkov nx(en.position_sigma_m, en.correlation_s, dt, start), ny(en.position_sigma_m, en.correlation_s, dt, start);
  GaussMarkov nv(en.speed_sigma_mps, en.correlation_s, dt, start), npsi(en.heading_sigma_rad, en.correlation_s, dt, start);
  GaussMarkov ncourse(en.heading_sigma_rad, en.correlation_s, dt, start);
  GaussianNoise vibration(options.seed ^ 0x9e3779b97f4a7c15ULL);

  // The filter is told what it measures: the stand-in's errors (one LiDAR period of correlation is
  // short against the truck's dynamics, so they count as white) and the gyro with its vibration.
  ControlEkfConfig told = options.ekf;
  told.position_sigma_m = en.position_sigma_m;
  told.speed_sigma_mps = en.speed_sigma_mps;
  told.heading_sigma_rad = told.course_sigma_rad = en.heading_sigma_rad;
  told.yaw_rate_sigma_radps = std::hypot(options.ekf.yaw_rate_sigma_radps, options.extra_gyro_noise);
  ControlEkf ekf(model, told);
  size_t c = 0, k = 0;
  uint64_t seq = 0;
  for (const sim::TruthState& s : log.truth) {
    // Commands up to and including this stamp go in first (the VCU sample at the same time is
    // already known when the ESKF publishes).
    while (c < log.commands.size() && log.commands[c].t <= s.t) {
      const sim::CommandSample& cs = log.commands[c];
      msg::VehicleCommand m;
      m.header(header(cs.t, c));
      m.steering_command(cs.steering_command);
      m.acceleration_command(cs.acceleration_command);
      m.measured_speed(cs.measured_speed);
      m.measured_steering_angle(cs.measured_steering_angle);
      on_message(ekf, m);
      ++c;
    }
    const Eigen::Vector3d v_world = s.orientation * s.velocity_body;
    double roll, pitch, yaw;
    quaternion_to_rpy(Eigen::Quaterniond(s.orientation.w(), s.orientation.x(), s.orientation.y(), s.orientation.z()), &roll,
                      &pitch, &yaw);
    const double speed = std::hypot(v_world.x(), v_world.y()) + nv.step(rng);
    const double heading = yaw + npsi.step(rng);
    msg::Pva pva;
    pva.header(header(s.t, seq++));
    pva.pose().position().x(s.position.x() + nx.step(rng));
    pva.pose().position().y(s.position.y() + ny.step(rng));
    pva.pose().position().z(s.position.z());
    pva.pose().orientation(msg::from_eigen(rpy_to_quaternion(roll, pitch, heading)));
    // The velocity's direction carries its own error, as large as the heading's.
    const double course = std::atan2(v_world.y(), v_world.x()) + ncourse.step(rng);
    pva.velocity().x(speed * std::cos(course));
    pva.velocity().y(speed * std::sin(course));
    pva.velocity().z(v_world.z());
    // The ESKF's yaw rate: the gyro, bias-corrected. The IMU runs on the truth's stamps.
    while (k + 1 < imu.size() && imu[k + 1].t <= s.t) ++k;
    const double raw = imu[k].angular_velocity.z() - imu[k].gyro_bias.z() +
                       (options.extra_gyro_noise > 0.0 ? options.extra_gyro_noise * vibration.normal() : 0.0);
    pva.angular_velocity().z(raw);
    pva.status(msg::STATUS_OK);
    on_message(ekf, pva);
    msg::LocalizationOutput out;
    output_message(ekf, &out);
    res.t.push_back(static_cast<double>(s.t - t0) * 1e-9);
    res.truth.push_back(s.angular_velocity_body.z());
    res.raw.push_back(raw);
    res.ekf.push_back(out.yaw_rate());
  }

  const double fs = 1.0 / dt;
  res.raw_score = score_signal(res.raw, res.truth, dt, options.score);
  res.ekf_score = score_signal(res.ekf, res.truth, dt, options.score);
  // The least-delay (highest) cutoff whose noise is at most the Control EKF's; without one, the
  // quietest cutoff.
  double best_quiet = 1e300, quiet_fc = options.max_cutoff_hz, matched_fc = -1.0;
  const int steps = std::max(2, options.cutoff_steps);
  for (int i = 0; i < steps; ++i) {
    const double fc = options.min_cutoff_hz *
                      std::pow(options.max_cutoff_hz / options.min_cutoff_hz, static_cast<double>(i) / (steps - 1));
    const SignalScore sc = score_signal(low_pass(res.raw, fc, fs), res.truth, dt, options.score);
    if (sc.noise_rms < best_quiet) best_quiet = sc.noise_rms, quiet_fc = fc;
    if (sc.noise_rms <= res.ekf_score.noise_rms) matched_fc = fc;
  }
  res.low_pass_matched = matched_fc > 0.0;
  res.low_pass_cutoff_hz = res.low_pass_matched ? matched_fc : quiet_fc;
  res.low_pass = low_pass(res.raw, res.low_pass_cutoff_hz, fs);
  res.low_pass_score = score_signal(res.low_pass, res.truth, dt, options.score);
  return res;
}

namespace {

struct Trace {
  const std::vector<double>* y;
  cv::Scalar color;
  int thickness;
  std::string label;
};

void draw_panel(cv::Mat& img, const cv::Rect& box, const YawRateResult& r, size_t lo, size_t hi,
                const std::vector<Trace>& traces, const std::string& caption) {
  double ymin = 1e300, ymax = -1e300;
  for (const Trace& t : traces) {
    for (size_t i = lo; i < hi; ++i) ymin = std::min(ymin, (*t.y)[i]), ymax = std::max(ymax, (*t.y)[i]);
  }
  const double pad = 0.05 * std::max(ymax - ymin, 1e-6);
  ymin -= pad;
  ymax += pad;
  const double t0 = r.t[lo], t1 = r.t[hi - 1];
  auto px = [&](double t) { return box.x + static_cast<int>((t - t0) / std::max(t1 - t0, 1e-9) * box.width); };
  auto py = [&](double y) { return box.y + box.height - static_cast<int>((y - ymin) / (ymax - ymin) * box.height); };
  cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
  // Grid: time every "nice" step, yaw rate in deg/s.
  const double span = t1 - t0;
  const double tstep = span > 60 ? 10.0 : span > 20 ? 5.0 : 1.0;
  for (double t = std::ceil(t0 / tstep) * tstep; t <= t1; t += tstep) {
    cv::line(img, {px(t), box.y}, {px(t), box.y + box.height}, cv::Scalar(230, 230, 230), 1);
    cv::putText(img, cv::format("%.0f", t), {px(t) - 10, box.y + box.height + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  const double ydeg = (ymax - ymin) * 180.0 / M_PI;
  const double ystep_deg = ydeg > 8 ? 2.0 : ydeg > 4 ? 1.0 : ydeg > 1.6 ? 0.5 : 0.2;
  const double ystep = ystep_deg * M_PI / 180.0;
  for (double y = std::ceil(ymin / ystep) * ystep; y <= ymax; y += ystep) {
    cv::line(img, {box.x, py(y)}, {box.x + box.width, py(y)}, cv::Scalar(230, 230, 230), 1);
    cv::putText(img, cv::format("%.1f", y * 180.0 / M_PI), {box.x - 45, py(y) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (const Trace& t : traces) {
    std::vector<cv::Point> pts;
    for (size_t i = lo; i < hi; ++i) pts.push_back({px(r.t[i]), py((*t.y)[i])});
    cv::polylines(img, pts, false, t.color, t.thickness, cv::LINE_AA);
  }
  cv::putText(img, caption, {box.x + 8, box.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
}

}  // namespace

void plot_yaw_rate(const YawRateResult& r, const std::string& png_path, const std::string& title) {
  if (r.t.size() < 10) throw std::runtime_error("nothing to plot");
  const int w = 1600, h = 1000;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::vector<Trace> traces = {
      {&r.raw, cv::Scalar(170, 170, 170), 1,
       cv::format("raw ESKF (gyro z): noise %.4f deg/s, delay %.0f ms", r.raw_score.noise_rms * 180 / M_PI,
                  r.raw_score.delay_s * 1e3)},
      {&r.low_pass, cv::Scalar(200, 120, 0), 2,
       cv::format("2nd-order low-pass %.2f Hz: noise %.4f deg/s, delay %.0f ms", r.low_pass_cutoff_hz,
                  r.low_pass_score.noise_rms * 180 / M_PI, r.low_pass_score.delay_s * 1e3)},
      {&r.ekf, cv::Scalar(0, 0, 220), 2,
       cv::format("Control EKF: noise %.4f deg/s, delay %.0f ms", r.ekf_score.noise_rms * 180 / M_PI,
                  r.ekf_score.delay_s * 1e3)},
      {&r.truth, cv::Scalar(0, 0, 0), 1, "truth"}};
  cv::putText(img, title, {70, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t i = 0; i < traces.size(); ++i) {
    const cv::Point p(70 + static_cast<int>(i % 2) * 760, 58 + static_cast<int>(i / 2) * 24);
    cv::line(img, p + cv::Point(0, -5), p + cv::Point(30, -5), traces[i].color, 3);
    cv::putText(img, traces[i].label, p + cv::Point(40, 0), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  draw_panel(img, cv::Rect(70, 100, w - 100, 400), r, 0, r.t.size(), traces, "yaw rate, deg/s, over time, s");
  // Zoom: 8 s around the fastest change of the true yaw rate.
  size_t peak = 1;
  double best = 0.0;
  for (size_t i = 1; i < r.truth.size(); ++i) {
    const double d = std::abs(r.truth[i] - r.truth[i - 1]);
    if (r.t[i] > 5.0 && d > best) best = d, peak = i;
  }
  const double dt = r.t[1] - r.t[0];
  const size_t half = static_cast<size_t>(4.0 / dt);
  const size_t lo = peak > half ? peak - half : 0;
  const size_t hi = std::min(r.t.size(), lo + 2 * half);
  draw_panel(img, cv::Rect(70, 560, w - 100, 400), r, lo, hi, traces, "zoom: 8 s around the fastest yaw-rate change");
  if (!cv::imwrite(png_path, img)) throw std::runtime_error("cannot write " + png_path);
}

}  // namespace milepost::control_ekf
