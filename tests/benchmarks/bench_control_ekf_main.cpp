// milepost-bench-control-ekf: the cost of one Control EKF step (predict over 10 ms + update with an
// ESKF sample, through the message API the node uses), with the identified simulator model.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "milepost/common/time.hpp"
#include "milepost/common/cli.hpp"
#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/messages.hpp"

namespace {

using namespace milepost;
using namespace milepost::control_ekf;

msg::Header header(int64_t t) {
  msg::Header h;
  h.stamp(to_msg_time(t));
  h.frame_id("utm");
  return h;
}

int run(int argc, char** argv) {
  cli::ArgParser args("milepost-bench-control-ekf",
                      "Times one Control EKF step (predict 10 ms + update) and prints median and p99 against the "
                      "10 us target.");
  args.option("steps", "N", "steps to time", "200000")
      .option("model", "FILE", "truck model file", std::string(MILEPOST_CONTROL_EKF_MODELS_DIR) + "/sim_truck.yaml");
  if (!args.parse(argc, argv)) return 0;
  const long long steps = args.get_int("steps");
  if (steps < 100) throw cli::UsageError("--steps: at least 100");
  ControlEkf ekf(load_truck_model(args.get("model")));
  const int64_t t0 = 1700000000LL * 1000000000LL;
  std::vector<msg::Pva> samples(1000);
  std::vector<msg::VehicleCommand> commands(1000);
  // A gentle weave at 30 m/s; the samples repeat, so the benchmark shifts them along.
  double x = 620000.0, y = 3460000.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const double psi = 0.3 + 0.01 * std::sin(0.01 * static_cast<double>(i));
    x += 30.0 * std::cos(psi) * 0.01;
    y += 30.0 * std::sin(psi) * 0.01;
    samples[i].pose().position().x(x);
    samples[i].pose().position().y(y);
    samples[i].pose().orientation().z(std::sin(psi / 2));
    samples[i].pose().orientation().w(std::cos(psi / 2));
    samples[i].velocity().x(30.0 * std::cos(psi));
    samples[i].velocity().y(30.0 * std::sin(psi));
    commands[i].steering_command(0.002 * std::sin(0.02 * static_cast<double>(i)));
    commands[i].acceleration_command(0.1);
  }
  std::vector<double> ns;
  ns.reserve(static_cast<size_t>(steps));
  msg::LocalizationOutput out;
  for (long long k = 0; k < steps; ++k) {
    msg::Pva p = samples[static_cast<size_t>(k) % samples.size()];
    const double lap = static_cast<double>(k / static_cast<long long>(samples.size()));
    p.pose().position().x(p.pose().position().x() + lap * (x - 620000.0));
    p.pose().position().y(p.pose().position().y() + lap * (y - 3460000.0));
    msg::VehicleCommand& c = commands[static_cast<size_t>(k) % commands.size()];
    const int64_t t = t0 + k * 10000000LL;
    p.header(header(t));
    c.header(header(t));
    const auto a = std::chrono::steady_clock::now();
    if (k % 2 == 0) on_message(ekf, c);
    on_message(ekf, p);
    output_message(ekf, &out);
    const auto b = std::chrono::steady_clock::now();
    ns.push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count()));
  }
  std::sort(ns.begin(), ns.end());
  const double median = ns[ns.size() / 2] * 1e-3, p99 = ns[ns.size() * 99 / 100] * 1e-3;
  std::printf("control_ekf step (command, predict 10 ms, update, output): %lld steps\n", steps);
  std::printf("  median %.2f us, p99 %.2f us, target <= 10 us: %s\n", median, p99, median <= 10.0 ? "met" : "NOT met");
  std::printf("  (final yaw rate %.5f rad/s, resets %llu)\n", out.yaw_rate(),
              static_cast<unsigned long long>(ekf.counters().resets));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return milepost::cli::run_main("milepost-bench-control-ekf", [&] { return run(argc, argv); });
}
