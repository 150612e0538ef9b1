// The Control EKF: its model step and Jacobian, tracking data of its own model, heading wrap,
// rejection of bad input, what the output carries, the command delay, and the node's exits.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <random>
#include <string>

#include "milepost/common/time.hpp"
#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/messages.hpp"
#include <milepost/msg/eigen.hpp>

#include "tool_run.hpp"

namespace milepost::control_ekf {
namespace {

constexpr TimeNs kT0 = 1700000000LL * 1000000000LL;

msg::Header header(TimeNs t) {
  msg::Header h;
  h.stamp(to_msg_time(t));
  h.frame_id("utm");
  return h;
}

msg::VehicleCommand command(TimeNs t, double steer, double a_cmd) {
  msg::VehicleCommand c;
  c.header(header(t));
  c.steering_command(steer);
  c.acceleration_command(a_cmd);
  return c;
}

msg::Pva pva(TimeNs t, double x, double y, double speed, double heading, double z = 0.0, double roll = 0.0,
             double pitch = 0.0, double yaw_rate = 0.0) {
  msg::Pva p;
  p.header(header(t));
  p.pose().position().x(x);
  p.pose().position().y(y);
  p.pose().position().z(z);
  p.pose().orientation(msg::from_eigen(rpy_to_quaternion(roll, pitch, heading)));
  p.velocity().x(speed * std::cos(heading));
  p.velocity().y(speed * std::sin(heading));
  p.angular_velocity().z(yaw_rate);
  p.status(msg::STATUS_OK);
  return p;
}

const TruckModel kModel = TruckModel::paper(-40.0, -0.03, 2.0, 2.0);

TEST(ControlEkfModel, JacobianMatchesNumericalDifferentiation) {
  State x;
  x << 10.0, 20.0, 25.0, 0.7, 0.02, 0.3, 0.004;  // small x, y: the differences keep their digits
  const Inputs u{0.01, 0.5};
  Covariance F;
  InputJacobian G;
  propagate(kModel, x, u, 0.01, &F, &G);
  for (int j = 0; j < kStates; ++j) {
    const double h = 1e-6;
    State p = x, m = x;
    p[j] += h;
    m[j] -= h;
    const State d = (propagate(kModel, p, u, 0.01) - propagate(kModel, m, u, 0.01)) / (2 * h);
    for (int i = 0; i < kStates; ++i) EXPECT_NEAR(F(i, j), d[i], 1e-7) << i << "," << j;
  }
  for (int j = 0; j < 2; ++j) {
    Inputs p = u, m = u;
    (j == 0 ? p.steer : p.a_cmd) += 1e-6;
    (j == 0 ? m.steer : m.a_cmd) -= 1e-6;
    const State d = (propagate(kModel, x, p, 0.01) - propagate(kModel, x, m, 0.01)) / 2e-6;
    for (int i = 0; i < kStates; ++i) EXPECT_NEAR(G(i, j), d[i], 1e-7);
  }
}

// Drives the filter's own model with weaving steering and speed changes; the filter sees the
// commands and noisy position, speed, heading and yaw rate.
TEST(ControlEkf, TracksDataOfItsOwnModel) {
  ControlEkfConfig cfg;
  ControlEkf ekf(kModel, cfg);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  State truth;
  truth << 620000.0, 3460000.0, 25.0, 0.3, 0.0, 0.0, 0.0;
  double sq_r = 0.0, sq_pos = 0.0, sq_r_meas = 0.0;
  int count = 0;
  double prev_heading = truth[kPsi];
  for (int k = 0; k < 6000; ++k) {
    const TimeNs t = kT0 + static_cast<TimeNs>(k) * 10000000LL;
    const double s = k * 0.01;
    const Inputs u{0.01 * std::sin(0.5 * s), 0.5 * std::sin(0.1 * s)};
    if (k % 2 == 0) on_message(ekf, command(t, u.steer, u.a_cmd));
    const double heading = truth[kPsi] + 0.001 * n(rng);
    ASSERT_TRUE(on_message(ekf, pva(t, truth[kX] + 0.03 * n(rng), truth[kY] + 0.03 * n(rng), truth[kV] + 0.02 * n(rng),
                                heading, 0.0, 0.0, 0.0, truth[kR] + 0.001 * n(rng))));
    if (k > 500) {
      sq_r += std::pow(ekf.state()[kR] - truth[kR], 2);
      sq_pos += std::pow(ekf.state()[kX] - truth[kX], 2) + std::pow(ekf.state()[kY] - truth[kY], 2);
      sq_r_meas += std::pow(wrap_angle(heading - prev_heading) / 0.01 - truth[kR], 2);
      ++count;
    }
    prev_heading = heading;
    truth = propagate(kModel, truth, u, 0.01);
  }
  const double r_rms = std::sqrt(sq_r / count);
  EXPECT_LT(r_rms, 0.002);                                // the weave reaches about 0.01 rad/s
  EXPECT_LT(r_rms, 0.05 * std::sqrt(sq_r_meas / count));  // far below differentiating the heading
  EXPECT_LT(std::sqrt(sq_pos / count), 0.04);
}

// The ESKF's error changes over seconds, not from sample to sample: here a Gauss-Markov error
// of 5 s (0.05 m, 0.01 m/s, 0.03 deg) that the samples report in their covariance. Averaging a
// hundred samples a second does not reduce it; the published covariance must still cover it.
// A filter that took the samples as independent measurements reported 1-2 cm and a NEES of 12-760
// on the benchmark's clips.
TEST(ControlEkf, ThePublishedCovarianceCoversTheEskfsSlowError) {
  ControlEkf ekf(kModel);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  State truth;
  truth << 620000.0, 3460000.0, 25.0, 0.3, 0.0, 0.0, 0.0;
  const double tau = 5.0, dt = 0.01, phi = std::exp(-dt / tau), w = std::sqrt(1.0 - phi * phi);
  const double sp = 0.05, sv = 0.01, sh = 0.03 * M_PI / 180.0;
  double ex = sp * n(rng), ey = sp * n(rng), ev = sv * n(rng), eh = sh * n(rng);
  double nees = 0.0, dev_sq = 0.0;
  int count = 0;
  for (int k = 0; k < 30000; ++k) {
    const TimeNs t = kT0 + static_cast<TimeNs>(k) * 10000000LL;
    const Inputs u{0.01 * std::sin(0.5 * k * dt), 0.5 * std::sin(0.1 * k * dt)};
    if (k % 2 == 0) on_message(ekf, command(t, u.steer, u.a_cmd));
    ex = phi * ex + w * sp * n(rng), ey = phi * ey + w * sp * n(rng);
    ev = phi * ev + w * sv * n(rng), eh = phi * eh + w * sh * n(rng);
    const double heading = truth[kPsi] + eh;
    msg::Pva p = pva(t, truth[kX] + ex, truth[kY] + ey, truth[kV] + ev, heading, 0.0, 0.0, 0.0,
                     truth[kR] + 0.0005 * n(rng));
    p.covariance()[0] = p.covariance()[10] = sp * sp;
    const double c = std::cos(heading), s = std::sin(heading);
    p.covariance()[3 * 9 + 3] = sv * sv * c * c;
    p.covariance()[3 * 9 + 4] = p.covariance()[4 * 9 + 3] = sv * sv * c * s;
    p.covariance()[4 * 9 + 4] = sv * sv * s * s;
    p.covariance()[80] = sh * sh;
    ASSERT_TRUE(on_message(ekf, p));
    if (k > 500) {
      const OutputCovariance C = ekf.published_covariance();
      Eigen::Matrix3d c3;
      c3 << C(kX, kX), C(kX, kY), C(kX, kPsi), C(kY, kX), C(kY, kY), C(kY, kPsi), C(kPsi, kX), C(kPsi, kY),
          C(kPsi, kPsi);
      const Eigen::Vector3d e(ekf.state()[kX] - truth[kX], ekf.state()[kY] - truth[kY],
                              wrap_angle(ekf.state()[kPsi] - truth[kPsi]));
      nees += e.dot(c3.ldlt().solve(e));
      dev_sq += std::pow(ekf.state()[kX] - p.pose().position().x(), 2) +
                std::pow(ekf.state()[kY] - p.pose().position().y(), 2);
      ++count;
    }
    truth = propagate(kModel, truth, u, dt);
  }
  const double nees_per_dof = nees / count / 3.0;
  EXPECT_GT(nees_per_dof, 0.5) << nees_per_dof;
  EXPECT_LT(nees_per_dof, 2.0) << nees_per_dof;
  // It stays on the ESKF: within 1 cm RMS while the ESKF itself is 5 cm off (its speed and
  // heading errors here do not fit its position's, so the truck model cannot follow it exactly).
  EXPECT_LT(std::sqrt(dev_sq / count), 0.01) << std::sqrt(dev_sq / count);
}

// A loaded truck's course is not its body's yaw: here 0.5 deg of sideslip in a steady curve. The
// filter moves along psi + beta and measures beta by the ESKF velocity's direction, so its
// position stays on the ESKF's and its heading on the yaw.
TEST(ControlEkf, ItMovesAlongTheCourseNotTheBody) {
  ControlEkf ekf(TruckModel::paper(-40.0, 0.0, 2.0, 2.0));
  const double v = 25.0, r = 0.02, beta = 0.5 * M_PI / 180.0, dt = 0.01;
  double x = 620000.0, y = 3460000.0, psi = 0.2;
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const TimeNs t = kT0 + static_cast<TimeNs>(k) * 10000000LL;
    if (k % 2 == 0) on_message(ekf, command(t, r * 40.0 / v / 2.0, 0.0));  // r_dot = 0 at this r
    msg::Pva p = pva(t, x, y, v, psi, 0.0, 0.0, 0.0, r);
    p.velocity().x(v * std::cos(psi + beta));
    p.velocity().y(v * std::sin(psi + beta));
    ASSERT_TRUE(on_message(ekf, p));
    if (k > 200) worst = std::max(worst, std::hypot(ekf.state()[kX] - x, ekf.state()[kY] - y));
    x += v * std::cos(psi + beta + 0.5 * r * dt) * dt;
    y += v * std::sin(psi + beta + 0.5 * r * dt) * dt;
    psi += r * dt;
  }
  EXPECT_NEAR(ekf.state()[kBeta], beta, 2e-4);
  EXPECT_NEAR(wrap_angle(ekf.state()[kPsi] - (psi - r * dt)), 0.0, 1e-4);
  EXPECT_LT(worst, 0.002);
}

// The published covariance is the ESKF's plus deviation_covariance_scale times the filter's own;
// the factor changes no estimate and no covariance the filter runs on.
TEST(ControlEkf, TheDeviationScaleMultipliesOnlyTheFiltersShareOfThePublishedCovariance) {
  ControlEkfConfig whole, scaled;
  whole.deviation_covariance_scale = 1.0;
  scaled.deviation_covariance_scale = 0.06;
  ControlEkf a(kModel, whole), b(kModel, scaled);
  const double v = 25.0, r = 0.01, dt = 0.01;
  double x = 620000.0, y = 3460000.0, psi = 0.2;
  msg::Pva p;
  for (int k = 0; k < 500; ++k) {
    const TimeNs t = kT0 + static_cast<TimeNs>(k) * 10000000LL;
    if (k % 2 == 0) {
      on_message(a, command(t, 0.002 * std::sin(0.3 * k * dt), 0.1));
      on_message(b, command(t, 0.002 * std::sin(0.3 * k * dt), 0.1));
    }
    p = pva(t, x, y, v, psi, 0.0, 0.0, 0.0, r);
    p.covariance()[0] = p.covariance()[10] = 0.01 * 0.01;
    p.covariance()[80] = 1e-8;
    ASSERT_TRUE(on_message(a, p));
    ASSERT_TRUE(on_message(b, p));
    x += v * std::cos(psi) * dt;
    y += v * std::sin(psi) * dt;
    psi += r * dt;
  }
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.covariance(), b.covariance());
  const OutputCovariance ca = a.published_covariance(), cb = b.published_covariance();
  const OutputCovariance own = a.covariance().topLeftCorner<6, 6>();
  EXPECT_LT((ca - own - (cb - 0.06 * own)).norm(), 1e-12);  // the same ESKF share in both
  EXPECT_NEAR(cb(kPsi, kPsi), 0.06 * own(kPsi, kPsi) + 1e-8, 1e-13);
  EXPECT_GT(own(kPsi, kPsi), 0.0);
}

