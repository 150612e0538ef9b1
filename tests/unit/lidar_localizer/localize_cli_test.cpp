// `milepost-localize --scan` through the executable: a map imported with `milepost-map import` from
// a synthetic road written as a PCD, one scan file localized in it, the JSON and the plot checked.
#include "scratch_dir.hpp"
#include "synthetic_scene.hpp"
#include "tool_run.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace milepost::lidar_localizer {
namespace {

namespace fs = std::filesystem;

using test_tools::run_tool;
using test_tools::ToolRun;
const auto q = test_tools::quoted;

// PCD v0.7, DATA binary, fields x y z intensity as float.
void write_pcd(const fs::path& path, const std::vector<std::array<float, 4>>& points) {
  std::ofstream out(path, std::ios::binary);
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
         "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH "
      << points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points.size() << "\nDATA binary\n";
  out.write(reinterpret_cast<const char*>(points.data()), static_cast<std::streamsize>(points.size() * sizeof(points[0])));
}

// The value after "key": in a one-object JSON line: a number, a "string", or a [list] of numbers.
std::string json_raw(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": ";
  const size_t at = json.find(tag);
  if (at == std::string::npos) return {};
  const size_t from = at + tag.size();
  if (json[from] == '"') return json.substr(from + 1, json.find('"', from + 1) - from - 1);
  if (json[from] == '[') return json.substr(from + 1, json.find(']', from) - from - 1);
  if (json[from] == '{') return json.substr(from + 1, json.find('}', from) - from - 1);
  return json.substr(from, json.find_first_of(",}", from) - from);
}
bool json_has(const std::string& json, const std::string& key) {
  return json.find("\"" + key + "\": ") != std::string::npos;
}
double json_number(const std::string& json, const std::string& key) {
  const std::string raw = json_raw(json, key);
  char* end = nullptr;
  const double v = std::strtod(raw.c_str(), &end);
  return end != raw.c_str() ? v : std::nan("");
}
std::vector<double> json_numbers(const std::string& json, const std::string& key) {
  std::vector<double> v;
  const std::string raw = json_raw(json, key);
  const char* s = raw.c_str();
  while (*s) {
    char* end = nullptr;
    v.push_back(std::strtod(s, &end));
    if (end == s) return {};  // not a number
    s = end;
    while (*s == ',' || *s == ' ') ++s;
  }
  return v;
}

// The map frame's origin in UTM: the PCD holds coordinates local to it, as an Autoware map does.
const Eigen::Vector3d kOrigin(512000.0, 3460096.0, 150.0);
// The vehicle in the local frame, on the scene's right lane heading east-north-east.
const Eigen::Vector3d kTruthLocal(4.0, -1.8, -1.8 * 0.02 + 4.0 * 0.001);
constexpr double kTruthYaw = 0.02;  // rad
constexpr double kDeg = M_PI / 180.0;

class LocalizeCli : public ::testing::Test {
 protected:

  // Writes the road as map.pcd (local coordinates) and imports it into dir_/map.
  void import_map() {
    const auto scene = testing::scene_points(Eigen::Vector3d::Zero(), -70.0, 70.0, 0.12, 5);
    std::vector<std::array<float, 4>> pts;
    for (const auto& p : scene) {
      pts.push_back({static_cast<float>(p.p.x()), static_cast<float>(p.p.y()), static_cast<float>(p.p.z()), p.intensity});
    }
    write_pcd(dir_ / "map.pcd", pts);
    const ToolRun r = run_tool("milepost-map",
                               "import " + q(dir_ / "map.pcd") + " --out " + q(dir_ / "map") + " --origin " +
                                   std::to_string(kOrigin.x()) + "," + std::to_string(kOrigin.y()) + "," +
                                   std::to_string(kOrigin.z()),
                               dir_ / "import.err");
    ASSERT_EQ(r.code, 0) << r.out << r.err;
  }

  // A scan at the truth pose from a second, independent sampling of the road (other seed and spacing).
  void write_scan() {
    const auto scene = testing::scene_points(Eigen::Vector3d::Zero(), -70.0, 70.0, 0.1, 17);
    const BodyPoints b = testing::scan_at(scene, kTruthLocal, kTruthYaw, 50.0, 80000, 3);
    std::vector<std::array<float, 4>> pts;
    for (size_t i = 0; i < b.size(); ++i) pts.push_back({b.x[i], b.y[i], b.z[i], b.intensity[i]});
    write_pcd(dir_ / "scan.pcd", pts);
  }

  // x,y,z in UTM and angles in degrees: the truth moved 0.25 m forward, 0.15 m left, 0.3 deg in yaw.
  std::string prior_argument() const {
    const Eigen::Vector2d fwd(std::cos(kTruthYaw), std::sin(kTruthYaw)), left(-fwd.y(), fwd.x());
    const Eigen::Vector2d xy = (kOrigin + kTruthLocal).head<2>() + 0.25 * fwd + 0.15 * left;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f,0,0,%.4f", xy.x(), xy.y(), kOrigin.z() + kTruthLocal.z() + 0.1,
                  kTruthYaw / kDeg + 0.3);
    return buf;
  }

