#pragma once
// Every field of every generated type filled with distinct values, the leaves a decoder must find
// in it, and one round-trip case per type: what the CDR decoder's tests check it against.
#include <milepost/common/cdr_value.hpp>
#include <milepost/common/idl_reflection.hpp>
#include <milepost/msg/idl_text.hpp>
#include <milepost/msg/serialization.hpp>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

namespace milepost::cdr_test {

namespace idl = milepost::idl;
namespace cdr = milepost::cdr;
namespace msg = milepost::msg;

using Flat = std::vector<std::pair<std::string, cdr::Scalar>>;

// ---------------------------------------------------------------------------------------------
// Every field of every generated type, in IDL order: one function per struct drives both the
// filler and the expectation, so the two cannot drift apart.

template <class V> void visit(V& v, const std::string& p, msg::Time& m) {
  v(p + "sec", m.sec());
  v(p + "nanosec", m.nanosec());
}
template <class V> void visit(V& v, const std::string& p, msg::Header& m) {
  v(p + "stamp", m.stamp());
  v(p + "frame_id", m.frame_id());
  v(p + "seq", m.seq());
}
template <class V> void visit(V& v, const std::string& p, msg::Vector3& m) {
  v(p + "x", m.x());
  v(p + "y", m.y());
  v(p + "z", m.z());
}
template <class V> void visit(V& v, const std::string& p, msg::Quaternion& m) {
  v(p + "x", m.x());
  v(p + "y", m.y());
  v(p + "z", m.z());
  v(p + "w", m.w());
}
template <class V> void visit(V& v, const std::string& p, msg::Pose& m) {
  v(p + "position", m.position());
  v(p + "orientation", m.orientation());
}
template <class V> void visit(V& v, const std::string& p, msg::Twist& m) {
  v(p + "linear", m.linear());
  v(p + "angular", m.angular());
}
template <class V> void visit(V& v, const std::string& p, msg::Counter& m) {
  v(p + "key", m.key());
  v(p + "value", m.value());
}
template <class V> void visit(V& v, const std::string& p, msg::KeyValue& m) {
  v(p + "key", m.key());
  v(p + "value", m.value());
}
template <class V> void visit(V& v, const std::string& p, msg::Diagnostics& m) {
  v(p + "header", m.header());
  v(p + "component_name", m.component_name());
  v(p + "hostname", m.hostname());
  v(p + "pid", m.pid());
  v(p + "level", m.level());
  v(p + "message", m.message());
  v(p + "counters", m.counters());
  v(p + "values", m.values());
  v(p + "uptime_s", m.uptime_s());
}
template <class V> void visit(V& v, const std::string& p, msg::GroundTruth& m) {
  v(p + "header", m.header());
  v(p + "pose", m.pose());
  v(p + "twist", m.twist());
  v(p + "acceleration", m.acceleration());
  v(p + "odometer", m.odometer());
}
template <class V> void visit(V& v, const std::string& p, msg::Marginal& m) {
  v(p + "lateral_mean", m.lateral_mean());
  v(p + "lateral_std", m.lateral_std());
  v(p + "longitudinal_mean", m.longitudinal_mean());
  v(p + "longitudinal_std", m.longitudinal_std());
  v(p + "yaw_mean", m.yaw_mean());
  v(p + "yaw_std", m.yaw_std());
  v(p + "peak_probability", m.peak_probability());
  v(p + "effective_samples", m.effective_samples());
  v(p + "lateral_pdf", m.lateral_pdf());
  v(p + "longitudinal_pdf", m.longitudinal_pdf());
  v(p + "yaw_pdf", m.yaw_pdf());
}
template <class V> void visit(V& v, const std::string& p, msg::LikelihoodDiagnostics& m) {
  v(p + "marginal", m.marginal());
  v(p + "best_cost", m.best_cost());
  v(p + "worst_cost", m.worst_cost());
  v(p + "points_used", m.points_used());
  v(p + "points_unmatched", m.points_unmatched());
}
template <class V> void visit(V& v, const std::string& p, msg::LidarPose& m) {
  v(p + "header", m.header());
  v(p + "pose", m.pose());
  v(p + "covariance", m.covariance());
  v(p + "status", m.status());
  v(p + "reason", m.reason());
  v(p + "mode", m.mode());
  v(p + "prior", m.prior());
  v(p + "ndt", m.ndt());
  v(p + "intensity", m.intensity());
  v(p + "fused", m.fused());
  v(p + "input_points", m.input_points());
  v(p + "hypotheses", m.hypotheses());
  v(p + "preprocess_ms", m.preprocess_ms());
  v(p + "optimization_ms", m.optimization_ms());
  v(p + "sampling_ms", m.sampling_ms());
  v(p + "total_ms", m.total_ms());
  v(p + "dropped_scans", m.dropped_scans());
}
template <class V> void visit(V& v, const std::string& p, msg::Pva& m) {
  v(p + "header", m.header());
  v(p + "pose", m.pose());
  v(p + "velocity", m.velocity());
  v(p + "angular_velocity", m.angular_velocity());
  v(p + "linear_acceleration", m.linear_acceleration());
  v(p + "covariance", m.covariance());
  v(p + "gyro_bias", m.gyro_bias());
  v(p + "accel_bias", m.accel_bias());
  v(p + "status", m.status());
  v(p + "reason", m.reason());
  v(p + "lidar_updates_accepted", m.lidar_updates_accepted());
  v(p + "lidar_updates_rejected", m.lidar_updates_rejected());
  v(p + "time_since_lidar", m.time_since_lidar());
}
template <class V> void visit(V& v, const std::string& p, msg::LocalizationOutput& m) {
  v(p + "header", m.header());
  v(p + "pose", m.pose());
  v(p + "speed", m.speed());
  v(p + "heading", m.heading());
  v(p + "yaw_rate", m.yaw_rate());
  v(p + "acceleration", m.acceleration());
  v(p + "covariance", m.covariance());
  v(p + "status", m.status());
  v(p + "reason", m.reason());
}
template <class V> void visit(V& v, const std::string& p, msg::PointCloud& m) {
  v(p + "header", m.header());
  v(p + "deskewed", m.deskewed());
  v(p + "x", m.x());
  v(p + "y", m.y());
  v(p + "z", m.z());
  v(p + "intensity", m.intensity());
  v(p + "ring", m.ring());
  v(p + "unit", m.unit());
  v(p + "time_offset", m.time_offset());
}
template <class V> void visit(V& v, const std::string& p, msg::Imu& m) {
  v(p + "header", m.header());
  v(p + "orientation", m.orientation());
  v(p + "orientation_covariance", m.orientation_covariance());
  v(p + "angular_velocity", m.angular_velocity());
  v(p + "angular_velocity_covariance", m.angular_velocity_covariance());
  v(p + "linear_acceleration", m.linear_acceleration());
  v(p + "linear_acceleration_covariance", m.linear_acceleration_covariance());
}
template <class V> void visit(V& v, const std::string& p, msg::GnssFix& m) {
  v(p + "header", m.header());
  v(p + "fix_type", m.fix_type());
  v(p + "satellites", m.satellites());
  v(p + "latitude", m.latitude());
  v(p + "longitude", m.longitude());
  v(p + "altitude", m.altitude());
  v(p + "utm_zone", m.utm_zone());
  v(p + "utm_north", m.utm_north());
  v(p + "easting", m.easting());
  v(p + "northing", m.northing());
  v(p + "position_covariance", m.position_covariance());
}
template <class V> void visit(V& v, const std::string& p, msg::VehicleCommand& m) {
  v(p + "header", m.header());
  v(p + "steering_command", m.steering_command());
  v(p + "acceleration_command", m.acceleration_command());
  v(p + "measured_speed", m.measured_speed());
  v(p + "measured_steering_angle", m.measured_steering_angle());
}

template <class T> struct is_array : std::false_type {};
template <class T, size_t N> struct is_array<std::array<T, N>> : std::true_type {};
template <class T> struct is_vector : std::false_type {};
template <class T> struct is_vector<std::vector<T>> : std::true_type {};

inline std::string index(const std::string& p, size_t i) { return p + "[" + std::to_string(i) + "]"; }

// Distinct, non-default values: negative and wide integers (every byte set), floats that are not
// exact decimals, strings with UTF-8, enums other than the first enumerator.
struct Filler {
  uint64_t k = 0;

