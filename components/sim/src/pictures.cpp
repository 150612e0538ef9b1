// Bird's-eye pictures of a clip pair and PCD export of single scans.
#include "milepost/sim/pictures.hpp"

#include <milepost/msg/eigen.hpp>

#include <milepost/msg/serialization.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/sim/truck.hpp"

namespace milepost::sim {
namespace {

namespace fs = std::filesystem;

struct DriveRecord {
  std::string name;
  std::string path;
  std::vector<TruthState> truth;
};

// The ground truth of a drive (the clouds are streamed later, one at a time).
DriveRecord read_drive(const std::string& path, const std::string& name) {
  DriveRecord d;
  d.name = name;
  d.path = path;
  mcap::IndexedReader reader(path);
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kGroundTruth};
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    {
      msg::GroundTruth gt;
      msg::deserialize(v.message.data, gt, "a ground-truth message in " + d.path);
      TruthState s;
      s.t = from_msg_time(gt.header().stamp());
      s.position = msg::to_eigen(gt.pose().position());
      s.orientation = msg::to_eigen(gt.pose().orientation());
      s.odometer = gt.odometer();
      d.truth.push_back(s);
    }
    return true;
  });
  return d;
}

struct Stretch {
  double start_m, end_m;
  std::string kind;
};

std::vector<Stretch> read_changes(const std::string& scenario_path) {
  std::vector<Stretch> out;
  if (!fs::exists(scenario_path)) return out;
  const YAML::Node root = YAML::LoadFile(scenario_path);
  for (const char* key : {"changes", "mapping_changes"}) {
    const YAML::Node list = root[key];
    if (!list || !list.IsSequence()) continue;
    for (const auto& c : list) {
      out.push_back({c["start_m"].as<double>(0.0), c["end_m"].as<double>(0.0), c["kind"].as<std::string>("change")});
    }
  }
  return out;
}

// Road-aligned picture frame: u along the drive's chord, v to its left, metres.
struct StripFrame {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d along = Eigen::Vector2d::UnitX(), across = Eigen::Vector2d::UnitY();
  double u_min = 0, u_max = 1, v_min = 0, v_max = 1, resolution = 0.2;
  int width() const { return static_cast<int>(std::ceil((u_max - u_min) / resolution)); }
  int height() const { return static_cast<int>(std::ceil((v_max - v_min) / resolution)); }
  // Pixel of a world point; v up in the picture.
  cv::Point pixel(double x, double y) const {
    const Eigen::Vector2d d = Eigen::Vector2d(x, y) - origin;
    return {static_cast<int>((d.dot(along) - u_min) / resolution), static_cast<int>((v_max - d.dot(across)) / resolution)};
  }
};

struct Layers {
  cv::Mat intensity, elevation;  // CV_8UC3 each
};

