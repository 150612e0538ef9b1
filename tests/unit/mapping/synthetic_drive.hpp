#pragma once
// A synthetic drive for the mapping tests: a truck at 30 m/s due east (along x) at 100 m up, a flat
// ground plane 2 m below base_link and a wall across the road at a fixed easting, seen by a LiDAR
// whose 0.1 s sweep assigns each point its own time, so the truck moves 3 m within one scan.
#include <milepost/msg/serialization.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/mcap/writer.hpp"

namespace milepost::mapping::test {

struct SyntheticDrive {
  double speed = 30.0;             // m/s along x
  double start_east = 500150.0;    // m, easting of base_link at t0
  double north = 4000000.0;        // m
  double up = 100.0;               // m, base_link height
  double wall_east = 500200.4;     // m, the middle of a 0.8 m voxel column
  double sweep_s = 0.1;            // one scan covers [stamp - sweep, stamp]
  TimeNs t0 = 1700000000000000000LL;
  int scans = 15;                  // at 10 Hz, the first one stamped t0 + sweep
  // Claim every point was measured at the scan stamp (the body coordinates stay those of the true
  // measurement times): what a map built without deskew sees.
  bool zero_time_offsets = false;
  bool write_lidar = true;
  bool write_poses = true;
  // Per scan: one point 12 m above the truck and one 80 m ahead, which the default filters skip.
  bool add_filtered_points = true;
  // A parked truck beside the road (a box of world coordinates, seen on its road side and its
  // top), in this drive only when `truck` is set.
  bool truck = false;
  double truck_east0 = 500175.0, truck_east1 = 500187.0;
  double truck_north0 = 4000006.0, truck_north1 = 4000008.5;
  double truck_bottom = 99.0, truck_top = 102.0;
  float truck_intensity = 200.0f;

  double east_at(TimeNs t) const { return start_east + speed * to_seconds(t - t0); }
  TimeNs stamp(int scan) const { return t0 + from_seconds(sweep_s * (scan + 1)); }
};

inline void write_synthetic_drive(const std::string& path, const SyntheticDrive& d) {
  mcap::Writer writer(path);
  const uint16_t pose_channel = d.write_poses ? writer.add_channel(0, topics::kGroundTruth, "cdr") : 0;
  const uint16_t lidar_channel = d.write_lidar ? writer.add_channel(0, topics::kLidarPoints, "cdr") : 0;
  uint32_t seq = 0;
  auto put = [&](uint16_t channel, TimeNs t, mcap::Bytes data) {
    mcap::Message m;
    m.channel_id = channel;
    m.sequence = seq++;
    m.log_time = static_cast<mcap::Timestamp>(t);
    m.publish_time = m.log_time;
    m.data = std::move(data);
    writer.write(m);
  };
  const TimeNs end = d.stamp(d.scans - 1) + from_seconds(0.05);
  int next_scan = 0;
  for (TimeNs t = d.t0; t <= end; t += 10000000LL) {  // 100 Hz
    if (d.write_poses) {
      msg::GroundTruth gt;
      gt.header().stamp(to_msg_time(t));
      gt.header().frame_id("utm");
      gt.pose().position().x(d.east_at(t));
      gt.pose().position().y(d.north);
      gt.pose().position().z(d.up);
      gt.pose().orientation().w(1.0);
      gt.twist().linear().x(d.speed);
      gt.odometer(d.speed * to_seconds(t - d.t0));
      put(pose_channel, t, msg::serialize(gt));
    }
    while (d.write_lidar && next_scan < d.scans && d.stamp(next_scan) <= t) {
      const TimeNs stamp = d.stamp(next_scan++);
      msg::PointCloud c;
      c.header().stamp(to_msg_time(stamp));
      c.header().frame_id("base_link");
      // Azimuth-ordered sweep from -pi to pi over [stamp - sweep, stamp].
      auto offset_of = [&](double bx, double by) {
        const double a = std::atan2(by, bx);
        return -d.sweep_s * (1.0 - (a + M_PI) / (2.0 * M_PI));
      };
      auto add = [&](double bx, double by, double bz, float intensity, double offset) {
        c.x().push_back(static_cast<float>(bx));
        c.y().push_back(static_cast<float>(by));
        c.z().push_back(static_cast<float>(bz));
        c.intensity().push_back(intensity);
        c.ring().push_back(0);
        c.unit().push_back(0);
        c.time_offset().push_back(d.zero_time_offsets ? 0.0f : static_cast<float>(offset));
      };
      for (double bx = -30.0; bx <= 30.0 + 1e-9; bx += 0.5) {
        for (double by = -10.0; by <= 10.0 + 1e-9; by += 0.5) add(bx, by, -2.0, 40.0f, offset_of(bx, by));
      }
      const double nominal_x = d.wall_east - d.east_at(stamp);
      for (double wy = -10.0; wy <= 10.0 + 1e-9; wy += 0.2) {
        for (double wz = 99.0; wz <= 103.0 + 1e-9; wz += 0.2) {
          const double offset = offset_of(nominal_x, wy);
          const TimeNs t_point = stamp + from_seconds(offset);
          add(d.wall_east - d.east_at(t_point), wy, wz - d.up, 100.0f, offset);
        }
      }
      if (d.truck) {
        // A static world point seen at its own time within the sweep, like the wall.
        auto add_world = [&](double wx, double wy, double wz) {
          const double offset = offset_of(wx - d.east_at(stamp), wy - d.north);
          const TimeNs t_point = stamp + from_seconds(offset);
          add(wx - d.east_at(t_point), wy - d.north, wz - d.up, d.truck_intensity, offset);
        };
        for (double e = d.truck_east0; e <= d.truck_east1 + 1e-9; e += 0.2) {
          for (double z = d.truck_bottom; z <= d.truck_top + 1e-9; z += 0.2) add_world(e, d.truck_north0, z);
          for (double n = d.truck_north0; n <= d.truck_north1 + 1e-9; n += 0.2) add_world(e, n, d.truck_top);
        }
      }
      if (d.add_filtered_points) {
        add(0.0, 0.0, 12.0, 10.0f, 0.0);
        add(80.0, 0.0, 0.0, 10.0f, 0.0);
      }
      put(lidar_channel, stamp, msg::serialize(c));
    }
  }
  writer.close();
}

}  // namespace milepost::mapping::test
