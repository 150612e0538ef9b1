#pragma once
// Deterministic, field-distinct messages of every contract type: sample_of<T>(seq) sets every
// field (nested, arrays, sequences, enums, strings) to a value derived from seq, so a receiver
// can rebuild the expected message from its seq and compare field by field.
#include <cstdint>
#include <string>

#include <milepost/msg/types.hpp>

namespace milepost::testing {

inline double v(uint64_t seq, int field) { return static_cast<double>(seq) * 1000.0 + field + 0.25; }

inline void fill(msg::Header& h, uint64_t seq, int f) {
  h.stamp().sec(static_cast<int32_t>(1700000000 + seq));
  h.stamp().nanosec(static_cast<uint32_t>(seq * 1000 + f));
  h.frame_id("frame_" + std::to_string(seq) + "_" + std::to_string(f));
  h.seq(seq);
}
inline void fill(msg::Vector3& x, uint64_t seq, int f) {
  x.x(v(seq, f));
  x.y(v(seq, f + 1));
  x.z(v(seq, f + 2));
}
inline void fill(msg::Quaternion& q, uint64_t seq, int f) {
  q.x(v(seq, f));
  q.y(v(seq, f + 1));
  q.z(v(seq, f + 2));
  q.w(v(seq, f + 3));
}
inline void fill(msg::Pose& p, uint64_t seq, int f) {
  fill(p.position(), seq, f);
  p.position().x(620000.123456789 + seq);  // UTM-sized values must survive exactly
  p.position().y(3460000.987654321 + seq);
  fill(p.orientation(), seq, f + 10);
}
template <size_t N>
inline void fill(std::array<double, N>& a, uint64_t seq, int f) {
  for (size_t i = 0; i < N; ++i) a[i] = v(seq, f + static_cast<int>(i));
}
inline void fill(msg::Marginal& m, uint64_t seq, int f) {
  m.lateral_mean(v(seq, f));
  m.lateral_std(v(seq, f + 1));
  m.longitudinal_mean(v(seq, f + 2));
  m.longitudinal_std(v(seq, f + 3));
  m.yaw_mean(v(seq, f + 4));
  m.yaw_std(v(seq, f + 5));
  m.peak_probability(v(seq, f + 6));
  m.effective_samples(v(seq, f + 7));
  for (int i = 0; i < 20; ++i) {
    m.lateral_pdf().push_back(static_cast<float>(v(seq, f + 10 + i)));
    m.longitudinal_pdf().push_back(static_cast<float>(v(seq, f + 40 + i)));
    m.yaw_pdf().push_back(static_cast<float>(v(seq, f + 70 + i)));
  }
}
inline void fill(msg::LikelihoodDiagnostics& d, uint64_t seq, int f) {
  fill(d.marginal(), seq, f);
  d.best_cost(v(seq, f + 100));
  d.worst_cost(v(seq, f + 101));
  d.points_used(static_cast<uint32_t>(seq + f + 102));
  d.points_unmatched(static_cast<uint32_t>(seq + f + 103));
}

template <typename T>
T sample_of(uint64_t seq, size_t cloud_points = 1000);

template <>
inline msg::PointCloud sample_of<msg::PointCloud>(uint64_t seq, size_t n) {
  msg::PointCloud c;
  fill(c.header(), seq, 1);
  c.deskewed(seq % 2 == 1);
  c.x().resize(n);
  c.y().resize(n);
  c.z().resize(n);
  c.intensity().resize(n);
  c.ring().resize(n);
  c.unit().resize(n);
  c.time_offset().resize(n);
  for (size_t i = 0; i < n; ++i) {
    c.x()[i] = static_cast<float>(i) * 0.01f + seq;
    c.y()[i] = -static_cast<float>(i) * 0.02f;
    c.z()[i] = static_cast<float>(i % 97) * 0.1f;
    c.intensity()[i] = static_cast<float>((i + seq) % 256);
    c.ring()[i] = static_cast<uint16_t>(i % 128);
    c.unit()[i] = static_cast<uint8_t>(i % 4);
    c.time_offset()[i] = static_cast<float>(i) / static_cast<float>(n) * 0.1f - 0.1f;
  }
  return c;
}

template <>
inline msg::Imu sample_of<msg::Imu>(uint64_t seq, size_t) {
  msg::Imu m;
  fill(m.header(), seq, 2);
  fill(m.orientation(), seq, 3);
  fill(m.orientation_covariance(), seq, 10);
  fill(m.angular_velocity(), seq, 20);
  fill(m.angular_velocity_covariance(), seq, 30);
  fill(m.linear_acceleration(), seq, 40);
  fill(m.linear_acceleration_covariance(), seq, 50);
  return m;
}

template <>
inline msg::GnssFix sample_of<msg::GnssFix>(uint64_t seq, size_t) {
  msg::GnssFix m;
  fill(m.header(), seq, 3);
  m.fix_type(static_cast<msg::GnssFixType>(seq % 6));
  m.satellites(static_cast<uint16_t>(seq + 7));
  m.latitude(31.2 + seq * 1e-7);
  m.longitude(-97.7 - seq * 1e-7);
  m.altitude(180.5 + seq);
  m.utm_zone(14);
  m.utm_north(seq % 2 == 0);
  m.easting(620000.5 + seq);
  m.northing(3460000.25 + seq);
  fill(m.position_covariance(), seq, 60);
  return m;
}

template <>
inline msg::VehicleCommand sample_of<msg::VehicleCommand>(uint64_t seq, size_t) {
  msg::VehicleCommand m;
  fill(m.header(), seq, 4);
  m.steering_command(v(seq, 1) * 1e-6);
  m.acceleration_command(v(seq, 2));
  m.measured_speed(v(seq, 3));
  m.measured_steering_angle(v(seq, 4));
  return m;
}

template <>
inline msg::LidarPose sample_of<msg::LidarPose>(uint64_t seq, size_t) {
  msg::LidarPose m;
  fill(m.header(), seq, 5);
  fill(m.pose(), seq, 1);
  fill(m.covariance(), seq, 100);
  m.status(static_cast<msg::LocalizationStatus>(seq % 3));
  m.reason(static_cast<msg::StatusReason>(seq % 10));
  m.mode(static_cast<msg::LocalizerMode>(seq % 3));
  fill(m.prior(), seq, 200);
  fill(m.ndt(), seq, 300);
  fill(m.intensity(), seq, 500);
  fill(m.fused(), seq, 700);
  m.input_points(static_cast<uint32_t>(seq + 100000));
  m.hypotheses(8000);
  m.preprocess_ms(v(seq, 801));
  m.optimization_ms(v(seq, 802));
  m.sampling_ms(v(seq, 803));
  m.total_ms(v(seq, 804));
  m.dropped_scans(seq * 3);
  return m;
}

template <>
inline msg::Pva sample_of<msg::Pva>(uint64_t seq, size_t) {
  msg::Pva m;
  fill(m.header(), seq, 6);
  fill(m.pose(), seq, 1);
  fill(m.velocity(), seq, 20);
  fill(m.angular_velocity(), seq, 30);
  fill(m.linear_acceleration(), seq, 40);
  fill(m.covariance(), seq, 100);
  fill(m.gyro_bias(), seq, 200);
  fill(m.accel_bias(), seq, 210);
  m.status(static_cast<msg::LocalizationStatus>((seq + 1) % 3));
  m.reason(static_cast<msg::StatusReason>((seq + 1) % 10));
  m.lidar_updates_accepted(static_cast<uint32_t>(seq * 10));
  m.lidar_updates_rejected(static_cast<uint32_t>(seq));
  m.time_since_lidar(v(seq, 300));
  return m;
}

template <>
inline msg::LocalizationOutput sample_of<msg::LocalizationOutput>(uint64_t seq, size_t) {
  msg::LocalizationOutput m;
  fill(m.header(), seq, 7);
  fill(m.pose(), seq, 1);
  m.speed(v(seq, 20));
  m.heading(v(seq, 21));
  m.yaw_rate(v(seq, 22));
  m.acceleration(v(seq, 23));
  fill(m.covariance(), seq, 100);
  m.status(static_cast<msg::LocalizationStatus>((seq + 2) % 3));
  m.reason(static_cast<msg::StatusReason>((seq + 2) % 10));
  return m;
}

template <>
inline msg::GroundTruth sample_of<msg::GroundTruth>(uint64_t seq, size_t) {
  msg::GroundTruth m;
  fill(m.header(), seq, 8);
  fill(m.pose(), seq, 1);
  fill(m.twist().linear(), seq, 20);
  fill(m.twist().angular(), seq, 30);
  fill(m.acceleration(), seq, 40);
  m.odometer(v(seq, 50));
  return m;
}

template <>
inline msg::Diagnostics sample_of<msg::Diagnostics>(uint64_t seq, size_t) {
  msg::Diagnostics m;
  fill(m.header(), seq, 9);
  m.component_name("component_" + std::to_string(seq));
  m.hostname("host");
  m.pid(static_cast<uint32_t>(1000 + seq));
  m.level(static_cast<msg::DiagnosticLevel>(seq % 4));
  m.message("message " + std::to_string(seq));
  for (int i = 0; i < 3; ++i) {
    msg::Counter c;
    c.key("counter_" + std::to_string(i));
    c.value(static_cast<int64_t>(seq) * 1000000000LL + i);
    m.counters().push_back(c);
    msg::KeyValue kv;
    kv.key("key_" + std::to_string(i));
    kv.value("value_" + std::to_string(seq + i));
    m.values().push_back(kv);
  }
  m.uptime_s(v(seq, 60));
  return m;
}

}  // namespace milepost::testing
