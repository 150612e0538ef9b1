// milepost-bench-e2e: end-to-end latency of the five-process graph (launch_configs/replay.yaml):
// from a LiDAR scan's arrival to the /localization/output sample that first carries it, at real
// time through milepost-replay, milepost-lidar-localizer, milepost-eskf, milepost-control-ekf (and
// milepost-record, which records their outputs as in the replay test).
//
// The benchmark is a DDS participant of its own that reads the four topics of the chain and
// stamps every sample's arrival with one steady clock, so the stages add up:
//   t0  the point cloud arrives (/sensors/lidar/points)
//   t1  the LidarPose with the cloud's header stamp arrives (/localization/lidar_pose)
//   t2  the first Pva (/localization/eskf) that has taken that pose as an accepted update: the
//       ESKF's time_since_lidar is the Pva's stamp minus the newest accepted pose's stamp, so the
//       Pva's stamp - time_since_lidar equals the scan's stamp (within 1 us of the seconds' rounding)
//       exactly while this scan is the newest accepted one, and lidar_updates_accepted > 0 rules out
//       the value before the first update (the filter's start time). A pose the ESKF rejects (gate,
//       status, too old) never matches and is counted as "no accepted ESKF update".
//   t3  the first /localization/output stamped at or after that Pva's stamp: the Control EKF
//       publishes one output per accepted Pva, stamped with the Pva's stamp, so this is the output
//       of that Pva (or of the next one the Control EKF accepted).
// The arrival stamps are taken on the node's executor thread, after the sample was taken from the
// reader (for a cloud: deserialized). The benchmark reports that delay per topic (DDS reception
// to callback) so its share of the figures is visible, and --no-cloud-reader runs without the
// extra reader of the big topic (then only the stages from the LiDAR pose on) to show what the
// extra reader costs the graph. Measured on the shared 2-core machine: the cloud reader costs this
// process ~0.2 ms per cloud (the whole benchmark used 2-3% of a core) and the replayer one more
// shared-memory notification per cloud; with and without it the stages agreed within the spread
// between runs.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "milepost/common/cli.hpp"
#include "milepost/common/config.hpp"
#include "milepost/common/log.hpp"
#include "milepost/common/memory.hpp"
#include "milepost/common/node.hpp"
#include "milepost/common/shutdown.hpp"
#include "milepost/common/text.hpp"
#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/sim/clip.hpp"
#include "process_util.hpp"

extern char** environ;

namespace milepost {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::max(0.0, std::ceil(q * static_cast<double>(v.size())) - 1)))];
}

struct Stats {
  std::string name;
  std::vector<double> ms;
};

void print_stats(const std::vector<Stats>& rows) {
  std::printf("  %-34s %6s %9s %9s %9s %9s\n", "stage (ms)", "count", "median", "p90", "p99", "max");
  for (const auto& r : rows) {
    if (r.ms.empty()) {
      std::printf("  %-34s %6d %9s %9s %9s %9s\n", r.name.c_str(), 0, "-", "-", "-", "-");
      continue;
    }
    std::printf("  %-34s %6zu %9.2f %9.2f %9.2f %9.2f\n", r.name.c_str(), r.ms.size(), percentile(r.ms, 0.5),
                percentile(r.ms, 0.9), percentile(r.ms, 0.99), *std::max_element(r.ms.begin(), r.ms.end()));
  }
}

std::string stats_json(const Stats& r) {
  const double mx = r.ms.empty() ? std::nan("") : *std::max_element(r.ms.begin(), r.ms.end());
  return "{\"count\": " + std::to_string(r.ms.size()) + ", \"median_ms\": " + text::json_number(percentile(r.ms, 0.5)) +
         ", \"p90_ms\": " + text::json_number(percentile(r.ms, 0.9)) + ", \"p99_ms\": " +
         text::json_number(percentile(r.ms, 0.99)) + ", \"max_ms\": " + text::json_number(mx) + "}";
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string line;
  std::getline(f, line);
  return line;
}