  template <class T> void operator()(const std::string& p, T& x) {
    if constexpr (std::is_same_v<T, bool>) {
      x = (k++ % 2) == 0;
    } else if constexpr (std::is_enum_v<T>) {
      x = static_cast<T>(1 + (k++ % 2));
    } else if constexpr (std::is_same_v<T, char>) {
      x = static_cast<char>('a' + k++ % 26);
    } else if constexpr (std::is_integral_v<T>) {
      x = static_cast<T>(0x0123456789abcdefULL * ++k);
      if (x == 0) x = 1;
    } else if constexpr (std::is_floating_point_v<T>) {
      ++k;
      x = static_cast<T>((k % 2 ? -1.0 : 1.0) * (static_cast<double>(k) + 1.0 / 3.0));
    } else if constexpr (std::is_same_v<T, std::string>) {
      x = "s" + std::to_string(k++) + "-\xc3\xa9";
    } else if constexpr (is_array<T>::value) {
      for (size_t i = 0; i < x.size(); ++i) (*this)(index(p, i), x[i]);
    } else if constexpr (is_vector<T>::value) {
      using E = typename T::value_type;
      x.resize(std::is_class_v<E> && !std::is_same_v<E, std::string> ? 2 : 3 + k % 4);
      for (size_t i = 0; i < x.size(); ++i) {
        if constexpr (std::is_same_v<E, bool>) {
          x[i] = (k++ % 2) == 0;
        } else {
          (*this)(index(p, i), x[i]);
        }
      }
    } else {
      visit(*this, p + ".", x);
    }
  }
};

// The (path, value) leaves the decoder must produce for an object, in wire order.
struct Expector {
  Flat out;