  ::milepost::test::ScratchDir scratch_{"milepost_localize_cli"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(LocalizeCli, ScanModeReportsThePoseAndCovarianceAsJsonAndDrawsTheMarginals) {
  import_map();
  write_scan();
  const ToolRun r = run_tool("milepost-localize",
                             "--map " + q(dir_ / "map") + " --scan " + q(dir_ / "scan.pcd") + " --prior " +
                                 prior_argument() + " --json --plot " + q(dir_ / "marginals.png"),
                             dir_ / "localize.err");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string& j = r.out;
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.find('\n'), j.size() - 1) << "one object on one line";
  for (const char* key : {"x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "covariance", "covariance_units",
                          "status", "reason", "mode", "refined", "timing"}) {
    EXPECT_TRUE(json_has(j, key)) << key << " missing in " << j;
  }
  const Eigen::Vector3d truth = kOrigin + kTruthLocal;
  const Eigen::Vector3d p(json_number(j, "x_m"), json_number(j, "y_m"), json_number(j, "z_m"));
  const Eigen::Vector3d e = Eigen::AngleAxisd(kTruthYaw, Eigen::Vector3d::UnitZ()).inverse() * (p - truth);
  EXPECT_LT(std::abs(e.x()), 0.10) << "longitudinal error; " << j;
  EXPECT_LT(std::abs(e.y()), 0.05) << "lateral error; " << j;
  EXPECT_LT(std::abs(e.z()), 0.05) << "vertical error; " << j;
  EXPECT_LT(std::abs(json_number(j, "yaw_deg") - kTruthYaw / kDeg), 0.1) << "yaw, degrees; " << j;
  EXPECT_LT(std::abs(json_number(j, "roll_deg")), 0.3) << "roll, degrees (the road's crossfall is 1.1 deg)";
  EXPECT_EQ(json_raw(j, "status"), "OK") << j;
  EXPECT_EQ(json_raw(j, "mode"), "fused");
  EXPECT_EQ(json_raw(j, "covariance_units"), "m, rad");

  const std::vector<double> cov = json_numbers(j, "covariance");
  ASSERT_EQ(cov.size(), 36u) << j;
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(cov[static_cast<size_t>(i * 6 + i)], 0.0) << "variance " << i;
    for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(cov[static_cast<size_t>(i * 6 + k)], cov[static_cast<size_t>(k * 6 + i)]);
  }
  // Row-major x y z roll pitch yaw: the planar entries are m^2, the yaw one rad^2, all below the grid's reach.
  EXPECT_LT(cov[0], 0.25);
  EXPECT_LT(cov[35], std::pow(0.5 * kDeg, 2));
  const std::string timing = json_raw(j, "timing");
  EXPECT_NE(timing.find("\"total_ms\": "), std::string::npos) << timing;

  std::ifstream png(dir_ / "marginals.png", std::ios::binary);
  ASSERT_TRUE(png.good()) << "no plot written";
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::memcmp(magic, "\x89PNG\r\n\x1a\n", 8), 0);
  EXPECT_GT(fs::file_size(dir_ / "marginals.png"), 10000u) << "three panels with curves, axes and a legend";
}

TEST_F(LocalizeCli, TextOutputNamesStatusCovarianceAndModeOverride) {
  import_map();
  write_scan();
  const ToolRun r = run_tool("milepost-localize",
                             "--map " + q(dir_ / "map") + " --scan " + q(dir_ / "scan.pcd") + " --prior " +
                                 prior_argument() + " --mode ndt-only",
                             dir_ / "localize.err");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("mode ndt-only: status"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("covariance (right perturbation"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pose   x "), std::string::npos) << r.out;
}

TEST_F(LocalizeCli, BadPriorStringExitsWith2) {
  write_scan();
  fs::create_directories(dir_ / "map");
  for (const char* prior : {"1,2,3", "1,2,3,4,5,x", "1,2,3,4,5,6,7", "nan,0,0,0,0,0"}) {
    const ToolRun r = run_tool("milepost-localize",
                               "--map " + q(dir_ / "map") + " --scan " + q(dir_ / "scan.pcd") + " --prior '" + prior + "'",
                               dir_ / "localize.err");
    EXPECT_EQ(r.code, 2) << prior << ": " << r.out << r.err;
    EXPECT_NE(r.err.find("--prior"), std::string::npos) << r.err;
  }
}

TEST_F(LocalizeCli, MissingScanOrMapExitsWith2NamingIt) {
  import_map();
  ToolRun r = run_tool("milepost-localize",
                       "--map " + q(dir_ / "map") + " --scan " + q(dir_ / "absent.pcd") + " --prior 0,0,0,0,0,0",
                       dir_ / "localize.err");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("absent.pcd"), std::string::npos) << r.err;
  write_scan();
  r = run_tool("milepost-localize",
               "--map " + q(dir_ / "no_map") + " --scan " + q(dir_ / "scan.pcd") + " --prior 0,0,0,0,0,0",
               dir_ / "localize.err");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("--map"), std::string::npos) << r.err;
  r = run_tool("milepost-localize", "--map " + q(dir_ / "map") + " --scan " + q(dir_ / "scan.pcd"), dir_ / "localize.err");
  EXPECT_EQ(r.code, 2) << "no --prior: " << r.out << r.err;
}

}  // namespace
}  // namespace milepost::lidar_localizer