// One scan through the chain, keyed by its header stamp.
struct Scan {
  std::optional<Clock::time_point> cloud, pose, eskf, output;
  TimeNs pva_stamp = 0;
  msg::LocalizationStatus pose_status = msg::STATUS_LOST;
  double localizer_ms = 0.0;  // the localizer's own wall time for the scan (LidarPose.total_ms)
  uint32_t hypotheses = 0;
};

// Arrival delay inside the benchmark: DDS reception (wall clock) to the callback.
struct Delivery {
  std::vector<double> ms;
  void add(const ReceiveInfo& info) {
    if (info.reception_timestamp_ns <= 0) return;
    const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch()).count();
    ms.push_back(static_cast<double>(now - info.reception_timestamp_ns) * 1e-6);
  }
};

struct Measurement {
  std::map<TimeNs, Scan> scans;
  // Scans whose ESKF update arrived, waiting for their output, by the Pva's stamp.
  std::multimap<TimeNs, TimeNs> awaiting_output;
  uint64_t clouds = 0, poses = 0, pvas = 0, outputs = 0;
  uint64_t eskf_before_pose = 0;  // matched Pva arrived before the bench saw the pose itself
  uint64_t last_accepted = 0, last_rejected = 0;
  uint64_t localizer_dropped = 0;
  size_t cloud_points = 0;
  Clock::time_point last_pva;
  Delivery cloud_delivery, pose_delivery, pva_delivery, output_delivery;
};

constexpr TimeNs kStampTolerance = 1000;  // ns: time_since_lidar is seconds in a double

void on_cloud(Measurement& m, const msg::PointCloud& c, const ReceiveInfo& info) {
  const auto now = Clock::now();
  m.cloud_delivery.add(info);
  ++m.clouds;
  m.cloud_points = std::max(m.cloud_points, c.x().size());
  Scan& s = m.scans[from_msg_time(c.header().stamp())];
  if (!s.cloud) s.cloud = now;
}

void on_pose(Measurement& m, const msg::LidarPose& p, const ReceiveInfo& info) {
  const auto now = Clock::now();
  m.pose_delivery.add(info);
  ++m.poses;
  m.localizer_dropped = std::max<uint64_t>(m.localizer_dropped, p.dropped_scans());
  Scan& s = m.scans[from_msg_time(p.header().stamp())];
  if (s.pose) return;
  s.pose = now;
  s.pose_status = p.status();
  s.localizer_ms = p.total_ms();
  s.hypotheses = p.hypotheses();
}

void on_pva(Measurement& m, const msg::Pva& p, const ReceiveInfo& info) {
  const auto now = Clock::now();
  m.pva_delivery.add(info);
  ++m.pvas;
  m.last_pva = now;
  m.last_accepted = p.lidar_updates_accepted();
  m.last_rejected = p.lidar_updates_rejected();
  if (p.lidar_updates_accepted() == 0 || !std::isfinite(p.time_since_lidar())) return;
  const TimeNs stamp = from_msg_time(p.header().stamp());
  const TimeNs newest_accepted = stamp - static_cast<TimeNs>(std::llround(p.time_since_lidar() * 1e9));
  auto it = m.scans.lower_bound(newest_accepted - kStampTolerance);
  if (it == m.scans.end() || it->first > newest_accepted + kStampTolerance) return;
  Scan& s = it->second;
  if (s.eskf) return;
  if (!s.pose) ++m.eskf_before_pose;
  s.eskf = now;
  s.pva_stamp = stamp;
  m.awaiting_output.emplace(stamp, it->first);
}

void on_output(Measurement& m, const msg::LocalizationOutput& o, const ReceiveInfo& info) {
  const auto now = Clock::now();
  m.output_delivery.add(info);
  ++m.outputs;
  const TimeNs stamp = from_msg_time(o.header().stamp());
  const auto end = m.awaiting_output.upper_bound(stamp);
  for (auto it = m.awaiting_output.begin(); it != end; ++it) m.scans[it->second].output = now;
  m.awaiting_output.erase(m.awaiting_output.begin(), end);
}

