// milepost-localize: runs the LiDAR localizer outside the DDS graph: over the scans of a recorded
// drive with a ground-truth prior plus noise (errors, NEES and timing per drive).
#include "milepost/common/cli.hpp"
#include "milepost/common/config.hpp"
#include "milepost/lidar_localizer/drive_evaluation.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace milepost {
namespace {

using namespace lidar_localizer;

constexpr const char* kProgram = "milepost-localize";

std::vector<double> parse_list(const std::string& text, size_t n, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw cli::UsageError(what + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != n) throw cli::UsageError(what + ": expected " + std::to_string(n) + " comma-separated numbers");
  return v;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

int run(int argc, char** argv) {
  cli::ArgParser args(kProgram,
                      "Localize recorded scans against a map with the dual-likelihood LiDAR localizer. With --drive, "
                      "every scan of a recording is localized from its ground-truth pose plus seeded noise (the prior "
                      "an ESKF would give), and the errors are reported with the thresholds of the benchmark "
                      "(lateral 0.20 m, longitudinal 0.50 m, yaw 0.30 deg).");
  args.option("map", "DIR", "map directory (milepost-map build or import)")
      .option("drive", "FILE.mcap", "a recorded drive with /sensors/lidar/points and /ground_truth/pose")
      .option("mode", "M", "fused, ndt-only or intensity-only (overrides the config)")
      .option("config", "FILE.yaml", "localizer configuration (see --describe)")
      .option("set", "KEY=VALUE", "override one configuration key (repeatable)", std::nullopt, true)
      .option("noise", "LON,LAT,YAW", "prior noise standard deviations: m, m, deg", "0.3,0.2,0.2")
      .option("seed", "N", "seed of the prior noise", "7")
      .option("scans", "N", "localize at most N scans (0 = all)", "0")
      .option("stride", "N", "use every N-th scan", "1")
      .option("csv", "FILE", "write one line per scan (errors, NEES, status, timing)")
      .flag("json", "print the summary as one JSON object")
      .flag("describe", "print every configuration key with its value and exit")
      .epilog("example:\n  milepost-localize --map build/demo/map --drive build/demo/clip/test.mcap --scans 50");
  if (!args.parse(argc, argv)) return 0;

  std::vector<std::string> overrides = args.get_all("set");
  if (auto m = args.get_optional("mode")) overrides.push_back("mode=" + *m);
  const auto config = config::load<LocalizerConfig>(args.get_optional("config").value_or(""), overrides);
  if (args.has("describe")) {
    for (const auto& line : config::describe(config)) std::cout << line << "\n";
    return 0;
  }
  const std::string map = args.get("map");
  const std::string drive = args.get("drive");
  DriveEvaluationOptions options;
  const auto noise = parse_list(args.get("noise"), 3, "--noise");
  options.noise.longitudinal_m = noise[0];
  options.noise.lateral_m = noise[1];
  options.noise.yaw_deg = noise[2];
  options.noise.seed = static_cast<uint64_t>(args.get_int("seed"));
  options.max_scans = static_cast<size_t>(args.get_int("scans"));
  options.stride = static_cast<size_t>(std::max<long long>(1, args.get_int("stride")));

  std::ofstream csv;
  if (auto path = args.get_optional("csv")) {
    csv.open(*path);
    if (!csv) throw std::runtime_error("cannot write " + *path);
    csv << "stamp_ns,longitudinal_m,lateral_m,vertical_m,yaw_deg,prior_longitudinal_m,prior_lateral_m,prior_yaw_deg,"
           "nees,status,reason,total_ms,sampling_ms,optimization_ms\n";
  }
  size_t n = 0;
  const auto frames = evaluate_drive(drive, map, config, options, [&](const FrameError& f, const LocalizationResult&) {
    ++n;
    if (csv.is_open()) {
      csv << f.stamp_ns << ',' << f.longitudinal << ',' << f.lateral << ',' << f.vertical << ',' << f.yaw * 180.0 / M_PI << ','
          << f.prior_longitudinal << ',' << f.prior_lateral << ',' << f.prior_yaw * 180.0 / M_PI << ',' << f.nees << ','
          << status_name(f.status) << ',' << reason_name(f.reason) << ',' << f.times.total_ms << ',' << f.times.sampling_ms
          << ',' << f.times.optimization_ms << '\n';
    }
    if (!args.has("json") && n % 20 == 0) std::cerr << "localized " << n << " scans\n";
  });
  const DriveSummary s = summarize(frames);
  if (args.has("json")) {
    std::cout << "{\"frames\": " << s.frames << ", \"mode\": \"" << config.mode << "\", \"lateral_rmse_m\": " << s.lateral_rmse
              << ", \"longitudinal_rmse_m\": " << s.longitudinal_rmse << ", \"yaw_rmse_deg\": " << s.yaw_rmse_deg
              << ", \"lateral_max_m\": " << s.lateral_max << ", \"longitudinal_max_m\": " << s.longitudinal_max
              << ", \"yaw_max_deg\": " << s.yaw_max_deg << ", \"failed_share\": " << s.failed_share
              << ", \"nees_mean\": " << s.nees_mean << ", \"ok\": " << s.ok << ", \"degraded\": " << s.degraded
              << ", \"lost\": " << s.lost << ", \"total_ms_median\": " << s.total_ms_median
              << ", \"total_ms_p99\": " << s.total_ms_p99 << "}\n";
  } else {
    std::cout << "mode " << config.mode << ", " << s.frames << " scans\n"
              << "  lateral      RMSE " << fixed(s.lateral_rmse, 3) << " m   max " << fixed(s.lateral_max, 3) << " m\n"
              << "  longitudinal RMSE " << fixed(s.longitudinal_rmse, 3) << " m   max " << fixed(s.longitudinal_max, 3) << " m\n"
              << "  yaw          RMSE " << fixed(s.yaw_rmse_deg, 3) << " deg max " << fixed(s.yaw_max_deg, 3) << " deg\n"
              << "  frames over the thresholds " << fixed(100.0 * s.failed_share, 1) << " %\n"
              << "  NEES (x, y, yaw) mean " << fixed(s.nees_mean, 2) << " (3 when the covariance is honest)\n"
              << "  status OK " << s.ok << ", DEGRADED " << s.degraded << ", LOST " << s.lost << "\n"
              << "  time per scan median " << fixed(s.total_ms_median, 1) << " ms, p99 " << fixed(s.total_ms_p99, 1) << " ms\n";
  }
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  return milepost::cli::run_main(milepost::kProgram, [&] { return milepost::run(argc, argv); });
}
