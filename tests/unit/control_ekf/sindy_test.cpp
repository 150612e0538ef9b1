// SINDy identification: the least-squares core against its reference, the Savitzky-Golay
// derivatives, recovery of known weights from data of the filter's own model, and milepost-sindy
// on a recording.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <milepost/msg/serialization.hpp>

#include "milepost/common/qos.hpp"
#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/drive_io.hpp"
#include "milepost/control_ekf/sindy.hpp"
#include "milepost/mcap/writer.hpp"
#include "milepost/record/recording.hpp"

#include "scratch_dir.hpp"
#include "tool_run.hpp"

namespace milepost::control_ekf {
namespace {

// A file of the running test in the binary's scratch directory (removed when the tests end).
std::string temp_path(const std::string& stem) {
  static const test::ScratchDir dir("milepost_cekf_test");
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return dir.file(std::string(info->name()) + "_" + stem);
}

TEST(LeastSquares, QrAgreesWithTheNormalEquationsReference) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd theta(500, 6);
  Eigen::VectorXd y(500);
  for (int i = 0; i < 500; ++i) {
    for (int j = 0; j < 6; ++j) theta(i, j) = n(rng) * (j + 1);
    y[i] = n(rng);
  }
  const Eigen::VectorXd a = least_squares(theta, y);
  const Eigen::VectorXd b = least_squares_normal_equations(theta, y);
  EXPECT_LT((a - b).norm(), 1e-10);
}

TEST(Stlsq, WithoutThresholdOrRidgeItIsPlainLeastSquares) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd theta(300, 5);
  Eigen::VectorXd y(300);
  for (int i = 0; i < 300; ++i) {
    for (int j = 0; j < 5; ++j) theta(i, j) = n(rng);
    y[i] = n(rng);
  }
  StlsqOptions o;
  o.threshold = 0.0;
  o.ridge = 0.0;
  const StlsqResult r = stlsq(theta, y, o);
  EXPECT_LT((r.coefficients - least_squares_normal_equations(theta, y)).norm(), 1e-10);
}

TEST(Stlsq, RemovesTermsThatAreNotInTheData) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd theta(1000, 6);
  Eigen::VectorXd y(1000);
  for (int i = 0; i < 1000; ++i) {
    for (int j = 0; j < 6; ++j) theta(i, j) = n(rng);
    y[i] = 3.0 * theta(i, 1) - 0.5 * theta(i, 4) + 0.01 * n(rng);
  }
  const StlsqResult r = stlsq(theta, y, StlsqOptions{});
  const std::vector<bool> expected = {false, true, false, false, true, false};
  EXPECT_EQ(r.active, expected);
  EXPECT_NEAR(r.coefficients[1], 3.0, 0.01);
  EXPECT_NEAR(r.coefficients[4], -0.5, 0.01);
}

TEST(SavitzkyGolay, CubicIsDifferentiatedExactly) {
  std::vector<double> t, y;
  for (int i = 0; i < 300; ++i) {
    const double s = 0.01 * i + 0.0003 * (i % 3);  // slightly uneven stamps
    t.push_back(s);
    y.push_back(1.0 + 2.0 * s - 0.5 * s * s + 0.1 * s * s * s);
  }
  const SavitzkyGolay sg = savitzky_golay(t, y, 0.4, 3);
  for (size_t i = 0; i < t.size(); ++i) {
    const double s = t[i];
    EXPECT_NEAR(sg.value[i], y[i], 1e-9);
    EXPECT_NEAR(sg.d1[i], 2.0 - s + 0.3 * s * s, 1e-8);
    EXPECT_NEAR(sg.d2[i], -1.0 + 0.6 * s, 1e-7);
  }
}

// A drive of the filter's own model: weaving steering of several frequencies and a speed
// schedule between about 12 and 28 m/s, integrated at 1 kHz, sampled at 100 Hz, commands at 50 Hz.
std::vector<DriveSample> own_model_drive(const TruckModel& model, double seconds, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2 * M_PI);
  const double p1 = phase(rng), p2 = phase(rng), p3 = phase(rng);
  State x;
  x << 0.0, 0.0, 20.0, 0.0, 0.0, 0.0, 0.0;
  std::vector<DriveSample> out;
  Inputs u;
  for (int k = 0; k <= static_cast<int>(seconds * 1000); ++k) {
    const double t = k * 1e-3;
    if (k % 20 == 0) {
      u.steer = 0.006 * std::sin(0.7 * t + p1) + 0.003 * std::sin(2.3 * t + p2);
      u.a_cmd = 0.6 * std::sin(0.08 * t + p3) + 0.3 * std::sin(0.9 * t + p2);
    }
    if (k % 10 == 0) out.push_back({t, x[kV], x[kR], u.steer, u.a_cmd});
    x = propagate(model, x, u, 1e-3);
  }
  return out;
}

