#include "milepost/common/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace milepost {
namespace {

struct Moments {
  double std = 0.0;
  double lag1 = 0.0;  // autocorrelation at one step
};

Moments moments(const std::vector<double>& x) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double var = 0.0, cov = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    var += (x[i] - mean) * (x[i] - mean);
    if (i > 0) cov += (x[i] - mean) * (x[i - 1] - mean);
  }
  return {std::sqrt(var / static_cast<double>(x.size())), cov / var};
}

TEST(GaussianNoise, TheSameSeedGivesTheSameStreamAndTheStreamIsStandardNormal) {
  GaussianNoise a(42), b(42), c(43);
  std::vector<double> x;
  bool differs = false;
  for (int i = 0; i < 100000; ++i) {
    const double v = a.normal();
    EXPECT_EQ(v, b.normal());
    differs |= v != c.normal();
    x.push_back(v);
  }
  EXPECT_TRUE(differs);
  const Moments m = moments(x);
  EXPECT_NEAR(m.std, 1.0, 0.01);
  EXPECT_NEAR(m.lag1, 0.0, 0.01);
}

// Stationary std sigma and lag-1 autocorrelation exp(-dt / tau); white when tau is 0.
TEST(GaussMarkov, HasItsStationaryStdAndCorrelationTime) {
  const double sigma = 0.3, dt = 0.01;
  for (double tau : {0.0, 0.05, 0.5}) {
    GaussianNoise noise(7);
    GaussMarkov process(sigma, tau, dt, GaussMarkov::Start::Stationary);
    std::vector<double> x;
    for (int i = 0; i < 400000; ++i) x.push_back(process.step(noise));
    const Moments m = moments(x);
    const double rho = tau > 0.0 ? std::exp(-dt / tau) : 0.0;
    EXPECT_NEAR(m.std, sigma, 0.03 * sigma) << "tau " << tau;
    EXPECT_NEAR(m.lag1, rho, 0.01) << "tau " << tau;
  }
}

TEST(GaussMarkov, StartsAtZeroOrFromItsStationaryDistribution) {
  GaussianNoise a(1), b(1);
  GaussMarkov from_zero(1.0, 10.0, 0.01), stationary(1.0, 10.0, 0.01, GaussMarkov::Start::Stationary);
  const double first_zero = from_zero.step(a), first_stationary = stationary.step(b);
  // Both drew the same normal n: from zero the first value is drive * n = sqrt(1 - rho^2) n, from
  // the stationary distribution sigma * n.
  EXPECT_NEAR(first_zero, std::sqrt(1.0 - std::exp(-0.002)) * first_stationary, 1e-12);
  EXPECT_EQ(from_zero.value(), first_zero);
}

}  // namespace
}  // namespace milepost