  template <class T> void operator()(const std::string& p, T& x) {
    if constexpr (std::is_same_v<T, bool>) {
      out.emplace_back(p, x);
    } else if constexpr (std::is_enum_v<T>) {
      out.emplace_back(p, static_cast<uint64_t>(x));
    } else if constexpr (std::is_same_v<T, char>) {
      out.emplace_back(p, std::string(1, x));
    } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
      out.emplace_back(p, static_cast<int64_t>(x));
    } else if constexpr (std::is_integral_v<T>) {
      out.emplace_back(p, static_cast<uint64_t>(x));
    } else if constexpr (std::is_floating_point_v<T>) {
      out.emplace_back(p, static_cast<double>(x));
    } else if constexpr (std::is_same_v<T, std::string>) {
      out.emplace_back(p, x);
    } else if constexpr (is_array<T>::value || is_vector<T>::value) {
      for (size_t i = 0; i < x.size(); ++i) {
        if constexpr (std::is_same_v<typename T::value_type, bool>) {
          out.emplace_back(index(p, i), static_cast<bool>(x[i]));
        } else {
          (*this)(index(p, i), x[i]);
        }
      }
    } else {
      visit(*this, p + ".", x);
    }
  }
};

// The leaves of a decoded tree, in order, with the same path spelling as Expector.
inline void flatten(const cdr::Value& v, const std::string& path, Flat& out) {
  switch (v.kind) {
    case cdr::Value::Kind::Scalar:
    case cdr::Value::Kind::Enum: out.emplace_back(path, v.scalar); return;
    case cdr::Value::Kind::Struct:
      for (size_t i = 0; i < v.items.size(); ++i)
        flatten(v.items[i], (path.empty() ? "" : path + ".") + v.decl->members[i].name, out);
      return;
    case cdr::Value::Kind::List:
      for (size_t i = 0; i < v.size(); ++i) flatten(v.element(i), index(path, i), out);
      return;
  }
}

inline std::string show(const cdr::Scalar& s) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::string>)
          return "\"" + x + "\"";
        else if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, double>) {
          char b[40];
          std::snprintf(b, sizeof b, "%.17g (double)", x);
          return b;
        } else
          return std::to_string(x) + (std::is_same_v<T, int64_t> ? " (int64)" : " (uint64)");
      },
      s);
}

