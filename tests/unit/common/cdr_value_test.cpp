// The dynamic CDR decoder, checked against what fastddsgen's generated code and Fast CDR
// actually write.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cdr_test_messages.hpp"

namespace {

using namespace milepost::cdr_test;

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

}  // namespace
