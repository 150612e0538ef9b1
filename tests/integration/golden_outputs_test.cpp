// Behaviour held byte for byte: the demo clip (make demo's scenario, seed and length) and the
// replay test's clip, their maps and milepost-offline's poses, filter outputs and recordings,
// digested and compared with tests/integration/golden_digests.txt. A refactor must leave every
// digest as it is. A change that is meant to alter behaviour rewrites the file
// (MILEPOST_UPDATE_GOLDEN=1 ctest -R GoldenOutputs) and says so in its commit; the lines that
// moved name what changed (the clip, the map, or which topic of the run).
//
// The localizer runs its portable kernels here (localizer.scoring.kernel=portable): the AVX-512 kernels sum
// in another order, so a run with them depends on whether the CPU has AVX-512.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/sim/clip.hpp"
#include "process_util.hpp"
#include "scratch_dir.hpp"

namespace milepost {
namespace {

namespace fs = std::filesystem;

const std::string kBin = MILEPOST_BIN_DIR;
const std::string kSrc = MILEPOST_SOURCE_DIR;
const std::string kGolden = kSrc + "/tests/integration/golden_digests.txt";

// FNV-1a, 64 bits.
class Digest {
 public:
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h_ = (h_ ^ p[i]) * 0x100000001b3ULL;
  }
  void add(const std::string& s) { add(s.data(), s.size()); }
  void add(uint64_t v) { add(&v, sizeof v); }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  uint64_t h_ = 0xcbf29ce484222325ULL;
};

// Per topic, the digest of its messages in the file's order (log time, sequence, payload), and
// their count: what a recording says, without its container's layout.
std::map<std::string, std::string> topic_digests(const std::string& path) {
  std::map<std::string, Digest> digests;
  std::map<std::string, uint64_t> counts;
  mcap::IndexedReader reader(path);
  reader.read_messages(mcap::ReadMessagesOptions{}, [&](const mcap::MessageView& v) {
    Digest& d = digests[v.channel.topic];
    d.add(static_cast<uint64_t>(v.message.log_time));
    d.add(static_cast<uint64_t>(v.message.sequence));
    d.add(v.message.data.data(), v.message.data.size());
    ++counts[v.channel.topic];
    return true;
  });
  std::map<std::string, std::string> out;
  for (const auto& [topic, d] : digests) out[topic] = d.hex() + " (" + std::to_string(counts[topic]) + " messages)";
  return out;
}

// Every file of a map directory, by name and bytes.
std::string directory_digest(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  Digest d;
  for (const fs::path& f : files) {
    d.add(fs::relative(f, dir).string());
    d.add(testing::read_file(f.string()));
  }
  return d.hex() + " (" + std::to_string(files.size()) + " files)";
}

std::map<std::string, std::string> read_golden() {
  std::map<std::string, std::string> out;
  std::ifstream in(kGolden);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) out[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return out;
}

void write_golden(const std::map<std::string, std::string>& digests) {
  std::ofstream out(kGolden);
  out << "# Digests of the golden-output test (tests/integration/golden_outputs_test.cpp): FNV-1a 64 of\n"
         "# each topic's messages, of each map's files. Rewritten with MILEPOST_UPDATE_GOLDEN=1.\n";
  for (const auto& [key, value] : digests) out << key << '\t' << value << '\n';
}

class GoldenOutputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scratch_ = std::make_unique<::milepost::test::ScratchDir>("milepost_golden_outputs"); }
  // The rewrite keeps the lines of clips this process did not digest (ctest runs each test in
  // its own process).
  static void TearDownTestSuite() {
    if (std::getenv("MILEPOST_UPDATE_GOLDEN") != nullptr) {
      std::map<std::string, std::string> merged;
      for (const auto& [key, value] : read_golden()) {
        if (digested_.count(key.substr(0, key.find('/'))) == 0) merged[key] = value;
      }
      for (const auto& [key, value] : found_) merged[key] = value;
      write_golden(merged);
    }
    scratch_.reset();
  }

  // The clip pair, its map and the offline run, digested under `name/...`; then compared.
  static void digest_clip(const std::string& name, const std::string& scenario, double length_m,
                          const std::vector<std::string>& offline_sets) {
    const fs::path dir = scratch_->path() / name;
    sim::ClipOptions o;
    o.length_m = length_m;
    o.seed = 1;
    o.out_dir = dir.string();
    sim::generate_clip_pair(sim::load_scenario(kSrc + "/components/sim/scenarios/" + scenario + ".yaml"), o);
    mapping::MapBuilder builder;
    mapping::add_drive(builder, (dir / "mapping.mcap").string(), mapping::DriveMapOptions{});
    mapping::write_map((dir / "map").string(), builder.build(),
                       mapping::ManifestInfo{14, mapping::Hemisphere::North, "unknown", {"mapping.mcap"}, {}});
    std::vector<std::string> argv = {kBin + "/milepost-offline", "--input", (dir / "test.mcap").string(), "--map",
                                     (dir / "map").string(), "--out", (dir / "run.mcap").string(),
                                     "--localizer-config", kSrc + "/launch_configs/demo/lidar_localizer.yaml",
                                     "--eskf-config", kSrc + "/launch_configs/eskf.yaml", "--control-ekf-config",
                                     kSrc + "/launch_configs/control_ekf.yaml", "--set",
                                     "lidar_localizer.localizer.scoring.kernel=portable"};
    for (const std::string& s : offline_sets) {
      argv.push_back("--set");
      argv.push_back(s);
    }
    const std::string log = (dir / "offline.log").string();
    const pid_t pid = testing::spawn(argv, {}, log);
    ASSERT_GT(pid, 0);
    ASSERT_EQ(testing::wait_exit(pid, std::chrono::seconds(600)), 0) << testing::read_file(log);

    digested_.insert(name);
    std::map<std::string, std::string> now;
    for (const auto& [topic, d] : topic_digests((dir / "test.mcap").string())) now[name + "/clip/test.mcap " + topic] = d;
    for (const auto& [topic, d] : topic_digests((dir / "mapping.mcap").string())) now[name + "/clip/mapping.mcap " + topic] = d;
    now[name + "/map"] = directory_digest(dir / "map");
    for (const auto& [topic, d] : topic_digests((dir / "run.mcap").string())) now[name + "/offline " + topic] = d;

    const std::map<std::string, std::string> golden = read_golden();
    int moved = 0;
    for (const auto& [key, value] : now) {
      found_[key] = value;
      const auto it = golden.find(key);
      if (it == golden.end()) {
        ADD_FAILURE() << key << ": no golden digest (now " << value << ")";
        ++moved;
      } else if (it->second != value) {
        ADD_FAILURE() << key << ": " << value << ", golden " << it->second;
        ++moved;
      }
    }
    for (const auto& [key, value] : golden) {
      if (key.rfind(name + "/", 0) == 0 && now.count(key) == 0) {
        ADD_FAILURE() << key << ": in the golden file, not produced any more";
        ++moved;
      }
    }
    std::printf("%s: %zu digests, %d moved\n", name.c_str(), now.size(), moved);
    if (moved > 0) {
      std::printf("behaviour changed: if it was meant to, rewrite %s with MILEPOST_UPDATE_GOLDEN=1\n", kGolden.c_str());
    }
  }

  static std::unique_ptr<::milepost::test::ScratchDir> scratch_;
  static std::map<std::string, std::string> found_;
  static std::set<std::string> digested_;
};
std::unique_ptr<::milepost::test::ScratchDir> GoldenOutputs::scratch_;
std::map<std::string, std::string> GoldenOutputs::found_;
std::set<std::string> GoldenOutputs::digested_;

// make demo's clip: repavement_dots_to_paint_1, seed 1, 400 m.
TEST_F(GoldenOutputs, TheDemoClipItsMapAndItsRunAreWhatTheyWere) {
  digest_clip("demo", "repavement_dots_to_paint_1", 400.0, {});
}

// The replay test's clip (highway_1, 200 m), run as launch_configs/replay.yaml runs the ESKF.
TEST_F(GoldenOutputs, TheReplayTestsClipItsMapAndItsRunAreWhatTheyWere) {
  digest_clip("replay", "highway_1", 200.0, {"eskf.lidar.apply_delay_s=0.05"});
}

}  // namespace
}  // namespace milepost