// Stops the graph if the benchmark leaves early (an error, or SIGINT).
struct ChildGuard {
  pid_t pid = -1;
  ~ChildGuard() {
    if (pid <= 0) return;
    kill(pid, SIGTERM);
    testing::wait_exit(pid, std::chrono::seconds(15));
  }
};

std::string tail(const std::string& text, size_t lines) {
  size_t pos = text.size();
  for (size_t n = 0; n <= lines && pos > 0; ++n) {
    pos = text.rfind('\n', pos - 1);
    if (pos == std::string::npos) return text;
  }
  return text.substr(pos + 1);
}

std::string self_dir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(MILEPOST_BIN_DIR) : self.parent_path().string();
}

void make_clip(const fs::path& dir, const std::string& scenario, double length_m, uint64_t seed) {
  std::printf("generating clip (%s, %.0f m, seed %llu)...\n", fs::path(scenario).filename().c_str(), length_m,
              static_cast<unsigned long long>(seed));
  std::fflush(stdout);
  sim::ClipOptions o;
  o.length_m = length_m;
  o.seed = seed;
  o.out_dir = dir.string();
  const sim::ClipResult clip = sim::generate_clip_pair(sim::load_scenario(scenario), o);
  std::printf("  test drive: %d scans, %.0f m, %llu points\n", clip.test.scans, clip.test.distance_m,
              static_cast<unsigned long long>(clip.test.points));
  std::printf("building map...\n");
  std::fflush(stdout);
  mapping::MapBuilder builder;
  mapping::add_drive(builder, (dir / "mapping.mcap").string(), mapping::DriveMapOptions{});
  mapping::write_map((dir / "map").string(), builder.build(),
                     mapping::ManifestInfo{14, mapping::Hemisphere::North, "unknown", {"mapping.mcap"}, {}});
}

