// milepost-offline: the LiDAR localizer, ESKF and Control EKF in one process over a recording,
// deterministically, with the same configuration files as the nodes; outputs as MCAP.
#include "milepost/common/cli.hpp"
#include "milepost/evaluation/offline_pipeline.hpp"

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace milepost {
namespace {

constexpr const char* kProgram = "milepost-offline";

int run(int argc, char** argv) {
  cli::ArgParser args(kProgram,
                      "Runs the LiDAR localizer, the ESKF and the Control EKF as libraries in one process over a "
                      "recording (IMU, LiDAR, GNSS, commands), in message order, and writes /localization/lidar_pose, "
                      "/localization/eskf and /localization/output as MCAP. Same input, same output bytes.");
  args.option("input", "FILE.mcap", "the recording (a simulated test.mcap or a milepost-record file)")
      .option("out", "FILE.mcap", "the output recording")
      .option("map", "DIR", "map directory (overrides map_dir of the localizer config)")
      .option("localizer-config", "FILE", "milepost-lidar-localizer config", "launch_configs/demo/lidar_localizer.yaml")
      .option("eskf-config", "FILE", "milepost-eskf config", "launch_configs/eskf.yaml")
      .option("control-ekf-config", "FILE", "milepost-control-ekf config", "launch_configs/control_ekf.yaml")
      .option("duration", "S", "process only the first S seconds (0: all)", "0")
      .option("set", "COMPONENT.KEY=VALUE",
              "override one config key of lidar_localizer, eskf or control_ekf (the process names of a launch file)",
              std::nullopt, true)
      .epilog("example:\n  milepost-offline --input build/demo/clip/test.mcap --map build/demo/map --out run.mcap\n"
              "  milepost-eval --truth build/demo/clip/test.mcap --estimate run.mcap");
  if (!args.parse(argc, argv)) return 0;
  evaluation::OfflineInputs in = [&] {
    try {
      return evaluation::load_offline_configs(args.get("localizer-config"), args.get("eskf-config"),
                                              args.get("control-ekf-config"), args.get_all("set"));
    } catch (const std::invalid_argument& e) {
      throw cli::UsageError(std::string("--set ") + e.what());
    }
  }();
  in.recording = args.get("input");
  in.output = args.get("out");
  if (auto m = args.get_optional("map")) in.localizer.map_dir = *m;
  if (in.localizer.map_dir.empty()) throw cli::UsageError("--map: no map directory (nor map_dir in the localizer config)");
  in.duration_s = args.get_double("duration");
  const auto st = evaluation::run_offline(in, [](const evaluation::OfflineStats& s) {
    std::cerr << "imu " << s.imu << ", scans " << s.scans_localized << "/" << s.scans << "\n";
  });
  std::printf("%s: %llu LiDAR poses (OK %llu, DEGRADED %llu, LOST %llu; %llu wide searches; %llu scans without a "
              "prior), %llu ESKF states, %llu outputs; localizer %.1f ms per scan\n",
              in.output.c_str(), static_cast<unsigned long long>(st.lidar_poses), static_cast<unsigned long long>(st.lidar_ok),
              static_cast<unsigned long long>(st.lidar_degraded), static_cast<unsigned long long>(st.lidar_lost),
              static_cast<unsigned long long>(st.wide_searches), static_cast<unsigned long long>(st.scans_without_prior),
              static_cast<unsigned long long>(st.eskf_states), static_cast<unsigned long long>(st.outputs),
              st.scans_localized ? st.localizer_ms_total / static_cast<double>(st.scans_localized) : 0.0);
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  return milepost::cli::run_main(milepost::kProgram, [&] { return milepost::run(argc, argv); });
}
