// milepost-sim: clip pairs of the scenario catalog as MCAP (generate, catalog), their pictures
// (render) and single scans as PCD (export-pcd).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <unistd.h>

#include "milepost/common/cli.hpp"
#include "milepost/sim/clip.hpp"
#include "milepost/sim/pictures.hpp"

namespace {

namespace fs = std::filesystem;
using namespace milepost;

const char* kProgram = "milepost-sim";

std::string usage() {
  return std::string("usage: ") + kProgram +
         " COMMAND [options]\n\n"
         "Highway simulator: clip pairs (mapping drive + test drive) of the scenario catalog as MCAP.\n\n"
         "commands:\n"
         "  generate    one clip pair: --scenario S --seed N --length-m L --out DIR [--preset default|paper]\n"
         "  catalog     every scenario of the catalog, each in DIR/<name>/\n"
         "  render      the bird's-eye picture of a clip pair: render CLIP_DIR\n"
         "  export-pcd  one scan of a recording as PCD: export-pcd FILE.mcap --scan K --out F.pcd\n\n"
         "`" + kProgram + " COMMAND --help` describes each command. Scenarios: " MILEPOST_SCENARIOS_DIR "\n";
}

// A scenario by catalog name ("highway_flat_1") or by path to a .yaml file.
sim::Scenario find_scenario(const std::string& which) {
  if (fs::exists(which) && fs::is_regular_file(which)) return sim::load_scenario(which);
  const fs::path in_catalog = fs::path(MILEPOST_SCENARIOS_DIR) / (which + ".yaml");
  if (fs::exists(in_catalog)) return sim::load_scenario(in_catalog.string());
  std::string known;
  for (const auto& f : sim::catalog_files(MILEPOST_SCENARIOS_DIR)) known += " " + fs::path(f).stem().string();
  throw cli::UsageError("unknown scenario '" + which + "': neither a file nor a name of the catalog (" +
                        MILEPOST_SCENARIOS_DIR + ")" + (known.empty() ? "" : "; known:" + known));
}

// Prints "mapping scan k/N, km/min" on one line, rewritten in place.
class ProgressLine {
 public:
  explicit ProgressLine(std::string prefix) : prefix_(std::move(prefix)), start_(std::chrono::steady_clock::now()) {}
  void operator()(const sim::ClipProgress& p) {
    if (p.drive != drive_) {
      if (!drive_.empty() && tty_) std::fprintf(stderr, "\n");
      drive_ = p.drive;
      drive_start_ = std::chrono::steady_clock::now();
    }
    // On a terminal the line is rewritten every 10 scans; in a log, one line per tenth of a drive.
    const int every = tty_ ? 10 : std::max(1, p.scans / 10);
    if (p.scan % every != 0 && p.scan != p.scans) return;
    const double minutes =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - drive_start_).count() / 60.0;
    const double km_per_min = minutes > 0 ? p.distance_m / 1000.0 / minutes : 0.0;
    std::fprintf(stderr, "%s%s%s scan %d/%d  %.2f km  %.2f km/min%s", tty_ ? "\r" : "", prefix_.c_str(),
                 p.drive.c_str(), p.scan, p.scans, p.distance_m / 1000.0, km_per_min, tty_ ? "   " : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (!drive_.empty() && tty_) std::fprintf(stderr, "\n");
  }
  double elapsed_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::string prefix_, drive_;
  bool tty_ = ::isatty(2) != 0;
  std::chrono::steady_clock::time_point start_, drive_start_;
};

void report(const sim::ClipResult& r, double seconds) {
  for (const auto* d : {&r.mapping, &r.test}) {
    std::printf("%s: %d scans, %.2f km, %.1f MB, %llu points\n", d->file.c_str(), d->scans, d->distance_m / 1000.0,
                static_cast<double>(d->bytes) / 1e6, static_cast<unsigned long long>(d->points));
  }
  std::printf("%s\n%.1f s for both drives, %.2f km of test drive per minute of the pair\n", r.scenario_file.c_str(), seconds,
              seconds > 0 ? r.test.distance_m / 1000.0 / (seconds / 60.0) : 0.0);
}

void add_generation_options(cli::ArgParser& a, bool catalog) {
  a.option("seed", "N", "random seed (same seed, same bytes)", std::string("1"));
  a.option("length-m", "L", catalog ? "clip length, m (0: each scenario's own)" : "clip length, m (0: the scenario's own)",
           std::string("0"));
  a.option("out", "DIR", catalog ? "output directory (one subdirectory per scenario)" : "output directory");
  a.option("preset", "NAME", "LiDAR rig: default (4 x 32 rings) or paper (4 x 128 rings)", std::string("default"));
  a.option("imu-grade", "GRADE", "INS grade: navigation, tactical or automotive", std::string("tactical"));
  a.flag("no-pictures", "skip the bird's-eye picture of each clip");
}

sim::ClipOptions generation_options(const cli::ArgParser& a) {
  sim::ClipOptions o;
  o.seed = static_cast<uint64_t>(a.get_int("seed"));
  o.length_m = a.get_double("length-m");
  if (o.length_m < 0) throw cli::UsageError("--length-m must be >= 0");
  o.rig_preset = a.get("preset");
  o.imu_grade = a.get("imu-grade");
  if (o.imu_grade != "navigation" && o.imu_grade != "tactical" && o.imu_grade != "automotive") {
    throw cli::UsageError("--imu-grade accepts navigation, tactical or automotive, not '" + o.imu_grade + "'");
  }
  if (o.rig_preset != "default" && o.rig_preset != "paper") {
    throw cli::UsageError("--preset accepts default or paper, not '" + o.rig_preset + "'");
  }
  return o;
}

int run_generate(int argc, char** argv) {
  cli::ArgParser a(std::string(kProgram) + " generate", "Generates one clip pair (mapping.mcap, test.mcap, scenario.yaml).");
  a.option("scenario", "S", "scenario name in the catalog, or a path to a scenario file");
  a.option("trajectory", "FILE", "a KITTI pose file: the road follows its path (the scenario's road.trajectory_file)");
  add_generation_options(a, false);
  if (!a.parse(argc, argv, 2)) return 0;
  sim::ClipOptions o = generation_options(a);
  o.out_dir = a.get("out");
  sim::Scenario scenario = find_scenario(a.get("scenario"));
  if (auto t = a.get_optional("trajectory")) scenario.road.trajectory_file = *t;
  ProgressLine progress(scenario.name + " ");
  o.progress = [&](const sim::ClipProgress& p) { progress(p); };
  const sim::ClipResult r = sim::generate_clip_pair(scenario, o);
  progress.finish();
  report(r, progress.elapsed_s());
  if (!a.has("no-pictures")) std::printf("%s\n", sim::render_clip(o.out_dir).c_str());
  return 0;
}

int run_catalog(int argc, char** argv) {
  cli::ArgParser a(std::string(kProgram) + " catalog", "Generates every scenario of the catalog, each in DIR/<name>/.");
  add_generation_options(a, true);
  a.option("only", "PREFIX", "only the scenarios whose name starts with PREFIX (urban_, highway_, ...)", std::string(""));
  if (!a.parse(argc, argv, 2)) return 0;
  const sim::ClipOptions base = generation_options(a);
  const std::string out = a.get("out");
  const std::string only = a.get("only");
  const auto files = sim::catalog_files(MILEPOST_SCENARIOS_DIR);
  if (files.empty()) throw std::runtime_error(std::string("no scenario files in ") + MILEPOST_SCENARIOS_DIR);
  const auto start = std::chrono::steady_clock::now();
  double km = 0.0;
  int done = 0, index = 0;
  for (const auto& file : files) {
    ++index;
    const std::string name = fs::path(file).stem().string();
    if (name.rfind(only, 0) != 0) continue;
    const sim::Scenario scenario = sim::load_scenario(file);
    sim::ClipOptions o = base;
    o.out_dir = (fs::path(out) / name).string();
    ProgressLine progress("[" + std::to_string(index) + "/" + std::to_string(files.size()) + "] " + name + " ");
    o.progress = [&](const sim::ClipProgress& p) { progress(p); };
    const sim::ClipResult r = sim::generate_clip_pair(scenario, o);
    progress.finish();
    report(r, progress.elapsed_s());
    if (!a.has("no-pictures")) sim::render_clip(o.out_dir);
    km += r.test.distance_m / 1000.0;
    ++done;
  }
  const double minutes = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 60.0;
  std::printf("catalog: %d clip pairs in %s, %.1f km of test drive, %.1f min\n", done, out.c_str(), km, minutes);
  return 0;
}

int run_render(int argc, char** argv) {
  cli::ArgParser a(std::string(kProgram) + " render", "Writes CLIP_DIR/birdseye.png: intensity and elevation of each drive, trajectory, changed stretches.");
  a.positional("CLIP_DIR", "a directory written by generate or catalog");
  a.option("stride", "N", "use every N-th scan", std::string("1"));
  a.option("max-width", "PX", "width of the picture along the road, pixels", std::string("6000"));
  a.option("out", "FILE.png", "where to write the picture (default: CLIP_DIR/birdseye.png)");
  if (!a.parse(argc, argv, 2)) return 0;
  sim::PictureOptions po;
  po.scan_stride = static_cast<int>(a.get_int("stride"));
  if (po.scan_stride < 1) throw cli::UsageError("--stride must be >= 1");
  po.max_width_px = a.get_double("max-width");
  if (po.max_width_px < 200 || po.max_width_px > 100000) throw cli::UsageError("--max-width must be in 200 .. 100000");
  po.output = a.get_optional("out").value_or("");
  std::printf("%s\n", sim::render_clip(a.positionals().at(0), po).c_str());
  return 0;
}

int run_export(int argc, char** argv) {
  cli::ArgParser a(std::string(kProgram) + " export-pcd", "Writes one scan of /sensors/lidar/points as PCD (x y z intensity ring, body frame).");
  a.positional("FILE.mcap", "a drive of a clip pair, or any recording");
  a.option("scan", "K", "scan index, from 0", std::string("0"));
  a.option("out", "F.pcd", "output file");
  if (!a.parse(argc, argv, 2)) return 0;
  const long long k = a.get_int("scan");
  if (k < 0) throw cli::UsageError("--scan must be >= 0");
  sim::export_pcd(a.positionals().at(0), static_cast<int>(k), a.get("out"));
  std::printf("%s\n", a.get("out").c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main(kProgram, [&]() -> int {
    if (argc < 2) throw cli::UsageError("a command is required (generate, catalog, render, export-pcd)");
    const std::string command = argv[1];
    if (command == "--help" || command == "-h" || command == "help") {
      std::cout << usage();
      return 0;
    }
    if (command == "generate") return run_generate(argc, argv);
    if (command == "catalog") return run_catalog(argc, argv);
    if (command == "render") return run_render(argc, argv);
    if (command == "export-pcd") return run_export(argc, argv);
    throw cli::UsageError("unknown command '" + command + "' (generate, catalog, render, export-pcd)");
  });
}
