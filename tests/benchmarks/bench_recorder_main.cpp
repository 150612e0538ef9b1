// milepost-bench-recorder: milepost-record under the load of the paper's rig: four LiDAR streams
// (10 Hz, 100k points each, realistic noisy geometry so compression is not flattered) and IMU at
// 100 Hz for `--duration` seconds, once per compression. Prints messages lost, MB/s written, the
// recorder's CPU seconds per recorded MB, the compression ratio, and the indexed reader's
// throughput for a time-ordered read of the file.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <thread>

#include "milepost/common/cli.hpp"
#include "milepost/common/log.hpp"
#include "milepost/common/memory.hpp"
#include "milepost/common/node.hpp"
#include "milepost/common/shutdown.hpp"
#include "milepost/mcap/indexed_reader.hpp"

namespace milepost {
namespace {

std::string topic_of_unit(int u) { return "/sensors/lidar/unit" + std::to_string(u) + "/points"; }

// A spinning 128-ring scan of a highway: ground, a wall at 20 m, noisy ranges and intensities.
msg::PointCloud make_scan(size_t n, int unit, std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, 0.02f);
  std::uniform_real_distribution<float> refl(5.0f, 60.0f);
  msg::PointCloud c;
  for (auto* v : {&c.x(), &c.y(), &c.z(), &c.intensity(), &c.time_offset()}) v->resize(n);
  c.ring().resize(n);
  c.unit().assign(n, static_cast<uint8_t>(unit));
  const size_t per_ring = n / 128;
  for (size_t i = 0; i < n; ++i) {
    const size_t ring = i % 128, step = i / 128;
    const float az = 6.2831853f * static_cast<float>(step) / static_cast<float>(per_ring);
    const float elev = -0.4f + 0.5f * static_cast<float>(ring) / 127.0f;
    float r = elev < -0.01f ? 2.5f / -std::sin(elev) : 20.0f / std::max(0.05f, std::fabs(std::cos(az)));
    r = std::min(r, 120.0f) + noise(rng);
    c.x()[i] = r * std::cos(elev) * std::cos(az);
    c.y()[i] = r * std::cos(elev) * std::sin(az);
    c.z()[i] = r * std::sin(elev);
    c.intensity()[i] = refl(rng);
    c.ring()[i] = static_cast<uint16_t>(ring);
    c.time_offset()[i] = -0.1f + 0.1f * az / 6.2831853f;
  }
  return c;
}

int run_publisher(double duration_s, size_t points, int domain) {
  NodeOptions o;
  o.domain_id = domain;
  o.heartbeat = false;
  Node node("bench_sensors", o);
  std::vector<std::shared_ptr<Publisher<msg::PointCloud>>> clouds;
  for (int u = 0; u < 4; ++u) clouds.push_back(node.advertise<msg::PointCloud>(topic_of_unit(u), QosPreset::Sensor));
  auto imu = node.advertise<msg::Imu>("/sensors/imu", QosPreset::Sensor);
  for (auto& c : clouds) c->wait_for_subscribers(1, std::chrono::seconds(30));
  imu->wait_for_subscribers(1, std::chrono::seconds(30));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  std::mt19937 rng(7);
  // A few distinct scans per unit, cycled, so content varies without generation dominating.
  std::vector<std::vector<msg::PointCloud>> scans(4);
  for (int u = 0; u < 4; ++u) {
    for (int k = 0; k < 5; ++k) scans[u].push_back(make_scan(points, u, rng));
  }
  msg::Imu m;
  const auto start = std::chrono::steady_clock::now();
  const int ticks = static_cast<int>(duration_s * 100);
  for (int t = 0; t < ticks; ++t) {
    std::this_thread::sleep_until(start + std::chrono::milliseconds(10 * t));
    const TimeNs now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch()).count();
    m.header().seq(static_cast<uint64_t>(t));
    m.header().stamp(to_msg_time(now));
    m.angular_velocity().z(std::sin(t * 0.01));
    imu->publish(m);
    if (t % 10 == 0) {
      for (int u = 0; u < 4; ++u) {
        auto& c = scans[u][(t / 10) % 5];
        c.header().seq(static_cast<uint64_t>(t / 10));
        c.header().stamp(to_msg_time(now));
        clouds[u]->publish(c);
      }
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::printf("published %d IMU and %d x 4 clouds\n", ticks, (ticks + 9) / 10);
  std::fflush(stdout);
  return 0;
}

pid_t spawn_recorder(const std::string& bin, const std::string& out, const std::string& compression, int domain) {
  pid_t pid = fork();
  if (pid == 0) {
    setenv("MILEPOST_DOMAIN_ID", std::to_string(domain).c_str(), 1);
    std::vector<std::string> args = {bin + "/milepost-record", "--output", out, "--set", "compression=" + compression,
                                     "--log-level", "warn", "/sensors/imu"};
    for (int u = 0; u < 4; ++u) args.push_back(topic_of_unit(u));
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main("milepost-bench-recorder", [&]() -> int {
    cli::ArgParser args("milepost-bench-recorder",
                        "milepost-record under four 100k-point LiDAR streams at 10 Hz plus IMU at 100 Hz,\n"
                        "for each compression; then the indexed reader's time-ordered throughput.");
    args.option("duration", "S", "seconds of traffic per compression", "60")
        .option("points", "N", "points per cloud", "100000")
        .option("compressions", "LIST", "compressions to measure", "zstd,lz4")
        .option("dir", "DIR", "where the recordings go", "/tmp");
    if (!args.parse(argc, argv)) return 0;
    log::set_level(log::Level::Warn);
    keep_large_blocks_in_heap();
    const double duration = args.get_double("duration");
    const size_t points = static_cast<size_t>(args.get_int("points"));
    std::string self(4096, '\0');
    self.resize(static_cast<size_t>(readlink("/proc/self/exe", self.data(), self.size())));
    const std::string bin = self.substr(0, self.rfind('/'));
    std::printf("%-6s %8s %8s %10s %12s %10s %14s\n", "codec", "lost", "MB/s", "ratio", "CPU s/MB", "file MB",
                "read MB/s");
    for (const auto& compression : cli::split(args.get("compressions"), ',')) {
      const int domain = 200 + static_cast<int>(getpid() % 30);
      const std::string out = args.get("dir") + "/bench_recorder_" + compression + ".mcap";
      std::remove(out.c_str());
      pid_t rec = spawn_recorder(bin, out, compression, domain);
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      std::fflush(stdout);
      pid_t pub = fork();
      if (pub == 0) {
        std::freopen("/dev/null", "w", stdout);
        _exit(run_publisher(duration, points, domain));
      }
      int status = 0;
      waitpid(pub, &status, 0);
      kill(rec, SIGTERM);
      rusage usage{};
      wait4(rec, &status, 0, &usage);
      const double cpu = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
                         usage.ru_stime.tv_usec * 1e-6;
      mcap::IndexedReader reader(out);
      const auto& st = reader.statistics();
      const uint64_t expected = static_cast<uint64_t>(duration * 100) + 4 * static_cast<uint64_t>((duration * 100 + 9) / 10);
      uint64_t payload = 0, count = 0;
      const auto t0 = std::chrono::steady_clock::now();
      reader.read_messages({}, [&](const mcap::MessageView& v) {
        payload += v.message.data.size();
        ++count;
        return true;
      });
      const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      FILE* f = std::fopen(out.c_str(), "rb");
      std::fseek(f, 0, SEEK_END);
      const double file_mb = std::ftell(f) / 1e6;
      std::fclose(f);
      const uint64_t lost = expected > (st ? st->message_count : 0) ? expected - st->message_count : 0;
      std::printf("%-6s %8llu %8.1f %10.2f %12.4f %10.1f %14.0f\n", compression.c_str(),
                  static_cast<unsigned long long>(lost), file_mb / duration, payload / 1e6 / file_mb,
                  cpu / (payload / 1e6), file_mb, payload / 1e6 / read_s);
      std::printf("       recorded %llu of %llu messages, %.1f MB of payload, recorder CPU %.1f s over %.0f s\n",
                  static_cast<unsigned long long>(count), static_cast<unsigned long long>(expected), payload / 1e6,
                  cpu, duration);
      std::fflush(stdout);
    }
    return 0;
  });
}
