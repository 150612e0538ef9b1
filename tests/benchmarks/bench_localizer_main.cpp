// milepost-bench-localizer: time per stage and per scan of the LiDAR localizer on a simulated
// highway clip, for the paper's configuration and a lighter one, and the brute-force reference
// for comparison.
#include "milepost/common/cli.hpp"
#include "milepost/lidar_localizer/drive_evaluation.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/sim/clip.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace milepost {
namespace {

namespace fs = std::filesystem;
using namespace lidar_localizer;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())) - 1))];
}

struct Row {
  std::string name;
  std::vector<double> v;
};

void print_rows(const std::vector<Row>& rows) {
  std::printf("  %-26s %9s %9s\n", "stage", "median", "p99");
  for (const auto& r : rows) std::printf("  %-26s %7.2f ms %6.2f ms\n", r.name.c_str(), percentile(r.v, 0.5), percentile(r.v, 0.99));
}

int run(int argc, char** argv) {
  cli::ArgParser args("milepost-bench-localizer",
                      "Times the LiDAR localizer per stage on a simulated highway clip (generated unless --clip is "
                      "given): the paper's configuration (8000 hypotheses, 5000 NDT points, 30000 intensity points) "
                      "and a lighter one, plus one scan through the brute-force reference.");
  args.option("clip", "DIR", "a clip directory with test.mcap and map/ (default: generate one)")
      .option("scans", "N", "scans per configuration", "40")
      .option("work", "DIR", "where a generated clip goes", "/tmp/milepost-bench-localizer");
  if (!args.parse(argc, argv)) return 0;
  const size_t scans = static_cast<size_t>(args.get_int("scans"));
  std::string clip = args.get_optional("clip").value_or("");
  if (clip.empty()) {
    clip = args.get("work");
    if (!fs::exists(fs::path(clip) / "map" / mapping::kManifestFileName)) {
      std::cout << "generating a 250 m highway clip (paper LiDAR rig) in " << clip << " ...\n";
      sim::ClipOptions o;
      o.length_m = 250.0;
      o.out_dir = clip;
      o.rig_preset = "paper";
      sim::generate_clip_pair(sim::load_scenario(std::string(MILEPOST_SOURCE_DIR) + "/components/sim/scenarios/highway_1.yaml"), o);
      mapping::MapBuilder builder;
      mapping::add_drive(builder, (fs::path(clip) / "mapping.mcap").string(), mapping::DriveMapOptions{});
      mapping::write_map((fs::path(clip) / "map").string(), builder.build(), mapping::ManifestInfo{14, mapping::Hemisphere::North, "", {}});
    }
  }
  const std::string drive = (fs::path(clip) / "test.mcap").string(), map = (fs::path(clip) / "map").string();
  std::cout << "clip " << clip << "; AVX-512 kernels " << (PoseScorer::avx512_available() ? "yes" : "no (portable)") << "\n";

  struct Variant {
    std::string name;
    LocalizerConfig config;
  };
  std::vector<Variant> variants(2);
  variants[0].name = "paper: 20x20x20 hypotheses, 5000 NDT + 30000 intensity points";
  variants[1].name = "light: 10x10x10 hypotheses, 2000 NDT + 10000 intensity points";
  variants[1].config.grid.longitudinal_steps = variants[1].config.grid.lateral_steps = variants[1].config.grid.yaw_steps = 10;
  variants[1].config.sampler.ndt_points = 2000;
  variants[1].config.sampler.intensity_points = 10000;
  for (const auto& var : variants) {
    std::vector<Row> rows{{"preprocess", {}}, {"map window", {}}, {"initial optimization (LM)", {}},
                          {"pose sampling", {}}, {"posterior", {}}, {"total", {}},
                          {"  sampling: placement", {}}, {"  sampling: lattice", {}}, {"  sampling: kernels", {}}};
    DriveEvaluationOptions opt;
    opt.max_scans = scans;
    const auto frames = evaluate_drive(drive, map, var.config, opt, [&](const FrameError& f, const LocalizationResult&) {
      rows[0].v.push_back(f.times.preprocess_ms);
      rows[1].v.push_back(f.times.map_ms);
      rows[2].v.push_back(f.times.optimization_ms);
      rows[3].v.push_back(f.times.sampling_ms);
      rows[4].v.push_back(f.times.posterior_ms);
      rows[5].v.push_back(f.times.total_ms);
      rows[6].v.push_back(f.times.sampling.placement_ms);
      rows[7].v.push_back(f.times.sampling.lattice_ms);
      rows[8].v.push_back(f.times.sampling.kernels_ms);
    });
    const DriveSummary s = summarize(frames);
    std::cout << "\n" << var.name << " (" << frames.size() << " scans; lateral RMSE " << s.lateral_rmse << " m)\n";
    print_rows(rows);
  }
  std::cout << "\ntarget (paper configuration): total median <= 46 ms, p99 <= 60 ms\n";
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  return milepost::cli::run_main("milepost-bench-localizer", [&] { return milepost::run(argc, argv); });
}
