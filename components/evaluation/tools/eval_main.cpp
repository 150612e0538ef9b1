// milepost-eval: a localization run against ground truth with the paper's metrics.
#include <limits>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "error_plot.hpp"
#include "milepost/common/cli.hpp"
#include "milepost/common/config.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/evaluation/recording_input.hpp"
#include "milepost/evaluation/report.hpp"

namespace milepost::evaluation {
namespace {

namespace fs = std::filesystem;

constexpr const char* kProgram = "milepost-eval";

struct ClipInput {
  std::string name, truth, estimate;
};

// "clips/highway_1/test.mcap" -> "highway_1"; "runs/highway_1.mcap" -> "highway_1"
std::string default_name(const std::string& truth) {
  const fs::path p(truth);
  const std::string stem = p.stem().string();
  if ((stem == "test" || stem == "mapping" || stem == "run") && p.has_parent_path() &&
      !p.parent_path().filename().empty()) {
    return p.parent_path().filename().string();
  }
  return stem;
}

std::vector<ClipInput> summary_inputs(const std::string& dir, const std::string& run_file,
                                      const std::string& truth_file) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a directory");
  std::vector<fs::path> subdirs;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory() && fs::is_regular_file(e.path() / run_file)) subdirs.push_back(e.path());
  }
  std::sort(subdirs.begin(), subdirs.end());
  if (subdirs.empty()) throw InputError(dir + ": no subdirectory holds a " + run_file);
  std::vector<ClipInput> out;
  for (const fs::path& d : subdirs) {
    ClipInput c;
    c.name = d.filename().string();
    c.estimate = (d / run_file).string();
    // A recording with both topics is its own truth.
    c.truth = fs::is_regular_file(d / truth_file) ? (d / truth_file).string() : c.estimate;
    out.push_back(c);
  }
  return out;
}

std::string per_clip_path(const std::string& path, const std::string& name, bool several) {
  if (!several) return path;
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + "_" + name + p.extension().string())).string();
}