int run(const cli::ArgParser& args) {
  const double rate = args.get_double("rate");
  if (!(rate > 0.0) || rate > 100.0) throw cli::UsageError("--rate must be in (0, 100], got " + args.get("rate"));
  const long long domain = args.get_int("domain");
  if (domain < 0 || domain > 232) throw cli::UsageError("--domain must be a DDS domain id 0..232, got " + args.get("domain"));
  const double length_m = args.get_double("length-m");
  if (!(length_m > 0.0)) throw cli::UsageError("--length-m must be positive, got " + args.get("length-m"));
  const long long seed = args.get_int("seed");
  if (seed < 0) throw cli::UsageError("--seed must be >= 0, got " + args.get("seed"));
  const double timeout_s = args.get_double("timeout");
  if (!(timeout_s > 0.0)) throw cli::UsageError("--timeout must be positive, got " + args.get("timeout"));
  const bool cloud_reader = !args.has("no-cloud-reader");
  const bool paced = args.has("paced");

  const std::string bin = args.get_optional("bin-dir").value_or(self_dir());
  const std::string launch = bin + "/milepost-launch";
  if (access(launch.c_str(), X_OK) != 0) throw cli::UsageError(launch + " is not an executable file (see --bin-dir)");
  const std::string launch_file = args.get("launch-file");
  if (!fs::is_regular_file(launch_file)) throw cli::UsageError("--launch-file " + launch_file + " is not a file");

  fs::path clip;
  if (auto c = args.get_optional("clip")) {
    clip = *c;
    if (!fs::is_regular_file(clip / "test.mcap") || !fs::is_directory(clip / "map")) {
      throw cli::UsageError("--clip " + clip.string() + " must hold test.mcap and map/");
    }
  } else if (!fs::is_regular_file(args.get("scenario"))) {
    throw cli::UsageError("--scenario " + args.get("scenario") + " is not a file");
  }
  const bool own_work = !args.has("work");
  const fs::path work = own_work ? fs::temp_directory_path() / ("milepost-bench-e2e-" + std::to_string(getpid()))
                                 : fs::path(args.get("work"));
  fs::create_directories(work);
  struct WorkGuard {
    fs::path dir;
    bool remove;
    ~WorkGuard() {
      std::error_code ec;
      if (remove) fs::remove_all(dir, ec);
    }
  } work_guard{work, own_work && !args.has("keep")};

  if (clip.empty()) {
    clip = work;
    make_clip(work, args.get("scenario"), length_m, static_cast<uint64_t>(seed));
  }

  Measurement m;
  ChildGuard child;
  {
    NodeOptions options;
    options.domain_id = static_cast<int>(domain);
    options.heartbeat = false;
    Node node("bench_e2e", options);
    // The cloud reader's queue holds two, like the localizer's: a cloud the benchmark cannot take
    // in time is dropped (and counted), never queued behind the others.
    std::shared_ptr<Subscription<msg::PointCloud>> cloud_sub;
    if (cloud_reader) {
      cloud_sub = node.subscribe_with_info<msg::PointCloud>(
          topics::kLidarPoints, find_topic(topics::kLidarPoints)->qos,
          [&](const msg::PointCloud& c, const ReceiveInfo& i) { on_cloud(m, c, i); }, 2);
    }
    auto pose_sub = node.subscribe_with_info<msg::LidarPose>(
        topics::kLidarPose, find_topic(topics::kLidarPose)->qos,
        [&](const msg::LidarPose& p, const ReceiveInfo& i) { on_pose(m, p, i); });
    auto pva_sub = node.subscribe_with_info<msg::Pva>(
        topics::kEskf, find_topic(topics::kEskf)->qos, [&](const msg::Pva& p, const ReceiveInfo& i) { on_pva(m, p, i); },
        200);
    auto out_sub = node.subscribe_with_info<msg::LocalizationOutput>(
        topics::kOutput, find_topic(topics::kOutput)->qos,
        [&](const msg::LocalizationOutput& o, const ReceiveInfo& i) { on_output(m, o, i); }, 200);
    struct Spinner {
      Node& node;
      std::thread thread;
      void stop() {
        if (!thread.joinable()) return;
        node.stop();
        thread.join();
      }
      ~Spinner() { stop(); }
    } spinner{node, std::thread([&node] { node.spin(); })};

    const std::string load_before = load_average();
    std::printf("running five processes (%s, replay rate %g, domain %lld%s%s)...\n", fs::path(launch_file).filename().c_str(),
                rate, domain, cloud_reader ? "" : ", without the point-cloud reader",
                paced ? ", paced: each pose applied 50 ms after its scan" : ", as deployed: poses applied on arrival");
    std::fflush(stdout);
    const std::string log_file = (work / "launch.log").string();
    const std::vector<std::string> env = {"MILEPOST_REPLAY_INPUT=" + (clip / "test.mcap").string(),
                                          "MILEPOST_REPLAY_MAP=" + (clip / "map").string(),
                                          "MILEPOST_REPLAY_OUTPUT=" + (work / "run.mcap").string(),
                                          "MILEPOST_REPLAY_RATE=" + text::json_number(rate),
                                          "MILEPOST_DOMAIN_ID=" + std::to_string(domain)};
    const auto started = Clock::now();
    const double cpu_before = cpu_seconds();
    // replay.yaml is paced for reproducibility; latency as deployed is without it: poses applied on
    // arrival, the replay at the recording's clock, scans dropped when the localizer falls behind.
    std::vector<std::string> launch_argv = {launch, launch_file};
    if (!paced) {
      for (const char* s : {"replayer.pace_topic=", "eskf.lidar.apply_delay_s=0"}) {
        launch_argv.push_back("--set");
        launch_argv.push_back(s);
      }
    }
    child.pid = testing::spawn(launch_argv, env, log_file);
    if (child.pid <= 0) {
      throw std::runtime_error("cannot start " + launch);
    }
    int rc = -1;
    bool timed_out = false;
    for (;;) {
      int status = 0;
      if (waitpid(child.pid, &status, WNOHANG) == child.pid) {
        child.pid = -1;
        rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (shutdown::requested()) break;
      if (ms_between(started, Clock::now()) > timeout_s * 1e3) {
        timed_out = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const double wall_s = ms_between(started, Clock::now()) * 1e-3;
    const double bench_cpu_s = cpu_seconds() - cpu_before;
    const std::string load_after = load_average();
    spinner.stop();
    if (shutdown::requested()) {
      std::fprintf(stderr, "milepost-bench-e2e: interrupted; stopping the graph\n");
      return 130;
    }
    if (timed_out) {
      throw std::runtime_error("the graph did not end within --timeout " + args.get("timeout") + " s; last of " + log_file +
                               ":\n" + tail(testing::read_file(log_file), 20));
    }
    if (rc != 0) {
      throw std::runtime_error("milepost-launch exited with " + std::to_string(rc) + "; last of " + log_file + ":\n" +
                               tail(testing::read_file(log_file), 30));
    }
    if (m.poses == 0 || (cloud_reader && m.clouds == 0)) {
      throw std::runtime_error("no " + std::string(m.poses == 0 ? "LiDAR poses" : "point clouds") + " seen on domain " +
                               std::to_string(domain) + " (" + log_file + ")");
    }

    // The first localized scan waits for its map tiles (startup_map_wait_s and the neighbours'
    // grace period): reported on its own, outside the statistics.
    TimeNs first_stamp = -1;
    for (const auto& [stamp, s] : m.scans) {
      if (s.pose) {
        first_stamp = stamp;
        break;
      }
    }
    Stats cloud_pose{"cloud -> lidar pose", {}},
        localizer{cloud_reader ? "  of which localizer compute" : "localizer compute (total_ms)", {}},
        pose_eskf{"lidar pose -> ESKF", {}}, eskf_out{"ESKF -> output", {}}, total{"total cloud -> output", {}},
        pose_out{"lidar pose -> output", {}};
    uint64_t no_pose = 0, pose_without_cloud = 0, no_eskf = 0, no_output = 0, status_ok = 0, status_degraded = 0,
             status_lost = 0, no_eskf_ok = 0, no_eskf_at_end = 0;
    for (const auto& [stamp, s] : m.scans) {
      if (!s.pose) {
        if (s.cloud) ++no_pose;
        continue;
      }
      (s.pose_status == msg::STATUS_OK ? status_ok : s.pose_status == msg::STATUS_DEGRADED ? status_degraded : status_lost)++;
      if (!s.cloud && cloud_reader) ++pose_without_cloud;
      if (!s.eskf) {
        ++no_eskf;
        if (s.pose_status == msg::STATUS_OK) ++no_eskf_ok;
        // The replay's IMU ended before this pose: no ESKF sample could follow it.
        if (m.pvas > 0 && *s.pose > m.last_pva) ++no_eskf_at_end;
      } else if (!s.output) {
        ++no_output;
      }
      if (stamp == first_stamp) continue;
      if (s.cloud) {
        cloud_pose.ms.push_back(ms_between(*s.cloud, *s.pose));
        localizer.ms.push_back(s.localizer_ms);
      } else if (!cloud_reader) {
        localizer.ms.push_back(s.localizer_ms);
      }
      if (s.eskf) pose_eskf.ms.push_back(ms_between(*s.pose, *s.eskf));
      if (s.eskf && s.output) {
        eskf_out.ms.push_back(ms_between(*s.eskf, *s.output));
        pose_out.ms.push_back(ms_between(*s.pose, *s.output));
        if (s.cloud) total.ms.push_back(ms_between(*s.cloud, *s.output));
      }
    }

    std::printf("graph ran %.1f s; load average before %s, after %s\n", wall_s, load_before.c_str(), load_after.c_str());
    std::printf("benchmark's own CPU while the graph ran: %.2f s (%.1f%% of one core)\n", bench_cpu_s,
                100.0 * bench_cpu_s / wall_s);
    std::printf("received: %llu clouds (up to %zu points), %llu lidar poses, %llu ESKF samples, %llu outputs\n",
                static_cast<unsigned long long>(m.clouds), m.cloud_points, static_cast<unsigned long long>(m.poses),
                static_cast<unsigned long long>(m.pvas), static_cast<unsigned long long>(m.outputs));
    std::printf("scans: %llu clouds without a lidar pose (no prior yet, or dropped by the localizer: it reports %llu dropped)\n",
                static_cast<unsigned long long>(no_pose), static_cast<unsigned long long>(m.localizer_dropped));
    std::printf("       lidar poses OK %llu, DEGRADED %llu, LOST %llu; %llu with no accepted ESKF update (%llu of them OK,\n"
                "       %llu after the last ESKF sample, i.e. the end of the replay)\n",
                static_cast<unsigned long long>(status_ok), static_cast<unsigned long long>(status_degraded),
                static_cast<unsigned long long>(status_lost), static_cast<unsigned long long>(no_eskf),
                static_cast<unsigned long long>(no_eskf_ok), static_cast<unsigned long long>(no_eskf_at_end));
    std::printf("       ESKF counters at the end: %llu accepted, %llu rejected; %llu updates without an output\n",
                static_cast<unsigned long long>(m.last_accepted), static_cast<unsigned long long>(m.last_rejected),
                static_cast<unsigned long long>(no_output));
    if (pose_without_cloud > 0 || m.eskf_before_pose > 0) {
      std::printf("       %llu lidar poses whose cloud this reader missed, %llu ESKF updates seen before their pose\n",
                  static_cast<unsigned long long>(pose_without_cloud), static_cast<unsigned long long>(m.eskf_before_pose));
    }
    std::printf("bench reader drops: clouds %llu, poses %llu, ESKF %llu, outputs %llu\n",
                static_cast<unsigned long long>(cloud_sub ? cloud_sub->dropped() : 0),
                static_cast<unsigned long long>(pose_sub->dropped()), static_cast<unsigned long long>(pva_sub->dropped()),
                static_cast<unsigned long long>(out_sub->dropped()));
    const auto it = m.scans.find(first_stamp);
    if (it != m.scans.end()) {
      const Scan& f = it->second;
      auto stage = [](const std::optional<Clock::time_point>& a, const std::optional<Clock::time_point>& b) {
        return a && b ? text::fixed(ms_between(*a, *b), 1) + " ms" : std::string("-");
      };
      std::printf("first scan (map tiles loading, not in the statistics): cloud -> lidar pose %s, -> ESKF %s, -> output %s\n",
                  stage(f.cloud, f.pose).c_str(), stage(f.pose, f.eskf).c_str(), stage(f.eskf, f.output).c_str());
    }
    if (args.has("per-scan")) {
      std::printf("  %-20s %-8s %10s %12s %9s %9s %9s\n", "scan stamp", "status", "hypotheses", "localizer ms",
                  "->pose", "->ESKF", "->output");
      auto stage = [](const std::optional<Clock::time_point>& a, const std::optional<Clock::time_point>& b) {
        return a && b ? text::fixed(ms_between(*a, *b), 2) : std::string("-");
      };
      for (const auto& [stamp, s] : m.scans) {
        std::printf("  %-20s %-8s %10u %12s %9s %9s %9s\n", text::fixed(to_seconds(stamp), 3).c_str(),
                    !s.pose ? "-" : s.pose_status == msg::STATUS_OK ? "OK" : s.pose_status == msg::STATUS_DEGRADED ? "DEGRADED" : "LOST",
                    s.hypotheses, s.pose ? text::fixed(s.localizer_ms, 2).c_str() : "-", stage(s.cloud, s.pose).c_str(),
                    stage(s.pose, s.eskf).c_str(), stage(s.eskf, s.output).c_str());
      }
    }
    const std::vector<Stats> rows = cloud_reader ? std::vector<Stats>{cloud_pose, localizer, pose_eskf, eskf_out, total}
                                                 : std::vector<Stats>{localizer, pose_eskf, eskf_out, pose_out};
    print_stats(rows);
    std::vector<Stats> delivery = {{"lidar pose", m.pose_delivery.ms},
                                   {"ESKF", m.pva_delivery.ms},
                                   {"output", m.output_delivery.ms}};
    if (cloud_reader) delivery.insert(delivery.begin(), Stats{"point cloud", m.cloud_delivery.ms});
    std::printf("bench's own delivery, DDS reception -> callback (inside the figures above):\n");
    print_stats(delivery);
    std::fflush(stdout);

    if (auto json = args.get_optional("json")) {
      std::ofstream f(*json);
      if (!f) throw std::runtime_error("cannot write " + *json);
      f << "{\n  \"rate\": " << text::json_number(rate) << ",\n  \"cloud_reader\": " << (cloud_reader ? "true" : "false")
        << ",\n  \"loadavg_before\": " << text::json_string(load_before)
        << ",\n  \"loadavg_after\": " << text::json_string(load_after) << ",\n  \"wall_s\": " << text::json_number(wall_s)
        << ",\n  \"bench_cpu_s\": " << text::json_number(bench_cpu_s)
        << ",\n  \"clouds\": " << m.clouds << ",\n  \"lidar_poses\": " << m.poses << ",\n  \"clouds_without_pose\": " << no_pose
        << ",\n  \"localizer_dropped\": " << m.localizer_dropped << ",\n  \"poses_ok\": " << status_ok
        << ",\n  \"poses_degraded\": " << status_degraded << ",\n  \"poses_lost\": " << status_lost
        << ",\n  \"poses_without_eskf_update\": " << no_eskf
        << ",\n  \"poses_after_last_eskf_sample\": " << no_eskf_at_end << ",\n  \"eskf_accepted\": " << m.last_accepted
        << ",\n  \"eskf_rejected\": " << m.last_rejected << ",\n  \"updates_without_output\": " << no_output;
      if (it != m.scans.end() && it->second.output && it->second.cloud) {
        f << ",\n  \"first_scan_total_ms\": " << text::json_number(ms_between(*it->second.cloud, *it->second.output));
      }
      f << ",\n  \"stages\": {";
      for (size_t i = 0; i < rows.size(); ++i) {
        std::string key = rows[i].name;
        key.erase(0, key.find_first_not_of(' '));
        f << (i ? "," : "") << "\n    " << text::json_string(key) << ": " << stats_json(rows[i]);
      }
      f << "\n  }\n}\n";
    }
  }
  if (args.has("keep") || !own_work) std::printf("kept %s\n", work.c_str());
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main("milepost-bench-e2e", [&]() -> int {
    const std::string src = MILEPOST_SOURCE_DIR;
    cli::ArgParser args("milepost-bench-e2e",
                        "End-to-end latency of the five processes of launch_configs/replay.yaml: LiDAR scan arrival\n"
                        "-> LiDAR pose -> ESKF update -> /localization/output, measured by an extra DDS reader of\n"
                        "those topics with one steady clock. Prints count, median, p90, p99 and max per stage.");
    args.option("clip", "DIR", "a clip to replay (test.mcap and map/); default: generate one")
        .option("scenario", "FILE", "scenario of the generated clip", src + "/components/sim/scenarios/highway_1.yaml")
        .option("length-m", "M", "length of the generated clip", "200")
        .option("seed", "N", "simulator seed of the generated clip", "1")
        .option("work", "DIR", "scratch directory (clip, map, run.mcap, launch.log); default a temporary one")
        .flag("keep", "keep the temporary scratch directory")
        .option("rate", "R", "replay rate (1 = real time, which is what the latency means)", "1")
        .option("domain", "N", "DDS domain id of the graph and the benchmark", "171")
        .option("timeout", "S", "give up when the graph runs longer", "600")
        .option("bin-dir", "DIR", "where milepost-launch and the nodes are; default this executable's directory")
        .option("launch-file", "FILE", "the graph", src + "/launch_configs/replay.yaml")
        .flag("no-cloud-reader", "do not read /sensors/lidar/points (stages from the LiDAR pose on only): shows what the extra reader of the big topic costs")
        .flag("per-scan", "also print every scan's stages")
        .flag("paced", "keep replay.yaml's pacing and 50 ms apply delay (reproducible; latency then includes the delay)")
        .option("json", "FILE", "also write the figures as JSON");
    if (!args.parse(argc, argv)) return 0;
    log::set_level(log::Level::Warn);
    keep_large_blocks_in_heap();
    shutdown::install();
    return run(args);
  });
}
