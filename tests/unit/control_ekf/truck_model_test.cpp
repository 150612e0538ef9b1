// The truck model's terms, their gradients and the model file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "milepost/common/config.hpp"
#include "milepost/control_ekf/truck_model.hpp"

#include "scratch_dir.hpp"

namespace milepost::control_ekf {
namespace {

// A file of the running test in the binary's scratch directory (removed when the tests end).
std::string temp_path(const std::string& stem) {
  static const test::ScratchDir dir("milepost_cekf_test");
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return dir.file(std::string(info->name()) + "_" + stem);
}

TEST(TruckModel, PaperModelEvaluatesTheDesignEquations) {
  const TruckModel m = TruckModel::paper(-50.0, -0.04, 2.5, 2.0);
  const TermInputs in{20.0, 0.03, 0.4, 0.01, 1.0};
  EXPECT_NEAR(m.r_dot(in), (-50.0 / 20.0 + -0.04 * 20.0) * 0.03 + 2.5 * 0.01, 1e-12);
  EXPECT_NEAR(m.a_dot(in), 2.0 * (1.0 - 0.4), 1e-12);
  EXPECT_DOUBLE_EQ(m.w1(), -50.0);
  EXPECT_DOUBLE_EQ(m.w4(), 2.0);
}

TEST(TruckModel, OneOverSpeedTermsAreGuardedBelowMinSpeed) {
  const TermInputs stopped{0.0, 0.1, 0.0, 0.02, 0.0};
  EXPECT_DOUBLE_EQ(term_value(Term::kROverV, stopped, 1.0), 0.1);
  EXPECT_DOUBLE_EQ(term_value(Term::kSteerOverV, stopped, 2.0), 0.01);
  EXPECT_DOUBLE_EQ(term_gradient(Term::kROverV, stopped, 1.0).v, 0.0);
  EXPECT_TRUE(std::isfinite(TruckModel::paper(-50, 0, 1, 1).r_dot(stopped)));
}

TEST(TruckModel, EveryTermGradientMatchesNumericalDifferentiation) {
  const TermInputs in{17.0, 0.02, -0.3, 0.015, 0.7};
  const double h = 1e-6;
  for (int i = 0; i < kTermCount; ++i) {
    const Term t = static_cast<Term>(i);
    const TermGradient g = term_gradient(t, in, 1.0);
    auto num = [&](double TermInputs::*field) {
      TermInputs p = in, m = in;
      p.*field += h;
      m.*field -= h;
      return (term_value(t, p, 1.0) - term_value(t, m, 1.0)) / (2 * h);
    };
    EXPECT_NEAR(g.v, num(&TermInputs::v), 1e-6) << term_name(t);
    EXPECT_NEAR(g.r, num(&TermInputs::r), 1e-6) << term_name(t);
    EXPECT_NEAR(g.a, num(&TermInputs::a), 1e-6) << term_name(t);
    EXPECT_NEAR(g.steer, num(&TermInputs::steer), 1e-6) << term_name(t);
    EXPECT_NEAR(g.a_cmd, num(&TermInputs::a_cmd), 1e-6) << term_name(t);
  }
}

TEST(TruckModel, TermNamesRoundTrip) {
  for (int i = 0; i < kTermCount; ++i) {
    Term t;
    ASSERT_TRUE(parse_term(term_name(static_cast<Term>(i)), &t));
    EXPECT_EQ(static_cast<int>(t), i);
  }
  Term t;
  EXPECT_FALSE(parse_term("r*r", &t));
}

TEST(TruckModelFile, WrittenModelReadsBackIdentically) {
  TruckModel m = TruckModel::paper(-48.25, -0.0375, 2.125, 1.875);
  m.yaw_rate.terms.push_back({Term::kOne, 1e-4});
  m.min_speed_mps = 2.5;
  m.command_delay_s = 0.12;
  m.fit_yaml = "{method: STLSQ, threshold: 0.02}";
  const std::string path = temp_path("model.yaml");
  save_truck_model(m, path);
  const TruckModel r = load_truck_model(path);
  std::remove(path.c_str());
  EXPECT_DOUBLE_EQ(r.w1(), m.w1());
  EXPECT_DOUBLE_EQ(r.w2(), m.w2());
  EXPECT_DOUBLE_EQ(r.w3(), m.w3());
  EXPECT_DOUBLE_EQ(r.w4(), m.w4());
  EXPECT_DOUBLE_EQ(r.yaw_rate.coefficient(Term::kOne), 1e-4);
  EXPECT_EQ(r.yaw_rate.terms.size(), 4u);
  EXPECT_DOUBLE_EQ(r.min_speed_mps, 2.5);
  EXPECT_DOUBLE_EQ(r.command_delay_s, 0.12);
  EXPECT_NE(r.fit_yaml.find("STLSQ"), std::string::npos);
}

void expect_error(const std::string& text, const std::string& key, int line, const std::string& problem_part) {
  try {
    parse_truck_model(text, "model.yaml");
    FAIL() << "accepted: " << text;
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    if (line > 0) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(problem_part), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("model.yaml"), std::string::npos) << e.what();
  }
}

TEST(TruckModelFile, BadFilesAreRefusedNamingLineAndKey) {
  const std::string head = "format: milepost-truck-model\nversion: 1\n";
  expect_error(head + "yaw_rate:\n  r/q: 1\nacceleration: {}\n", "yaw_rate.r/q", 4, "unknown term");
  expect_error(head + "yaw_rate:\n  steer: fast\nacceleration: {}\n", "yaw_rate.steer", 4, "finite number");
  expect_error(head + "yaw_rate: {}\nacceleration: {}\ncolour: red\n", "colour", 5, "unknown key");
  expect_error(head + "acceleration: {}\n", "yaw_rate", 0, "missing");
  expect_error("version: 1\nyaw_rate: {}\nacceleration: {}\n", "format", 0, "missing");
  expect_error(head + "min_speed_mps: -1\nyaw_rate: {}\nacceleration: {}\n", "min_speed_mps", 3, "0.1 .. 50");
  EXPECT_THROW(load_truck_model("/nonexistent/truck.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace milepost::control_ekf