inline void expect_same_leaves(const Flat& expected, const Flat& decoded, const std::string& what) {
  ASSERT_EQ(expected.size(), decoded.size()) << what << ": number of leaf values";
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(expected[i].first, decoded[i].first) << what << ": leaf " << i;
    EXPECT_TRUE(expected[i].second == decoded[i].second)
        << what << ": " << expected[i].first << " expected " << show(expected[i].second) << ", decoded "
        << show(decoded[i].second);
  }
}

// Fast CDR writing big endian, the other encapsulation a reader must accept.
template <class T> std::vector<uint8_t> serialize_big_endian(const T& m) {
  std::vector<char> buf(T::getCdrSerializedSize(m) + 64);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::BIG_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  m.serialize(ser);
  return std::vector<uint8_t>(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(ser.getSerializedDataLength()));
}

inline const idl::TypeRegistry& reg() { return idl::TypeRegistry::builtin(); }
inline idl::TypeRegistry registry_of(const std::string& text) { return idl::TypeRegistry::from_text("test.idl", text); }

// One round-trip case per generated type: fill, serialize as Fast DDS does, decode, compare.
struct RoundTrip {
  std::function<void(bool big_endian)> run;
};

template <class T> std::pair<std::string, RoundTrip> round_trip() {
  return {msg::TypeSupport<T>::name, RoundTrip{[](bool big_endian) {
            T m;
            Filler fill;
            visit(fill, "", m);
            Expector expect;
            visit(expect, "", m);
            std::vector<uint8_t> bytes = big_endian ? serialize_big_endian(m) : msg::serialize(m);
            ASSERT_GE(bytes.size(), 4u);
            EXPECT_EQ(bytes[1], big_endian ? 0x00 : 0x01);
            const idl::Decl& type = reg().get_struct(msg::TypeSupport<T>::name);
            cdr::Value v = cdr::decode(type, bytes);
            Flat decoded;
            flatten(v, "", decoded);
            expect_same_leaves(expect.out, decoded, std::string(msg::TypeSupport<T>::name) +
                                                        (big_endian ? " (big endian)" : " (little endian)"));
          }}};
}

inline const std::map<std::string, RoundTrip>& round_trips() {
  static const std::map<std::string, RoundTrip> cases = {
      round_trip<msg::Time>(),         round_trip<msg::Header>(),
      round_trip<msg::Vector3>(),      round_trip<msg::Quaternion>(),
      round_trip<msg::Pose>(),         round_trip<msg::Twist>(),
      round_trip<msg::Counter>(),      round_trip<msg::KeyValue>(),
      round_trip<msg::Diagnostics>(),  round_trip<msg::GroundTruth>(),
      round_trip<msg::Marginal>(),     round_trip<msg::LikelihoodDiagnostics>(),
      round_trip<msg::LidarPose>(),    round_trip<msg::Pva>(),
      round_trip<msg::LocalizationOutput>(), round_trip<msg::PointCloud>(),
      round_trip<msg::Imu>(),          round_trip<msg::GnssFix>(),
      round_trip<msg::VehicleCommand>(),
  };
  return cases;
}

inline msg::LidarPose sample_lidar_pose() {
  msg::LidarPose m;
  m.header().stamp().sec(1700000000);
  m.header().stamp().nanosec(123456789);
  m.header().frame_id("map");
  m.header().seq(42);
  m.pose().position().x(512345.25);
  m.pose().orientation().w(1.0);
  m.covariance()[0] = 1e-9;
  m.covariance()[35] = 0.1;
  m.status(msg::STATUS_DEGRADED);
  m.reason(msg::REASON_MULTI_MODAL);
  m.mode(msg::MODE_INTENSITY_ONLY);
  m.ndt().points_used(5000);
  m.fused().yaw_pdf({0.5f, 0.25f, 0.1f});
  m.dropped_scans(std::numeric_limits<uint64_t>::max());
  return m;
}

}  // namespace milepost::cdr_test
