// milepost-benchmark: the catalog end to end. For each scenario x seed: the clip pair generated
// (cached by scenario, seed, length, rig preset and simulator version), the map built from the
// mapping drive (cached likewise), the pipeline run over the test drive (milepost-offline's
// library), LiDAR pose, ESKF and output evaluated; then a report (Markdown, JSON, one error plot
// per clip). Resumable: every stage writes beside its result and renames it into place, and a clip
// whose result is there for the same configuration is not run again.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <set>
#include <thread>
#include <vector>

#include "error_plot.hpp"
#include "milepost/common/cli.hpp"
#include "milepost/common/config.hpp"
#include "milepost/common/text.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/control_ekf/node_config.hpp"
#include "milepost/evaluation/benchmark.hpp"
#include "milepost/evaluation/offline_pipeline.hpp"
#include "milepost/evaluation/recording_input.hpp"
#include "milepost/evaluation/report.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/map_builder.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/sim/clip.hpp"
#include "milepost/sim/scenario.hpp"
#include "milepost/sim/version.hpp"

namespace milepost::evaluation::benchmark {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kProgram = "milepost-benchmark";

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string duration_text(double s) {
  if (s < 90.0) return text::fixed(s, 0) + " s";
  if (s < 5400.0) return text::fixed(s / 60.0, 1) + " min";
  return text::fixed(s / 3600.0, 1) + " h";
}

// FNV-1a: a stable fingerprint of text (the run key).
std::string fingerprint(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void write_file(const fs::path& path, const std::string& text) {
  const fs::path partial = path.string() + ".partial";
  {
    std::ofstream f(partial);
    if (!f || !(f << text)) throw std::runtime_error("cannot write " + partial.string());
  }
  fs::rename(partial, path);
}

std::string read_file(const fs::path& path) {
  std::ifstream f(path);
  if (!f) throw InputError("cannot read " + path.string());
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Options {
  std::vector<ClipSpec> clips;
  double length_m = 1000.0;
  std::string preset = "default";
  std::string mode = "fused";
  int jobs = 1;
  fs::path work, out;
  bool keep_clips = false;
  bool voxel_samples = false;  // maps built with milepost-map build --voxel-samples
  OfflineInputs pipeline;  // recording, output and map_dir are per clip
  std::string run_key;
  std::string command;
};

// Where a clip pair and its map are cached: one directory per scenario, seed, length, preset and
// simulator version.
fs::path cache_dir(const Options& o, const ClipSpec& c) {
  return o.work / "clips" /
         (c.name() + "_" + text::fixed(o.length_m, 0) + "m_" + o.preset + "_sim" + MILEPOST_SIM_VERSION);
}

class Log {
 public:
  explicit Log(size_t total) : total_(total), start_(Clock::now()) {}
  void line(const std::string& clip, const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::cout << "[" << done_ << "/" << total_ << " done, " << duration_text(seconds_since(start_)) << "] " << clip << ": "
              << what << std::endl;
  }
  // A clip finished after `run_s` of work (0 for one taken from a previous run).
  void finished(const std::string& clip, const std::string& what, double run_s, int jobs) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (run_s > 0.0) {
      ++ran_;
      run_total_s_ += run_s;
    }
    std::string eta;
    if (ran_ > 0 && done_ < total_) {
      eta = ", ETA " + duration_text(run_total_s_ / ran_ * static_cast<double>(total_ - done_) / jobs);
    }
    std::cout << "[" << done_ << "/" << total_ << " done, " << duration_text(seconds_since(start_)) << eta << "] " << clip
              << ": " << what << std::endl;
  }

 private:
  std::mutex mutex_;
  size_t total_, done_ = 0, ran_ = 0;
  double run_total_s_ = 0.0;
  Clock::time_point start_;
};

ClipResult run_clip(const Options& o, const ClipSpec& c, Log& log) {
  ClipResult r;
  r.spec = c;
  r.length_m = o.length_m;
  r.preset = o.preset;
  r.mode = o.mode;
  r.run_key = o.run_key;
  const fs::path cache = cache_dir(o, c);
  const fs::path clip_dir = cache / "clip", map_dir = cache / (o.voxel_samples ? "map" : "map_road_planes");
  const fs::path result_dir = o.out / "clips" / c.name();
  fs::create_directories(result_dir);
  fs::create_directories(o.out / "plots");
  const fs::path test = clip_dir / "test.mcap", mapping = clip_dir / "mapping.mcap";

  const bool need_map = !fs::exists(map_dir / "map.yaml");
  if (!fs::exists(test) || (need_map && !fs::exists(mapping))) {
    log.line(c.name(), "generating the clip pair (" + text::fixed(o.length_m, 0) + " m, preset " + o.preset + ")");
    const auto t = Clock::now();
    const fs::path partial = cache / "clip.partial";
    fs::remove_all(partial);
    fs::create_directories(partial);
    sim::ClipOptions opt;
    opt.seed = c.seed;
    opt.length_m = o.length_m;
    opt.rig_preset = o.preset;
    opt.out_dir = partial.string();
    sim::generate_clip_pair(sim::load_scenario((fs::path(MILEPOST_SCENARIOS_DIR) / (c.scenario + ".yaml")).string()), opt);
    fs::remove_all(clip_dir);
    fs::rename(partial, clip_dir);
    r.times.generate_s = seconds_since(t);
  }
  if (need_map) {
    log.line(c.name(), "building the map from the mapping drive");
    const auto t = Clock::now();
    const fs::path partial = cache / "map.partial";
    fs::remove_all(partial);
    // As milepost-map build does with its defaults (and --voxel-samples when given).
    mapping::MapBuilderConfig map_config;
    map_config.ndt.horizontal_surfaces = !o.voxel_samples;
    mapping::MapBuilder builder{map_config};
    const mapping::DriveMapOptions options;
    mapping::add_drives(builder, {mapping.string()}, options, 2);
    mapping::ManifestInfo info;
    info.utm_zone = 14;
    info.build_time = "unknown";
    info.source_drives = {"mapping.mcap"};
    info.intensity_band = mapping::IntensityBand{options.intensity_max_range_m, options.intensity_max_height_m};
    mapping::write_map(partial.string(), builder.build(), info);
    fs::remove_all(map_dir);
    fs::rename(partial, map_dir);
    r.times.map_s = seconds_since(t);
  }
  if (!o.keep_clips) fs::remove(mapping);  // the map is built: the mapping drive is not needed again

  log.line(c.name(), "running the pipeline over the test drive");
  auto t = Clock::now();
  OfflineInputs in = o.pipeline;
  in.recording = test.string();
  const fs::path run = result_dir / "run.mcap";
  in.output = run.string() + ".partial";
  in.localizer.map_dir = map_dir.string();
  const OfflineStats stats = run_offline(in);
  fs::rename(in.output, run);
  r.times.offline_s = seconds_since(t);
  r.localizer_ms_per_scan = stats.scans_localized ? stats.localizer_ms_total / static_cast<double>(stats.scans_localized) : 0.0;

  t = Clock::now();
  EvaluationConfig config;
  config.from_first_ok = true;
  const TruthTrajectory truth(read_truth(test.string(), topics::kGroundTruth), from_seconds(config.max_truth_gap_s));
  const std::map<std::string, std::string> topic_of = {
      {"lidar_pose", topics::kLidarPose}, {"eskf", topics::kEskf}, {"output", topics::kOutput}};
  for (const std::string& name : evaluated_topics()) {
    ClipReport report;
    report.name = c.name();
    report.truth_file = test.string();
    report.truth_topic = topics::kGroundTruth;
    report.estimate_file = run.string();
    report.estimate_topic = topic_of.at(name);
    EstimateStream stream = read_estimates(run.string(), report.estimate_topic);
    report.estimate_type = stream.type;
    // A topic that never reports OK is scored over all its frames (its availability says the rest).
    const bool any_ok = std::any_of(stream.samples.begin(), stream.samples.end(),
                                    [](const EstimateSample& e) { return e.status == msg::STATUS_OK; });
    EvaluationConfig topic_config = config;
    topic_config.from_first_ok = any_ok;
    report.evaluation = evaluate_clip(truth, std::move(stream.samples), topic_config);
    if (name == "output") {
      r.plot = "plots/" + c.name() + ".png";
      write_error_plot(report, config, (o.out / r.plot).string());
    }
    r.topics[name] = report.evaluation.metrics;
  }
  r.times.evaluate_s = seconds_since(t);
  if (!o.keep_clips) fs::remove(test);
  write_file(result_dir / "result.json", to_json(r));
  return r;
}

// The results of the planned clips found under `dir`/clips (for the same run key).
std::vector<ClipResult> read_results(const fs::path& dir, const std::vector<ClipSpec>* only, const std::string* run_key) {
  std::vector<ClipResult> out;
  if (!fs::is_directory(dir / "clips")) return out;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir / "clips")) {
    if (fs::is_regular_file(e.path() / "result.json")) files.push_back(e.path() / "result.json");
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    ClipResult r = clip_result_from_json(read_file(f), f.string());
    if (run_key && r.run_key != *run_key) continue;
    if (only && std::none_of(only->begin(), only->end(), [&](const ClipSpec& c) { return c.name() == r.spec.name(); })) continue;
    out.push_back(std::move(r));
  }
  return out;
}

