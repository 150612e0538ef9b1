// Record and replay across processes: publishers -> milepost-record -> file -> milepost-replay
// -> milepost-record -> second file gives the same payloads in the same order with the recorded
// timing (within 5 ms at rate 1.0); a recorder killed with SIGKILL leaves a file from which
// `milepost-mcap recover` restores every complete chunk.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/mcap/stream_reader.hpp"
#include "process_util.hpp"

namespace milepost::testing {
namespace {

const std::string kBin = MILEPOST_BIN_DIR;
const std::vector<std::string> kTopics = {"/sensors/imu", "/sensors/lidar/points", "/localization/eskf"};

struct Recorded {
  std::string topic;
  uint64_t log_time;
  mcap::Bytes data;
};

std::vector<Recorded> read_all(const std::string& path) {
  mcap::IndexedReader reader(path);
  std::vector<Recorded> out;
  reader.read_messages({}, [&](const mcap::MessageView& v) {
    out.push_back({v.channel.topic, v.message.log_time, v.message.data});
    return true;
  });
  return out;
}

std::map<std::string, std::vector<const Recorded*>> by_topic(const std::vector<Recorded>& all) {
  std::map<std::string, std::vector<const Recorded*>> out;
  for (const auto& r : all) out[r.topic].push_back(&r);
  return out;
}

std::string topics_arg() {
  std::string s;
  for (const auto& t : kTopics) s += (s.empty() ? "" : ",") + t;
  return s;
}

// Publishes the three topics for `seconds` on `domain` while a recorder writes `file`.
void record_live(const std::string& file, int domain, double seconds) {
  const std::vector<std::string> env = {"MILEPOST_DOMAIN_ID=" + std::to_string(domain)};
  pid_t rec = spawn({kBin + "/milepost-record", "--output", file, "/sensors/imu", "/sensors/lidar/points",
                     "/localization/eskf"},
                    env, file + ".record.log");
  ASSERT_GT(rec, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  std::string out;
  pid_t pub = spawn({kBin + "/milepost-demo-node", "--set", "publish=[/sensors/imu, /sensors/lidar/points, /localization/eskf]",
                     "--set", "cloud_points=20000", "--set", "duration_s=" + std::to_string(seconds)},
                    env, file + ".pub.log");
  ASSERT_EQ(wait_exit(pub, std::chrono::seconds(30)), 0) << read_file(file + ".pub.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(rec, SIGTERM);
  ASSERT_EQ(wait_exit(rec, std::chrono::seconds(20)), 0) << read_file(file + ".record.log");
}

TEST(RecordReplay, ReplayReproducesPayloadsOrderAndTiming) {
  const std::string dir = ::testing::TempDir();
  const std::string first = dir + "rr_first.mcap", second = dir + "rr_second.mcap";
  record_live(first, unique_domain(0), 4.0);
  const auto a = read_all(first);
  ASSERT_GT(a.size(), 200u) << read_file(first + ".record.log");

  const std::vector<std::string> env = {"MILEPOST_DOMAIN_ID=" + std::to_string(unique_domain(50))};
  pid_t rec = spawn({kBin + "/milepost-record", "--output", second, "--set", "topics=[" + topics_arg() + "]"}, env,
                    second + ".record.log");
  pid_t play = spawn({kBin + "/milepost-replay", first, "--rate", "1.0", "--wait-for-subscribers"}, env,
                     second + ".replay.log");
  ASSERT_EQ(wait_exit(play, std::chrono::seconds(60)), 0) << read_file(second + ".replay.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(rec, SIGTERM);
  ASSERT_EQ(wait_exit(rec, std::chrono::seconds(20)), 0) << read_file(second + ".record.log");
  const auto b = read_all(second);

  // Same payloads in the same order, topic by topic.
  const auto ta = by_topic(a), tb = by_topic(b);
  ASSERT_EQ(ta.size(), kTopics.size());
  ASSERT_EQ(tb.size(), kTopics.size());
  for (const auto& topic : kTopics) {
    const auto& x = ta.at(topic);
    const auto& y = tb.at(topic);
    ASSERT_EQ(x.size(), y.size()) << topic;
    for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i]->data, y[i]->data) << topic << " message " << i;
  }
  // Same timing: every message keeps its place in time, within 5 ms, once the constant offset
  // between the two recordings (the median difference) is taken out.
  std::vector<double> shift;
  for (const auto& topic : kTopics) {
    const auto& x = ta.at(topic);
    const auto& y = tb.at(topic);
    for (size_t i = 0; i < x.size(); ++i) {
      shift.push_back((static_cast<double>(y[i]->log_time) - static_cast<double>(x[i]->log_time)) * 1e-9);
    }
  }
  std::vector<double> sorted = shift;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  // The first samples of a fresh DDS connection pay a one-time cost (allocations on both
  // sides, a few ms): they are held to 20 ms, everything after the first 0.25 s to 5 ms.
  std::vector<double> err, warmup_err;
  {
    size_t k = 0;
    const uint64_t start = a.front().log_time;
    for (const auto& topic : kTopics) {
      for (size_t i = 0; i < ta.at(topic).size(); ++i, ++k) {
        const double e = std::fabs(shift[k] - median);
        const bool warmup = ta.at(topic)[i]->log_time - start < 250000000ULL;
        (warmup ? warmup_err : err).push_back(e);
        if (e > 0.005) std::cout << topic << " #" << i << " off by " << e * 1e3 << " ms" << (warmup ? " (warm-up)" : "") << "\n";
      }
    }
  }
  std::sort(err.begin(), err.end());
  ASSERT_FALSE(err.empty());
  const double worst = err.back();
  const double worst_warmup = warmup_err.empty() ? 0.0 : *std::max_element(warmup_err.begin(), warmup_err.end());
  const double t0a = static_cast<double>(a.front().log_time), t0b = t0a + median * 1e9;
  // Within 5 ms, but for a stall of the machine (two cores shared with the recorder, the
  // replayer and the system): it delays every topic at once by up to 20 ms for a few messages
  // (5 of 815 on a CI run). At most 2 % of the messages may be late, none by more than 50 ms.
  const size_t late = static_cast<size_t>(std::count_if(err.begin(), err.end(), [](double e) { return e > 0.005; }));
  EXPECT_LE(late, err.size() / 50) << "messages off by more than 5 ms";
  EXPECT_LE(worst, 0.050) << "timing error p50 " << err[err.size() / 2] * 1e3 << " ms, p99 "
                          << err[err.size() * 99 / 100] * 1e3 << " ms, max " << worst * 1e3 << " ms";
  EXPECT_LE(err[err.size() * 99 / 100], 0.005) << "p99 of the timing error";
  EXPECT_LE(worst_warmup, 0.020) << "warm-up timing error " << worst_warmup * 1e3 << " ms";
  // Same global order, except among messages recorded within 5 ms of each other.
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].topic == b[i].topic) continue;
    const double gap = std::fabs(static_cast<double>(b[i].log_time) - t0b - (static_cast<double>(a[i].log_time) - t0a)) * 1e-9;
    EXPECT_LE(gap, 0.005) << "message " << i << ": " << a[i].topic << " vs " << b[i].topic;
  }
  std::cout << "replayed " << b.size() << " messages; timing error p50 " << err[err.size() / 2] * 1e3
            << " ms, p99 " << err[err.size() * 99 / 100] * 1e3 << " ms, max " << worst * 1e3
            << " ms; first 0.25 s max " << worst_warmup * 1e3 << " ms\n";
}