Layers render_drive(const DriveRecord& d, const StripFrame& f, const PictureOptions& opt) {
  const int w = f.width(), h = f.height();
  cv::Mat i_sum(h, w, CV_32F, cv::Scalar(0)), i_cnt(h, w, CV_32F, cv::Scalar(0));
  cv::Mat i_max(h, w, CV_32F, cv::Scalar(0));
  cv::Mat z_max(h, w, CV_32F, cv::Scalar(-1e9f));
  auto accumulate = [&](const msg::PointCloud& c) {
    const TimeNs stamp = from_msg_time(c.header().stamp());
    float last_offset = std::numeric_limits<float>::quiet_NaN();
    TruthState pose;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    for (size_t i = 0; i < c.x().size(); ++i) {
      const float to = c.time_offset()[i];
      if (to != last_offset) {
        pose = interpolate(d.truth, stamp + static_cast<TimeNs>(std::llround(static_cast<double>(to) * 1e9)));
        R = pose.orientation.toRotationMatrix();
        last_offset = to;
      }
      const Eigen::Vector3d pb(c.x()[i], c.y()[i], c.z()[i]);
      if (pb.head<2>().norm() > opt.max_point_range_m) continue;
      const Eigen::Vector3d pw = pose.position + R * pb;
      const cv::Point px = f.pixel(pw.x(), pw.y());
      if (px.x < 0 || px.y < 0 || px.x >= w || px.y >= h) continue;
      // Intensity of the ground only (markings, pavement, grass), not of what stands on it.
      if (pb.z() < 0.3) {
        i_sum.at<float>(px) += c.intensity()[i];
        i_cnt.at<float>(px) += 1.0f;
        i_max.at<float>(px) = std::max(i_max.at<float>(px), c.intensity()[i]);
      }
      float& z = z_max.at<float>(px);
      z = std::max(z, static_cast<float>(pw.z() - pose.position.z()));
    }
  };
  mcap::IndexedReader reader(d.path);
  mcap::ReadMessagesOptions ro;
  ro.topics = {topics::kLidarPoints};
  int cloud_index = 0;
  msg::PointCloud c;
  reader.read_messages(ro, [&](const mcap::MessageView& v) {
    if (cloud_index++ % std::max(1, opt.scan_stride) != 0) return true;
    msg::deserialize(v.message.data, c, "a point cloud in " + d.path);
    accumulate(c);
    return true;
  });
  Layers out;
  cv::Mat gray(h, w, CV_8U, cv::Scalar(0));
  cv::Mat elev(h, w, CV_8U, cv::Scalar(0));
  cv::Mat known(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float n = i_cnt.at<float>(y, x);
      if (n > 0) {
        // A pixel is coarser than a lane line at overview scales: show the brightest return
        // (markings stay visible) blended with the mean (pavement texture), with a square-root
        // stretch so asphalt (10-30) and paint (100-200) both read.
        const float v = 0.5f * (i_max.at<float>(y, x) + i_sum.at<float>(y, x) / n);
        gray.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255.0f * std::sqrt(std::min(v, 255.0f) / 255.0f));
      }
      const float z = z_max.at<float>(y, x);
      if (z > -1e8f) {
        // -3 m .. +6 m around the truck's own height
        elev.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>((z + 3.0f) / 9.0f * 255.0f);
        known.at<uint8_t>(y, x) = 255;
      }
    }
  }
  cv::cvtColor(gray, out.intensity, cv::COLOR_GRAY2BGR);
  cv::applyColorMap(elev, out.elevation, cv::COLORMAP_JET);
  out.elevation.setTo(cv::Scalar(0, 0, 0), known == 0);
  return out;
}

void annotate(cv::Mat& img, const DriveRecord& d, const StripFrame& f, const std::vector<Stretch>& changes,
              const std::string& label) {
  // Changed stretches: from the first to the last truth sample driven inside the stretch.
  for (const auto& c : changes) {
    int u0 = std::numeric_limits<int>::max(), u1 = std::numeric_limits<int>::min();
    for (const auto& s : d.truth) {
      if (s.odometer < c.start_m || s.odometer > c.end_m) continue;
      const int u = f.pixel(s.position.x(), s.position.y()).x;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
    }
    if (u0 > u1) continue;
    cv::rectangle(img, cv::Point(u0, 2), cv::Point(u1, img.rows - 3), cv::Scalar(0, 220, 255), 2);
    cv::putText(img, c.kind, cv::Point(u0 + 4, img.rows - 8), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 220, 255), 1);
  }
  std::vector<cv::Point> line;
  for (size_t i = 0; i < d.truth.size(); i += 10) line.push_back(f.pixel(d.truth[i].position.x(), d.truth[i].position.y()));
  if (line.size() >= 2) cv::polylines(img, line, false, cv::Scalar(0, 0, 255), 1);
  cv::putText(img, label, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1);
}

std::ofstream open_pcd(const std::string& path, size_t n) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error("cannot write " + path);
  o << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring\n"
    << "SIZE 4 4 4 4 2\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH " << n << "\nHEIGHT 1\n"
    << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA ascii\n";
  return o;
}

}  // namespace

