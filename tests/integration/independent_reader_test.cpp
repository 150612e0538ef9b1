// Our recordings as other tools read them: the MCAP project's TypeScript reader opens the file
// (every chunk compression we write) and Foxglove's OMG IDL decoder decodes every message against
// the `omgidl` schema in it. The expected values are written from the generated C++ objects
// before serialization, so nothing of ours (CDR decoder, IDL reflection) judges its own output.
//
// The readers are the npm packages pinned in tests/js/package-lock.json; on a fresh clone this
// test installs them with `npm ci` and fails, never skips, when that is impossible (offline).
#include <gtest/gtest.h>
#include <sys/file.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <milepost/msg/serialization.hpp>

#include "milepost/common/text.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/record/recording.hpp"
#include "process_util.hpp"
#include "sample_messages.hpp"

namespace milepost::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kJsDir = fs::path(MILEPOST_SOURCE_DIR) / "tests" / "js";

// ---- Expected values as JSON, from the objects themselves ----
//
// The encoding check_recording.mjs expects: numbers exact (a float32 field as the double it
// widens to, which is what the decoder returns), 64-bit integers as decimal strings (JSON
// numbers stop being exact at 2^53), enums as their numeric value (the decoder reads uint32).

// Shortest exact text (text::json_number keeps 9 digits, enough for a table but not exact).
std::string json_number(double d) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, d);  // shortest text that reads back exactly
  return std::string(buf, r.ptr);
}

using text::json_string;

template <typename T>
struct IsList : std::false_type {};
template <typename T>
struct IsList<std::vector<T>> : std::true_type {};
template <typename T, size_t N>
struct IsList<std::array<T, N>> : std::true_type {};

class JsonObject {
 public:
  JsonObject& add(const char* name, const std::string& json) {
    if (!body_.empty()) body_ += ',';
    body_ += json_string(name) + ':' + json;
    return *this;
  }
  std::string str() const { return "{" + body_ + "}"; }

 private:
  std::string body_;
};

std::string json(const msg::Time& t);
std::string json(const msg::Header& h);
std::string json(const msg::Vector3& x);
std::string json(const msg::Quaternion& q);
std::string json(const msg::Pose& p);
std::string json(const msg::Twist& t);
std::string json(const msg::Marginal& m);
std::string json(const msg::LikelihoodDiagnostics& d);
std::string json(const msg::Counter& c);
std::string json(const msg::KeyValue& kv);

template <typename T>
std::string json(const T& x) {
  if constexpr (std::is_same_v<T, bool>) {
    return x ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return std::to_string(static_cast<uint32_t>(x));
  } else if constexpr (std::is_floating_point_v<T>) {
    return json_number(static_cast<double>(x));
  } else if constexpr (std::is_integral_v<T> && sizeof(T) == 8) {
    return "\"" + std::to_string(x) + "\"";
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(x);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return json_string(x);
  } else {
    static_assert(IsList<T>::value, "no expected-JSON encoding for this type");
    std::string out = "[";
    for (const auto& e : x) {
      if (out.size() > 1) out += ',';
      out += json(e);
    }
    return out + "]";
  }
}

std::string json(const msg::Time& t) {
  return JsonObject().add("sec", json(t.sec())).add("nanosec", json(t.nanosec())).str();
}
std::string json(const msg::Header& h) {
  return JsonObject().add("stamp", json(h.stamp())).add("frame_id", json(h.frame_id())).add("seq", json(h.seq())).str();
}
std::string json(const msg::Vector3& x) {
  return JsonObject().add("x", json(x.x())).add("y", json(x.y())).add("z", json(x.z())).str();
}
std::string json(const msg::Quaternion& q) {
  return JsonObject().add("x", json(q.x())).add("y", json(q.y())).add("z", json(q.z())).add("w", json(q.w())).str();
}
std::string json(const msg::Pose& p) {
  return JsonObject().add("position", json(p.position())).add("orientation", json(p.orientation())).str();
}
std::string json(const msg::Twist& t) {
  return JsonObject().add("linear", json(t.linear())).add("angular", json(t.angular())).str();
}
std::string json(const msg::Marginal& m) {
  return JsonObject()
      .add("lateral_mean", json(m.lateral_mean()))
      .add("lateral_std", json(m.lateral_std()))
      .add("longitudinal_mean", json(m.longitudinal_mean()))
      .add("longitudinal_std", json(m.longitudinal_std()))
      .add("yaw_mean", json(m.yaw_mean()))
      .add("yaw_std", json(m.yaw_std()))
      .add("peak_probability", json(m.peak_probability()))
      .add("effective_samples", json(m.effective_samples()))
      .add("lateral_pdf", json(m.lateral_pdf()))
      .add("longitudinal_pdf", json(m.longitudinal_pdf()))
      .add("yaw_pdf", json(m.yaw_pdf()))
      .str();
}
std::string json(const msg::LikelihoodDiagnostics& d) {
  return JsonObject()
      .add("marginal", json(d.marginal()))
      .add("best_cost", json(d.best_cost()))
      .add("worst_cost", json(d.worst_cost()))
      .add("points_used", json(d.points_used()))
      .add("points_unmatched", json(d.points_unmatched()))
      .str();
}
std::string json(const msg::Counter& c) {
  return JsonObject().add("key", json(c.key())).add("value", json(c.value())).str();
}
std::string json(const msg::KeyValue& kv) {
  return JsonObject().add("key", json(kv.key())).add("value", json(kv.value())).str();
}