TEST(ControlEkf, HeadingAcrossPlusMinusPiStaysContinuous) {
  ControlEkfConfig cfg;
  ControlEkf ekf(TruckModel::paper(-40.0, 0.0, 2.0, 2.0), cfg);
  // Driving west, turning left at 0.05 rad/s across the +-pi seam.
  double psi = M_PI - 0.05, x = 0, y = 0;
  for (int k = 0; k < 300; ++k) {
    const TimeNs t = kT0 + static_cast<TimeNs>(k) * 10000000LL;
    if (k % 2 == 0) on_message(ekf, command(t, 0.05 * 40.0 / 20.0 / 2.0, 0.0));
    on_message(ekf, pva(t, x, y, 20.0, wrap_angle(psi), 0.0, 0.0, 0.0, 0.05));
    if (k > 50) {
      EXPECT_NEAR(ekf.state()[kR], 0.05, 0.01) << k;
    }
    EXPECT_NEAR(wrap_angle(ekf.state()[kPsi] - psi), 0.0, 0.01) << k;
    x += 20.0 * std::cos(psi) * 0.01;
    y += 20.0 * std::sin(psi) * 0.01;
    psi += 0.05 * 0.01;
  }
  EXPECT_LT(std::abs(ekf.state()[kPsi]), M_PI + 1e-12);
}

