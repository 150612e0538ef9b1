#pragma once
// The configuration of milepost-control-ekf (the model file and the filter's section), shared
// with the offline runner so both read the same file the same way.
#include "milepost/common/config.hpp"
#include "milepost/control_ekf/control_ekf.hpp"

#include <filesystem>
#include <string>

namespace milepost::control_ekf {

struct ControlEkfNodeConfig {
  // The identified truck model (milepost-sindy); relative paths are relative to the config file.
  std::string model_file;
  ControlEkfConfig filter;
  double report_period_s = 5.0;
  static void describe(config::Schema<ControlEkfNodeConfig>& s) {
    s.field("model_file", &ControlEkfNodeConfig::model_file,
            "truck model file (milepost-sindy --out), relative to this config file")
        .check([](const std::string& v) { return v.empty() ? std::string("must name a truck model file") : std::string(); },
               "a file path");
    s.section("filter", &ControlEkfNodeConfig::filter, "the filter's noise and timing");
    s.field("report_period_s", &ControlEkfNodeConfig::report_period_s, "log line period, s").range(0.1, 3600.0);
  }
};

// A model path relative to the config file that names it.
inline std::string resolve_model_path(const std::string& file, const std::string& config_path) {
  namespace fs = std::filesystem;
  const fs::path p(file);
  if (p.is_absolute() || config_path.empty()) return p.string();
  return (fs::path(config_path).parent_path() / p).lexically_normal().string();
}

}  // namespace milepost::control_ekf
