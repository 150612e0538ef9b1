#include "milepost/lidar_localizer/drive_evaluation.hpp"

#include "milepost/common/angles.hpp"
#include "milepost/common/frame_error.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/lidar_localizer/tile_source.hpp"
#include "milepost/mcap/indexed_reader.hpp"

#include <milepost/msg/serialization.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace milepost::lidar_localizer {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())) - 1));
  return v[i];
}

}  // namespace

DriveSummary summarize(const std::vector<FrameError>& frames) {
  DriveSummary s;
  s.frames = frames.size();
  if (frames.empty()) return s;
  std::vector<double> totals;
  ErrorStats lateral, longitudinal, yaw, vertical, roll, pitch;
  size_t failed = 0, unflagged = 0;
  for (const auto& f : frames) {
    lateral.add(f.lateral_m);
    longitudinal.add(f.longitudinal_m);
    yaw.add(f.yaw_rad);
    vertical.add(f.vertical_m);
    roll.add(f.roll);
    pitch.add(f.pitch);
    if (f.fails()) {
      ++failed;
      if (f.status == msg::STATUS_OK && !f.covered(f.std_longitudinal, f.std_lateral, f.std_yaw)) ++unflagged;
    }
    s.nees_mean += f.nees;
    if (f.status == msg::STATUS_OK) s.nees_ok_mean += f.nees;
    if (f.std_longitudinal > 0.0) s.nees_longitudinal += std::pow(f.longitudinal_m / f.std_longitudinal, 2);
    if (f.std_lateral > 0.0) s.nees_lateral += std::pow(f.lateral_m / f.std_lateral, 2);
    if (f.std_yaw > 0.0) s.nees_yaw += std::pow(f.yaw_rad / f.std_yaw, 2);
    (f.status == msg::STATUS_OK ? s.ok : f.status == msg::STATUS_DEGRADED ? s.degraded : s.lost)++;
    totals.push_back(f.times.total_ms);
  }
  const double n = static_cast<double>(frames.size());
  constexpr double kDeg = 180.0 / M_PI;
  s.lateral_rmse = lateral.rmse();
  s.longitudinal_rmse = longitudinal.rmse();
  s.yaw_rmse_deg = yaw.rmse() * kDeg;
  s.vertical_rmse = vertical.rmse();
  s.roll_rmse_deg = roll.rmse() * kDeg;
  s.pitch_rmse_deg = pitch.rmse() * kDeg;
  s.lateral_max = lateral.max_abs;
  s.longitudinal_max = longitudinal.max_abs;
  s.yaw_max_deg = yaw.max_abs * kDeg;
  s.failed_share = static_cast<double>(failed) / n;
  s.unflagged_failed_share = static_cast<double>(unflagged) / n;
  s.nees_mean /= n;
  s.nees_ok_mean = s.ok > 0 ? s.nees_ok_mean / static_cast<double>(s.ok) : 0.0;
  s.nees_longitudinal /= n;
  s.nees_lateral /= n;
  s.nees_yaw /= n;
  s.total_ms_median = percentile(totals, 0.5);
  s.total_ms_p99 = percentile(totals, 0.99);
  return s;
}

