// IDL reflection and the dynamic CDR decoder, checked against what fastddsgen's generated code
// and Fast CDR actually write.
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

namespace {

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

std::string index(const std::string& p, size_t i) { return p + "[" + std::to_string(i) + "]"; }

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
void flatten(const cdr::Value& v, const std::string& path, Flat& out) {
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

std::string show(const cdr::Scalar& s) {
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

void expect_same_leaves(const Flat& expected, const Flat& decoded, const std::string& what) {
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

const idl::TypeRegistry& reg() { return idl::TypeRegistry::builtin(); }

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

const std::map<std::string, RoundTrip>& round_trips() {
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

// The struct names found by the same textual scan embed_idl.cmake does for types.hpp, so the
// registry is checked against something other than its own parser.
std::set<std::string> structs_in_idl_text() {
  auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::set<std::string> names;
  for (const auto& f : msg::idl_files()) {
    const std::string& t = f.text;
    for (size_t p = t.find("struct"); p != std::string::npos; p = t.find("struct", p + 1)) {
      size_t q = p + 6;
      if ((p > 0 && ident(t[p - 1])) || q >= t.size() || !std::isspace(static_cast<unsigned char>(t[q]))) continue;
      while (q < t.size() && std::isspace(static_cast<unsigned char>(t[q]))) ++q;
      size_t e = q;
      while (e < t.size() && ident(t[e])) ++e;
      if (e > q) names.insert(t.substr(q, e - q));
    }
  }
  return names;
}

msg::LidarPose sample_lidar_pose() {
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

// Structural equality of two declarations (from different registries).
void expect_equivalent(const idl::Decl& a, const idl::Decl& b);

void expect_equivalent(const idl::TypeSpec& a, const idl::TypeSpec& b, const std::string& where) {
  ASSERT_EQ(static_cast<int>(a.kind), static_cast<int>(b.kind)) << where;
  EXPECT_EQ(static_cast<int>(a.primitive), static_cast<int>(b.primitive)) << where;
  EXPECT_EQ(a.bound.value, b.bound.value) << where;
  ASSERT_EQ(a.dims.size(), b.dims.size()) << where;
  for (size_t i = 0; i < a.dims.size(); ++i) EXPECT_EQ(a.dims[i].value, b.dims[i].value) << where;
  ASSERT_EQ(a.element == nullptr, b.element == nullptr) << where;
  if (a.element) expect_equivalent(*a.element, *b.element, where + "<element>");
  ASSERT_EQ(a.decl == nullptr, b.decl == nullptr) << where;
  if (a.decl) expect_equivalent(*a.decl, *b.decl);
}

void expect_equivalent(const idl::Decl& a, const idl::Decl& b) {
  ASSERT_EQ(a.qualified, b.qualified);
  EXPECT_EQ(static_cast<int>(a.kind), static_cast<int>(b.kind)) << a.qualified;
  ASSERT_EQ(a.members.size(), b.members.size()) << a.qualified;
  for (size_t i = 0; i < a.members.size(); ++i) {
    EXPECT_EQ(a.members[i].name, b.members[i].name) << a.qualified;
    expect_equivalent(a.members[i].type, b.members[i].type, a.qualified + "." + a.members[i].name);
  }
  ASSERT_EQ(a.enumerators.size(), b.enumerators.size()) << a.qualified;
  for (size_t i = 0; i < a.enumerators.size(); ++i) {
    EXPECT_EQ(a.enumerators[i].name, b.enumerators[i].name) << a.qualified;
    EXPECT_EQ(a.enumerators[i].value, b.enumerators[i].value) << a.qualified;
  }
  if (a.kind == idl::Decl::Kind::Typedef || a.kind == idl::Decl::Kind::Const)
    expect_equivalent(a.type, b.type, a.qualified);
  EXPECT_TRUE(a.value == b.value) << a.qualified;
}

idl::TypeRegistry registry_of(const std::string& text) { return idl::TypeRegistry::from_text("test.idl", text); }

// ---------------------------------------------------------------------------------------------
// Parsing

TEST(IdlParser, ParsesEveryEmbeddedFile) {
  const auto& files = msg::idl_files();
  ASSERT_GE(files.size(), 6u);
  for (const auto& f : files) {
    // This file first, so its own #includes are what pulls in the others.
    std::vector<msg::IdlFile> set = {f};
    for (const auto& o : files)
      if (o.name != f.name) set.push_back(o);
    idl::TypeRegistry r(set);
    size_t from_file = 0;
    for (const idl::Decl* d : r.decls()) from_file += d->file == f.name;
    EXPECT_GT(from_file, 0u) << f.name << " declares nothing";
  }
}

TEST(TypeRegistry, FindsEveryStructByEitherNameForm) {
  std::set<std::string> expected = structs_in_idl_text();
  ASSERT_GE(expected.size(), 19u);
  for (const auto& name : expected) {
    const idl::Decl* a = reg().find("milepost::msg::" + name);
    ASSERT_NE(a, nullptr) << name;
    EXPECT_EQ(a->kind, idl::Decl::Kind::Struct) << name;
    EXPECT_EQ(reg().find("milepost/msg/" + name), a) << name;
    EXPECT_EQ(reg().find("::milepost::msg::" + name), a) << name;
  }
  EXPECT_EQ(reg().structs().size(), expected.size());
  EXPECT_EQ(reg().find("milepost::msg::NoSuchType"), nullptr);
  EXPECT_THROW(reg().get("milepost::msg::NoSuchType"), idl::IdlError);
  EXPECT_THROW(reg().get_struct("milepost::msg::LocalizationStatus"), idl::IdlError);
}

TEST(TypeRegistry, DescribesMembersAsWritten) {
  const idl::Decl& lidar = reg().get_struct("milepost::msg::LidarPose");
  ASSERT_NE(lidar.member("covariance"), nullptr);
  const idl::TypeSpec& cov = lidar.member("covariance")->type;
  EXPECT_EQ(cov.kind, idl::TypeSpec::Kind::Array);
  ASSERT_EQ(cov.dims.size(), 1u);
  EXPECT_EQ(cov.dims[0].value, 36u);
  EXPECT_EQ(cov.element->primitive, idl::Primitive::Float64);
  EXPECT_EQ(lidar.member("status")->type.decl, reg().find("milepost::msg::LocalizationStatus"));
  EXPECT_EQ(lidar.member("header")->type.decl->member("stamp")->type.decl->qualified, "milepost::msg::Time");
  EXPECT_EQ(lidar.file, "Localization.idl");

  const idl::Decl& cloud = reg().get_struct("milepost::msg::PointCloud");
  const idl::TypeSpec& x = cloud.member("x")->type;
  EXPECT_EQ(x.kind, idl::TypeSpec::Kind::Sequence);
  EXPECT_EQ(x.bound.value, 0u);
  EXPECT_EQ(x.element->primitive, idl::Primitive::Float32);
  EXPECT_EQ(cloud.member("ring")->type.element->primitive, idl::Primitive::UInt16);
  EXPECT_EQ(cloud.member("unit")->type.element->primitive, idl::Primitive::Octet);

  const idl::Decl& reason = reg().get("milepost::msg::StatusReason");
  ASSERT_EQ(reason.enumerators.size(), 10u);
  EXPECT_EQ(reason.enumerators[9].name, "REASON_COVARIANCE_TOO_LARGE");
  EXPECT_EQ(reason.enumerators[9].value, 9u);

  const idl::Decl& max_points = reg().get("milepost::msg::POINT_CLOUD_MAX_POINTS");
  EXPECT_EQ(max_points.kind, idl::Decl::Kind::Const);
  EXPECT_TRUE(max_points.value == idl::ConstValue(uint64_t{300000}));
}

TEST(IdlParser, ReadsTheWiderIdlSubset) {
  idl::TypeRegistry r({{"base.idl", R"idl(
#ifndef BASE_IDL
#define BASE_IDL
#pragma once
module base { const long N = 0x4; /* block
  comment */ const unsigned long long BIG = 18446744073709551615; };
#endif
)idl"},
                       {"wide.idl", R"idl(// line comment
#include "idl/base.idl"
module outer {
  module inner {
    const unsigned long M = base::N << 1 | 1;   // 9
    const double HALF = 1.0 / 2;
    const string NAME = "a" "b";
    const boolean YES = TRUE;
    typedef double Mat3[3][3];
    typedef sequence<long, M> Ints;
    struct Fwd;
    enum Color { @value(3) RED, GREEN, @value(10) BLUE };
    @topic(name = "x (y)", platform = "*")
    struct All {
      @key int8 a; uint8 b; int16 c; uint16 d; int32 e; uint32 f; int64 g; uint64 h;
      short s; unsigned short us; long l; unsigned long ul; long long ll; unsigned long long ull;
      float fl; double db; boolean bo; octet oc; char ch;
      string<M> bounded;
      @verbatim(language = "comment", text = "has ) inside")
      sequence<sequence<long>> nested;
      sequence<float, ::base::N> small;
      double grid[2][base::N];
      Mat3 r, q[2];
      Ints ints;
      Color color;
    };
  };
  struct User { inner::All all; ::outer::inner::Color c; };
};

)idl"}});
  const idl::Decl& all = r.get_struct("outer::inner::All");
  ASSERT_EQ(all.members.size(), 27u);
  const std::vector<idl::Primitive> prims = {
      idl::Primitive::Int8,   idl::Primitive::UInt8,  idl::Primitive::Int16,   idl::Primitive::UInt16,
      idl::Primitive::Int32,  idl::Primitive::UInt32, idl::Primitive::Int64,   idl::Primitive::UInt64,
      idl::Primitive::Int16,  idl::Primitive::UInt16, idl::Primitive::Int32,   idl::Primitive::UInt32,
      idl::Primitive::Int64,  idl::Primitive::UInt64, idl::Primitive::Float32, idl::Primitive::Float64,
      idl::Primitive::Bool,   idl::Primitive::Octet,  idl::Primitive::Char};
  for (size_t i = 0; i < prims.size(); ++i) {
    EXPECT_EQ(all.members[i].type.kind, idl::TypeSpec::Kind::Primitive) << all.members[i].name;
    EXPECT_EQ(all.members[i].type.primitive, prims[i]) << all.members[i].name;
  }
  EXPECT_EQ(all.member("bounded")->type.primitive, idl::Primitive::String);
  EXPECT_EQ(all.member("bounded")->type.bound.value, 9u);
  EXPECT_EQ(all.member("bounded")->type.bound.constant, r.find("outer::inner::M"));
  const idl::TypeSpec& nested = all.member("nested")->type;
  EXPECT_EQ(nested.kind, idl::TypeSpec::Kind::Sequence);
  EXPECT_EQ(nested.element->kind, idl::TypeSpec::Kind::Sequence);
  EXPECT_EQ(all.member("small")->type.bound.value, 4u);
  const idl::TypeSpec& grid = all.member("grid")->type;
  ASSERT_EQ(grid.dims.size(), 2u);
  EXPECT_EQ(grid.dims[0].value, 2u);
  EXPECT_EQ(grid.dims[1].value, 4u);
  const idl::TypeSpec& q = all.member("q")->type;
  ASSERT_EQ(q.kind, idl::TypeSpec::Kind::Array);
  EXPECT_EQ(idl::resolve(*q.element).dims.size(), 2u);
  EXPECT_EQ(idl::resolve(all.member("r")->type).dims[1].value, 3u);
  EXPECT_EQ(idl::resolve(all.member("ints")->type).bound.value, 9u);

  const idl::Decl& color = r.get("outer::inner::Color");
  ASSERT_EQ(color.enumerators.size(), 3u);
  EXPECT_EQ(color.enumerators[0].value, 3u);
  EXPECT_EQ(color.enumerators[1].value, 4u);
  EXPECT_EQ(color.enumerators[2].value, 10u);
  EXPECT_EQ(r.get("outer::User").member("c")->type.decl, &color);

  EXPECT_TRUE(r.get("base::BIG").value == idl::ConstValue(std::numeric_limits<uint64_t>::max()));
  EXPECT_TRUE(r.get("outer::inner::HALF").value == idl::ConstValue(0.5));
  EXPECT_TRUE(r.get("outer::inner::NAME").value == idl::ConstValue(std::string("ab")));
  EXPECT_TRUE(r.get("outer::inner::YES").value == idl::ConstValue(true));
  EXPECT_EQ(r.find("outer::inner::Fwd"), nullptr);  // a forward declaration declares nothing yet
}

TEST(IdlParser, IncludesResolveByPathThenFileNameAndCyclesAreErrors) {
  // Two files named T.idl: the include's path decides which one is read.
  idl::TypeRegistry r({{"b/T.idl", "module b { struct T { long x; }; };"},
                       {"a/T.idl", "module a { struct T { double y; }; };"},
                       {"main.idl", "#include \"a/T.idl\"\nmodule m { struct S { a::T t; }; };"}});
  EXPECT_EQ(r.get("a::T").file, "a/T.idl");
  EXPECT_EQ(r.get_struct("m::S").member("t")->type.decl, r.find("a::T"));

  try {
    idl::TypeRegistry({{"x.idl", "#include \"y.idl\"\n"}, {"y.idl", "\n#include \"x.idl\"\n"}});
    ADD_FAILURE() << "an include cycle was accepted";
  } catch (const idl::IdlError& e) {
    EXPECT_EQ(e.file(), "y.idl") << e.what();
    EXPECT_EQ(e.line(), 2) << e.what();
    EXPECT_NE(std::string(e.what()).find("cycle"), std::string::npos) << e.what();
  }
}

TEST(IdlParser, ErrorsNameFileAndLine) {
  struct Bad {
    const char* text;
    int line;
    const char* says;
  };
  const std::vector<Bad> cases = {
      {"module m {\n  struct S {\n    Unknown u;\n  };\n};\n", 3, "unknown type 'Unknown'"},
      {"module m {\n  struct S {\n    long a\n  };\n};\n", 4, "expected ';'"},
      {"module m {\n  union U switch (long) { case 1: long a; };\n};\n", 2, "not supported"},
      {"#include \"Missing.idl\"\n", 1, "cannot include 'Missing.idl'"},
      {"struct S { long a; };\n\nstruct S { long b; };\n", 3, "already declared at test.idl:1"},
      {"struct S { long a; long a; };\n", 1, "two members named 'a'"},
      {"/* never closed\n struct S {};", 1, "unterminated"},
      {"struct S {\n  double m[0];\n};\n", 2, "array dimension"},
      {"const octet X = 300;\n", 1, "fits octet"},
      {"struct S { long double d; };\n", 1, "long double"},
      {"struct S : Base { long a; };\n", 1, "inheritance"},
      {"module m {\n  struct S { long a; };\n", 3, "missing '}'"},
      {"struct S { S inner; };\n", 1, "unknown type 'S'"},
  };
  for (const auto& c : cases) {
    try {
      registry_of(c.text);
      ADD_FAILURE() << "no error for: " << c.text;
    } catch (const idl::IdlError& e) {
      EXPECT_EQ(e.file(), "test.idl") << c.text;
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find("test.idl:" + std::to_string(c.line)), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Decoding

TEST(CdrDecode, EveryStructTypeHasARoundTripCase) {
  std::set<std::string> have;
  for (const auto& [name, c] : round_trips()) have.insert(name);
  std::set<std::string> want;
  for (const idl::Decl* d : reg().structs()) want.insert(d->qualified);
  EXPECT_EQ(have, want) << "add a visit() and a round_trip<T>() for every new IDL struct";
}

TEST(CdrDecode, EveryStructTypeDecodesToTheValuesFastCdrWrote) {
  for (const auto& [name, c] : round_trips()) {
    SCOPED_TRACE(name);
    c.run(false);
  }
}

TEST(CdrDecode, EveryStructTypeDecodesFromBigEndian) {
  for (const auto& [name, c] : round_trips()) {
    SCOPED_TRACE(name);
    c.run(true);
  }
}

TEST(CdrDecode, ReadsPathsEnumLabelsAndTypedSequences) {
  msg::LidarPose m = sample_lidar_pose();
  const std::vector<uint8_t> bytes = msg::serialize(m);
  cdr::Value v = cdr::decode("milepost::msg::LidarPose", bytes.data(), bytes.size());
  EXPECT_EQ(v.at("header.stamp.sec").as_int(), 1700000000);
  EXPECT_EQ(v.at("header.stamp.nanosec").as_uint(), 123456789u);
  EXPECT_EQ(v.at("header.frame_id").as_string(), "map");
  EXPECT_EQ(v.at("header.seq").as_uint(), 42u);
  EXPECT_EQ(v.at("pose.position.x").as_double(), 512345.25);
  EXPECT_EQ(v.at("covariance[0]").as_double(), 1e-9);
  EXPECT_EQ(v.at("covariance[35]").as_double(), 0.1);
  EXPECT_EQ(v.field("covariance").size(), 36u);
  EXPECT_EQ(v.at("status").enum_label(), "STATUS_DEGRADED");
  EXPECT_EQ(v.at("reason").enum_label(), "REASON_MULTI_MODAL");
  EXPECT_EQ(v.at("reason").as_uint(), static_cast<uint64_t>(msg::REASON_MULTI_MODAL));
  EXPECT_EQ(v.at("mode").as_string(), "MODE_INTENSITY_ONLY");
  EXPECT_EQ(v.at("ndt.points_used").as_uint(), 5000u);
  EXPECT_EQ(v.at("fused.yaw_pdf[2]").as_double(), static_cast<double>(0.1f));
  EXPECT_EQ(v.at("fused.yaw_pdf").vector<float>(), (std::vector<float>{0.5f, 0.25f, 0.1f}));
  EXPECT_EQ(v.at("dropped_scans").as_uint(), std::numeric_limits<uint64_t>::max());
  EXPECT_THROW(v.at("dropped_scans").as_int(), std::out_of_range);
  EXPECT_THROW(v.at("no_such_field"), std::out_of_range);
  EXPECT_THROW(v.at("covariance[36]"), std::out_of_range);
  EXPECT_THROW(v.at("covariance[1].x"), std::out_of_range);
  EXPECT_THROW(v.at("header.frame_id").as_double(), std::invalid_argument);

  msg::PointCloud cloud;
  cloud.deskewed(true);
  cloud.x({1.0f, 2.0f, 3.5f});
  cloud.ring({0, 31, 65535});
  cloud.unit({0, 1, 255});
  cdr::Value c = cdr::decode(reg().get_struct("milepost/msg/PointCloud"), msg::serialize(cloud));
  EXPECT_TRUE(c.at("deskewed").as_bool());
  EXPECT_EQ(c.at("x[2]").as_double(), 3.5);
  EXPECT_EQ(c.at("ring").vector<uint16_t>(), (std::vector<uint16_t>{0, 31, 65535}));
  EXPECT_EQ(c.at("unit").vector<uint8_t>(), (std::vector<uint8_t>{0, 1, 255}));
  EXPECT_EQ(c.at("y").size(), 0u);
  EXPECT_THROW(c.at("x").vector<double>(), std::bad_variant_access);

  msg::Diagnostics d;
  d.level(msg::DIAG_STALE);
  d.counters().resize(2);
  d.counters()[1].key("dropped");
  d.counters()[1].value(-7);
  d.uptime_s(12.5);
  cdr::Value dv = cdr::decode(reg().get_struct("milepost::msg::Diagnostics"), msg::serialize(d));
  EXPECT_EQ(dv.at("level").enum_label(), "DIAG_STALE");
  EXPECT_EQ(dv.at("counters[1].key").as_string(), "dropped");
  EXPECT_EQ(dv.at("counters[1].value").as_int(), -7);
  EXPECT_EQ(dv.at("values").size(), 0u);
  EXPECT_EQ(dv.at("uptime_s").as_double(), 12.5);

  msg::GnssFix g;
  g.fix_type(msg::GNSS_RTK_FIXED);
  g.utm_north(true);
  g.satellites(17);
  g.position_covariance()[8] = 2.25;
  cdr::Value gv = cdr::decode(reg().get_struct("milepost::msg::GnssFix"), msg::serialize(g));
  EXPECT_EQ(gv.at("fix_type").enum_label(), "GNSS_RTK_FIXED");
  EXPECT_TRUE(gv.at("utm_north").as_bool());
  EXPECT_EQ(gv.at("satellites").as_uint(), 17u);
  EXPECT_EQ(gv.at("position_covariance[8]").as_double(), 2.25);
}

TEST(CdrDecode, DecodesAHandBuiltBigEndianHeader) {
  // milepost::msg::Header {stamp {sec = -2, nanosec = 0x01020304}, frame_id = "ab", seq = 5}
  const std::vector<uint8_t> bytes = {
      0x00, 0x00, 0x00, 0x00,                          // encapsulation: CDR big endian
      0xff, 0xff, 0xff, 0xfe,                          // sec
      0x01, 0x02, 0x03, 0x04,                          // nanosec
      0x00, 0x00, 0x00, 0x03, 'a', 'b', 0x00,          // frame_id, length counts the NUL
      0x00,                                            // pad seq to 8 (offset 16 after the header)
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x05,  // seq
  };
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::Header"), bytes);
  EXPECT_EQ(v.at("stamp.sec").as_int(), -2);
  EXPECT_EQ(v.at("stamp.nanosec").as_uint(), 0x01020304u);
  EXPECT_EQ(v.at("frame_id").as_string(), "ab");
  EXPECT_EQ(v.at("seq").as_uint(), 5u);

  // The same message written by Fast CDR in big endian is byte for byte the hand-built one.
  msg::Header h;
  h.stamp().sec(-2);
  h.stamp().nanosec(0x01020304);
  h.frame_id("ab");
  h.seq(5);
  EXPECT_EQ(serialize_big_endian(h), bytes);
}

TEST(CdrDecode, EveryTruncatedPrefixThrowsWithAnOffset) {
  msg::LidarPose lidar = sample_lidar_pose();
  msg::Diagnostics diag;
  diag.header().frame_id("base_link");
  diag.component_name("lidar_localizer");
  diag.counters().resize(3);
  diag.counters()[2].key("k");
  diag.values().resize(1);
  diag.values()[0].value("v");
  msg::PointCloud cloud;
  cloud.x({1, 2, 3});
  cloud.ring({1, 2, 3});
  cloud.unit({1, 2, 3});
  cloud.time_offset({0.1f, 0.2f, 0.3f});
  const std::vector<std::pair<std::string, std::vector<uint8_t>>> samples = {
      {"milepost::msg::LidarPose", msg::serialize(lidar)},
      {"milepost::msg::Diagnostics", msg::serialize(diag)},
      {"milepost::msg::PointCloud", msg::serialize(cloud)},
  };
  for (const auto& [name, full] : samples) {
    const idl::Decl& type = reg().get_struct(name);
    ASSERT_NO_THROW(cdr::decode(type, full));
    for (size_t n = 0; n < full.size(); ++n) {
      // An exact-size copy, so a read past the end is a real out-of-bounds access under ASan.
      std::vector<uint8_t> prefix(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      try {
        cdr::decode(type, prefix);
        ADD_FAILURE() << name << ": a " << n << "-byte prefix of " << full.size() << " decoded";
      } catch (const cdr::CdrError& e) {
        EXPECT_LE(e.offset(), n) << e.what();
        EXPECT_NE(std::string(e.what()).find("offset"), std::string::npos);
      }
    }
  }
}

TEST(CdrDecode, CorruptLengthsAndBooleansThrowBeforeAllocating) {
  msg::PointCloud cloud;
  cloud.deskewed(true);
  cloud.x({1, 2, 3});
  const std::vector<uint8_t> good = msg::serialize(cloud);
  const idl::Decl& type = reg().get_struct("milepost::msg::PointCloud");
  // Layout after the 4-byte header: sec 0..3, nanosec 4..7, frame_id length 8..11 (1: just the
  // NUL) and NUL at 12, padding to 16, seq 16..23, deskewed 24, padding, x count 28..31.
  ASSERT_EQ(good[4 + 8], 1);
  ASSERT_EQ(good[4 + 24], 1);
  ASSERT_EQ(good[4 + 28], 3);

  std::vector<uint8_t> huge_count = good;
  for (int i = 0; i < 4; ++i) huge_count[4 + 28 + i] = 0xff;
  try {
    cdr::decode(type, huge_count);
    ADD_FAILURE() << "a 4-billion-element sequence decoded";
  } catch (const cdr::CdrError& e) {
    EXPECT_EQ(e.offset(), 4u + 32u) << e.what();
    EXPECT_EQ(e.path(), "x") << e.what();
  }

  std::vector<uint8_t> huge_string = good;
  huge_string[4 + 8 + 3] = 0x7f;
  try {
    cdr::decode(type, huge_string);
    ADD_FAILURE() << "a 2 GB string decoded";
  } catch (const cdr::CdrError& e) {
    EXPECT_EQ(e.path(), "header.frame_id") << e.what();
  }

  std::vector<uint8_t> bad_bool = good;
  bad_bool[4 + 24] = 2;
  try {
    cdr::decode(type, bad_bool);
    ADD_FAILURE() << "boolean byte 2 decoded";
  } catch (const cdr::CdrError& e) {
    EXPECT_EQ(e.path(), "deskewed") << e.what();
    EXPECT_EQ(e.offset(), 4u + 25u) << e.what();
  }

  msg::Diagnostics diag;
  diag.counters().resize(1);
  std::vector<uint8_t> d = msg::serialize(diag);
  const idl::Decl& dtype = reg().get_struct("milepost::msg::Diagnostics");
  // After the header (24 bytes) come component_name 24..28, hostname 32..36, pid 40, level 44,
  // message 48..52 and the counters count at 56: patch it to 0x40000001 elements of at least
  // 12 bytes each.
  ASSERT_EQ(cdr::decode(dtype, d).at("counters").size(), 1u);
  ASSERT_EQ(d[4 + 56], 1);
  d[4 + 56 + 3] = 0x40;
  EXPECT_THROW(cdr::decode(dtype, d), cdr::CdrError);
}

TEST(CdrDecode, RejectsOtherEncapsulations) {
  msg::Time t;
  std::vector<uint8_t> bytes = msg::serialize(t);
  const idl::Decl& type = reg().get_struct("milepost::msg::Time");
  for (uint8_t kind : {0x02, 0x03, 0x07, 0x0b, 0x55}) {
    bytes[1] = kind;
    EXPECT_THROW(cdr::decode(type, bytes), cdr::CdrError) << int{kind};
  }
  bytes[0] = 0x01;
  bytes[1] = 0x01;
  EXPECT_THROW(cdr::decode(type, bytes), cdr::CdrError);
  EXPECT_THROW(cdr::decode(type, std::vector<uint8_t>{0x00, 0x01}), cdr::CdrError);
  EXPECT_THROW(cdr::decode(reg().get("milepost::msg::LocalizationStatus"), bytes), cdr::CdrError);
}

TEST(CdrDecode, FollowsFastCdrForEmptySequencesArraysAndOtherPrimitives) {
  idl::TypeRegistry r = registry_of(R"(
module t {
  typedef double Row[3];
  struct Item { char c; string s; };
  struct S {
    sequence<double> empty;     // Fast CDR writes only the count, no alignment for the elements
    unsigned long after_empty;
    octet o;
    sequence<double> empty2;
    unsigned long after_empty2;
    double m[2][3];
    Row rows[2];
    int8 i8;
    short i16;
    Item items[2];
    sequence<boolean> flags;
    long long last;
  };
};
)");
  char buf[512] = {};
  eprosima::fastcdr::FastBuffer fb(buf, sizeof buf);
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  ser << std::vector<double>{} << uint32_t{0xAABBCCDD} << uint8_t{7} << std::vector<double>{} << uint32_t{9};
  std::array<std::array<double, 3>, 2> m = {{{1, 2, 3}, {4, 5, 6}}};
  ser << m << m;
  ser << int8_t{-5} << int16_t{-300};
  ser << 'x' << std::string("one") << 'y' << std::string("");
  ser << std::vector<bool>{true, false, true} << int64_t{-1234567890123};
  std::vector<uint8_t> bytes(buf, buf + ser.getSerializedDataLength());

  cdr::Value v = cdr::decode(r.get_struct("t::S"), bytes);
  EXPECT_EQ(v.at("empty").size(), 0u);
  EXPECT_EQ(v.at("after_empty").as_uint(), 0xAABBCCDDu);
  EXPECT_EQ(v.at("o").as_uint(), 7u);
  EXPECT_EQ(v.at("after_empty2").as_uint(), 9u);
  EXPECT_EQ(v.at("m[1][2]").as_double(), 6.0);
  EXPECT_EQ(v.at("m[0]").vector<double>(), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(v.at("rows[1][0]").as_double(), 4.0);
  EXPECT_EQ(v.at("i8").as_int(), -5);
  EXPECT_EQ(v.at("i16").as_int(), -300);
  EXPECT_EQ(v.at("items[0].c").as_string(), "x");
  EXPECT_EQ(v.at("items[0].s").as_string(), "one");
  EXPECT_EQ(v.at("items[1].c").as_string(), "y");
  EXPECT_EQ(v.at("items[1].s").as_string(), "");
  EXPECT_TRUE(v.at("flags[0]").as_bool());
  EXPECT_FALSE(v.at("flags[1]").as_bool());
  EXPECT_EQ(v.at("last").as_int(), -1234567890123);
}

TEST(CdrDecode, KeepsALargePointCloudAsTypedBuffers) {
  msg::PointCloud cloud;
  const size_t n = msg::POINT_CLOUD_MAX_POINTS;
  cloud.x().resize(n);
  cloud.ring().resize(n);
  cloud.unit().resize(n);
  for (size_t i = 0; i < n; ++i) {
    cloud.x()[i] = static_cast<float>(i) * 0.5f;
    cloud.ring()[i] = static_cast<uint16_t>(i % 128);
    cloud.unit()[i] = static_cast<uint8_t>(i % 3);
  }
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::PointCloud"), msg::serialize(cloud));
  EXPECT_TRUE(v.at("x").typed);
  EXPECT_EQ(v.at("x").vector<float>(), cloud.x());
  EXPECT_EQ(v.at("ring").vector<uint16_t>(), cloud.ring());
  EXPECT_EQ(v.at("unit").vector<uint8_t>(), cloud.unit());
  EXPECT_EQ(v.at("x[299999]").as_double(), 299999 * 0.5);
}

// ---------------------------------------------------------------------------------------------
// Schemas

TEST(OmgidlSchema, LidarPoseListsItsDependenciesFirst) {
  const std::string s = idl::omgidl_schema("milepost::msg::LidarPose");
  auto at = [&](const std::string& what) {
    size_t p = s.find(what);
    EXPECT_NE(p, std::string::npos) << what << " missing from\n" << s;
    return p;
  };
  size_t lidar = at("struct LidarPose {");
  for (const char* dep : {"struct Time {", "struct Header {", "struct Vector3 {", "struct Quaternion {",
                          "struct Pose {", "struct Marginal {", "struct LikelihoodDiagnostics {",
                          "enum LocalizationStatus {", "enum StatusReason {", "enum LocalizerMode {"})
    EXPECT_LT(at(dep), lidar) << dep;
  EXPECT_LT(at("struct Time {"), at("struct Header {"));
  EXPECT_LT(at("struct Marginal {"), at("struct LikelihoodDiagnostics {"));
  EXPECT_EQ(s.find("#include"), std::string::npos);
  EXPECT_EQ(s.find("struct Twist"), std::string::npos) << "Twist is not used by LidarPose";
  EXPECT_EQ(s.find("struct LidarPose"), s.rfind("struct LidarPose")) << "declared once";
  EXPECT_NE(s.find("module milepost {\n  module msg {\n    struct Time {"), std::string::npos) << s;
  EXPECT_NE(s.find("double covariance[36];"), std::string::npos) << s;
  EXPECT_NE(s.find("sequence<float> yaw_pdf;"), std::string::npos) << s;
}

TEST(OmgidlSchema, EveryStructSchemaReparsesToTheSameType) {
  for (const idl::Decl* d : reg().structs()) {
    SCOPED_TRACE(d->qualified);
    const std::string s = reg().omgidl_schema(d->qualified);
    idl::TypeRegistry r = registry_of(s);  // throws if a dependency came after its use
    expect_equivalent(r.get_struct(d->qualified), *d);
    for (const idl::Decl* dep : r.decls()) expect_equivalent(*dep, reg().get(dep->qualified));
  }
}

TEST(OmgidlSchema, KeepsConstantsTypedefsAndEnumValues) {
  idl::TypeRegistry r = registry_of(R"(
module a { const unsigned long N = 4; const string TAG = "q\"uote"; const double UNUSED = 1.5; };
module b {
  typedef sequence<float, a::N> Floats;
  enum E { @value(2) X, Y };
  struct S { Floats f; string<a::N> s; double m[a::N][2]; E e; };
};
)");
  const std::string s = r.omgidl_schema("b::S");
  EXPECT_NE(s.find("const unsigned long N = 4;"), std::string::npos) << s;
  EXPECT_NE(s.find("typedef sequence<float, a::N> Floats;"), std::string::npos) << s;
  EXPECT_NE(s.find("double m[a::N][2];"), std::string::npos) << s;
  EXPECT_NE(s.find("@value(2) X"), std::string::npos) << s;
  EXPECT_EQ(s.find("UNUSED"), std::string::npos) << s;
  EXPECT_EQ(s.find("TAG"), std::string::npos) << s;
  idl::TypeRegistry again = registry_of(s);
  expect_equivalent(again.get_struct("b::S"), r.get_struct("b::S"));
  EXPECT_TRUE(again.get("a::N").value == r.get("a::N").value);
}

// ---------------------------------------------------------------------------------------------
// Printing

TEST(ToYaml, PrintsNestedFieldsAndEnumLabelsLikeRos2Echo) {
  msg::LidarPose m = sample_lidar_pose();
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::LidarPose"), msg::serialize(m));
  const std::string y = cdr::to_yaml(v);
  EXPECT_EQ(y.rfind("header:\n  stamp:\n    sec: 1700000000\n    nanosec: 123456789\n  frame_id: map\n  seq: 42\n", 0), 0u)
      << y;
  EXPECT_NE(y.find("\nstatus: STATUS_DEGRADED\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\ncovariance:\n- 1e-09\n- 0.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\n    w: 1.0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  yaw_pdf:\n  - 0.5\n  - 0.25\n  - 0.1\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  lateral_pdf: []\n"), std::string::npos) << y;

  YAML::Node doc = YAML::Load(y);
  EXPECT_EQ(doc["header"]["stamp"]["sec"].as<int64_t>(), 1700000000);
  EXPECT_EQ(doc["header"]["frame_id"].as<std::string>(), "map");
  EXPECT_EQ(doc["pose"]["position"]["x"].as<double>(), 512345.25);
  EXPECT_EQ(doc["reason"].as<std::string>(), "REASON_MULTI_MODAL");
  EXPECT_EQ(doc["fused"]["yaw_pdf"][2].as<float>(), 0.1f);
  EXPECT_EQ(doc["dropped_scans"].as<uint64_t>(), std::numeric_limits<uint64_t>::max());
}

TEST(ToYaml, QuotesStringsThatWouldReadBackAsSomethingElse) {
  msg::Diagnostics d;
  d.component_name("");
  d.hostname("true");
  d.message("a: b\nline two");
  d.counters().resize(2);
  d.counters()[0].key("42");
  d.counters()[1].key("it's");
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::Diagnostics"), msg::serialize(d));
  const std::string y = cdr::to_yaml(v);
  YAML::Node doc = YAML::Load(y);
  EXPECT_EQ(doc["component_name"].as<std::string>(), "") << y;
  EXPECT_EQ(doc["hostname"].as<std::string>(), "true") << y;
  EXPECT_EQ(doc["message"].as<std::string>(), "a: b\nline two") << y;
  EXPECT_EQ(doc["counters"][0]["key"].as<std::string>(), "42") << y;
  EXPECT_EQ(doc["counters"][1]["key"].as<std::string>(), "it's") << y;
  EXPECT_NE(y.find("counters:\n- key: '42'\n  value: 0\n- key: it's\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nvalues: []\n"), std::string::npos) << y;
}

TEST(ToYaml, TruncatesLongListsUnlessFull) {
  msg::PointCloud cloud;
  cloud.x().resize(100);
  for (size_t i = 0; i < 100; ++i) cloud.x()[i] = static_cast<float>(i);
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::PointCloud"), msg::serialize(cloud));
  auto x_items = [](const std::string& y) {
    size_t b = y.find("\nx:\n") + 4, e = y.find("\ny:");
    std::string block = y.substr(b, e - b + 1);
    return std::count(block.begin(), block.end(), '\n');
  };
  const std::string brief = cdr::to_yaml(v);
  EXPECT_EQ(x_items(brief), 17) << brief;
  EXPECT_NE(brief.find("- 15.0\n- ... (84 more)\ny: []\n"), std::string::npos) << brief;
  EXPECT_EQ(YAML::Load(brief)["x"].size(), 17u);

  const std::string three = cdr::to_yaml(v, {3});
  EXPECT_NE(three.find("\nx:\n- 0.0\n- 1.0\n- 2.0\n- ... (97 more)\n"), std::string::npos) << three;

  const std::string full = cdr::to_yaml(v, {0});
  EXPECT_EQ(x_items(full), 100) << full;
  EXPECT_EQ(full.find("more)"), std::string::npos);
  EXPECT_EQ(YAML::Load(full)["x"][99].as<float>(), 99.0f);
}

TEST(ToYaml, NestsListsOfStructsAndArraysOfArrays) {
  idl::TypeRegistry r = registry_of("module t { struct P { long a; long b; }; struct S { P ps[2]; long m[2][2]; }; };");
  char buf[128] = {};
  eprosima::fastcdr::FastBuffer fb(buf, sizeof buf);
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  for (int32_t i : {1, 2, 3, 4, 5, 6, 7, 8}) ser << i;
  cdr::Value v = cdr::decode(r.get_struct("t::S"), std::vector<uint8_t>(buf, buf + ser.getSerializedDataLength()));
  EXPECT_EQ(cdr::to_yaml(v), "ps:\n- a: 1\n  b: 2\n- a: 3\n  b: 4\nm:\n- - 5\n  - 6\n- - 7\n  - 8\n");
  EXPECT_EQ(cdr::to_json(v), R"({"ps":[{"a":1,"b":2},{"a":3,"b":4}],"m":[[5,6],[7,8]]})");
}

TEST(ToYaml, PrintsFloatsAsPythonReprDoes) {
  idl::TypeRegistry r = registry_of("struct F { double d[10]; float f[2]; };");
  char buf[256] = {};
  eprosima::fastcdr::FastBuffer fb(buf, sizeof buf);
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  for (double d : {0.0, -0.0, 1.0, 0.0001, 1e-05, 1e15, 1e16, 1.0 / 3.0, -512345.25, 123456789.125}) ser << d;
  ser << 0.1f << 3e38f;
  cdr::Value v = cdr::decode(r.get_struct("F"), std::vector<uint8_t>(buf, buf + ser.getSerializedDataLength()));
  EXPECT_EQ(cdr::to_yaml(v),
            "d:\n- 0.0\n- -0.0\n- 1.0\n- 0.0001\n- 1e-05\n- 1000000000000000.0\n- 1e+16\n"
            "- 0.3333333333333333\n- -512345.25\n- 123456789.125\nf:\n- 0.1\n- 3e+38\n");
}

TEST(ToJson, IsOneLineAtFullPrecision) {
  msg::LidarPose m = sample_lidar_pose();
  m.covariance()[1] = 1.0 / 3.0;
  m.covariance()[2] = std::numeric_limits<double>::quiet_NaN();
  m.fused().lateral_pdf({1.0f / 3.0f});
  m.header().frame_id("quote\" slash\\ tab\t");
  cdr::Value v = cdr::decode(reg().get_struct("milepost::msg::LidarPose"), msg::serialize(m));
  const std::string j = cdr::to_json(v);
  EXPECT_EQ(j.find('\n'), std::string::npos);
  EXPECT_EQ(j.rfind(R"({"header":{"stamp":{"sec":1700000000,"nanosec":123456789},"frame_id":"quote\" slash\\ tab\t","seq":42})", 0), 0u) << j;
  EXPECT_NE(j.find(R"("covariance":[1e-09,0.3333333333333333,null,)"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("status":"STATUS_DEGRADED")"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("dropped_scans":18446744073709551615})"), std::string::npos) << j;
  // A float32 as its exact double value: lossless whatever precision the reader uses.
  EXPECT_NE(j.find(R"("lateral_pdf":[0.3333333432674408])"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("yaw_pdf":[0.5,0.25,0.10000000149011612])"), std::string::npos) << j;

  YAML::Node doc = YAML::Load(j);  // JSON is YAML flow syntax
  EXPECT_EQ(doc["covariance"][1].as<double>(), 1.0 / 3.0);
  EXPECT_EQ(doc["header"]["frame_id"].as<std::string>(), "quote\" slash\\ tab\t");
}

}  // namespace