int run(int argc, char** argv) {
  cli::ArgParser args(kProgram,
                      "Evaluates a localization run against ground truth with the paper's metrics: per frame "
                      "e = R_gt^T (p_est - p_gt) (e.x longitudinal, e.y lateral) and the wrapped yaw difference; a "
                      "frame fails when |lateral| > 0.20 m, |longitudinal| > 0.50 m or |yaw| > 0.30 deg, a clip "
                      "when any frame fails. Prints the table, writes JSON and an error plot.");
  args.option("truth", "CLIP.mcap", "recording with the ground truth (repeat with --estimate for several clips)",
              std::nullopt, true)
      .option("estimate", "RUN.mcap", "recording with the estimates (may be the truth file itself)", std::nullopt,
              true)
      .option("name", "NAME", "clip name for the table and JSON, one per clip (default: from the truth path)",
              std::nullopt, true)
      .option("topic", "TOPIC", "estimate topic: LidarPose, Pva or LocalizationOutput", topics::kOutput)
      .option("truth-topic", "TOPIC", "ground-truth topic (GroundTruth)", topics::kGroundTruth)
      .option("summary", "DIR", "evaluate every subdirectory of DIR that holds a run file")
      .option("run-file", "FILE", "with --summary: the estimate recording in each subdirectory", "run.mcap")
      .option("truth-file", "FILE",
              "with --summary: the truth recording in each subdirectory (absent: the run file is its own truth)",
              "test.mcap")
      .option("json", "FILE|-", "write every metric as JSON to FILE, or to stdout with '-' (the table then goes to stderr)")
      .option("plot", "FILE.png", "error plot; with several clips FILE_<name>.png per clip")
      .option("csv", "FILE.csv", "one line per frame (errors, reported stds, status, NEES, fails, flagged); with several clips FILE_<name>.csv per clip")
      .option("config", "FILE", "YAML with thresholds and evaluation settings (keys: --print-config)")
      .option("set", "KEY=VALUE", "override a configuration key, e.g. thresholds.lateral_m=0.3", std::nullopt, true)
      .flag("from-first-ok", "score from the first estimate with status OK on (a pipeline's start-up before its first "
            "LiDAR fix is not scored; the skipped estimates are reported)")
      .flag("print-config", "print the configuration and exit")
      .epilog(
          "Exit code: 0 every clip passes, 1 a clip fails, 2 bad input (missing topic, wrong type, no overlap with\n"
          "the truth, bad options).\n\n"
          "Examples:\n"
          "  milepost-eval --truth clips/highway_1/test.mcap --estimate run.mcap --plot errors.png\n"
          "  milepost-eval --truth run.mcap --estimate run.mcap --topic /localization/lidar_pose --json -\n"
          "  milepost-eval --truth a/test.mcap --estimate a/run.mcap --truth b/test.mcap --estimate b/run.mcap\n"
          "  milepost-eval --summary runs/   # runs/<clip>/run.mcap (+ runs/<clip>/test.mcap)\n");
  if (!args.parse(argc, argv)) return 0;

  EvaluationConfig config = config::load<EvaluationConfig>(args.get_optional("config").value_or(""), args.get_all("set"));
  if (args.has("from-first-ok")) config.from_first_ok = true;  // the same as --set from_first_ok=true
  if (args.has("print-config")) {
    for (const std::string& line : config::describe(config)) std::cout << line << "\n";
    return 0;
  }

  std::vector<ClipInput> inputs;
  const std::vector<std::string> truths = args.get_all("truth");
  const std::vector<std::string> estimates = args.get_all("estimate");
  const std::vector<std::string> names = args.get_all("name");
  if (auto dir = args.get_optional("summary")) {
    if (!truths.empty() || !estimates.empty()) throw cli::UsageError("--summary does not take --truth/--estimate");
    inputs = summary_inputs(*dir, args.get("run-file"), args.get("truth-file"));
  } else {
    if (truths.empty() || estimates.empty()) throw cli::UsageError("--truth and --estimate are required (or --summary)");
    if (truths.size() != estimates.size()) {
      throw cli::UsageError("--truth and --estimate come in pairs: got " + std::to_string(truths.size()) +
                            " and " + std::to_string(estimates.size()));
    }
    for (size_t i = 0; i < truths.size(); ++i) inputs.push_back({default_name(truths[i]), truths[i], estimates[i]});
  }
  if (!names.empty()) {
    if (names.size() != inputs.size()) {
      throw cli::UsageError("--name given " + std::to_string(names.size()) + " times for " +
                            std::to_string(inputs.size()) + " clips");
    }
    for (size_t i = 0; i < names.size(); ++i) inputs[i].name = names[i];
  }

  const std::optional<std::string> json = args.get_optional("json");
  std::ostream& table = (json && *json == "-") ? std::cerr : std::cout;
  const bool several = inputs.size() > 1;
  std::vector<ClipReport> reports;
  int bad = 0;
  for (const ClipInput& in : inputs) {
    try {
      ClipReport r;
      r.name = in.name;
      r.truth_file = in.truth;
      r.truth_topic = args.get("truth-topic");
      r.estimate_file = in.estimate;
      r.estimate_topic = args.get("topic");
      const TruthTrajectory truth(read_truth(in.truth, r.truth_topic), from_seconds(config.max_truth_gap_s));
      EstimateStream stream = read_estimates(in.estimate, r.estimate_topic);
      r.estimate_type = stream.type;
      try {
        r.evaluation = evaluate_clip(truth, std::move(stream.samples), config);
      } catch (const InputError& e) {
        throw InputError(in.estimate + ": " + r.estimate_topic + " against " + in.truth + ": " + e.what());
      }
      if (!several) table << clip_table(r, config);
      if (auto plot = args.get_optional("plot")) {
        const std::string path = per_clip_path(*plot, r.name, several);
        write_error_plot(r, config, path);
        table << "wrote " << path << "\n";
      }
      if (auto csv = args.get_optional("csv")) {
        const std::string path = per_clip_path(*csv, r.name, several);
        std::ofstream f(path);
        if (!f || !(f << frames_csv(r))) throw InputError("cannot write " + path);
        table << "wrote " << path << "\n";
      }
      reports.push_back(std::move(r));
    } catch (const InputError& e) {
      std::cerr << kProgram << ": " << (several ? "clip " + in.name + ": " : "") << e.what() << "\n";
      ++bad;
    }
  }
  if (several && !reports.empty()) table << summary_table(reports, config);
  if (json && !reports.empty()) {
    const std::string text = to_json(reports, config);
    if (*json == "-") {
      std::cout << text;
    } else {
      std::ofstream f(*json);
      if (!f || !(f << text)) throw InputError("cannot write " + *json);
      table << "wrote " << *json << "\n";
    }
  }
  if (bad > 0) return 2;
  const bool all_pass = std::all_of(reports.begin(), reports.end(),
                                    [](const ClipReport& r) { return r.evaluation.metrics.passed; });
  return all_pass ? 0 : 1;
}

}  // namespace
}  // namespace milepost::evaluation

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main(evaluation::kProgram, [&]() -> int {
    try {
      return evaluation::run(argc, argv);
    } catch (const cli::UsageError&) {
      throw;
    } catch (const config::ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      // Exit 1 means "a clip fails"; everything that stops the evaluation is bad input.
      std::cerr << evaluation::kProgram << ": " << e.what() << "\n";
      return 2;
    }
  });
}
