#include "milepost/common/track.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <vector>

namespace milepost::track {
namespace {

struct Sample {
  TimeNs t = 0;
  double value = 0.0;
};

const std::vector<Sample> kTrack = {{100, 1.0}, {200, 2.0}, {400, 4.0}};

TEST(Track, LocatesATimeBeforeAtBetweenAndAfterTheSamples) {
  EXPECT_EQ(locate(kTrack, 99).where, Where::Before);
  EXPECT_EQ(locate(std::vector<Sample>{}, 100).where, Where::Before);
  const Span after = locate(kTrack, 401);
  EXPECT_EQ(after.where, Where::After);
  EXPECT_EQ(after.lower, 2u);

  const Span first = locate(kTrack, 100);
  EXPECT_EQ(first.where, Where::Inside);
  EXPECT_TRUE(first.exact());
  EXPECT_EQ(first.upper, 0u);
  const Span last = locate(kTrack, 400);
  EXPECT_TRUE(last.exact());
  EXPECT_EQ(last.upper, 2u);

  const Span between = locate(kTrack, 250);
  EXPECT_EQ(between.where, Where::Inside);
  EXPECT_FALSE(between.exact());
  EXPECT_EQ(between.lower, 1u);
  EXPECT_EQ(between.upper, 2u);
  EXPECT_DOUBLE_EQ(between.fraction, 0.25);
  EXPECT_DOUBLE_EQ(lerp(kTrack[between.lower].value, kTrack[between.upper].value, between.fraction), 2.5);
}

TEST(Track, TakesAnyRandomAccessSequenceAndAnyStampField) {
  struct Stamped {
    TimeNs stamp = 0;
  };
  const std::deque<Stamped> samples = {{0}, {1000000000}};
  const Span span = locate(samples, 250000000, [](const Stamped& s) { return s.stamp; });
  EXPECT_EQ(span.where, Where::Inside);
  EXPECT_DOUBLE_EQ(span.fraction, 0.25);
}

// Stamps at UTM-era nanoseconds: the fraction comes from their difference, not from two doubles
// of 1.7e18 that cannot tell 1 ns apart.
TEST(Track, KeepsTheFractionExactAtLargeStamps) {
  const TimeNs t0 = 1700000000000000000LL;
  EXPECT_DOUBLE_EQ(fraction(t0, t0 + 4, t0 + 1), 0.25);
}

TEST(Track, SlerpsUnitQuaternionsToAUnitQuaternionBetweenThem) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond b(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond m = slerp(a, b, 0.25);
  EXPECT_NEAR(m.norm(), 1.0, 1e-15);
  EXPECT_NEAR(Eigen::AngleAxisd(m).angle(), 0.3, 1e-12);
  const Eigen::Vector3d p = lerp(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 8, -4), 0.25);
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(1, 2, -1)));
}

}  // namespace
}  // namespace milepost::track
