#include "milepost/mapping/intensity_cell.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace milepost::mapping {
namespace {

TEST(IntensityCellAccumulator, MatchesBruteForceMeanAndVariance) {
  std::mt19937 rng(3);
  for (size_t n : {2u, 17u, 1000u, 50000u}) {
    std::vector<double> values(n);
    for (double& v : values) v = std::uniform_real_distribution<double>(0.0, 255.0)(rng);
    IntensityCellAccumulator acc;
    for (double v : values) acc.add(v);
    double mean = 0.0;
    for (double v : values) mean += v;
    mean /= static_cast<double>(n);
    double var = 0.0;
    for (double v : values) var += (v - mean) * (v - mean);
    var /= static_cast<double>(n);
    EXPECT_EQ(acc.count(), n);
    EXPECT_LE(std::abs(acc.mean() - mean), 1e-9 * mean);
    EXPECT_LE(std::abs(acc.variance() - var), 1e-9 * var);
  }
}

TEST(IntensityCell, StoresQuantizedMeanAndStddev) {
  IntensityCellAccumulator acc;
  for (double v : {10.0, 20.0, 30.0, 40.0}) acc.add(v);
  const IntensityCell cell = make_intensity_cell({3, 4}, acc);
  EXPECT_EQ(cell.count, 4);
  EXPECT_NEAR(cell.mean(), 25.0, 0.5 / kIntensityQuantizationSteps);
  EXPECT_NEAR(cell.stddev(), std::sqrt(125.0), 0.5 / kIntensityQuantizationSteps);
  EXPECT_NEAR(cell.variance(), 125.0, 2.0 * std::sqrt(125.0) / kIntensityQuantizationSteps);
}

TEST(IntensityCell, QuantizationClampsToItsRange) {
  EXPECT_EQ(quantize_intensity(-3.0), 0);
  EXPECT_EQ(quantize_intensity(1000.0), 65535);
  EXPECT_EQ(quantize_intensity(1.0), 256);
  EXPECT_DOUBLE_EQ(dequantize_intensity(quantize_intensity(100.5)), 100.5);
}

TEST(IntensityCell, CountSaturates) {
  IntensityCellAccumulator acc;
  for (int i = 0; i < 70000; ++i) acc.add(5.0);
  EXPECT_EQ(make_intensity_cell({0, 0}, acc).count, 65535);
}

TEST(CellIndexOf, FloorsTowardsNegativeInfinity) {
  EXPECT_EQ(cell_index_of(0.124, -0.001, 0.125), (CellIndex{0, -1}));
  EXPECT_EQ(cell_index_of(63.99, 0.125, 0.125), (CellIndex{511, 1}));
}

}  // namespace
}  // namespace milepost::mapping
