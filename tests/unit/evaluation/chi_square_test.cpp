// The chi-square distribution behind the NEES bounds.
#include <gtest/gtest.h>

#include <cmath>

#include "milepost/common/chi_square.hpp"

namespace milepost::evaluation {
namespace {

TEST(ChiSquare, QuantilesMatchTheTables) {
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.95, 2), 5.991465, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.95, 3), 7.814728, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.99, 3), 11.344867, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.05, 3), 0.351846, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.95, 30), 43.772972, 1e-4);
}

TEST(ChiSquare, TwoDofCdfIsOneMinusExp) {
  for (double x : {0.1, 1.0, 3.0, 10.0, 40.0}) EXPECT_NEAR(chi_square_cdf(x, 2), 1.0 - std::exp(-x / 2), 1e-12);
}

TEST(ChiSquare, QuantileInvertsTheCdf) {
  for (double dof : {1.0, 2.0, 3.0, 6.0}) {
    for (double p : {0.01, 0.5, 0.95, 0.999}) EXPECT_NEAR(chi_square_cdf(chi_square_quantile(p, dof), dof), p, 1e-10);
  }
}

}  // namespace
}  // namespace milepost::evaluation