std::string json(const msg::PointCloud& c) {
  return JsonObject()
      .add("header", json(c.header()))
      .add("deskewed", json(c.deskewed()))
      .add("x", json(c.x()))
      .add("y", json(c.y()))
      .add("z", json(c.z()))
      .add("intensity", json(c.intensity()))
      .add("ring", json(c.ring()))
      .add("unit", json(c.unit()))
      .add("time_offset", json(c.time_offset()))
      .str();
}
std::string json(const msg::Imu& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("orientation", json(m.orientation()))
      .add("orientation_covariance", json(m.orientation_covariance()))
      .add("angular_velocity", json(m.angular_velocity()))
      .add("angular_velocity_covariance", json(m.angular_velocity_covariance()))
      .add("linear_acceleration", json(m.linear_acceleration()))
      .add("linear_acceleration_covariance", json(m.linear_acceleration_covariance()))
      .str();
}
std::string json(const msg::GnssFix& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("fix_type", json(m.fix_type()))
      .add("satellites", json(m.satellites()))
      .add("latitude", json(m.latitude()))
      .add("longitude", json(m.longitude()))
      .add("altitude", json(m.altitude()))
      .add("utm_zone", json(m.utm_zone()))
      .add("utm_north", json(m.utm_north()))
      .add("easting", json(m.easting()))
      .add("northing", json(m.northing()))
      .add("position_covariance", json(m.position_covariance()))
      .str();
}
std::string json(const msg::VehicleCommand& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("steering_command", json(m.steering_command()))
      .add("acceleration_command", json(m.acceleration_command()))
      .add("measured_speed", json(m.measured_speed()))
      .add("measured_steering_angle", json(m.measured_steering_angle()))
      .str();
}
std::string json(const msg::LidarPose& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("pose", json(m.pose()))
      .add("covariance", json(m.covariance()))
      .add("status", json(m.status()))
      .add("reason", json(m.reason()))
      .add("mode", json(m.mode()))
      .add("prior", json(m.prior()))
      .add("ndt", json(m.ndt()))
      .add("intensity", json(m.intensity()))
      .add("fused", json(m.fused()))
      .add("input_points", json(m.input_points()))
      .add("hypotheses", json(m.hypotheses()))
      .add("preprocess_ms", json(m.preprocess_ms()))
      .add("optimization_ms", json(m.optimization_ms()))
      .add("sampling_ms", json(m.sampling_ms()))
      .add("total_ms", json(m.total_ms()))
      .add("dropped_scans", json(m.dropped_scans()))
      .str();
}
std::string json(const msg::Pva& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("pose", json(m.pose()))
      .add("velocity", json(m.velocity()))
      .add("angular_velocity", json(m.angular_velocity()))
      .add("linear_acceleration", json(m.linear_acceleration()))
      .add("covariance", json(m.covariance()))
      .add("gyro_bias", json(m.gyro_bias()))
      .add("accel_bias", json(m.accel_bias()))
      .add("status", json(m.status()))
      .add("reason", json(m.reason()))
      .add("lidar_updates_accepted", json(m.lidar_updates_accepted()))
      .add("lidar_updates_rejected", json(m.lidar_updates_rejected()))
      .add("time_since_lidar", json(m.time_since_lidar()))
      .str();
}
std::string json(const msg::LocalizationOutput& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("pose", json(m.pose()))
      .add("speed", json(m.speed()))
      .add("heading", json(m.heading()))
      .add("yaw_rate", json(m.yaw_rate()))
      .add("acceleration", json(m.acceleration()))
      .add("covariance", json(m.covariance()))
      .add("status", json(m.status()))
      .add("reason", json(m.reason()))
      .str();
}
std::string json(const msg::GroundTruth& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("pose", json(m.pose()))
      .add("twist", json(m.twist()))
      .add("acceleration", json(m.acceleration()))
      .add("odometer", json(m.odometer()))
      .str();
}
std::string json(const msg::Diagnostics& m) {
  return JsonObject()
      .add("header", json(m.header()))
      .add("component_name", json(m.component_name()))
      .add("hostname", json(m.hostname()))
      .add("pid", json(m.pid()))
      .add("level", json(m.level()))
      .add("message", json(m.message()))
      .add("counters", json(m.counters()))
      .add("values", json(m.values()))
      .add("uptime_s", json(m.uptime_s()))
      .str();
}