void for_each_drive_scan(const std::string& drive_mcap, const DriveEvaluationOptions& options,
                         const std::function<bool(DriveScan&)>& on_scan) {
  const TruthTrack truth(drive_mcap);
  PriorNoiseSource noise(options.noise);
  mcap::IndexedReader reader(drive_mcap);
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kLidarPoints};
  msg::PointCloud cloud;
  size_t index = 0, delivered = 0;
  TimeNs first = 0;
  DriveScan d;
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    if (options.max_scans > 0 && delivered >= options.max_scans) return false;
    if (index++ % std::max<size_t>(options.stride, 1) != 0) return true;
    msg::deserialize(v.message.data, cloud, "a " + topics::kLidarPoints + " message in " + drive_mcap);
    d.stamp = from_msg_time(cloud.header().stamp());
    if (first == 0) first = d.stamp;
    if (to_seconds(d.stamp - first) < options.skip_first_s) return true;
    if (!truth.at(d.stamp, &d.truth)) return true;
    const Eigen::Vector3d rpy = roll_pitch_yaw(d.truth.orientation);
    // Noise drawn for every scan in the same order, so a run repeats.
    const PriorOffset offset = noise.next();
    d.prior_longitudinal = offset.longitudinal;
    d.prior_lateral = offset.lateral;
    d.prior_yaw = offset.yaw;
    Prior at_truth;
    at_truth.position = d.truth.position;
    at_truth.roll = rpy.x();
    at_truth.pitch = rpy.y();
    at_truth.yaw = rpy.z();
    d.prior = PriorNoiseSource::apply(at_truth, offset);
    // The prior says how uncertain it is, as an ESKF's would: the search window follows it.
    if (options.prior_reports_noise || options.start) {
      const PriorNoise& pn = options.noise;
      d.prior.longitudinal_std_m = pn.longitudinal_m;
      d.prior.lateral_std_m = pn.lateral_m;
      d.prior.yaw_std_rad = pn.yaw_deg * M_PI / 180.0;
      d.prior.position_std_m = std::hypot(pn.longitudinal_m, pn.lateral_m);
    }
    d.prior.velocity_body = d.truth.velocity_body;
    d.prior.angular_velocity_body = d.truth.angular_velocity_body;
    d.scan = scan_from_msg(cloud);
    ++delivered;
    return on_scan(d);
  });
}

std::vector<FrameError> evaluate_drive(const std::string& drive_mcap, const std::string& map_dir,
                                       const LocalizerConfig& config, const DriveEvaluationOptions& options,
                                       const std::function<void(const FrameError&, const LocalizationResult&)>& on_frame) {
  DirectoryTileSource tiles(map_dir);
  LidarLocalizer localizer(config, tiles.grid(), tiles);
  std::vector<FrameError> frames;
  for_each_drive_scan(drive_mcap, options, [&](DriveScan& d) {
    const TruthSample& gt = d.truth;
    const Eigen::Vector3d truth_rpy = roll_pitch_yaw(gt.orientation);
    const LocalizationResult r = localizer.localize(std::move(d.scan), d.prior, static_cast<uint64_t>(d.stamp), options.start);
    FrameError f;
    f.stamp_ns = d.stamp;
    static_cast<PoseError&>(f) = pose_error(gt.position, gt.orientation, r.position, r.yaw, Thresholds{});
    f.roll = wrap_angle(r.roll - truth_rpy.x());
    f.pitch = wrap_angle(r.pitch - truth_rpy.y());
    f.prior_longitudinal = d.prior_longitudinal;
    f.prior_lateral = d.prior_lateral;
    f.prior_yaw = d.prior_yaw;
    // NEES over (x, y, yaw) in the reported pose's body frame.
    const Eigen::Vector2d dp = (r.position - gt.position).head<2>();
    const double c = std::cos(r.yaw), sn = std::sin(r.yaw);
    const Eigen::Vector3d err(c * dp.x() + sn * dp.y(), -sn * dp.x() + c * dp.y(), f.yaw_rad);
    Eigen::Matrix3d P;
    const int idx[3] = {0, 1, 5};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) P(i, j) = r.covariance(idx[i], idx[j]);
    }
    f.nees = err.dot(P.ldlt().solve(err));
    f.std_longitudinal = std::sqrt(P(0, 0));
    f.std_lateral = std::sqrt(P(1, 1));
    f.std_yaw = std::sqrt(P(2, 2));
    f.status = r.status;
    f.reason = r.reason;
    f.times = r.times;
    frames.push_back(f);
    if (on_frame) on_frame(f, r);
    return true;
  });
  if (frames.empty()) throw std::runtime_error(drive_mcap + ": no scan within the ground truth's time span");
  return frames;
}

}  // namespace milepost::lidar_localizer
