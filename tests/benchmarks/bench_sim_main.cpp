// milepost-bench-sim: how fast the simulator generates test drives (km of test drive per minute of
// wall time on this machine) for the default and the paper LiDAR rig, and how many bytes a
// kilometre of recording takes. Target (issue 4): 1 km of highway, default rig, in <= 60 s.
#include <chrono>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <thread>

#include "milepost/common/cli.hpp"
#include "milepost/sim/clip.hpp"

namespace {

namespace fs = std::filesystem;
using namespace milepost;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Figures {
  std::string preset;
  double km = 0, prepare_s = 0, scans_s = 0;
  int scans = 0;
  uint64_t bytes = 0, points = 0;
};

Figures run(const sim::Scenario& scenario, const std::string& preset, double length_m, uint64_t seed,
            const fs::path& out) {
  Figures f;
  f.preset = preset;
  sim::ClipOptions o;
  o.seed = seed;
  o.length_m = length_m;
  o.rig_preset = preset;
  const sim::LidarRig rig = sim::LidarRig::preset(preset);
  const auto t0 = Clock::now();
  sim::DriveData drive = sim::prepare_drive(scenario, sim::DriveKind::Test, o, rig.rate_hz);
  f.prepare_s = seconds_since(t0);
  const auto t1 = Clock::now();
  const fs::path file = out / ("test_" + preset + ".mcap");
  const sim::DriveSummary s = sim::record_drive(drive, rig, file.string(), "test",
                                                [](const sim::ClipProgress& p) {
                                                  if (p.scan % 50 == 0) std::fprintf(stderr, "\r  scan %d/%d", p.scan, p.scans);
                                                });
  std::fprintf(stderr, "\n");
  f.scans_s = seconds_since(t1);
  f.km = s.distance_m / 1000.0;
  f.scans = s.scans;
  f.bytes = s.bytes;
  f.points = s.points;
  fs::remove(file);  // hundreds of MB per km; only its size is of interest
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("milepost-bench-sim", [&]() -> int {
    cli::ArgParser a("milepost-bench-sim", "Simulator generation speed (km of test drive per minute) and recording size.");
    a.option("scenario", "S", "scenario name in the catalog or path", std::string("highway_1"));
    a.option("length-m", "L", "test drive length for the default rig, m", std::string("1000"));
    a.option("paper-length-m", "L", "test drive length for the paper rig, m (0: skip it)", std::string("200"));
    a.option("seed", "N", "seed", std::string("1"));
    a.option("out", "DIR", "scratch directory for the recordings", std::string(""));
    if (!a.parse(argc, argv)) return 0;
    const std::string which = a.get("scenario");
    const fs::path file = fs::is_regular_file(which) ? fs::path(which) : fs::path(MILEPOST_SCENARIOS_DIR) / (which + ".yaml");
    if (!fs::exists(file)) throw cli::UsageError("unknown scenario '" + which + "'");
    const sim::Scenario scenario = sim::load_scenario(file.string());
    const fs::path out = a.get("out").empty() ? fs::temp_directory_path() / "milepost_bench_sim" : fs::path(a.get("out"));
    fs::create_directories(out);
    const uint64_t seed = static_cast<uint64_t>(a.get_int("seed"));

    std::vector<Figures> all;
    std::fprintf(stderr, "default rig, %.0f m of %s\n", a.get_double("length-m"), scenario.name.c_str());
    all.push_back(run(scenario, "default", a.get_double("length-m"), seed, out));
    if (a.get_double("paper-length-m") > 0) {
      std::fprintf(stderr, "paper rig, %.0f m of %s\n", a.get_double("paper-length-m"), scenario.name.c_str());
      all.push_back(run(scenario, "paper", a.get_double("paper-length-m"), seed, out));
    }
    std::printf("scenario %s, %u hardware threads\n", scenario.name.c_str(), std::thread::hardware_concurrency());
    std::printf("%-8s %8s %6s %10s %10s %10s %12s %12s %12s\n", "preset", "km", "scans", "prepare_s", "scans_s",
                "km/min", "s/km", "MB/km", "points/scan");
    for (const auto& f : all) {
      const double total = f.prepare_s + f.scans_s;
      std::printf("%-8s %8.3f %6d %10.2f %10.2f %10.3f %12.1f %12.1f %12.0f\n", f.preset.c_str(), f.km, f.scans,
                  f.prepare_s, f.scans_s, f.km / (total / 60.0), total / f.km, static_cast<double>(f.bytes) / 1e6 / f.km,
                  static_cast<double>(f.points) / std::max(1, f.scans));
    }
    const Figures& d = all.front();
    const double s_per_km = (d.prepare_s + d.scans_s) / d.km;
    std::printf("target 1 km of highway (default rig) in <= 60 s: %.1f s -> %s\n", s_per_km, s_per_km <= 60.0 ? "met" : "NOT met");
    return 0;
  });
}
