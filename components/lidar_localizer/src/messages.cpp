#include "milepost/lidar_localizer/messages.hpp"

#include <milepost/msg/eigen.hpp>

#include "milepost/common/topics.hpp"
#include "milepost/common/track.hpp"
#include "milepost/mcap/indexed_reader.hpp"

#include <milepost/msg/serialization.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace milepost::lidar_localizer {

RawScan scan_from_msg(const msg::PointCloud& c) {
  const size_t n = c.x().size();
  if (c.y().size() != n || c.z().size() != n || c.intensity().size() != n ||
      (!c.time_offset().empty() && c.time_offset().size() != n)) {
    throw std::runtime_error("point cloud with fields of different lengths");
  }
  RawScan s;
  s.points.x = c.x();
  s.points.y = c.y();
  s.points.z = c.z();
  s.points.intensity = c.intensity();
  s.time_offset = c.time_offset();
  if (s.time_offset.empty()) s.time_offset.assign(n, 0.0f);
  s.deskewed = c.deskewed();
  return s;
}

Eigen::Vector3d roll_pitch_yaw(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Quaterniond quaternion_from_rpy(double roll, double pitch, double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
}

namespace {

void fill_pose(const Eigen::Vector3d& p, double roll, double pitch, double yaw, msg::Pose* out) {
  out->position(msg::from_eigen(p));
  out->orientation(msg::from_eigen(quaternion_from_rpy(roll, pitch, yaw)));
}

void fill_marginal(const Distribution& d, msg::Marginal* m) {
  m->longitudinal_mean(d.mean.x());
  m->lateral_mean(d.mean.y());
  m->yaw_mean(d.mean.z());
  m->longitudinal_std(std::sqrt(d.covariance(0, 0)));
  m->lateral_std(std::sqrt(d.covariance(1, 1)));
  m->yaw_std(std::sqrt(d.covariance(2, 2)));
  m->peak_probability(d.peak_probability);
  m->effective_samples(d.effective_samples);
  m->lateral_pdf(d.lat_pdf);
  m->longitudinal_pdf(d.lon_pdf);
  m->yaw_pdf(d.yaw_pdf);
}

msg::StatusReason reason_msg(Reason r) {
  switch (r) {
    case Reason::None: return msg::REASON_NONE;
    case Reason::TooFewPoints: return msg::REASON_TOO_FEW_POINTS;
    case Reason::OutOfMap: return msg::REASON_OUT_OF_MAP;
    case Reason::FlatDistribution: return msg::REASON_FLAT_DISTRIBUTION;
    case Reason::MultiModal: return msg::REASON_MULTI_MODAL;
    case Reason::LikelihoodsDisagree: return msg::REASON_LIKELIHOODS_DISAGREE;
  }
  return msg::REASON_NONE;
}

}  // namespace

void fill_lidar_pose(const LocalizationResult& r, const Prior& prior, const msg::Header& scan_header, uint64_t dropped_scans,
                     msg::LidarPose* out) {
  out->header().stamp(scan_header.stamp());
  out->header().frame_id("utm");
  out->header().seq(scan_header.seq());
  fill_pose(r.position, r.roll, r.pitch, r.yaw, &out->pose());
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) out->covariance()[static_cast<size_t>(i * 6 + j)] = r.covariance(i, j);
  }
  out->status(r.status);
  out->reason(reason_msg(r.reason));
  out->mode(r.mode == Mode::Fused ? msg::MODE_FUSED : r.mode == Mode::NdtOnly ? msg::MODE_NDT_ONLY : msg::MODE_INTENSITY_ONLY);
  fill_pose(prior.position, prior.roll, prior.pitch, prior.yaw, &out->prior());
  fill_marginal(r.posterior.ndt, &out->ndt().marginal());
  out->ndt().best_cost(r.posterior.ndt.best_cost);
  out->ndt().worst_cost(r.posterior.ndt.worst_cost);
  out->ndt().points_used(r.counts.ndt);
  out->ndt().points_unmatched(r.counts.ndt_unmatched);
  fill_marginal(r.posterior.intensity, &out->intensity().marginal());
  out->intensity().best_cost(r.posterior.intensity.best_cost);
  out->intensity().worst_cost(r.posterior.intensity.worst_cost);
  out->intensity().points_used(r.counts.intensity);
  out->intensity().points_unmatched(r.counts.intensity_unmatched);
  fill_marginal(r.posterior.fused, &out->fused());
  out->input_points(r.input_points);
  out->hypotheses(r.grid ? static_cast<uint32_t>(r.grid->size()) : 0u);
  out->preprocess_ms(r.times.preprocess_ms);
  out->optimization_ms(r.times.optimization_ms);
  out->sampling_ms(r.times.sampling_ms);
  out->total_ms(r.times.total_ms);
  out->dropped_scans(dropped_scans);
}

void fill_unlocalized_lidar_pose(const msg::Header& scan_header, msg::StatusReason reason, Mode mode, uint64_t dropped_scans,
                                 msg::LidarPose* out) {
  *out = msg::LidarPose{};
  out->header().stamp(scan_header.stamp());
  out->header().frame_id("utm");
  out->header().seq(scan_header.seq());
  const double none = std::numeric_limits<double>::quiet_NaN();  // no pose: not a position at the origin
  for (msg::Pose* p : {&out->pose(), &out->prior()}) {
    p->position().x(none);
    p->position().y(none);
    p->position().z(none);
    p->orientation().w(1.0);
  }
  for (double& c : out->covariance()) c = none;
  out->status(msg::STATUS_LOST);
  out->reason(reason);
  out->mode(mode == Mode::Fused ? msg::MODE_FUSED : mode == Mode::NdtOnly ? msg::MODE_NDT_ONLY : msg::MODE_INTENSITY_ONLY);
  out->dropped_scans(dropped_scans);
}

TruthTrack::TruthTrack(const std::string& path) {
  mcap::IndexedReader reader(path);
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kGroundTruth};
  msg::GroundTruth gt;
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    msg::deserialize(v.message.data, gt, "a " + topics::kGroundTruth + " message in " + path);
    TruthSample s;
    s.t = from_msg_time(gt.header().stamp());
    s.position = msg::to_eigen(gt.pose().position());
    s.orientation = msg::to_eigen(gt.pose().orientation()).normalized();
    s.velocity_body = msg::to_eigen(gt.twist().linear());
    s.angular_velocity_body = msg::to_eigen(gt.twist().angular());
    samples_.push_back(s);
    return true;
  });
  if (samples_.empty()) throw std::runtime_error(path + ": no " + topics::kGroundTruth + " messages");
  std::stable_sort(samples_.begin(), samples_.end(), [](const TruthSample& a, const TruthSample& b) { return a.t < b.t; });
}

bool TruthTrack::at(TimeNs t, TruthSample* out) const {
  return track::at(samples_, t, [](const TruthSample& a, const TruthSample& b, double f) {
    TruthSample m;
    m.position = track::lerp(a.position, b.position, f);
    m.orientation = track::slerp(a.orientation, b.orientation, f);
    m.velocity_body = track::lerp(a.velocity_body, b.velocity_body, f);
    m.angular_velocity_body = track::lerp(a.angular_velocity_body, b.angular_velocity_body, f);
    return m;
  }, out);
}

}  // namespace milepost::lidar_localizer
