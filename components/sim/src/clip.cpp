// Clip pairs as MCAP: the mapping drive and the test drive of a scenario, written the way
// milepost-record writes live topics, in sensor-time order.
#include "milepost/sim/clip.hpp"

#include <milepost/msg/eigen.hpp>
#include <milepost/msg/serialization.hpp>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <milepost/msg/types.hpp>

#include "milepost/common/text.hpp"
#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/mcap/writer.hpp"
#include "milepost/record/contract_writer.hpp"

namespace milepost::sim {
namespace {

constexpr TimeNs kMappingStart = 1700000000LL * 1000000000LL;
// The test drive happens a week after the mapping drive.
constexpr TimeNs kTestStart = kMappingStart + 7LL * 86400LL * 1000000000LL;

uint64_t mix_seed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed * 0x9e3779b97f4a7c15ULL + stream * 0xd1b54a32d192ed03ULL + 0x632be59bd9b4e019ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

template <typename Header>
void stamp_header(Header& h, TimeNs t, const std::string& frame, uint64_t seq) {
  h.stamp(to_msg_time(t));
  h.frame_id(frame);
  h.seq(seq);
}


std::string number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

// A YAML double-quoted scalar: the escapes of a JSON string are YAML's too.
std::string quoted(const std::string& s) { return text::json_string(s); }

void emit_changes(std::ostringstream& o, const char* key, const std::vector<ChangeSpec>& changes) {
  if (changes.empty()) {
    o << key << ": []\n";
    return;
  }
  o << key << ":\n";
  for (const auto& c : changes) {
    o << "  - kind: " << quoted(c.kind) << "\n";
    o << "    start_m: " << number(c.start_m) << "\n";
    o << "    end_m: " << number(c.end_m) << "\n";
    o << "    lateral_shift_m: " << number(c.lateral_shift_m) << "\n";
    o << "    longitudinal_shift_m: " << number(c.longitudinal_shift_m) << "\n";
    o << "    mow_height_m: " << number(c.mow_height_m) << "\n";
    o << "    side: " << quoted(c.side) << "\n";
  }
}

}  // namespace

msg::GroundTruth to_message(const TruthState& s, uint64_t seq) {
  msg::GroundTruth m;
  stamp_header(m.header(), s.t, "utm", seq);
  m.pose().position(msg::from_eigen(s.position));
  m.pose().orientation(msg::from_eigen(s.orientation));
  m.twist().linear(msg::from_eigen(s.velocity_body));
  m.twist().angular(msg::from_eigen(s.angular_velocity_body));
  m.acceleration(msg::from_eigen(s.acceleration_body));
  m.odometer(s.odometer);
  return m;
}

msg::Imu to_message(const ImuSample& s, const ImuSpec& spec, uint64_t seq) {
  msg::Imu m;
  stamp_header(m.header(), s.t, "base_link", seq);
  m.orientation().w(1.0);
  m.orientation_covariance()[0] = -1.0;  // a plain IMU: no orientation
  m.angular_velocity(msg::from_eigen(s.angular_velocity));
  m.linear_acceleration(msg::from_eigen(s.specific_force));
  for (int i = 0; i < 3; ++i) {
    m.angular_velocity_covariance()[i * 4] = spec.gyro_noise * spec.gyro_noise;
    m.linear_acceleration_covariance()[i * 4] = spec.accel_noise * spec.accel_noise;
  }
  return m;
}

msg::GnssFix to_message(const GnssSample& s, const GnssSpec& spec, uint64_t seq) {
  msg::GnssFix m;
  stamp_header(m.header(), s.t, "gnss", seq);
  m.fix_type(s.fix ? msg::GNSS_SINGLE : msg::GNSS_NO_FIX);
  m.satellites(s.fix ? 12 : 0);
  m.latitude(s.latitude);
  m.longitude(s.longitude);
  m.altitude(s.altitude);
  m.utm_zone(static_cast<uint16_t>(spec.utm_zone));
  m.utm_north(true);
  m.easting(s.easting);
  m.northing(s.northing);
  m.position_covariance()[0] = s.horizontal_sigma * s.horizontal_sigma;
  m.position_covariance()[4] = s.horizontal_sigma * s.horizontal_sigma;
  m.position_covariance()[8] = s.vertical_sigma * s.vertical_sigma;
  return m;
}

msg::VehicleCommand to_message(const CommandSample& s, uint64_t seq) {
  msg::VehicleCommand m;
  stamp_header(m.header(), s.t, "base_link", seq);
  m.steering_command(s.steering_command);
  m.acceleration_command(s.acceleration_command);
  m.measured_speed(s.measured_speed);
  m.measured_steering_angle(s.measured_steering_angle);
  return m;
}

// The merged cloud as published. A rig with more returns than the contract's per-message limit
// (the paper preset) is thinned by a fixed stride, so the output stays deterministic.
msg::PointCloud to_message(const Scan& scan, uint64_t seq) {
  msg::PointCloud c;
  stamp_header(c.header(), scan.stamp, "base_link", seq);
  c.deskewed(false);
  const size_t limit = msg::POINT_CLOUD_MAX_POINTS;
  const size_t n_in = scan.points.size();
  const size_t n = std::min(n_in, limit);
  for (auto* v : {&c.x(), &c.y(), &c.z(), &c.intensity(), &c.time_offset()}) v->resize(n);
  c.ring().resize(n);
  c.unit().resize(n);
  for (size_t i = 0; i < n; ++i) {
    const ScanPoint& p = scan.points[n == n_in ? i : i * n_in / n];
    c.x()[i] = p.x;
    c.y()[i] = p.y;
    c.z()[i] = p.z;
    c.intensity()[i] = p.intensity;
    c.ring()[i] = p.ring;
    c.unit()[i] = p.unit;
    c.time_offset()[i] = p.time_offset;
  }
  return c;
}

DriveSummary record_drive(DriveData& d, const LidarRig& rig, const std::string& path, const std::string& name,
                         const std::function<void(const ClipProgress&)>& progress) {
  DriveSummary summary;
  summary.file = path;
  record::ContractWriter rec(path);
  const ImuSpec& imu_spec = d.imu_spec;
  const GnssSpec gnss_spec;
  const auto& truth = d.log.truth;
  const auto& cmds = d.log.commands;
  size_t i_gt = 0, i_imu = 0, i_cmd = 0, i_gnss = 0;
  // Everything stamped at or before `limit`, in time order; ties in a fixed topic order.
  auto flush_until = [&](TimeNs limit) {
    for (;;) {
      TimeNs best = limit;
      int which = -1;
      auto consider = [&](int k, bool have, TimeNs t) {
        if (have && t <= limit && (which < 0 || t < best)) {
          best = t;
          which = k;
        }
      };
      consider(0, i_gt < truth.size(), i_gt < truth.size() ? truth[i_gt].t : 0);
      consider(1, i_imu < d.imu.size(), i_imu < d.imu.size() ? d.imu[i_imu].t : 0);
      consider(2, i_cmd < cmds.size(), i_cmd < cmds.size() ? cmds[i_cmd].t : 0);
      consider(3, i_gnss < d.gnss.size(), i_gnss < d.gnss.size() ? d.gnss[i_gnss].t : 0);
      if (which < 0) return;
      if (which == 0) {
        auto m = to_message(truth[i_gt], i_gt);
        rec.write(topics::kGroundTruth, truth[i_gt].t, m);
        ++i_gt;
      } else if (which == 1) {
        auto m = to_message(d.imu[i_imu], imu_spec, i_imu);
        rec.write(topics::kImu, d.imu[i_imu].t, m);
        ++i_imu;
      } else if (which == 2) {
        auto m = to_message(cmds[i_cmd], i_cmd);
        rec.write(topics::kVehicleCommand, cmds[i_cmd].t, m);
        ++i_cmd;
      } else {
        auto m = to_message(d.gnss[i_gnss], gnss_spec, i_gnss);
        rec.write(topics::kGnss, d.gnss[i_gnss].t, m);
        ++i_gnss;
      }
    }
  };
  const TimeNs clip_start = truth.empty() ? 0 : truth.front().t;
  const int n_scans = static_cast<int>(d.scan_stamps.size());
  // The next scan is cast while this one is serialized, compressed and written.
  auto cast = [&](int k) {
    return std::async(std::launch::async,
                      [&, k] { return simulate_scan(*d.world, rig, truth, d.scan_stamps[k], clip_start, d.scan_seed); });
  };
  std::future<Scan> next;
  if (n_scans > 0) next = cast(0);
  for (int k = 0; k < n_scans; ++k) {
    const TimeNs stamp = d.scan_stamps[k];
    const Scan scan = next.get();
    if (k + 1 < n_scans) next = cast(k + 1);
    flush_until(stamp);
    auto m = to_message(scan, static_cast<uint64_t>(k));
    rec.write(topics::kLidarPoints, stamp, m);
    summary.points += scan.points.size();
    summary.scans = k + 1;
    summary.distance_m = interpolate(truth, stamp).odometer - truth.front().odometer;
    if (progress) progress(ClipProgress{name, k + 1, n_scans, summary.distance_m});
  }
  flush_until(std::numeric_limits<TimeNs>::max());
  if (!truth.empty()) summary.distance_m = truth.back().odometer - truth.front().odometer;
  summary.bytes = rec.close();
  return summary;
}

std::string scenario_yaml(const Scenario& s) {
  std::ostringstream o;
  o << "# scenario " << s.name << " as generated (the changes say what differs in the test drive)\n";
  o << "category: " << quoted(s.category) << "\n";
  o << "description: " << quoted(s.description) << "\n";
  o << "length_m: " << number(s.length_m) << "\n";
  o << "speed_kph: " << number(s.speed_kph) << "\n";
  const RoadSpec& r = s.road;
  o << "road:\n  segments: [";
  for (size_t i = 0; i < r.segments.size(); ++i) o << (i ? ", " : "") << quoted(r.segments[i]);
  o << "]\n";
  o << "  lanes: " << r.lanes << "\n  lane_width: " << number(r.lane_width) << "\n";
  o << "  shoulder_width: " << number(r.shoulder_width) << "\n  median: " << quoted(r.median) << "\n";
  o << "  median_width: " << number(r.median_width) << "\n  surface: " << quoted(r.surface) << "\n";
  o << "  markings: " << quoted(r.markings) << "\n  grade_amplitude: " << number(r.grade_amplitude) << "\n";
  o << "  grade_wavelength_m: " << number(r.grade_wavelength_m) << "\n";
  o << "  superelevation: " << number(r.superelevation) << "\n";
  o << "  start_easting: " << number(r.start_easting) << "\n  start_northing: " << number(r.start_northing) << "\n";
  o << "  start_heading_deg: " << number(r.start_heading_deg) << "\n";
  const RoadsideSpec& rs = s.roadside;
  o << "roadside:\n";
  o << "  grass_height: " << number(rs.grass_height) << "\n  terrain_relief: " << number(rs.terrain_relief) << "\n";
  o << "  ditch_depth: " << number(rs.ditch_depth) << "\n  guardrails: " << (rs.guardrails ? "true" : "false") << "\n";
  o << "  pole_spacing_m: " << number(rs.pole_spacing_m) << "\n  sign_spacing_m: " << number(rs.sign_spacing_m) << "\n";
  o << "  gantry_spacing_m: " << number(rs.gantry_spacing_m) << "\n";
  o << "  overpass_spacing_m: " << number(rs.overpass_spacing_m) << "\n";
  o << "  tree_density: " << number(rs.tree_density) << "\n  building_density: " << number(rs.building_density) << "\n";
  o << "  mile_marker_spacing_m: " << number(rs.mile_marker_spacing_m) << "\n";
  o << "  urban: " << (rs.urban ? "true" : "false") << "\n";
  o << "traffic:\n  vehicles_per_km: " << number(s.traffic.vehicles_per_km) << "\n";
  o << "  truck_share: " << number(s.traffic.truck_share) << "\n";
  emit_changes(o, "changes", s.changes);
  emit_changes(o, "mapping_changes", s.mapping_changes);
  return o.str();
}

DriveData prepare_drive(const Scenario& scenario, DriveKind kind, const ClipOptions& options, double rig_rate_hz) {
  DriveData d;
  const bool test = kind == DriveKind::Test;
  WorldOptions wo;
  wo.drive = kind;
  wo.seed = options.seed;  // one world for both drives; only the scenario's changes differ
  wo.length_m = options.length_m > 0 ? options.length_m : scenario.length_m;
  d.world = World::build(scenario, wo);
  const LanePath& path = d.world->path();

  DriveSpec spec;
  spec.speed_mps = scenario.speed_kph / 3.6;
  spec.start_lane = 0;
  spec.start_time = test ? kTestStart : kMappingStart;
  spec.seed = mix_seed(options.seed, test ? 2 : 1);
  bool occlusion = false;
  for (const auto& c : scenario.changes) occlusion = occlusion || c.kind == "occlusion";
  for (const auto& c : scenario.mapping_changes) occlusion = occlusion || c.kind == "occlusion";
  // The test drive changes lanes (the paper's test drives are not the mapping drive's lane),
  // except where the occluding trucks are placed around the ego's lane.
  if (test && !occlusion && path.lane_count() >= 2) {
    const double length = path.length();
    spec.lane_changes = {{0.3 * length, 1}, {0.65 * length, 0}};
  }
  d.log = simulate_drive(path, TruckParams{}, spec);
  d.imu_spec = ImuSpec::grade(options.imu_grade);
  d.imu = simulate_imu(d.log.truth, d.imu_spec, mix_seed(options.seed, test ? 12 : 11));
  d.gnss = simulate_gnss(d.log.truth, GnssSpec{}, mix_seed(options.seed, test ? 22 : 21));
  d.scan_seed = mix_seed(options.seed, test ? 32 : 31);
  if (!d.log.truth.empty()) {
    const TimeNs period = static_cast<TimeNs>(std::llround(1e9 / rig_rate_hz));
    for (TimeNs t = d.log.truth.front().t + period; t <= d.log.truth.back().t; t += period) d.scan_stamps.push_back(t);
  }
  return d;
}

ClipResult generate_clip_pair(const Scenario& scenario, const ClipOptions& options) {
  namespace fs = std::filesystem;
  fs::create_directories(options.out_dir);
  const LidarRig rig = LidarRig::preset(options.rig_preset);
  ClipResult result;
  {
    DriveData mapping = prepare_drive(scenario, DriveKind::Mapping, options, rig.rate_hz);
    result.mapping = record_drive(mapping, rig, (fs::path(options.out_dir) / "mapping.mcap").string(), "mapping",
                                 options.progress);
  }
  {
    DriveData test = prepare_drive(scenario, DriveKind::Test, options, rig.rate_hz);
    result.test = record_drive(test, rig, (fs::path(options.out_dir) / "test.mcap").string(), "test", options.progress);
  }
  Scenario written = scenario;
  if (options.length_m > 0) written.length_m = options.length_m;
  result.scenario_file = (fs::path(options.out_dir) / "scenario.yaml").string();
  std::ofstream out(result.scenario_file, std::ios::binary);
  out << scenario_yaml(written);
  if (!out) throw std::runtime_error("cannot write " + result.scenario_file);
  return result;
}

}  // namespace milepost::sim