std::string render_clip(const std::string& clip_dir, const PictureOptions& options) {
  std::vector<DriveRecord> drives;
  for (const char* name : {"mapping", "test"}) {
    const fs::path p = fs::path(clip_dir) / (std::string(name) + ".mcap");
    if (fs::exists(p)) drives.push_back(read_drive(p.string(), name));
  }
  if (drives.empty()) throw std::runtime_error(clip_dir + " holds neither mapping.mcap nor test.mcap");
  const DriveRecord& ref = drives.back();
  if (ref.truth.size() < 2) throw std::runtime_error(clip_dir + ": no ground truth to place the picture");

  StripFrame f;
  f.origin = ref.truth.front().position.head<2>();
  const Eigen::Vector2d chord = ref.truth.back().position.head<2>() - f.origin;
  if (chord.norm() > 1.0) f.along = chord.normalized();
  f.across = Eigen::Vector2d(-f.along.y(), f.along.x());
  double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
  for (const auto& d : drives) {
    for (const auto& s : d.truth) {
      const Eigen::Vector2d q = s.position.head<2>() - f.origin;
      u0 = std::min(u0, q.dot(f.along));
      u1 = std::max(u1, q.dot(f.along));
      v0 = std::min(v0, q.dot(f.across));
      v1 = std::max(v1, q.dot(f.across));
    }
  }
  const double margin = options.max_point_range_m;
  f.u_min = u0 - 10.0;
  f.u_max = u1 + 10.0;
  f.v_min = v0 - margin;
  f.v_max = v1 + margin;
  f.resolution = std::max(options.min_resolution_m, (f.u_max - f.u_min) / options.max_width_px);

  const std::vector<Stretch> changes = read_changes((fs::path(clip_dir) / "scenario.yaml").string());
  std::vector<cv::Mat> strips;
  for (const auto& d : drives) {
    Layers layers = render_drive(d, f, options);
    annotate(layers.intensity, d, f, changes, d.name + " drive: intensity");
    annotate(layers.elevation, d, f, changes, d.name + " drive: elevation (-3..+6 m)");
    strips.push_back(layers.intensity);
    strips.push_back(cv::Mat(4, layers.intensity.cols, CV_8UC3, cv::Scalar(64, 64, 64)));
    strips.push_back(layers.elevation);
    strips.push_back(cv::Mat(4, layers.intensity.cols, CV_8UC3, cv::Scalar(64, 64, 64)));
  }
  strips.pop_back();
  cv::Mat picture;
  cv::vconcat(strips, picture);
  const std::string out = options.output.empty() ? (fs::path(clip_dir) / "birdseye.png").string() : options.output;
  if (!cv::imwrite(out, picture)) throw std::runtime_error("cannot write " + out);
  return out;
}

void write_pcd(const msg::PointCloud& cloud, const std::string& path) {
  const size_t n = cloud.x().size();
  std::ofstream o = open_pcd(path, n);
  for (size_t i = 0; i < n; ++i) {
    o << cloud.x()[i] << ' ' << cloud.y()[i] << ' ' << cloud.z()[i] << ' ' << cloud.intensity()[i] << ' '
      << cloud.ring()[i] << '\n';
  }
  if (!o) throw std::runtime_error("cannot write " + path);
}

void write_pcd(const Scan& scan, const std::string& path) {
  std::ofstream o = open_pcd(path, scan.points.size());
  for (const auto& p : scan.points) o << p.x << ' ' << p.y << ' ' << p.z << ' ' << p.intensity << ' ' << p.ring << '\n';
  if (!o) throw std::runtime_error("cannot write " + path);
}

void export_pcd(const std::string& mcap_path, int scan_index, const std::string& pcd_path) {
  mcap::IndexedReader reader(mcap_path);
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kLidarPoints};
  int k = 0;
  bool found = false;
  msg::PointCloud cloud;
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    if (k++ != scan_index) return true;
    msg::deserialize(v.message.data, cloud, "a point cloud in " + mcap_path);
    found = true;
    return false;
  });
  if (!found) {
    throw std::runtime_error(mcap_path + " has " + std::to_string(k) + " scans on " + topics::kLidarPoints +
                             "; scan " + std::to_string(scan_index) + " does not exist");
  }
  write_pcd(cloud, pcd_path);
}

}  // namespace milepost::sim