// ---- The recording ----

constexpr uint64_t kMessagesPerTopic = 10;
constexpr uint64_t kBigCloudSeq = 4;         // 20k points: several chunks with kChunkSize
constexpr size_t kBigCloudPoints = 20000;
constexpr size_t kSmallCloudPoints = 50;
constexpr uint64_t kChunkSize = 16 * 1024;

// One topic's messages as pushed and as expected, in sequence order.
struct TopicRecording {
  std::string topic;
  std::string type;
  std::vector<std::string> expected;  // {"sequence":..,"log_time":..,"publish_time":..,"value":..}
};

// Message `seq` of every contract topic goes to the writer in turn, so the topics interleave in
// the chunks as in a real recording; the `expected` entries say what must come back.
template <typename T>
void push_message(record::RecordingWriter& writer, TopicRecording& rec, uint64_t seq, int topic_index) {
  const size_t points = seq == kBigCloudSeq ? kBigCloudPoints : kSmallCloudPoints;
  T m = sample_of<T>(seq, points);
  record::IncomingSample s;
  s.topic = rec.topic;
  s.type = rec.type;
  const TopicSpec* spec = find_topic(rec.topic);
  ASSERT_NE(spec, nullptr) << rec.topic;
  s.qos = qos_spec(spec->qos);
  s.publish_time = (1700000000ULL + seq) * 1000000000ULL + static_cast<uint64_t>(topic_index) * 1000;
  s.log_time = s.publish_time + 250000;
  s.data = msg::serialize(m);
  rec.expected.push_back(JsonObject()
                             .add("sequence", std::to_string(seq))
                             .add("log_time", "\"" + std::to_string(s.log_time) + "\"")
                             .add("publish_time", "\"" + std::to_string(s.publish_time) + "\"")
                             .add("value", json(m))
                             .str());
  ASSERT_TRUE(writer.push(std::move(s)));
}

template <typename T>
TopicRecording topic_of(const std::string& topic) {
  return {topic, msg::TypeSupport<T>::name, {}};
}

struct Recorded {
  std::vector<TopicRecording> topics;
  std::string expected_json;
};

Recorded record_every_contract_type(const std::string& path, mcap::Compression compression) {
  Recorded r;
  r.topics = {topic_of<msg::PointCloud>(topics::kLidarPoints),
              topic_of<msg::Imu>(topics::kImu),
              topic_of<msg::GnssFix>(topics::kGnss),
              topic_of<msg::VehicleCommand>(topics::kVehicleCommand),
              topic_of<msg::LidarPose>(topics::kLidarPose),
              topic_of<msg::Pva>(topics::kEskf),
              topic_of<msg::LocalizationOutput>(topics::kOutput),
              topic_of<msg::GroundTruth>(topics::kGroundTruth),
              topic_of<msg::Diagnostics>(topics::kDiagnostics)};
  record::RecordingOptions options;
  options.output = path;
  options.compression = compression;
  options.chunk_size = kChunkSize;
  record::RecordingWriter writer(options);
  for (uint64_t seq = 0; seq < kMessagesPerTopic; ++seq) {
    push_message<msg::PointCloud>(writer, r.topics[0], seq, 0);
    push_message<msg::Imu>(writer, r.topics[1], seq, 1);
    push_message<msg::GnssFix>(writer, r.topics[2], seq, 2);
    push_message<msg::VehicleCommand>(writer, r.topics[3], seq, 3);
    push_message<msg::LidarPose>(writer, r.topics[4], seq, 4);
    push_message<msg::Pva>(writer, r.topics[5], seq, 5);
    push_message<msg::LocalizationOutput>(writer, r.topics[6], seq, 6);
    push_message<msg::GroundTruth>(writer, r.topics[7], seq, 7);
    push_message<msg::Diagnostics>(writer, r.topics[8], seq, 8);
  }
  writer.close();
  EXPECT_EQ(writer.error(), "");
  EXPECT_EQ(writer.dropped(), 0u);

  JsonObject topics_json;
  for (const auto& t : r.topics) {
    std::string messages = "[";
    for (const auto& e : t.expected) messages += (messages.size() > 1 ? "," : "") + e;
    messages += "]";
    topics_json.add(t.topic.c_str(), JsonObject().add("schema", json_string(t.type)).add("messages", messages).str());
  }
  r.expected_json = JsonObject()
                        .add("profile", json_string(""))
                        .add("library", json_string("milepost-record"))
                        .add("compression", json_string(mcap::compression_name(compression)))
                        .add("topics", topics_json.str())
                        .str();
  return r;
}