TEST(ControlEkf, RejectsOutOfOrderDuplicateAndNonFiniteInput) {
  ControlEkf ekf(kModel);
  EXPECT_TRUE(on_message(ekf, command(kT0, 0.0, 0.0)));
  EXPECT_FALSE(on_message(ekf, command(kT0, 0.0, 0.0)));
  EXPECT_FALSE(on_message(ekf, command(kT0 + 1000, NAN, 0.0)));
  EXPECT_TRUE(on_message(ekf, pva(kT0 + 10000000, 0, 0, 20, 0)));
  EXPECT_FALSE(on_message(ekf, pva(kT0 + 10000000, 0, 0, 20, 0)));
  EXPECT_FALSE(on_message(ekf, pva(kT0 + 5000000, 0, 0, 20, 0)));
  EXPECT_FALSE(on_message(ekf, pva(kT0 + 20000000, NAN, 0, 20, 0)));
  EXPECT_EQ(ekf.counters().commands, 1u);
  EXPECT_EQ(ekf.counters().commands_rejected, 2u);
  EXPECT_EQ(ekf.counters().measurements, 1u);
  EXPECT_EQ(ekf.counters().measurements_rejected, 3u);
  EXPECT_EQ(ekf.time(), kT0 + 10000000);
}

TEST(ControlEkf, OutputCarriesHeightRollPitchFromTheEskfAndItsOwnState) {
  ControlEkf ekf(kModel);
  msg::LocalizationOutput out;
  EXPECT_FALSE(output_message(ekf, &out));
  on_message(ekf, command(kT0, 0.0, 0.0));
  on_message(ekf, pva(kT0, 620000.0, 3460000.0, 20.0, 1.0, 181.5, 0.02, -0.01));
  on_message(ekf, pva(kT0 + 10000000, 620000.2 * 1.0, 3460000.0, 20.0, 1.0, 181.6, 0.03, -0.02));
  ASSERT_TRUE(output_message(ekf, &out));
  EXPECT_DOUBLE_EQ(out.pose().position().z(), 181.6);
  msg::Quaternion q = out.pose().orientation();
  double roll, pitch, yaw;
  quaternion_to_rpy(msg::to_eigen(q), &roll, &pitch, &yaw);
  EXPECT_NEAR(roll, 0.03, 1e-12);
  EXPECT_NEAR(pitch, -0.02, 1e-12);
  EXPECT_NEAR(yaw, ekf.state()[kPsi], 1e-12);
  EXPECT_DOUBLE_EQ(out.heading(), ekf.state()[kPsi]);
  EXPECT_DOUBLE_EQ(out.yaw_rate(), ekf.state()[kR]);
  EXPECT_EQ(out.header().stamp().nanosec(), 10000000u);
  EXPECT_EQ(out.header().seq(), 1u);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(out.covariance()[i * 6 + j], out.covariance()[j * 6 + i]);
    EXPECT_GT(out.covariance()[i * 7], 0.0);
  }
  EXPECT_EQ(out.status(), msg::STATUS_OK);
}

