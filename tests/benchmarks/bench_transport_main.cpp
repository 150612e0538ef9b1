// milepost-bench-transport: one-way latency between two processes, from the publisher's write()
// to the subscriber's callback on its executor (what a component sees), for a 100k-point cloud
// and for IMU messages, with the contract's QoS (best-effort sensor streams). The publisher puts
// its CLOCK_MONOTONIC time in header.stamp; both processes share that clock.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <thread>

#include "milepost/common/cli.hpp"
#include "milepost/common/log.hpp"
#include "milepost/common/node.hpp"
#include "milepost/common/shutdown.hpp"

namespace milepost {
namespace {

int64_t mono_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Stats {
  std::vector<double> us;
  void print(const std::string& what, size_t sent) {
    if (us.empty()) {
      std::printf("%-28s no samples received of %zu\n", what.c_str(), sent);
      return;
    }
    std::sort(us.begin(), us.end());
    auto q = [&](double p) { return us[std::min(us.size() - 1, static_cast<size_t>(p * us.size()))]; };
    std::printf("%-28s n=%zu/%zu  p50 %9.1f us  p90 %9.1f us  p99 %9.1f us  max %9.1f us\n",
                what.c_str(), us.size(), sent, q(0.5), q(0.9), q(0.99), us.back());
  }
};

int run_subscriber(size_t clouds, size_t imus, const std::string& cloud_topic, const std::string& imu_topic) {
  Node node("bench_sub", NodeOptions{std::nullopt, "", false});
  Stats cloud, imu;
  size_t cloud_bytes_points = 0;
  node.subscribe<msg::PointCloud>(cloud_topic, QosPreset::Sensor, [&](const msg::PointCloud& c) {
    cloud.us.push_back((mono_ns() - from_msg_time(c.header().stamp())) * 1e-3);
    cloud_bytes_points = c.x().size();
  }, 5);
  node.subscribe<msg::Imu>(imu_topic, QosPreset::Sensor, [&](const msg::Imu& m) {
    imu.us.push_back((mono_ns() - from_msg_time(m.header().stamp())) * 1e-3);
  }, 100);
  // The publisher announces the end on a reliable topic so no best-effort sample is waited for.
  bool done = false;
  node.subscribe<msg::Diagnostics>("/bench/done", QosPreset::State, [&](const msg::Diagnostics&) { done = true; });
  node.executor().run_until([&] { return done; }, std::chrono::seconds(300));
  node.executor().run_until([] { return false; }, std::chrono::milliseconds(200));
  std::printf("one-way latency, publisher write() to subscriber callback (2 processes, shared memory)\n");
  cloud.print("point cloud " + std::to_string(cloud_bytes_points / 1000) + "k points", clouds);
  imu.print("imu", imus);
  return done ? 0 : 1;
}

int run_publisher(size_t clouds, double cloud_rate, size_t cloud_points, size_t imus, double imu_rate,
                  const std::string& cloud_topic, const std::string& imu_topic) {
  Node node("bench_pub", NodeOptions{std::nullopt, "", false});
  auto cloud_pub = node.advertise<msg::PointCloud>(cloud_topic, QosPreset::Sensor);
  auto imu_pub = node.advertise<msg::Imu>(imu_topic, QosPreset::Sensor);
  auto done_pub = node.advertise<msg::Diagnostics>("/bench/done", QosPreset::State);
  if (!cloud_pub->wait_for_subscribers(1, std::chrono::seconds(30)) ||
      !imu_pub->wait_for_subscribers(1, std::chrono::seconds(30)) ||
      !done_pub->wait_for_subscribers(1, std::chrono::seconds(30))) {
    std::cerr << "subscriber not found\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  msg::PointCloud cloud;
  for (auto* v : {&cloud.x(), &cloud.y(), &cloud.z(), &cloud.intensity(), &cloud.time_offset()}) {
    v->assign(cloud_points, 1.5f);
  }
  cloud.ring().assign(cloud_points, 7);
  cloud.unit().assign(cloud_points, 1);
  {
    // The in-process floor: Fast CDR serialization and deserialization of one cloud.
    msg::PointCloudPubSubType type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(
        static_cast<uint32_t>(msg::PointCloud::getCdrSerializedSize(cloud) + 64));
    std::vector<double> ser, de;
    for (int i = 0; i < 20; ++i) {
      msg::PointCloud out;
      payload.length = 0;
      payload.pos = 0;
      int64_t t0 = mono_ns();
      type.serialize(&cloud, &payload);
      int64_t t1 = mono_ns();
      type.deserialize(&payload, &out);
      int64_t t2 = mono_ns();
      ser.push_back((t1 - t0) * 1e-3);
      de.push_back((t2 - t1) * 1e-3);
    }
    std::sort(ser.begin(), ser.end());
    std::sort(de.begin(), de.end());
    std::printf("cloud: %zu points, %.2f MB serialized; in-process serialize p50 %.0f us, deserialize p50 %.0f us\n",
                cloud_points, payload.length / 1e6, ser[ser.size() / 2], de[de.size() / 2]);
    std::fflush(stdout);
  }
  // Clouds and IMU messages in separate phases, each at its own rate.
  auto next = std::chrono::steady_clock::now();
  for (size_t i = 0; i < clouds; ++i) {
    cloud.header().seq(i);
    cloud.header().stamp(to_msg_time(mono_ns()));
    cloud_pub->publish(cloud);
    next += std::chrono::nanoseconds(static_cast<int64_t>(1e9 / cloud_rate));
    std::this_thread::sleep_until(next);
  }
  msg::Imu imu;
  next = std::chrono::steady_clock::now();
  for (size_t i = 0; i < imus; ++i) {
    imu.header().seq(i);
    imu.header().stamp(to_msg_time(mono_ns()));
    imu_pub->publish(imu);
    next += std::chrono::nanoseconds(static_cast<int64_t>(1e9 / imu_rate));
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  done_pub->publish(msg::Diagnostics());
  done_pub->writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main("milepost-bench-transport", [&]() -> int {
    cli::ArgParser args("milepost-bench-transport",
                        "One-way latency between two processes for point clouds and IMU messages\n"
                        "(p50/p99). Targets: p50 <= 1 ms for a 100k-point cloud, <= 100 us for IMU.");
    args.option("clouds", "N", "point clouds to send", "200")
        .option("cloud-rate", "HZ", "point cloud rate", "10")
        .option("cloud-points", "N", "points per cloud", "100000")
        .option("imus", "N", "IMU messages to send", "2000")
        .option("imu-rate", "HZ", "IMU rate", "100");
    if (!args.parse(argc, argv)) return 0;
    log::set_level(log::Level::Warn);
    shutdown::install();
    const size_t clouds = static_cast<size_t>(args.get_int("clouds"));
    const size_t imus = static_cast<size_t>(args.get_int("imus"));
    const std::string suffix = std::to_string(getpid());
    const std::string cloud_topic = "/bench/points_" + suffix, imu_topic = "/bench/imu_" + suffix;
    std::fflush(stdout);
    pid_t child = fork();
    if (child < 0) throw std::runtime_error("fork failed");
    if (child == 0) {
      // The subscriber process: its own participant, created after the fork.
      const int rc = run_subscriber(clouds, imus, cloud_topic, imu_topic);
      std::fflush(stdout);
      _exit(rc);
    }
    const int rc = run_publisher(clouds, args.get_double("cloud-rate"),
                                 static_cast<size_t>(args.get_int("cloud-points")), imus,
                                 args.get_double("imu-rate"), cloud_topic, imu_topic);
    int status = 0;
    waitpid(child, &status, 0);
    return rc != 0 ? rc : (WIFEXITED(status) ? WEXITSTATUS(status) : 1);
  });
}
