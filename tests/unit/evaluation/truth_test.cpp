// Truth trajectory: interpolation at arbitrary stamps, coverage, rejected samples.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "milepost/evaluation/clip_metrics.hpp"
#include "milepost/evaluation/truth.hpp"
#include "synthetic_truth.hpp"

namespace milepost::evaluation {
namespace {

using test::kT0;
using test::Road;

TEST(TruthTrajectory, InterpolatesPositionLinearlyAtUtmScale) {
  Road road;
  const TruthTrajectory truth(road.samples(1.0, 10.0));
  // 30 ms after the 0.2 s sample: 30% of the way to the next one.
  const TruthLookup l = truth.at(kT0 + from_seconds(0.23));
  ASSERT_EQ(l.coverage, TruthCoverage::Inside);
  const Eigen::Vector3d expected = road.position(0.23);  // straight, constant speed: linear is exact
  EXPECT_NEAR(l.sample.position.x(), expected.x(), 1e-7);
  EXPECT_NEAR(l.sample.position.y(), expected.y(), 1e-7);
  EXPECT_NEAR(l.sample.odometer, road.speed * 0.23, 1e-9);
  EXPECT_EQ(l.sample.stamp, kT0 + from_seconds(0.23));
}

TEST(TruthTrajectory, SlerpsAttitudeBetweenSamples) {
  Road road;
  road.yaw_rate_extra = 0.4;  // 0.04 rad between 10 Hz samples
  const TruthTrajectory truth(road.samples(1.0, 10.0));
  const TruthLookup l = truth.at(kT0 + from_seconds(0.575));
  ASSERT_EQ(l.coverage, TruthCoverage::Inside);
  EXPECT_NEAR(yaw_of(l.sample.orientation), road.yaw(0.575), 1e-12);
}

TEST(TruthTrajectory, SlerpTakesTheShortWayAcrossPlusMinusPi) {
  TruthSample a, b;
  a.stamp = kT0;
  a.orientation = Eigen::AngleAxisd(M_PI - 0.01, Eigen::Vector3d::UnitZ());
  b.stamp = kT0 + from_seconds(0.01);
  b.orientation = Eigen::AngleAxisd(-M_PI + 0.01, Eigen::Vector3d::UnitZ());
  const TruthTrajectory truth({a, b});
  const TruthLookup l = truth.at(kT0 + from_seconds(0.005));
  ASSERT_EQ(l.coverage, TruthCoverage::Inside);
  EXPECT_NEAR(std::fabs(yaw_of(l.sample.orientation)), M_PI, 1e-9);
}

TEST(TruthTrajectory, StampsBeforeOrAfterTheSpanAreOutside) {
  const TruthTrajectory truth(Road{}.samples(1.0));
  EXPECT_EQ(truth.at(kT0 - 1).coverage, TruthCoverage::Outside);
  EXPECT_EQ(truth.at(kT0 + from_seconds(1.0) + 1).coverage, TruthCoverage::Outside);
  EXPECT_EQ(truth.at(kT0).coverage, TruthCoverage::Inside);
  EXPECT_EQ(truth.at(kT0 + from_seconds(1.0)).coverage, TruthCoverage::Inside);
}

TEST(TruthTrajectory, StampsInsideAGapLongerThanAllowedAreNotInterpolated) {
  std::vector<TruthSample> s = Road{}.samples(2.0, 10.0);
  s.erase(s.begin() + 5, s.begin() + 15);  // 0.5 s .. 1.4 s missing: a 1.1 s gap
  const TruthTrajectory truth(s, from_seconds(0.5));
  EXPECT_EQ(truth.at(kT0 + from_seconds(1.0)).coverage, TruthCoverage::Gap);
  EXPECT_EQ(truth.at(kT0 + from_seconds(0.35)).coverage, TruthCoverage::Inside);
  const TruthTrajectory lenient(s, from_seconds(2.0));
  EXPECT_EQ(lenient.at(kT0 + from_seconds(1.0)).coverage, TruthCoverage::Inside);
}

TEST(TruthTrajectory, SortsAndRejectsDuplicateAndNonFiniteSamples) {
  Road road;
  std::vector<TruthSample> s = road.samples(1.0, 10.0);  // 11 samples
  std::swap(s[2], s[7]);
  s.push_back(s[3]);  // duplicate stamp
  TruthSample bad = road.sample(0.05);
  bad.position.x() = std::numeric_limits<double>::quiet_NaN();
  s.push_back(bad);
  TruthSample zero_q = road.sample(0.15);
  zero_q.orientation.coeffs().setZero();
  s.push_back(zero_q);
  const TruthTrajectory truth(s);
  EXPECT_EQ(truth.samples().size(), 11u);
  EXPECT_EQ(truth.rejected(), 3u);
  for (size_t i = 1; i < truth.samples().size(); ++i) {
    EXPECT_LT(truth.samples()[i - 1].stamp, truth.samples()[i].stamp);
  }
}

}  // namespace
}  // namespace milepost::evaluation