TEST(ControlEkf, WithoutRecentCommandsTheOutputIsDegraded) {
  ControlEkfConfig cfg;
  cfg.command_timeout_s = 0.2;
  ControlEkf ekf(kModel, cfg);
  on_message(ekf, command(kT0, 0.0, 0.0));
  on_message(ekf, pva(kT0 + 100000000, 0, 0, 20, 0));
  msg::LocalizationOutput out;
  output_message(ekf, &out);
  EXPECT_EQ(out.status(), msg::STATUS_OK);
  on_message(ekf, pva(kT0 + 300000000, 4, 0, 20, 0));
  output_message(ekf, &out);
  EXPECT_EQ(out.status(), msg::STATUS_DEGRADED);
  EXPECT_EQ(out.reason(), msg::REASON_MEASUREMENT_TIMEOUT);
}

TEST(ControlEkf, CommandActsOnlyAfterTheModelsDelay) {
  TruckModel m = kModel;
  m.command_delay_s = 0.1;
  ControlEkfConfig cfg;
  cfg.yaw_rate_sigma_radps = 0.0;  // r from the model alone: the ESKF samples here do not turn
  ControlEkf ekf(m, cfg);
  on_message(ekf, command(kT0, 0.0, 0.0));
  on_message(ekf, pva(kT0, 0, 0, 20, 0));
  on_message(ekf, command(kT0 + 10000000, 0.05, 0.0));
  on_message(ekf, pva(kT0 + 100000000, 2.0, 0, 20, 0));  // 0.09 s after the step: not yet acting
  const double before = ekf.state()[kR];
  EXPECT_NEAR(before, 0.0, 1e-6);
  on_message(ekf, pva(kT0 + 200000000, 4.0, 0, 20, 0));
  EXPECT_GT(ekf.state()[kR], before + 0.005);
}