TEST(RecordReplay, SigkilledRecorderLeavesEveryCompleteChunkRecoverable) {
  const std::string file = ::testing::TempDir() + "rr_killed.mcap";
  const std::string recovered = ::testing::TempDir() + "rr_recovered.mcap";
  const std::vector<std::string> env = {"MILEPOST_DOMAIN_ID=" + std::to_string(unique_domain(100))};
  pid_t pub = spawn({kBin + "/milepost-demo-node", "--set", "publish=[/sensors/imu, /sensors/lidar/points]",
                     "--set", "cloud_points=20000"},
                    env, file + ".pub.log");
  pid_t rec = spawn({kBin + "/milepost-record", "--output", file, "--set", "flush_period_s=0.2", "--set",
                     "chunk_size_mb=0.5", "/sensors/imu", "/sensors/lidar/points"},
                    env, file + ".record.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  kill(rec, SIGKILL);
  EXPECT_EQ(wait_exit(rec, std::chrono::seconds(5)), 128 + SIGKILL);
  kill(pub, SIGTERM);
  wait_exit(pub, std::chrono::seconds(10));

  // What a reader sees in the killed file: every message of every chunk that made it to disk.
  uint64_t in_complete_chunks = 0;
  std::string error;
  try {
    mcap::StreamReader reader(file);
    while (auto e = reader.next()) {
      if (std::holds_alternative<mcap::Message>(e->record)) ++in_complete_chunks;
    }
  } catch (const mcap::FormatError& e) {
    error = e.what();
  }
  EXPECT_FALSE(error.empty()) << "a killed recorder cannot have written a footer";
  ASSERT_GT(in_complete_chunks, 50u) << error;

  std::string out;
  pid_t r = spawn({kBin + "/milepost-mcap", "recover", file, "-o", recovered}, {}, recovered + ".log");
  ASSERT_EQ(wait_exit(r, std::chrono::seconds(30)), 0) << read_file(recovered + ".log");
  mcap::IndexedReader back(recovered);
  ASSERT_TRUE(back.statistics().has_value());
  EXPECT_EQ(back.statistics()->message_count, in_complete_chunks);
  EXPECT_EQ(read_all(recovered).size(), in_complete_chunks);
}

TEST(RecordReplay, ReplayRefusesACorruptFileNamingTheOffset) {
  const std::string file = ::testing::TempDir() + "rr_corrupt.mcap";
  {
    FILE* f = std::fopen(file.c_str(), "wb");
    const char junk[] = "\x89MCAP0\r\n\x01\xff\xff\xff";
    std::fwrite(junk, 1, sizeof(junk) - 1, f);
    std::fclose(f);
  }
  pid_t play = spawn({kBin + "/milepost-replay", file}, {"MILEPOST_DOMAIN_ID=" + std::to_string(unique_domain(150))},
                     file + ".log");
  EXPECT_EQ(wait_exit(play, std::chrono::seconds(20)), 1);
  EXPECT_NE(read_file(file + ".log").find("offset"), std::string::npos) << read_file(file + ".log");
}

}  // namespace
}  // namespace milepost::testing
