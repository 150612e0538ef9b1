#include "milepost/mapping/drive_map.hpp"

#include <milepost/msg/eigen.hpp>

#include <Eigen/Geometry>

#include <milepost/msg/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "milepost/common/time.hpp"
#include <milepost/msg/serialization.hpp>

#include "milepost/common/topics.hpp"
#include "milepost/common/track.hpp"
#include "milepost/mcap/indexed_reader.hpp"

namespace milepost::mapping {
namespace {

struct StampedPose {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// The poses of a drive in time order, interpolated linearly in position and by slerp in
// orientation; nothing is extrapolated.
class PoseTrack {
 public:
  explicit PoseTrack(std::vector<StampedPose> poses) : poses_(std::move(poses)) {
    std::stable_sort(poses_.begin(), poses_.end(),
                     [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
  }
  size_t size() const { return poses_.size(); }
  double length() const {
    double sum = 0.0;
    for (size_t i = 1; i < poses_.size(); ++i) sum += (poses_[i].position - poses_[i - 1].position).norm();
    return sum;
  }

  bool at(TimeNs t, StampedPose* out) const {
    return track::at(poses_, t, [](const StampedPose& a, const StampedPose& b, double f) {
      StampedPose m;
      m.position = track::lerp(a.position, b.position, f);
      m.orientation = track::slerp(a.orientation, b.orientation, f);
      return m;
    }, out);
  }

 private:
  std::vector<StampedPose> poses_;
};

bool has_topic(const mcap::IndexedReader& reader, const std::string& topic) {
  for (const auto& [id, channel] : reader.channels()) {
    if (channel.topic == topic) return true;
  }
  return false;
}

PoseTrack read_poses(mcap::IndexedReader& reader, const std::string& path) {
  std::vector<StampedPose> poses;
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kGroundTruth};
  msg::GroundTruth gt;
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    msg::deserialize(v.message.data, gt, "a " + topics::kGroundTruth + " message in " + path);
    StampedPose p;
    p.t = from_msg_time(gt.header().stamp());
    p.position = msg::to_eigen(gt.pose().position());
    p.orientation = msg::to_eigen(gt.pose().orientation());
    if (p.orientation.norm() < 1e-9) {
      throw std::runtime_error(path + ": a " + topics::kGroundTruth + " message has a zero quaternion");
    }
    p.orientation.normalize();
    poses.push_back(p);
    return true;
  });
  if (poses.empty()) throw std::runtime_error(path + ": no " + topics::kGroundTruth + " messages");
  return PoseTrack(std::move(poses));
}

// Calls fn(world, intensity, in_band) for every point of the drive that passes the options'
// filters, deskewed; in_band: inside the intensity band.
template <typename Fn>
void for_each_drive_point(const std::string& mcap_path, const DriveMapOptions& options, DriveMapStats* stats_out,
                          Fn&& fn) {
  if (!(options.max_range_m > 0.0) || !std::isfinite(options.max_range_m) || !std::isfinite(options.max_height_m)) {
    throw std::invalid_argument("add_drive: max_range_m must be positive and finite, max_height_m finite");
  }
  if (options.scan_stride < 1) throw std::invalid_argument("add_drive: scan_stride must be at least 1");
  if (!(options.intensity_max_range_m > 0.0) || !std::isfinite(options.intensity_max_range_m) ||
      !std::isfinite(options.intensity_max_height_m)) {
    throw std::invalid_argument(
        "add_drive: intensity_max_range_m must be positive and finite, intensity_max_height_m finite");
  }

  mcap::IndexedReader reader(mcap_path);
  for (const std::string& topic : {topics::kGroundTruth, topics::kLidarPoints}) {
    if (!has_topic(reader, topic)) {
      throw std::runtime_error(mcap_path + ": no " + topic + " topic (a drive needs " + topics::kGroundTruth +
                               " and " + topics::kLidarPoints + ")");
    }
  }
  const PoseTrack track = read_poses(reader, mcap_path);

  DriveMapStats s;
  s.poses = track.size();
  s.distance_m = track.length();
  const double max_range_sq = options.max_range_m * options.max_range_m;
  const double intensity_range_sq = options.intensity_max_range_m * options.intensity_max_range_m;
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kLidarPoints};
  msg::PointCloud cloud;
  uint64_t scan_index = 0;
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    if (scan_index++ % static_cast<uint64_t>(options.scan_stride) != 0) return true;
    msg::deserialize(v.message.data, cloud, "a " + topics::kLidarPoints + " message in " + mcap_path);
    const size_t n = cloud.x().size();
    if (cloud.y().size() != n || cloud.z().size() != n || cloud.intensity().size() != n ||
        cloud.time_offset().size() != n) {
      throw std::runtime_error(mcap_path + ": a " + topics::kLidarPoints + " message has fields of different lengths");
    }
    ++s.scans;
    const TimeNs stamp = from_msg_time(cloud.header().stamp());
    // Points come in firing order, so neighbours usually share a time offset: the pose is
    // interpolated once per distinct offset.
    float last_offset = std::numeric_limits<float>::quiet_NaN();
    bool have_pose = false;
    StampedPose pose;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    for (size_t i = 0; i < n; ++i) {
      const float offset = cloud.time_offset()[i];
      if (!(offset == last_offset)) {
        last_offset = offset;
        const TimeNs t = stamp + static_cast<TimeNs>(std::llround(static_cast<double>(offset) * 1e9));
        have_pose = track.at(t, &pose);
        if (have_pose) R = pose.orientation.toRotationMatrix();
      }
      if (!have_pose) {
        ++s.points_outside_poses;
        continue;
      }
      const Eigen::Vector3d body(cloud.x()[i], cloud.y()[i], cloud.z()[i]);
      if (body.squaredNorm() > max_range_sq) {
        ++s.points_out_of_range;
        continue;
      }
      const Eigen::Vector3d world = pose.position + R * body;
      if (world.z() - pose.position.z() > options.max_height_m) {
        ++s.points_too_high;
        continue;
      }
      const bool in_band = body.z() <= options.intensity_max_height_m &&
                           body.x() * body.x() + body.y() * body.y() <= intensity_range_sq;
      fn(world, cloud.intensity()[i], in_band);
    }
    return true;
  });
  if (scan_index == 0) throw std::runtime_error(mcap_path + ": no " + topics::kLidarPoints + " messages");
  if (stats_out != nullptr) *stats_out = s;
}

}  // namespace