// ---- Running the independent reader ----

// Exit code (-1 on timeout) and the combined stdout and stderr of a command found on PATH.
int run(const std::vector<std::string>& args, std::string& output, std::chrono::seconds timeout) {
  static int n = 0;
  const std::string log = ::testing::TempDir() + "independent_reader_" + std::to_string(getpid()) + "_" +
                          std::to_string(n++) + ".log";
  std::vector<std::string> argv = {"/usr/bin/env"};
  argv.insert(argv.end(), args.begin(), args.end());
  const pid_t pid = spawn(argv, {}, log);
  if (pid < 0) {
    output = "could not start /usr/bin/env";
    return -1;
  }
  const int rc = wait_exit(pid, timeout);
  output = read_file(log);
  std::remove(log.c_str());
  return rc;
}

// Installs tests/js/node_modules from the pinned lockfile when it is missing (a fresh clone). The
// parameterized cases may run as parallel ctest processes, so an flock makes it happen once.
// Returns the problem, empty when the readers are installed.
std::string install_js_readers() {
  const fs::path marker = kJsDir / "node_modules" / ".package-lock.json";  // npm writes it last
  const std::string lock_path = std::string(MILEPOST_BIN_DIR) + "/js-readers-install.lock";
  const int fd = ::open(lock_path.c_str(), O_CREAT | O_RDWR, 0644);
  if (fd < 0) return "cannot open " + lock_path;
  ::flock(fd, LOCK_EX);
  std::string problem;
  if (!fs::exists(marker)) {
    const fs::path lockfile = kJsDir / "package-lock.json";
    const std::string pinned = read_file(lockfile.string());
    std::string out;
    const int rc = run({"npm", "ci", "--no-audit", "--no-fund", "--ignore-scripts", "--prefix", kJsDir.string()}, out,
                       std::chrono::seconds(240));
    // The lockfile is committed without registry URLs; keep it as pinned whatever npm did.
    if (read_file(lockfile.string()) != pinned) std::ofstream(lockfile, std::ios::binary) << pinned;
    if (rc != 0 || !fs::exists(marker)) {
      problem = "the independent readers are not installed and `npm ci --prefix " + kJsDir.string() +
                "` failed (exit " + std::to_string(rc) + "; offline?). Install them once with network access.\n" + out;
    }
  }
  ::flock(fd, LOCK_UN);
  ::close(fd);
  return problem;
}

class IndependentReader : public ::testing::TestWithParam<mcap::Compression> {};

TEST_P(IndependentReader, DecodesEveryFieldOfEveryContractTypeAsWritten) {
  const std::string problem = install_js_readers();
  ASSERT_TRUE(problem.empty()) << problem;

  const std::string name = mcap::compression_name(GetParam()).empty() ? "none" : mcap::compression_name(GetParam());
  const std::string base = ::testing::TempDir() + "independent_reader_" + name + "_" + std::to_string(getpid());
  const std::string mcap_path = base + ".mcap";
  const std::string expected_path = base + ".json";
  const Recorded recorded = record_every_contract_type(mcap_path, GetParam());
  std::ofstream(expected_path, std::ios::binary) << recorded.expected_json;

  std::string out;
  const int rc = run({"node", (kJsDir / "check_recording.mjs").string(), mcap_path, expected_path}, out,
                     std::chrono::seconds(60));
  std::cout << out;  // the reader's summary, and its first mismatch when there is one
  EXPECT_EQ(rc, 0) << "check_recording.mjs failed; its output is above";
  for (const auto& t : recorded.topics) {
    const std::string n = std::to_string(kMessagesPerTopic);
    const std::string line = t.topic + ": " + n + " messages decoded, " + n + " equal";
    EXPECT_TRUE(out.find(line + "\n") != std::string::npos) << "no summary line '" << line << "'";
  }
  // The 20k-point cloud alone is larger than a chunk: the reader must have crossed chunks.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("(\\d+) chunks"))) << out;
  EXPECT_GE(std::stoi(m[1]), 3) << out;

  if (!HasFailure()) {
    std::remove(mcap_path.c_str());
    std::remove(expected_path.c_str());
  }
}

INSTANTIATE_TEST_SUITE_P(EachCompression, IndependentReader,
                         ::testing::Values(mcap::Compression::Zstd, mcap::Compression::Lz4, mcap::Compression::None),
                         [](const ::testing::TestParamInfo<mcap::Compression>& info) {
                           const std::string n = mcap::compression_name(info.param);
                           return n.empty() ? std::string("none") : n;
                         });

}  // namespace
}  // namespace milepost::testing
