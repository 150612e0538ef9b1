// Per-frame errors and per-clip metrics: body-frame offsets, yaw wrap, thresholds, time
// alignment, NEES, availability.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "milepost/evaluation/clip_metrics.hpp"
#include "synthetic_truth.hpp"

namespace milepost::evaluation {
namespace {

using test::kT0;
using test::offset_estimate;
using test::Road;

constexpr double kRad = M_PI / 180.0;

std::vector<EstimateSample> offsets_along(const Road& road, double duration, double rate, double lon, double lat,
                                          double yaw) {
  std::vector<EstimateSample> out;
  const int n = static_cast<int>(std::lround(duration * rate));
  for (int i = 0; i <= n; ++i) out.push_back(offset_estimate(road.sample(i / rate), lon, lat, yaw));
  return out;
}

void expect_exact_offsets(const Road& road) {
  const TruthTrajectory truth(road.samples(10.0));
  const ClipEvaluation ev = evaluate_clip(truth, offsets_along(road, 10.0, 10.0, 0.31, -0.12, 0.2 * kRad), {});
  ASSERT_EQ(ev.frames.size(), 101u);
  for (const FrameError& f : ev.frames) {
    EXPECT_NEAR(f.longitudinal_m, 0.31, 1e-6);
    EXPECT_NEAR(f.lateral_m, -0.12, 1e-6);
    EXPECT_NEAR(f.vertical_m, 0.0, 1e-6);
    EXPECT_NEAR(f.yaw_rad, 0.2 * kRad, 1e-9);
  }
  const ClipMetrics& m = ev.metrics;
  EXPECT_NEAR(m.longitudinal.rmse, 0.31, 1e-6);
  EXPECT_NEAR(m.lateral.rmse, 0.12, 1e-6);
  EXPECT_NEAR(m.lateral.max_abs, 0.12, 1e-6);
  EXPECT_NEAR(m.lateral.mean, -0.12, 1e-6);
  EXPECT_NEAR(m.yaw.rmse, 0.2, 1e-6);  // deg
  EXPECT_NEAR(m.distance_m, road.speed * 10.0, 1e-6);
  EXPECT_NEAR(m.duration_s, 10.0, 1e-9);
  EXPECT_TRUE(m.passed);
}

TEST(FrameErrors, BodyFrameOffsetsOnAStraightRoadGiveExactLateralAndLongitudinal) {
  expect_exact_offsets(Road{});
}

TEST(FrameErrors, BodyFrameOffsetsOnACurveGiveExactLateralAndLongitudinal) {
  Road road;
  road.radius = 400.0;  // 250 m of a 400 m-radius left turn: the heading turns by 36 degrees
  road.heading = 2.9;
  expect_exact_offsets(road);
}

// Integrity: a failed frame is flagged by its status or by a 3-sigma (along the truth's body
// axes, whatever frame the covariance is in) that covers the error on every failing axis; a good
// frame only by its status.
TEST(FrameErrors, AFailedFrameIsFlaggedByItsStatusOrByA3SigmaThatCoversItsError) {
  Road road;
  road.heading = 1.1;  // the world covariance has to be turned onto the body axes
  const TruthSample t = road.sample(3.0);
  EstimateSample e = offset_estimate(t, 0.8, 0.05, 0.0);
  e.frame = CovarianceFrame::WorldPositionRightAttitude;
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(yaw_of(t.orientation)).toRotationMatrix();
  auto world_cov = [&](double lon_std, double lat_std) {
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    c.topLeftCorner<2, 2>() = r * Eigen::Vector2d(lon_std * lon_std, lat_std * lat_std).asDiagonal() * r.transpose();
    c(2, 2) = 1e-6;
    return c;
  };
  e.covariance = world_cov(0.3, 0.02);  // 3 sigma = 0.9 m along the road
  FrameError f = frame_error(t, e, {});
  ASSERT_TRUE(f.fails_longitudinal);
  EXPECT_NEAR(f.sigma_longitudinal_m, 0.3, 1e-9);
  EXPECT_NEAR(f.sigma_lateral_m, 0.02, 1e-9);
  EXPECT_TRUE(f.flagged());
  e.covariance = world_cov(0.02, 0.3);  // the same variance across the road covers nothing
  f = frame_error(t, e, {});
  EXPECT_FALSE(f.flagged());
  e.status = msg::STATUS_DEGRADED;
  EXPECT_TRUE(frame_error(t, e, {}).flagged());
  EstimateSample good = offset_estimate(t, 0.1, 0.05, 0.0);
  good.covariance = world_cov(0.02, 0.02);
  EXPECT_FALSE(frame_error(t, good, {}).flagged());
  good.status = msg::STATUS_LOST;
  EXPECT_TRUE(frame_error(t, good, {}).flagged());
}

// The clip counts them: failed frames flagged, good frames flagged (false alarms).
TEST(ClipMetrics, IntegrityCountsFlaggedFailedAndGoodFrames) {
  const Road road;
  const TruthTrajectory truth(road.samples(10.0));
  std::vector<EstimateSample> est = offsets_along(road, 9.9, 10.0, 0.0, 0.0, 0.0);  // 100 frames
  for (size_t i = 0; i < est.size(); ++i) {
    if (i < 10) est[i] = offset_estimate(road.sample(i / 10.0), 0.0, 0.5, 0.0);  // fail laterally
    if (i < 4) est[i].status = msg::STATUS_DEGRADED;  // 4 of the 10 flagged
    if (i >= 90) est[i].status = msg::STATUS_DEGRADED;  // 10 good frames flagged
  }
  const IntegrityMetrics m = evaluate_clip(truth, est, {}).metrics.integrity;
  EXPECT_EQ(m.failed, 10u);
  EXPECT_EQ(m.failed_flagged, 4u);
  EXPECT_EQ(m.good, 90u);
  EXPECT_EQ(m.good_flagged, 10u);
  EXPECT_NEAR(m.failed_flagged_share(), 0.4, 1e-12);
  EXPECT_NEAR(m.good_flagged_share(), 10.0 / 90.0, 1e-12);
}

TEST(FrameErrors, VerticalIsAlongTheTruthsUpAxisAndFailsNothing) {
  Road road;
  const TruthSample t = road.sample(1.0);
  const FrameError f = frame_error(t, offset_estimate(t, 0.0, 0.0, 0.0, 1.5), {});
  EXPECT_NEAR(f.vertical_m, 1.5, 1e-9);
  EXPECT_FALSE(f.fails());
}

TEST(FrameErrors, OnAGradeTheErrorsAreAlongThePitchedBodyAxes) {
  TruthSample t = Road{}.sample(2.0);
  // A 6% climb heading north-east, with 2 degrees of superelevation.
  t.orientation = Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(-std::atan(0.06), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(2.0 * kRad, Eigen::Vector3d::UnitX());
  const FrameError f = frame_error(t, offset_estimate(t, 0.3, -0.1, 0.1 * kRad, 0.2), {});
  EXPECT_NEAR(f.longitudinal_m, 0.3, 1e-9);
  EXPECT_NEAR(f.lateral_m, -0.1, 1e-9);
  EXPECT_NEAR(f.vertical_m, 0.2, 1e-9);
  EXPECT_NEAR(f.yaw_rad, 0.1 * kRad, 1e-5);  // heading of the pitched and rolled body x axis
  EXPECT_FALSE(f.fails());
}

TEST(FrameErrors, YawErrorWrapsAroundPlusMinusPi) {
  TruthSample t = Road{}.sample(0.0);
  t.orientation = Eigen::AngleAxisd(M_PI - 0.001, Eigen::Vector3d::UnitZ());
  EstimateSample e;
  e.stamp = t.stamp;
  e.position = t.position;
  e.orientation = Eigen::AngleAxisd(-M_PI + 0.001, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(frame_error(t, e, {}).yaw_rad, 0.002, 1e-12);
  std::swap(t.orientation, e.orientation);
  EXPECT_NEAR(frame_error(t, e, {}).yaw_rad, -0.002, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2 * M_PI, 1e-12);
}

TEST(FrameErrors, LateralThresholdEdges) {
  const TruthSample t = Road{}.sample(3.0);
  EXPECT_FALSE(frame_error(t, offset_estimate(t, 0.0, 0.1999), {}).fails());
  EXPECT_FALSE(frame_error(t, offset_estimate(t, 0.0, -0.1999), {}).fails());
  EXPECT_TRUE(frame_error(t, offset_estimate(t, 0.0, 0.2001), {}).fails_lateral);
  EXPECT_TRUE(frame_error(t, offset_estimate(t, 0.0, -0.2001), {}).fails_lateral);
}

TEST(FrameErrors, LongitudinalThresholdEdges) {
  const TruthSample t = Road{}.sample(3.0);
  EXPECT_FALSE(frame_error(t, offset_estimate(t, 0.4999, 0.0), {}).fails());
  EXPECT_TRUE(frame_error(t, offset_estimate(t, -0.5001, 0.0), {}).fails_longitudinal);
  EXPECT_FALSE(frame_error(t, offset_estimate(t, -0.5001, 0.0), {}).fails_lateral);
}

TEST(FrameErrors, YawThresholdEdges) {
  const TruthSample t = Road{}.sample(3.0);
  EXPECT_FALSE(frame_error(t, offset_estimate(t, 0.0, 0.0, 0.2999 * kRad), {}).fails());
  EXPECT_TRUE(frame_error(t, offset_estimate(t, 0.0, 0.0, -0.3001 * kRad), {}).fails_yaw);
}

TEST(FrameErrors, ThresholdsComeFromTheConfig) {
  const TruthSample t = Road{}.sample(3.0);
  Thresholds loose;
  loose.lateral_m = 0.3;
  EXPECT_TRUE(frame_error(t, offset_estimate(t, 0.0, 0.25), {}).fails());
  EXPECT_FALSE(frame_error(t, offset_estimate(t, 0.0, 0.25), loose).fails());
}

TEST(ClipMetrics, RmseMaxAndFailShareOfAKnownErrorSequence) {
  Road road;
  road.radius = 900.0;
  const TruthTrajectory truth(road.samples(10.0));
  std::vector<EstimateSample> est;
  // 100 frames: lateral alternating +0.1 / -0.05, one frame at 0.25 (fails), longitudinal 0.2.
  for (int i = 0; i < 100; ++i) {
    const double lat = i == 42 ? 0.25 : (i % 2 == 0 ? 0.1 : -0.05);
    est.push_back(offset_estimate(road.sample(i * 0.1), 0.2, lat, (i % 2 == 0 ? 0.1 : -0.1) * kRad));
  }
  const ClipMetrics m = evaluate_clip(truth, est, {}).metrics;
  ASSERT_EQ(m.frames, 100u);
  const double sum_sq = 49 * 0.01 + 50 * 0.0025 + 0.0625;
  EXPECT_NEAR(m.lateral.rmse, std::sqrt(sum_sq / 100), 1e-6);
  EXPECT_NEAR(m.lateral.max_abs, 0.25, 1e-6);
  EXPECT_NEAR(m.longitudinal.rmse, 0.2, 1e-6);
  EXPECT_NEAR(m.yaw.rmse, 0.1, 1e-6);
  EXPECT_NEAR(m.yaw.max_abs, 0.1, 1e-6);
  EXPECT_EQ(m.failed_frames, 1u);
  EXPECT_EQ(m.lateral.failed, 1u);
  EXPECT_EQ(m.longitudinal.failed, 0u);
  EXPECT_NEAR(m.fail_percent, 1.0, 1e-12);
  EXPECT_FALSE(m.passed);  // one failing frame fails the clip
}

TEST(ClipMetrics, EstimatesBetweenTruthSamplesAreComparedWithTheInterpolatedTruth) {
  Road road;
  road.yaw_rate_extra = 0.05;  // heading turns 0.5 mrad between 100 Hz samples
  const TruthTrajectory truth(road.samples(5.0, 100.0));
  std::vector<EstimateSample> est;
  // 10 Hz LiDAR poses stamped 3.7 ms after a truth sample, exact at their own stamps.
  for (int i = 0; i < 49; ++i) {
    const double t = 0.1 * i + 0.0037;
    est.push_back(offset_estimate(road.sample(t), 0.0, 0.0));
  }
  const ClipEvaluation ev = evaluate_clip(truth, est, {});
  ASSERT_EQ(ev.metrics.frames, 49u);
  EXPECT_LT(ev.metrics.lateral.max_abs, 1e-6);
  EXPECT_LT(ev.metrics.longitudinal.max_abs, 1e-6);
  EXPECT_LT(ev.metrics.yaw.max_abs, 1e-9);
  // Compared with the truth sample before the stamp instead, the longitudinal error would be 9 cm.
  EXPECT_NEAR(ev.frames[3].distance_m, road.speed * 0.3037, 1e-9);
}

TEST(ClipMetrics, EstimatesOutsideTheTruthAreExcludedAndCounted) {
  Road road;
  const TruthTrajectory truth(road.samples(2.0));
  std::vector<EstimateSample> est;
  for (int i = -5; i < 30; ++i) est.push_back(offset_estimate(road.sample(i * 0.1), 0.0, 0.0));
  EstimateSample dup = est[10];
  est.push_back(dup);
  EstimateSample nan = est[11];
  nan.position.x() = std::numeric_limits<double>::quiet_NaN();
  nan.stamp += 1000;
  est.push_back(nan);
  const ClipMetrics m = evaluate_clip(truth, est, {}).metrics;
  EXPECT_EQ(m.estimates, 37u);
  EXPECT_EQ(m.frames, 21u);  // 0.0 .. 2.0 s
  EXPECT_EQ(m.outside_truth, 14u);
  EXPECT_EQ(m.rejected, 2u);
}

TEST(ClipMetrics, FromFirstOkSkipsTheStartUpAndCountsIt) {
  Road road;
  const TruthTrajectory truth(road.samples(3.0));
  std::vector<EstimateSample> est;
  for (int i = 0; i <= 30; ++i) {
    // A start-up 5 m off and LOST for 1 s, then a good estimate; one DEGRADED later stays in.
    est.push_back(offset_estimate(road.sample(i * 0.1), i < 10 ? 5.0 : 0.0, 0.0));
    est.back().status = i < 10 ? msg::STATUS_LOST : i == 20 ? msg::STATUS_DEGRADED : msg::STATUS_OK;
  }
  EvaluationConfig c;
  c.from_first_ok = true;
  const ClipMetrics m = evaluate_clip(truth, est, c).metrics;
  EXPECT_EQ(m.before_first_ok, 10u);
  EXPECT_EQ(m.frames, 21u);
  EXPECT_NEAR(m.longitudinal.max_abs, 0.0, 1e-6);
  EXPECT_EQ(m.status.degraded, 1u);
  const ClipMetrics all = evaluate_clip(truth, est, {}).metrics;
  EXPECT_EQ(all.before_first_ok, 0u);
  EXPECT_EQ(all.frames, 31u);
  EXPECT_NEAR(all.longitudinal.max_abs, 5.0, 1e-6);
}

TEST(ClipMetrics, NoOverlapWithTheTruthIsAnInputError) {
  Road road;
  const TruthTrajectory truth(road.samples(2.0));
  std::vector<EstimateSample> est = {offset_estimate(road.sample(5.0), 0, 0)};
  EXPECT_THROW(evaluate_clip(truth, est, {}), InputError);
  const TruthTrajectory single({road.sample(0.0)});
  EXPECT_THROW(evaluate_clip(single, {offset_estimate(road.sample(0.0), 0, 0)}, {}), InputError);
}

TEST(ClipMetrics, AvailabilityIsTheShareOfOkFramesWithStatusCounts) {
  Road road;
  const TruthTrajectory truth(road.samples(10.0));
  std::vector<EstimateSample> est;
  for (int i = 0; i < 100; ++i) {
    EstimateSample e = offset_estimate(road.sample(i * 0.1), 0.0, 0.0);
    e.status = i < 70 ? msg::STATUS_OK : (i < 90 ? msg::STATUS_DEGRADED : msg::STATUS_LOST);
    est.push_back(e);
  }
  const ClipMetrics m = evaluate_clip(truth, est, {}).metrics;
  EXPECT_EQ(m.status.ok, 70u);
  EXPECT_EQ(m.status.degraded, 20u);
  EXPECT_EQ(m.status.lost, 10u);
  EXPECT_NEAR(m.availability, 0.7, 1e-12);
}

// An estimate whose error, in the convention of `frame`, is `d` (true minus estimated).
EstimateSample perturbed(const TruthSample& t, const Eigen::Vector3d& d, CovarianceFrame frame) {
  EstimateSample e;
  e.stamp = t.stamp;
  e.frame = frame;
  const Eigen::Quaterniond r_est = t.orientation * Eigen::Quaterniond(Eigen::AngleAxisd(-d.z(), Eigen::Vector3d::UnitZ()));
  e.orientation = r_est;
  const Eigen::Vector3d dp(d.x(), d.y(), 0.0);
  e.position = frame == CovarianceFrame::BodyRightPerturbation ? Eigen::Vector3d(t.position - r_est * dp)
                                                              : Eigen::Vector3d(t.position - dp);
  return e;
}

struct NeesRun {
  double mean = 0, expected = 0, within = 0;
  uint64_t frames = 0;
};

NeesRun nees_run(CovarianceFrame frame, double reported_scale, uint64_t seed) {
  Road road;
  road.radius = 700.0;
  const TruthTrajectory truth(road.samples(40.0));
  Eigen::Matrix3d p;
  p << 0.04 * 0.04, 0.3 * 0.04 * 0.02, 0.0,  //
      0.3 * 0.04 * 0.02, 0.02 * 0.02, 0.5 * 0.02 * 0.002,  //
      0.0, 0.5 * 0.02 * 0.002, 0.002 * 0.002;
  const Eigen::Matrix3d l = p.llt().matrixL();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::vector<EstimateSample> est;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d d = l * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    EstimateSample e = perturbed(road.sample(i * 0.01), d, frame);
    e.covariance = reported_scale * p;
    est.push_back(e);
  }
  const ClipMetrics m = evaluate_clip(truth, est, {}).metrics;
  return {m.nees.mean, m.nees.expected, m.nees.within_bound_share, m.nees.frames};
}

TEST(Nees, NoiseDrawnFromTheReportedCovarianceHasMeanNearDofInEveryFrame) {
  for (CovarianceFrame frame : {CovarianceFrame::BodyRightPerturbation, CovarianceFrame::WorldPositionRightAttitude,
                                CovarianceFrame::WorldHeading}) {
    const NeesRun r = nees_run(frame, 1.0, 7);
    EXPECT_EQ(r.frames, 4000u);
    EXPECT_DOUBLE_EQ(r.expected, 3.0);
    // The mean of 4000 chi-square(3) draws has a standard deviation of 0.039.
    EXPECT_NEAR(r.mean, 3.0, 0.16) << static_cast<int>(frame);
    // The share within the 95% bound: standard deviation 0.0034.
    EXPECT_NEAR(r.within, 0.95, 0.015) << static_cast<int>(frame);
  }
}

TEST(Nees, AnOverconfidentCovarianceShowsAsLargeNees) {
  const NeesRun r = nees_run(CovarianceFrame::BodyRightPerturbation, 0.25, 7);
  EXPECT_NEAR(r.mean, 12.0, 0.7);
  EXPECT_LT(r.within, 0.6);
}

TEST(Nees, OnlyReportedDimensionsCountAndNoCovarianceIsSkipped) {
  Road road;
  const TruthTrajectory truth(road.samples(1.0));
  const TruthSample t = road.sample(0.5);
  EstimateSample e = perturbed(t, {0.03, -0.04, 0.001}, CovarianceFrame::WorldPositionRightAttitude);
  e.covariance = Eigen::Vector3d(0.01, 0.04, 0.0).asDiagonal();  // no yaw variance reported
  const FrameError f = frame_error(t, e, {});
  EXPECT_EQ(f.nees_dof, 2);
  EXPECT_NEAR(f.nees, 0.03 * 0.03 / 0.01 + 0.04 * 0.04 / 0.04, 1e-9);

  e.covariance.setZero();
  const ClipMetrics m = evaluate_clip(truth, {e}, {}).metrics;
  EXPECT_EQ(m.nees.frames, 0u);
  EXPECT_EQ(m.nees.skipped, 1u);

  e.covariance << 1, 2, 0, 2, 1, 0, 0, 0, 1;  // not positive definite
  EXPECT_EQ(frame_error(t, e, {}).nees_dof, 0);
}

TEST(Estimates, EachMessageTypeGivesItsCovarianceBlock) {
  msg::LidarPose lp;
  for (size_t i = 0; i < 36; ++i) lp.covariance()[i] = static_cast<double>(i);
  lp.header().stamp().sec(1700000000);
  lp.header().stamp().nanosec(5);
  lp.pose().orientation().w(1.0);
  lp.status(msg::STATUS_DEGRADED);
  const EstimateSample a = from_message(lp);
  EXPECT_EQ(a.stamp, 1700000000000000005LL);
  EXPECT_EQ(a.status, msg::STATUS_DEGRADED);
  EXPECT_EQ(a.frame, CovarianceFrame::BodyRightPerturbation);
  EXPECT_EQ(a.covariance(0, 0), 0.0);
  EXPECT_EQ(a.covariance(1, 2), 1 * 6 + 5);   // (y, yaw)
  EXPECT_EQ(a.covariance(2, 2), 5 * 6 + 5);   // yaw

  msg::Pva pva;
  for (size_t i = 0; i < 81; ++i) pva.covariance()[i] = static_cast<double>(i);
  pva.pose().orientation().w(1.0);
  const EstimateSample b = from_message(pva);
  EXPECT_EQ(b.frame, CovarianceFrame::WorldPositionRightAttitude);
  EXPECT_EQ(b.covariance(0, 2), 0 * 9 + 8);
  EXPECT_EQ(b.covariance(2, 2), 8 * 9 + 8);
  EXPECT_EQ(b.status, msg::STATUS_OK);

  msg::LocalizationOutput out;
  for (size_t i = 0; i < 36; ++i) out.covariance()[i] = static_cast<double>(i);
  out.pose().orientation().w(1.0);
  out.status(msg::STATUS_LOST);
  const EstimateSample c = from_message(out);
  EXPECT_EQ(c.frame, CovarianceFrame::WorldHeading);
  EXPECT_EQ(c.covariance(2, 2), 3 * 6 + 3);  // psi
  EXPECT_EQ(c.covariance(1, 0), 1 * 6 + 0);
  EXPECT_EQ(c.status, msg::STATUS_LOST);
}

}  // namespace
}  // namespace milepost::evaluation
