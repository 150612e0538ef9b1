// The ESKF's configuration: the shipped YAML is the defaults, and bad values are refused.
#include <gtest/gtest.h>

#include <fstream>

#include "milepost/eskf/config.hpp"
#include "scratch_dir.hpp"

namespace milepost::eskf {
namespace {

// A YAML file in the binary's scratch directory (removed when the tests end).
std::string temp_yaml(const std::string& name, const std::string& text) {
  static const test::ScratchDir dir("milepost_eskf_config_test");
  const std::string path = dir.file(name + ".yaml");
  std::ofstream(path) << text;
  return path;
}

TEST(EskfConfig, ShippedYamlNamesEveryKeyWithTheDefaults) {
  const std::string path = std::string(MILEPOST_SOURCE_DIR) + "/launch_configs/eskf.yaml";
  const EskfConfig loaded = config::load<EskfConfig>(path);
  EXPECT_EQ(config::describe(loaded), config::describe(EskfConfig{}));
  // Every key appears in the file (a default only in the struct would hide from users).
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::string& line : config::describe(EskfConfig{})) {
    std::string key = line.substr(0, line.find(' '));
    key = key.substr(key.rfind('.') + 1);
    EXPECT_NE(text.find(key + ":"), std::string::npos) << key;
  }
}

TEST(EskfConfig, OutOfRangeValueNamesTheKey) {
  const std::string path = temp_yaml("range", "lidar:\n  gate_probability: 1.5\n");
  try {
    config::load<EskfConfig>(path);
    FAIL() << "accepted gate_probability 1.5";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.key(), "lidar.gate_probability");
    EXPECT_EQ(e.line(), 2);
  }
}

TEST(EskfConfig, InconsistentThresholdsAreRefused) {
  const std::string path = temp_yaml("rule", "status:\n  degraded_after_s: 5.0\n  lost_after_s: 2.0\n");
  EXPECT_THROW(config::load<EskfConfig>(path), config::ConfigError);
  EXPECT_THROW(config::load<EskfConfig>("", {"lidar.covariance_frame=map"}), config::ConfigError);
  EXPECT_THROW(config::load<EskfConfig>("", {"imu.unknown=1"}), config::ConfigError);
  EXPECT_NO_THROW(config::load<EskfConfig>("", {"estimate_gyro_bias=false", "bootstrap.utm_zone=14"}));
}

}  // namespace
}  // namespace milepost::eskf