TEST(ControlEkf, LargeJumpOfTheEskfReinitializes) {
  ControlEkf ekf(kModel);
  on_message(ekf, pva(kT0, 0, 0, 20, 0));
  on_message(ekf, pva(kT0 + 10000000, 50.0, 0, 20, 0));
  EXPECT_EQ(ekf.counters().resets, 1u);
  EXPECT_DOUBLE_EQ(ekf.state()[kX], 50.0);
}

// The ESKF reaching OK after its unconfirmed start moves its state: the filter starts over from
// it, the yaw rate included. The rate the model integrated meanwhile (here started from a 0.2
// rad/s ESKF sample of the start) would turn the heading by 0.1 deg per 10 ms after the reset.
TEST(ControlEkf, AResetWhenTheEskfReachesOkTakesItsYawRate) {
  ControlEkfConfig cfg;
  ControlEkf ekf(kModel, cfg);
  msg::Pva start = pva(kT0, 0, 0, 20, 0);
  start.status(msg::STATUS_DEGRADED);
  start.angular_velocity().z(0.2);
  on_message(ekf, start);
  EXPECT_NEAR(ekf.state()[kR], 0.2, 1e-9);
  msg::Pva ok = pva(kT0 + 10000000, 0.2, 0, 20, 0);
  ok.angular_velocity().z(0.001);
  on_message(ekf, ok);
  EXPECT_EQ(ekf.counters().resets, 1u);
  EXPECT_NEAR(ekf.state()[kR], 0.001, 1e-9);
  EXPECT_NEAR(ekf.state()[kPsi], 0.0, 1e-9);
}

// The tool's exit code.
int run(const std::string& args) { return test_tools::run_tool("milepost-control-ekf", args).code; }

TEST(ControlEkfNode, HelpExitsZeroAndAMissingOrBadModelExitsTwo) {
  EXPECT_EQ(run("--help"), 0);
  EXPECT_EQ(run(""), 2);  // no model_file
  EXPECT_EQ(run("--set model_file=/nonexistent.yaml"), 2);
  EXPECT_EQ(run("--set filter.max_step_s=5"), 2);
  EXPECT_EQ(run(std::string("--set model_file=") + MILEPOST_CONTROL_EKF_MODELS_DIR +
                "/sim_truck.yaml --print-config"),
            0);
}

}  // namespace
}  // namespace milepost::control_ekf