void write_report(const fs::path& out, const std::vector<ClipResult>& results, const ReportInfo& info) {
  write_file(out / "report.md", report_markdown(results, info));
  write_file(out / "report.json", report_json(results, info));
  const Pooled p = pool(results, "output");
  std::cout << "\n" << p.passed << " / " << p.clips << " clips pass on /localization/output; report " << (out / "report.md").string()
            << ", " << (out / "report.json").string() << std::endl;
}

std::string joined(int argc, char** argv) {
  std::string s = kProgram;
  for (int i = 1; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}

int run_benchmark(int argc, char** argv, int first) {
  cli::ArgParser args(std::string(kProgram) + " run",
                      "Runs catalog scenarios end to end: the clip pair generated (cached), the map built from the "
                      "mapping drive (cached), the localizer, ESKF and Control EKF run over the test drive, LiDAR pose, "
                      "ESKF and output evaluated from the first OK estimate on; then report.md, report.json and one "
                      "error plot per clip in --out. Resumable: a clip whose result is in --out for the same "
                      "configuration is not run again.");
  args.option("scenarios", "GLOBS", "comma-separated shell globs over the catalog's scenario names", "*")
      .option("seeds", "A-B", "seeds A to B (or one seed)", "1-2")
      .option("length-m", "M", "clip length, m", "1000")
      .option("preset", "NAME", "LiDAR rig: default or paper", "default")
      .option("mode", "MODE", "localizer mode: fused, ndt-only or intensity-only", "fused")
      .option("jobs", "N", "clips run at once (each localizer also uses its scoring threads)", "1")
      .option("shard", "i/N", "run shard i of N (every N-th clip of the plan from the i-th on); merge the shards' --out "
              "directories with 'milepost-benchmark merge'", "0/1")
      .option("work", "DIR", "the cache of clip pairs and maps", "build/benchmark/cache")
      .option("out", "DIR", "where results, plots and the report go", "build/benchmark/report")
      .flag("keep-clips", "keep the clip pairs (about 350 MB per km) after their map and run are done")
      .flag("voxel-samples", "build the maps as milepost-map build --voxel-samples does (cached beside the default maps)")
      .option("localizer-config", "FILE", "milepost-lidar-localizer config", "launch_configs/demo/lidar_localizer.yaml")
      .option("eskf-config", "FILE", "milepost-eskf config", "launch_configs/eskf.yaml")
      .option("control-ekf-config", "FILE", "milepost-control-ekf config", "launch_configs/control_ekf.yaml")
      .option("set", "COMPONENT.KEY=VALUE", "override one config key of lidar_localizer, eskf or control_ekf", std::nullopt, true)
      .flag("list", "print the plan (the clips this shard runs) and exit")
      .epilog("Exit code: 0 every clip passes on /localization/output, 1 a clip fails, 2 bad input.\n\n"
              "examples:\n"
              "  milepost-benchmark run --scenarios 'highway_*' --seeds 1-2 --jobs 2\n"
              "  milepost-benchmark run --shard 3/8 --out results/shard-3     # one machine of eight\n"
              "  milepost-benchmark merge --out results/all results/shard-*\n");
  if (!args.parse(argc, argv, first)) return 0;

  Options o;
  o.command = joined(argc, argv);
  std::vector<std::string> names;
  for (const std::string& f : sim::catalog_files(MILEPOST_SCENARIOS_DIR)) names.push_back(fs::path(f).stem().string());
  std::pair<uint64_t, uint64_t> seeds;
  Shard shard;
  std::vector<std::string> scenarios;
  try {
    scenarios = select_scenarios(names, args.get("scenarios"));
    seeds = parse_seeds(args.get("seeds"));
    shard = parse_shard(args.get("shard"));
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--") + e.what());
  }
  o.clips = plan(scenarios, seeds, shard);
  o.length_m = args.get_double("length-m");
  if (!(o.length_m >= 50.0 && o.length_m <= 20000.0)) throw cli::UsageError("--length-m: must be within 50..20000");
  o.preset = args.get("preset");
  if (o.preset != "default" && o.preset != "paper") throw cli::UsageError("--preset: default or paper, not '" + o.preset + "'");
  o.mode = args.get("mode");
  if (o.mode != "fused" && o.mode != "ndt-only" && o.mode != "intensity-only") {
    throw cli::UsageError("--mode: fused, ndt-only or intensity-only, not '" + o.mode + "'");
  }
  const long long jobs = args.get_int("jobs");
  if (jobs < 1 || jobs > 64) throw cli::UsageError("--jobs: must be 1..64");
  o.jobs = static_cast<int>(jobs);
  o.work = args.get("work");
  o.out = args.get("out");
  o.keep_clips = args.has("keep-clips");
  o.voxel_samples = args.has("voxel-samples");
  if (args.has("list")) {
    for (const ClipSpec& c : o.clips) std::cout << c.name() << "\n";
    return 0;
  }

  std::vector<std::string> overrides = args.get_all("set");
  overrides.push_back("lidar_localizer.localizer.mode=" + o.mode);
  try {
    o.pipeline = load_offline_configs(args.get("localizer-config"), args.get("eskf-config"), args.get("control-ekf-config"),
                                      overrides);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--set ") + e.what());
  }
  // The run key: every configuration value, the model file's text, the simulator, the clip's shape.
  std::string key = std::string("sim ") + MILEPOST_SIM_VERSION + " length " + text::fixed(o.length_m, 3) + " preset " + o.preset + "\n";
  key += o.voxel_samples ? "maps of voxel samples\n" : "maps with road planes\n";
  lidar_localizer::LidarLocalizerNodeConfig localizer = o.pipeline.localizer;
  localizer.map_dir.clear();  // per clip
  for (const std::string& l : config::describe(localizer)) key += l + "\n";
  for (const std::string& l : config::describe(o.pipeline.eskf)) key += l + "\n";
  for (const std::string& l : config::describe(o.pipeline.control_ekf)) key += l + "\n";
  key += read_file(o.pipeline.control_ekf_model);
  o.run_key = fingerprint(key);

  fs::create_directories(o.out / "clips");
  std::vector<ClipResult> previous = read_results(o.out, &o.clips, &o.run_key);
  std::map<std::string, ClipResult> done;
  for (ClipResult& r : previous) done.emplace(r.spec.name(), std::move(r));
  std::cout << kProgram << ": " << o.clips.size() << " clips (shard " << shard.index << "/" << shard.count << ", "
            << text::fixed(o.length_m, 0) << " m, preset " << o.preset << ", mode " << o.mode << ", " << o.jobs
            << " at once); " << done.size() << " already in " << o.out.string() << "; cache " << o.work.string()
            << std::endl;

  Log log(o.clips.size());
  std::vector<std::optional<ClipResult>> results(o.clips.size());
  std::atomic<size_t> next{0};
  std::atomic<int> errors{0};
  std::mutex done_mutex;
  auto worker = [&] {
    for (size_t i = next++; i < o.clips.size(); i = next++) {
      const ClipSpec& c = o.clips[i];
      if (auto it = done.find(c.name()); it != done.end()) {
        results[i] = it->second;
        log.finished(c.name(), std::string("taken from the previous run: ") + (it->second.passed() ? "PASS" : "FAIL"), 0.0, o.jobs);
        continue;
      }
      const auto t = Clock::now();
      try {
        results[i] = run_clip(o, c, log);
        const ClipMetrics& m = results[i]->topics.at("output");
        log.finished(c.name(),
                     std::string(m.passed ? "PASS" : "FAIL") + " (" + text::fixed(m.fail_percent, 2) + " % frames failed, max |lon| " +
                         text::fixed(m.longitudinal.max_abs, 2) + " m) in " + duration_text(seconds_since(t)),
                     seconds_since(t), o.jobs);
      } catch (const std::exception& e) {
        ++errors;
        log.finished(c.name(), std::string("ERROR: ") + e.what(), seconds_since(t), o.jobs);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < o.jobs; ++k) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();

  std::vector<ClipResult> all;
  for (auto& r : results) {
    if (r) all.push_back(*r);
  }
  ReportInfo info;
  info.command = o.command;
  write_report(o.out, all, info);
  if (errors > 0) {
    std::cerr << kProgram << ": " << errors << " clips could not be run (see above)\n";
    return 2;
  }
  return std::all_of(all.begin(), all.end(), [](const ClipResult& r) { return r.passed(); }) ? 0 : 1;
}

int run_merge(int argc, char** argv) {
  cli::ArgParser args(std::string(kProgram) + " merge",
                      "Merges the --out directories of several runs (the shards of one plan) into one report: their "
                      "clip results and plots go into --out, then report.md and report.json.");
  args.option("out", "DIR", "the merged report's directory")
      .positional("DIRS", "the runs' --out directories", true, true);
  if (!args.parse(argc, argv, 2)) return 0;
  const fs::path out = args.get("out");
  std::map<std::string, ClipResult> merged;
  fs::create_directories(out / "clips");
  fs::create_directories(out / "plots");
  for (const std::string& d : args.positionals()) {
    if (!fs::is_directory(fs::path(d) / "clips")) throw InputError(d + ": not a benchmark run directory (no clips/)");
    if (fs::equivalent(d, out)) continue;
    for (ClipResult& r : read_results(d, nullptr, nullptr)) {
      const std::string name = r.spec.name();
      if (merged.count(name)) throw InputError(name + ": in more than one of the directories (shards of different plans?)");
      fs::create_directories(out / "clips" / name);
      write_file(out / "clips" / name / "result.json", to_json(r));
      if (!r.plot.empty() && fs::exists(fs::path(d) / r.plot)) {
        fs::copy_file(fs::path(d) / r.plot, out / r.plot, fs::copy_options::overwrite_existing);
      }
      merged.emplace(name, std::move(r));
    }
  }
  std::vector<ClipResult> all;
  for (auto& [name, r] : merged) all.push_back(std::move(r));
  std::sort(all.begin(), all.end(), [](const ClipResult& a, const ClipResult& b) {
    return a.spec.scenario != b.spec.scenario ? a.spec.scenario < b.spec.scenario : a.spec.seed < b.spec.seed;
  });
  std::set<std::string> keys;
  for (const ClipResult& r : all) keys.insert(r.run_key);
  if (keys.size() > 1) std::cerr << kProgram << ": warning: the runs used " << keys.size() << " different configurations\n";
  ReportInfo info;
  info.command = joined(argc, argv);
  write_report(out, all, info);
  return std::all_of(all.begin(), all.end(), [](const ClipResult& r) { return r.passed(); }) ? 0 : 1;
}

int run(int argc, char** argv) {
  const std::string sub = argc > 1 ? argv[1] : "";
  if (sub == "merge") return run_merge(argc, argv);
  if (sub == "run") return run_benchmark(argc, argv, 2);
  if (sub == "--help" || sub == "-h" || sub == "help") {
    std::cout << "usage: " << kProgram << " [run] [options] | merge --out DIR DIRS...\n\n"
              << "  run     (the default) catalog scenarios end to end, with a report; see 'run --help'\n"
              << "  merge   several runs' (shards') results into one report; see 'merge --help'\n";
    return 0;
  }
  return run_benchmark(argc, argv, 1);
}

}  // namespace
}  // namespace milepost::evaluation::benchmark

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main(evaluation::benchmark::kProgram, [&]() -> int {
    try {
      return evaluation::benchmark::run(argc, argv);
    } catch (const cli::UsageError&) {
      throw;
    } catch (const config::ConfigError&) {
      throw;
    } catch (const evaluation::InputError& e) {
      std::cerr << evaluation::benchmark::kProgram << ": " << e.what() << "\n";
      return 2;
    }
  });
}