TEST(Sindy, RecoversTheWeightsOfItsOwnModelAndRemovesSpuriousTerms) {
  const TruckModel truth = TruckModel::paper(-45.0, -0.035, 2.2, 1.8);
  std::vector<std::vector<DriveSample>> drives;
  for (uint64_t seed = 1; seed <= 3; ++seed) drives.push_back(own_model_drive(truth, 200.0, seed));
  SindyOptions o;
  o.stlsq.ridge = 0.0;
  // v*steer survives 0.02 with a 3% share (it soaks up the same small derivative error).
  o.stlsq.threshold = 0.05;
  const Identification id = identify(drives, o);
  // Measured: w1 -43.9, w2 -0.0341, w3 2.14, w4 1.78 (within 3%: the derivatives of a response
  // to 50 Hz command steps are not exactly the model's instantaneous ones).
  EXPECT_NEAR(id.model.w1(), -45.0, 0.04 * 45.0);
  EXPECT_NEAR(id.model.w2(), -0.035, 0.04 * 0.035);
  EXPECT_NEAR(id.model.w3(), 2.2, 0.04 * 2.2);
  EXPECT_NEAR(id.model.w4(), 1.8, 0.04 * 1.8);
  ASSERT_EQ(id.model.yaw_rate.terms.size(), 3u) << truck_model_yaml(id.model);
  ASSERT_EQ(id.model.acceleration.terms.size(), 1u) << truck_model_yaml(id.model);
  EXPECT_GT(id.yaw_rate.holdout.r2, 0.999);
  EXPECT_GT(id.acceleration.holdout.r2, 0.999);
}

TEST(Sindy, TooLittleDataIsRefused) {
  const TruckModel truth = TruckModel::paper(-45.0, -0.035, 2.2, 1.8);
  EXPECT_THROW(identify({own_model_drive(truth, 0.5, 1)}, SindyOptions{}), std::invalid_argument);
}

msg::Header header(double t) {
  msg::Header h;
  const int64_t ns = 1700000000LL * 1000000000LL + static_cast<int64_t>(std::llround(t * 1e9));
  h.stamp().sec(static_cast<int32_t>(ns / 1000000000LL));
  h.stamp().nanosec(static_cast<uint32_t>(ns % 1000000000LL));
  return h;
}

// A recording as milepost-record writes it: /vehicle/command at 50 Hz, /ground_truth/pose at 100 Hz.
void write_recording(const std::string& path, const std::vector<DriveSample>& drive) {
  mcap::Writer w(path);
  auto channel = [&](const std::string& topic, const std::string& type, QosPreset q) {
    const record::SchemaChoice sc = record::schema_for_type(type);
    const uint16_t schema = w.add_schema(sc.name, sc.encoding, mcap::Bytes(sc.text.begin(), sc.text.end()));
    return w.add_channel(schema, topic, "cdr", record::channel_metadata(type, qos_spec(q)));
  };
  const uint16_t cmd = channel("/vehicle/command", "milepost::msg::VehicleCommand", QosPreset::Sensor);
  const uint16_t gt = channel("/ground_truth/pose", "milepost::msg::GroundTruth", QosPreset::State);
  uint32_t seq = 0;
  for (size_t i = 0; i < drive.size(); ++i) {
    const DriveSample& s = drive[i];
    const uint64_t log_time = 1700000000ULL * 1000000000ULL + static_cast<uint64_t>(std::llround(s.t * 1e9));
    if (i % 2 == 0) {
      msg::VehicleCommand c;
      c.header(header(s.t));
      c.steering_command(s.steer);
      c.acceleration_command(s.a_cmd);
      w.write({cmd, seq++, log_time, log_time, msg::serialize(c)});
    }
    msg::GroundTruth g;
    g.header(header(s.t));
    g.twist().linear().x(s.v);
    g.twist().angular().z(s.r);
    w.write({gt, seq++, log_time, log_time, msg::serialize(g)});
  }
  w.close();
}

// The tool's exit code.
int run(const std::string& args) { return test_tools::run_tool("milepost-sindy", args).code; }

TEST(SindyTool, IdentifiesFromRecordingsAndWritesAModelTheFilterReads) {
  const TruckModel truth = TruckModel::paper(-45.0, -0.035, 2.2, 1.8);
  const std::string a = temp_path("a.mcap"), b = temp_path("b.mcap"), model = temp_path("model.yaml");
  write_recording(a, own_model_drive(truth, 150.0, 4));
  write_recording(b, own_model_drive(truth, 150.0, 5));
  const std::vector<DriveSample> back = read_drive(a);
  EXPECT_EQ(back.size(), 15001u);
  ASSERT_EQ(run(std::string("--drive ") + a + " --drive " + b + " --out " + model +
                " --ridge 0"),
            0);
  const TruckModel m = load_truck_model(model);
  EXPECT_NEAR(m.w1(), -45.0, 0.05 * 45.0);
  EXPECT_NEAR(m.w3(), 2.2, 0.05 * 2.2);
  EXPECT_NEAR(m.w4(), 1.8, 0.05 * 1.8);
  EXPECT_EQ(run("--help"), 0);
  EXPECT_EQ(run(std::string("--out ") + model), 2);                          // no drive
  EXPECT_EQ(run(std::string("--drive ") + a + " --out " + model + " --holdout 1.5"), 2);
  EXPECT_EQ(run(std::string("--drive ") + a + " --out " + model + " --yaw-library r,q"), 2);
  EXPECT_NE(run(std::string("--drive /nonexistent.mcap --out ") + model), 0);
  EXPECT_NE(run(std::string("--drive ") + a + " --out " + model + " --state-topic /vehicle/command"), 0);
  std::remove(a.c_str());
  std::remove(b.c_str());
  std::remove(model.c_str());
}

}  // namespace
}  // namespace milepost::control_ekf
