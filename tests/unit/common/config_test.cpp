#include "milepost/common/config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "scratch_dir.hpp"

namespace milepost::config {
namespace {

struct NoiseConfig {
  double sigma = 0.1;
  int seed = 7;
  static void describe(Schema<NoiseConfig>& s) {
    s.field("sigma", &NoiseConfig::sigma, "standard deviation, m").range(0.0, 10.0);
    s.field("seed", &NoiseConfig::seed, "random seed").min(0);
  }
};

struct SampleConfig {
  double rate_hz = 10.0;
  int points = 5000;
  bool enabled = true;
  std::string mode = "fused";
  std::vector<double> extrinsics = {0.0, 0.0, 0.0};
  NoiseConfig noise;
  static void describe(Schema<SampleConfig>& s) {
    s.field("rate_hz", &SampleConfig::rate_hz, "publish rate, Hz").range(0.1, 1000.0);
    s.field("points", &SampleConfig::points, "points per scan").range(1, 300000);
    s.field("enabled", &SampleConfig::enabled, "on or off");
    s.field("mode", &SampleConfig::mode, "likelihoods used").one_of({"fused", "ndt-only", "intensity-only"});
    s.field("extrinsics", &SampleConfig::extrinsics, "x, y, z in m")
        .check([](const std::vector<double>& v) { return v.size() == 3 ? "" : "needs 3 values"; }, "3 numbers");
    s.section("noise", &SampleConfig::noise, "noise model");
    s.rule([](const SampleConfig& c) {
      return c.mode == "ndt-only" && !c.enabled ? "ndt-only needs enabled: true" : "";
    });
  }
};

// One directory per test program, removed when it exits.
const ::milepost::test::ScratchDir& scratch() {
  static const ::milepost::test::ScratchDir dir("milepost_config_test");
  return dir;
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = scratch().file(name);
  std::ofstream(path) << text;
  return path;
}

// Runs load() and returns the ConfigError it throws.
ConfigError error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  const std::string path = write_file("cfg_error.yaml", text);
  try {
    load<SampleConfig>(path, overrides);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return ConfigError("", 0, "", "");
}

TEST(Config, DefaultsComeFromTheStruct) {
  const auto cfg = load<SampleConfig>("");
  EXPECT_EQ(cfg.points, 5000);
  EXPECT_EQ(cfg.mode, "fused");
  EXPECT_DOUBLE_EQ(cfg.noise.sigma, 0.1);
}

TEST(Config, FileValuesAndSectionsAreRead) {
  const auto path = write_file("cfg_ok.yaml",
                               "rate_hz: 50\npoints: 30000\nenabled: false\nmode: intensity-only\n"
                               "extrinsics: [1.5, -0.5, 2]\nnoise:\n  sigma: 0.25\n  seed: 3\n");
  const auto cfg = load<SampleConfig>(path);
  EXPECT_DOUBLE_EQ(cfg.rate_hz, 50.0);
  EXPECT_EQ(cfg.points, 30000);
  EXPECT_FALSE(cfg.enabled);
  EXPECT_EQ(cfg.mode, "intensity-only");
  EXPECT_EQ(cfg.extrinsics, (std::vector<double>{1.5, -0.5, 2.0}));
  EXPECT_DOUBLE_EQ(cfg.noise.sigma, 0.25);
  EXPECT_EQ(cfg.noise.seed, 3);
}

TEST(Config, UnknownKeyNamesFileLineKeyAndKnownKeys) {
  const auto e = error_of("rate_hz: 5\npoints_per_scan: 10\n");
  EXPECT_EQ(e.key(), "points_per_scan");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("cfg_error.yaml:2"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("known keys: rate_hz, points"), std::string::npos) << e.what();
}

TEST(Config, UnknownKeyInsideASectionIsQualified) {
  const auto e = error_of("noise:\n  sigma: 1\n  sigmaa: 2\n");
  EXPECT_EQ(e.key(), "noise.sigmaa");
  EXPECT_EQ(e.line(), 3);
}

TEST(Config, WrongTypeIsRefused) {
  EXPECT_EQ(error_of("points: many\n").key(), "points");
  EXPECT_NE(error_of("points: many\n").problem().find("must be an integer"), std::string::npos);
  EXPECT_NE(error_of("points: 1.5\n").problem().find("must be an integer"), std::string::npos);
  EXPECT_NE(error_of("enabled: maybe\n").problem().find("boolean"), std::string::npos);
  EXPECT_NE(error_of("rate_hz: [1, 2]\n").problem().find("must be a number"), std::string::npos);
  EXPECT_NE(error_of("noise: 3\n").problem().find("map"), std::string::npos);
  EXPECT_NE(error_of("extrinsics: [1, a, 3]\n").problem().find("element 1"), std::string::npos);
}

TEST(Config, OutOfRangeNamesTheAllowedRange) {
  const auto e = error_of("\n\npoints: 500000\n");
  EXPECT_EQ(e.key(), "points");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.problem().find("allowed 1 .. 300000"), std::string::npos) << e.what();
  EXPECT_NE(error_of("rate_hz: .nan\n").problem().find("finite"), std::string::npos);
  EXPECT_NE(error_of("noise:\n  seed: -1\n").problem().find(">= 0"), std::string::npos);
}

TEST(Config, OneOfAndCustomChecks) {
  EXPECT_NE(error_of("mode: gps-only\n").problem().find("one of fused, ndt-only, intensity-only"),
            std::string::npos);
  EXPECT_NE(error_of("extrinsics: [1, 2]\n").problem().find("needs 3 values"), std::string::npos);
  EXPECT_NE(error_of("mode: ndt-only\nenabled: false\n").problem().find("ndt-only needs"), std::string::npos);
}

TEST(Config, SyntaxErrorNamesTheLine) {
  const auto e = error_of("rate_hz: 5\npoints: [1, 2\n");
  EXPECT_GE(e.line(), 2);
  EXPECT_EQ(e.key(), "(syntax)");
}

TEST(Config, MissingFileIsAClearError) {
  try {
    load<SampleConfig>("/nonexistent/x.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(Config, OverridesApplyAfterTheFileAndAreValidated) {
  const auto path = write_file("cfg_override.yaml", "points: 100\n");
  const auto cfg = load<SampleConfig>(path, {"points=200", "noise.sigma=2.5", "extrinsics=[4, 5, 6]"});
  EXPECT_EQ(cfg.points, 200);
  EXPECT_DOUBLE_EQ(cfg.noise.sigma, 2.5);
  EXPECT_EQ(cfg.extrinsics[2], 6.0);
  EXPECT_EQ(error_of("", {"points=0"}).key(), "points");
  EXPECT_EQ(error_of("", {"noise.sigmax=1"}).key(), "noise.sigmax");
  EXPECT_EQ(error_of("", {"nokey"}).key(), "nokey");
  EXPECT_EQ(error_of("", {"mode=ndt-only", "enabled=false"}).key(), "(config)");
}

TEST(Config, DescribeListsEveryKeyWithDefaultAndAllowed) {
  const auto lines = describe(SampleConfig{});
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_NE(lines[1].find("points = 5000"), std::string::npos);
  EXPECT_NE(lines[1].find("allowed 1 .. 300000"), std::string::npos);
  EXPECT_NE(lines[5].find("noise.sigma = 0.1"), std::string::npos);
}

}  // namespace
}  // namespace milepost::config

namespace milepost::config {
namespace {

struct Item {
  std::string kind = "a";
  double start = 0.0;
  static void describe(Schema<Item>& s) {
    s.field("kind", &Item::kind, "kind").one_of({"a", "b"});
    s.field("start", &Item::start, "start").min(0.0);
  }
};
struct WithList {
  std::vector<Item> items;
  static void describe(Schema<WithList>& s) { s.section_list("items", &WithList::items, "items"); }
};

TEST(Config, ListsOfSectionsAreReadAndValidatedPerElement) {
  const std::string path = scratch().file("cfg_list.yaml");
  std::ofstream(path) << "items:\n  - kind: b\n    start: 5\n  - kind: a\n";
  const auto cfg = load<WithList>(path);
  ASSERT_EQ(cfg.items.size(), 2u);
  EXPECT_EQ(cfg.items[0].kind, "b");
  EXPECT_DOUBLE_EQ(cfg.items[0].start, 5.0);
  std::ofstream(path) << "items:\n  - kind: b\n  - kind: c\n";
  try {
    load<WithList>(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "items[1].kind");
    EXPECT_EQ(e.line(), 3);
  }
}

}  // namespace
}  // namespace milepost::config