void add_drive(MapBuilder& builder, const std::string& mcap_path, const DriveMapOptions& options,
               DriveMapStats* stats) {
  const uint64_t added_before = builder.points_added();
  const uint64_t excluded_before = builder.points_excluded();
  const uint64_t ndt_only_before = builder.points_ndt_only();
  DriveMapStats s;
  for_each_drive_point(mcap_path, options, &s, [&](const Eigen::Vector3d& w, float intensity, bool in_band) {
    builder.add_point(w.x(), w.y(), w.z(), intensity, in_band);
  });
  s.points_added = builder.points_added() - added_before;
  s.points_ndt_only = builder.points_ndt_only() - ndt_only_before;
  s.points_excluded = builder.points_excluded() - excluded_before;
  if (stats != nullptr) *stats = s;
}

MergedDrivesStats add_drives(MapBuilder& builder, const std::vector<std::string>& mcap_paths,
                             const DriveMapOptions& options, uint32_t min_drives) {
  if (min_drives < 1) throw std::invalid_argument("add_drives: min_drives must be >= 1");
  if (mcap_paths.size() > 64) throw std::invalid_argument("add_drives: at most 64 drives");
  MergedDrivesStats out;
  out.min_drives = min_drives;
  out.merged = mcap_paths.size() >= 2 && min_drives >= 2;
  if (out.merged) {
    for (size_t d = 0; d < mcap_paths.size(); ++d) {
      for_each_drive_point(mcap_paths[d], options, nullptr, [&](const Eigen::Vector3d& w, float, bool) {
        builder.observe(static_cast<uint32_t>(d), w.x(), w.y(), w.z());
      });
    }
    out.merge = builder.exclude_unconfirmed(min_drives);
  }
  for (const std::string& path : mcap_paths) {
    DriveMapStats s;
    add_drive(builder, path, options, &s);
    out.drives.push_back(s);
  }
  return out;
}

}  // namespace milepost::mapping
