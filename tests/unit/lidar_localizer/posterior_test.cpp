// The posterior against plain sums over the grid, and the decisions of DESIGN.md section 4 on cost
// volumes of known shape: flat, two-peaked, a fooled likelihood beside a confident one.
#include "milepost/lidar_localizer/posterior.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace milepost::lidar_localizer {
namespace {

constexpr double kDeg = M_PI / 180.0;

PoseGrid default_grid() { return PoseGrid(PoseGridConfig{}, Eigen::Vector2d::Zero(), 0.0); }

// cost(lon, lat, yaw) at every hypothesis, in grid order.
std::vector<double> costs(const PoseGrid& g, const std::function<double(double, double, double)>& f) {
  std::vector<double> c(g.size());
  for (int k = 0; k < g.n_yaw(); ++k) {
    for (int a = 0; a < g.n_lon(); ++a) {
      for (int b = 0; b < g.n_lat(); ++b) c[g.index(k, a, b)] = f(g.lon_offset(a), g.lat_offset(b), g.yaw_offset(k));
    }
  }
  return c;
}

// n points at `per_point` each at the peak (lon0, lat0, yaw0), rising by `depth` temperatures at
// 0.1 m (or lon_scale_m along the road), 0.1 m and 0.1 deg from it: a likelihood as peaked as a
// highway scan's.
std::function<double(double, double, double)> peak(uint32_t n, double per_point, double lon0, double lat0, double yaw0,
                                                   double temperature, double depth = 1.0, double lon_scale_m = 0.1) {
  return [=](double lon, double lat, double yaw) {
    const double u = (lon - lon0) / lon_scale_m, v = (lat - lat0) / 0.1, w = (yaw - yaw0) / (0.1 * kDeg);
    return n * per_point + depth * temperature * (u * u + v * v + w * w);
  };
}

TEST(Posterior, ADistributionIsThePlainSumOverTheGrid) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> noise(0.0, 2.0);
  const double T = 40.0;
  const auto shape = peak(1000, 3.0, 0.2, -0.1, 0.1 * kDeg, T, 0.3);
  const std::vector<double> c = costs(g, [&](double lon, double lat, double yaw) { return shape(lon, lat, yaw) + noise(rng); });
  const Distribution d = distribution(g, c, T, config);
  ASSERT_FALSE(d.flat);

  // Reference: weights, mean and covariance by direct sums in long double.
  const double c_min = *std::min_element(c.begin(), c.end());
  long double z = 0.0L;
  for (double v : c) z += std::exp(-(v - c_min) / T);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<double> lon_pdf(g.n_lon(), 0.0);
  for (int k = 0; k < g.n_yaw(); ++k) {
    for (int a = 0; a < g.n_lon(); ++a) {
      for (int b = 0; b < g.n_lat(); ++b) {
        const double p = static_cast<double>(std::exp(-(c[g.index(k, a, b)] - c_min) / T) / z);
        EXPECT_NEAR(d.p[g.index(k, a, b)], p, 1e-12);
        mean += p * Eigen::Vector3d(g.lon_offset(a), g.lat_offset(b), g.yaw_offset(k));
        lon_pdf[a] += p;
      }
    }
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t h = 0; h < g.size(); ++h) {
    const auto [k, a, b] = g.indices(h);
    const Eigen::Vector3d o = Eigen::Vector3d(g.lon_offset(a), g.lat_offset(b), g.yaw_offset(k)) - mean;
    cov += d.p[h] * o * o.transpose();
  }
  const Eigen::Vector3d s(config.covariance_scale_longitudinal, config.covariance_scale_lateral, config.covariance_scale_yaw);
  const Eigen::Vector3d floor = config.resolution_floor * Eigen::Vector3d(g.lon_step(), g.lat_step(), g.yaw_step());
  Eigen::Matrix3d expected = s.cwiseSqrt().asDiagonal() * cov * s.cwiseSqrt().asDiagonal();
  expected.diagonal() += floor.cwiseProduct(floor);

  EXPECT_LT((d.mean - mean).norm(), 1e-12);
  EXPECT_LT((d.covariance - expected).norm(), 1e-12 * expected.norm());
  for (int a = 0; a < g.n_lon(); ++a) EXPECT_NEAR(d.lon_pdf[a], lon_pdf[a], 1e-6);
  EXPECT_NEAR(d.mean.x(), 0.2, 0.03);
  EXPECT_NEAR(d.mean.y(), -0.1, 0.03);
  EXPECT_EQ(d.best_cost, c_min);
}

// A peak sharper than a grid step: the grid's spread across the road is near 0 when the peak
// sits on a hypothesis and half a step when it falls between two, whatever its width; the
// reported variance is the curvature's, the width's in both cases. A broad axis keeps the grid's.
TEST(Posterior, APeakSharperThanAStepReportsTheVarianceOfItsCurvature) {
  const PoseGrid g = default_grid();
  PosteriorConfig config;
  ASSERT_TRUE(config.curvature_variance_lateral && config.curvature_variance_yaw);
  ASSERT_FALSE(config.curvature_variance_longitudinal);
  const double T = 10.0;
  const double sigma_lon = 3.0 * g.lon_step(), sigma_lat = 0.2 * g.lat_step(), sigma_yaw = 0.3 * g.yaw_step();
  // A Gaussian peak at (0, lat0, the 10th yaw hypothesis).
  auto peak_costs = [&](double lat0) {
    const double yaw0 = g.yaw_offset(9);
    return costs(g, [&](double lon, double lat, double yaw) {
      const double u = lon / sigma_lon, v = (lat - lat0) / sigma_lat, w = (yaw - yaw0) / sigma_yaw;
      return 500.0 + 0.5 * T * (u * u + v * v + w * w);
    });
  };
  Eigen::Vector2d spread_lat;
  for (const int between : {0, 1}) {
    const Distribution d = distribution(g, peak_costs(g.lat_offset(12) + 0.5 * between * g.lat_step()), T, config);
    ASSERT_FALSE(d.flat);
    spread_lat[between] = d.spread.y();
    const Eigen::Vector3d floor = Eigen::Vector3d(config.resolution_floor * g.lon_step(),
                                                  config.curvature_resolution_floor * g.lat_step(),
                                                  config.curvature_resolution_floor * g.yaw_step());
    EXPECT_NEAR(d.covariance(1, 1), config.covariance_scale_lateral * sigma_lat * sigma_lat + floor.y() * floor.y(),
                1e-9 * sigma_lat * sigma_lat);
    EXPECT_NEAR(d.covariance(2, 2), config.covariance_scale_yaw * sigma_yaw * sigma_yaw + floor.z() * floor.z(),
                1e-9 * sigma_yaw * sigma_yaw);
    EXPECT_NEAR(d.covariance(0, 0),
                config.covariance_scale_longitudinal * d.spread.x() * d.spread.x() + floor.x() * floor.x(), 1e-12);
    EXPECT_GT(d.spread.x(), g.lon_step());
  }
  EXPECT_LT(spread_lat[0], 0.05 * g.lat_step());
  EXPECT_GT(spread_lat[1], 0.45 * g.lat_step());
  // Without it, the variance across the road follows where the peak fell.
  config.curvature_variance_lateral = false;
  const Distribution d = distribution(g, peak_costs(g.lat_offset(12)), T, config);
  EXPECT_LT(d.covariance(1, 1) - std::pow(config.resolution_floor * g.lat_step(), 2),
            0.01 * config.covariance_scale_lateral * sigma_lat * sigma_lat);
}

TEST(Posterior, AFlatAxisSaysNothingAndReportsTheCentreWithItsFlatStd) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  // Flat in yaw only: peaked in longitudinal and lateral.
  const double T = 50.0;
  const std::vector<double> c = costs(g, [&](double lon, double lat, double) {
    const double u = lon / 0.1, v = lat / 0.1;
    return 3000.0 + T * (u * u + v * v);
  });
  const Distribution d = distribution(g, c, T, config);
  EXPECT_TRUE(d.flat);
  EXPECT_TRUE(d.flat_axis[2]);
  EXPECT_TRUE(d.uninformative_axis[2]);
  EXPECT_FALSE(d.flat_axis[0] || d.flat_axis[1]);
  // The yaw spread over the grid is the grid's own (uniform over +-0.5 deg, endpoints included);
  // what the axis reports is the configured no-information std, uncorrelated, at the centre.
  double uniform = 0.0;
  for (int k = 0; k < g.n_yaw(); ++k) uniform += g.yaw_offset(k) * g.yaw_offset(k) / g.n_yaw();
  EXPECT_NEAR(d.spread[2], std::sqrt(uniform), 1e-9);
  EXPECT_NEAR(std::sqrt(d.covariance(2, 2)), config.flat_yaw_std_deg * kDeg, 1e-12);
  EXPECT_EQ(d.covariance(0, 2), 0.0);
  EXPECT_EQ(d.covariance(1, 2), 0.0);
  EXPECT_EQ(d.estimate.z(), 0.0);
  const Distribution peaked = distribution(g, costs(g, peak(1000, 3.0, 0.0, 0.0, 0.0, T)), T, config);
  EXPECT_FALSE(peaked.flat);
  EXPECT_NEAR(d.covariance(0, 0), peaked.covariance(0, 0), 1e-12);

  // In the decision: DEGRADED, flat.
  const CostVolume both{c, c};
  const Posterior post = decide(g, both, PointCounts{1000, 1000, 0, 0}, Mode::Fused, config);
  EXPECT_EQ(post.status, msg::STATUS_DEGRADED);
  EXPECT_EQ(post.reason, Reason::FlatDistribution);
}

// A posterior sharper than the grid's step: the weighted mean snaps towards the nearest
// hypothesis, the estimate is the parabola's vertex through the peak and its neighbours.
TEST(Posterior, ASharpPeakBetweenHypothesesIsEstimatedBelowTheGridStep) {
  const PoseGrid g = default_grid();
  PosteriorConfig config;
  const double T = 10.0;
  // A quadratic energy with its minimum a third of a step from the nearest hypotheses, 20
  // temperatures deep at one step: almost all the mass on one hypothesis.
  const double lon0 = g.lon_offset(10) + g.lon_step() / 3.0, lat0 = g.lat_offset(9) - g.lat_step() / 4.0;
  const double yaw0 = g.yaw_offset(11) + 0.4 * g.yaw_step();
  const std::vector<double> c = costs(g, [&](double lon, double lat, double yaw) {
    const double u = (lon - lon0) / g.lon_step(), v = (lat - lat0) / g.lat_step(), w = (yaw - yaw0) / g.yaw_step();
    return 1000.0 + 20.0 * T * (u * u + v * v + w * w);
  });
  const Distribution d = distribution(g, c, T, config);
  ASSERT_FALSE(d.flat);
  EXPECT_NEAR(d.estimate.x(), lon0, 1e-9);
  EXPECT_NEAR(d.estimate.y(), lat0, 1e-9);
  EXPECT_NEAR(d.estimate.z(), yaw0, 1e-12);
  EXPECT_GT(std::abs(d.mean.x() - lon0), 0.2 * g.lon_step()) << "the weighted mean snaps to the hypotheses";
  config.subgrid_peak = false;
  const Distribution snapped = distribution(g, c, T, config);
  EXPECT_LT((snapped.estimate - snapped.mean).norm(), 1e-12) << "without a floor the peak's neighbourhood holds all the mass";
}

// A bounded likelihood has a floor: hypotheses every point fits about as badly. Its mass, spread
// over the whole grid and so centred on the grid's centre (the prior), pulls the weighted mean
// back toward the prior; the estimate is the mean over the peak's neighbourhood.
TEST(Posterior, TheFloorOfABoundedLikelihoodDoesNotPullTheEstimateToTheCentre) {
  const PoseGrid g = default_grid();
  PosteriorConfig config;
  config.subgrid_peak = false;  // the peak spans a few hypotheses: its mean, not a vertex
  const double T = 10.0;
  const double lon0 = 0.6, lat0 = -0.25, yaw0 = 0.2 * M_PI / 180.0;
  const std::vector<double> c = costs(g, [&](double lon, double lat, double yaw) {
    const double u = (lon - lon0) / g.lon_step(), v = (lat - lat0) / g.lat_step(), w = (yaw - yaw0) / g.yaw_step();
    return 1000.0 + T * std::min(0.5 * (u * u + v * v + w * w), 8.0);
  });
  const Distribution d = distribution(g, c, T, config);
  ASSERT_FALSE(d.flat_axis[0] || d.flat_axis[1] || d.flat_axis[2]);
  EXPECT_NEAR(d.estimate.x(), lon0, 0.05 * g.lon_step());
  EXPECT_NEAR(d.estimate.y(), lat0, 0.05 * g.lat_step());
  EXPECT_NEAR(d.estimate.z(), yaw0, 0.05 * g.yaw_step());
  EXPECT_GT(std::abs(d.mean.x() - lon0), 0.5 * g.lon_step()) << "the mean over the whole grid leans on its centre";
  config.peak_window_sigmas = 0.0;
  EXPECT_LT((distribution(g, c, T, config).estimate - d.mean).norm(), 1e-12);
}

TEST(Posterior, TwoSeparatedPeaksAreMultiModal) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  const double T = 50.0;
  const auto a = peak(1000, 3.0, -0.3, 0.0, 0.0, T, 3.0), b = peak(1000, 3.0, 0.3, 0.0, 0.0, T, 3.0);
  const std::vector<double> two = costs(g, [&](double lon, double lat, double yaw) {
    return std::min(a(lon, lat, yaw), b(lon, lat, yaw) + 0.2 * T);
  });
  const std::vector<double> one = costs(g, a);
  EXPECT_TRUE(distribution(g, two, T, config).multi_modal);
  EXPECT_FALSE(distribution(g, one, T, config).multi_modal);
  const Posterior post = decide(g, CostVolume{two, two}, PointCounts{1000, 1000, 0, 0}, Mode::NdtOnly, config);
  EXPECT_EQ(post.status, msg::STATUS_DEGRADED);
  EXPECT_EQ(post.reason, Reason::MultiModal);
}

// A flat likelihood (the intensity on a homogeneous new surface) beside a confident one: the
// product follows the confident one, and that is no disagreement.
TEST(Posterior, BesideAFlatLikelihoodTheFusionFollowsTheConfidentOne) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  const uint32_t n_ndt = 5000, n_int = 30000;
  const double t_ndt = config.ndt_temperature_per_point * n_ndt;
  const CostVolume c{costs(g, peak(n_ndt, config.ndt_nominal_cost_per_point, 0.3, -0.15, 0.2 * kDeg, t_ndt, 2.0)),
                     std::vector<double>(g.size(), n_int * config.intensity_nominal_cost_per_point)};
  const Posterior post = decide(g, c, PointCounts{n_ndt, n_int, 0, 0}, Mode::Fused, config);
  EXPECT_TRUE(post.intensity.flat);
  EXPECT_FALSE(post.ndt.flat);
  EXPECT_EQ(post.source, Posterior::Source::Fused);
  EXPECT_NE(post.reason, Reason::LikelihoodsDisagree);
  EXPECT_LT((post.fused.mean - post.ndt.mean).norm(), 1e-9);
  EXPECT_NEAR(post.fused.mean.x(), 0.3, 0.02);
  EXPECT_NEAR(post.fused.mean.z(), 0.2 * kDeg, 0.02 * kDeg);
}

// Two likelihoods that each say nothing along the road (spread above the uninformative fraction of
// the half range) multiply into a spread just below it: the fusion is flat there too (DEGRADED,
// its spread uncalibrated), not a confident pose beside the prior.
TEST(Posterior, WhereNeitherLikelihoodInformsTheFusionIsFlatToo) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  const uint32_t n = 1000;
  const double t = config.ndt_temperature_per_point * n;
  // Each 0.7 m wide along the road, peaked across it and in yaw.
  const CostVolume c{costs(g, peak(n, config.ndt_nominal_cost_per_point, 0.0, 0.0, 0.0, t, 1.0, 0.7)),
                     costs(g, peak(n, config.intensity_nominal_cost_per_point, 0.0, 0.0, 0.0, t, 1.0, 0.7))};
  const PointCounts counts{n, n, 0, 0};
  PosteriorConfig off = config;
  off.fused_needs_an_informative_likelihood = false;
  const Posterior before = decide(g, c, counts, Mode::Fused, off);
  ASSERT_TRUE(before.ndt.uninformative_axis[0] && before.intensity.uninformative_axis[0]);
  ASSERT_FALSE(before.fused.flat_axis[0]) << "spread " << before.fused.spread.x();
  EXPECT_EQ(before.status, msg::STATUS_OK);

  const Posterior post = decide(g, c, counts, Mode::Fused, config);
  EXPECT_TRUE(post.fused.flat_axis[0]);
  EXPECT_FALSE(post.fused.flat_axis[1] || post.fused.flat_axis[2]);
  EXPECT_EQ(post.status, msg::STATUS_DEGRADED);
  EXPECT_EQ(post.reason, Reason::FlatDistribution);
  const double floor = config.resolution_floor * g.lon_step();
  EXPECT_NEAR(post.fused.covariance(0, 0), post.fused.spread.x() * post.fused.spread.x() + floor * floor, 1e-12);
  EXPECT_GT(post.fused.covariance(0, 0), before.fused.covariance(0, 0) * 2.0);
  // The other axes are as before.
  EXPECT_NEAR(post.fused.covariance(1, 1), before.fused.covariance(1, 1), 1e-15);
  EXPECT_NEAR(post.fused.estimate.y(), before.fused.estimate.y(), 1e-12);
}

// Two confident likelihoods 0.8 m apart laterally: the one that fits worse than usual (here the
// intensity, as on repainted lanes; then the NDT, as on mown grass) is the fooled one.
TEST(Posterior, WhenConfidentLikelihoodsDisagreeTheBetterFitDecides) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  const uint32_t n_ndt = 5000, n_int = 30000;
  for (const bool intensity_fooled : {true, false}) {
    const double ndt_fit = intensity_fooled ? 1.0 : 1.6, int_fit = intensity_fooled ? 1.6 : 1.0;
    // Peaks deep enough to stay confident after the worse fit's tempering (1.6^2).
    const double t_ndt = config.ndt_temperature_per_point * n_ndt * ndt_fit * ndt_fit;
    const double t_int = config.intensity_temperature_per_point * n_int * int_fit * int_fit;
    const CostVolume c{costs(g, peak(n_ndt, ndt_fit * config.ndt_nominal_cost_per_point, 0.0, 0.4, 0.0, t_ndt, 2.0)),
                       costs(g, peak(n_int, int_fit * config.intensity_nominal_cost_per_point, 0.0, -0.4, 0.0, t_int, 2.0))};
    const Posterior post = decide(g, c, PointCounts{n_ndt, n_int, 0, 0}, Mode::Fused, config);
    // The peaks lie between hypotheses, so the best costs sit a little above them.
    EXPECT_NEAR(post.ndt_misfit, ndt_fit, 0.05);
    EXPECT_NEAR(post.intensity_misfit, int_fit, 0.05);
    EXPECT_GT(post.disagreement, config.disagreement_chi2);
    EXPECT_EQ(post.status, msg::STATUS_DEGRADED);
    EXPECT_EQ(post.reason, Reason::LikelihoodsDisagree) << reason_name(post.reason);
    EXPECT_EQ(post.source, intensity_fooled ? Posterior::Source::Ndt : Posterior::Source::Intensity);
    EXPECT_NEAR(post.chosen().mean.y(), intensity_fooled ? 0.4 : -0.4, 0.02);
    // Its lateral std covers the other's answer 0.8 m away.
    EXPECT_GT(std::sqrt(post.chosen().covariance(1, 1)), 0.75);
  }
}

// Most points off the map: with both likelihoods off, the scan lies beyond the map (LOST); with
// one off, in the fusion, the place changed (DEGRADED, the other carries the pose); a single
// likelihood off in its own mode is LOST.
TEST(Posterior, OneLikelihoodOffTheMapDegradesTheFusionAndBothLoseIt) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  const uint32_t n_ndt = 5000, n_int = 30000;
  const CostVolume c{costs(g, peak(n_ndt, config.ndt_nominal_cost_per_point, 0.0, 0.0, 0.0,
                                   config.ndt_temperature_per_point * n_ndt, 2.0)),
                     costs(g, peak(n_int, config.intensity_nominal_cost_per_point, 0.0, 0.0, 0.0,
                                   config.intensity_temperature_per_point * n_int, 2.0))};
  const uint32_t ndt_off = 4000, int_off = 25000;  // 80 % and 83 %, beyond max_unmatched_fraction
  EXPECT_EQ(decide(g, c, PointCounts{n_ndt, n_int, 0, 0}, Mode::Fused, config).status, msg::STATUS_OK);
  for (const PointCounts& counts : {PointCounts{n_ndt, n_int, ndt_off, 0}, PointCounts{n_ndt, n_int, 0, int_off}}) {
    const Posterior post = decide(g, c, counts, Mode::Fused, config);
    EXPECT_EQ(post.status, msg::STATUS_DEGRADED);
    EXPECT_EQ(post.reason, Reason::OutOfMap) << reason_name(post.reason);
    EXPECT_NEAR(post.chosen().estimate.y(), 0.0, 0.01);
  }
  const Posterior both = decide(g, c, PointCounts{n_ndt, n_int, ndt_off, int_off}, Mode::Fused, config);
  EXPECT_EQ(both.status, msg::STATUS_LOST);
  EXPECT_EQ(both.reason, Reason::OutOfMap) << reason_name(both.reason);
  EXPECT_EQ(decide(g, c, PointCounts{n_ndt, n_int, ndt_off, 0}, Mode::NdtOnly, config).status, msg::STATUS_LOST);
  EXPECT_EQ(decide(g, c, PointCounts{n_ndt, n_int, 0, int_off}, Mode::IntensityOnly, config).status, msg::STATUS_LOST);
  // The other likelihood's off-map points do not matter in a single mode.
  EXPECT_EQ(decide(g, c, PointCounts{n_ndt, n_int, 0, int_off}, Mode::NdtOnly, config).status, msg::STATUS_OK);
}

// The same shape fitting worse than the nominal level: tempered by (misfit)^2, so wider.
TEST(Posterior, AWorseFitIsTemperedWider) {
  const PoseGrid g = default_grid();
  const PosteriorConfig config;
  const uint32_t n = 5000;
  const double t = config.ndt_temperature_per_point * n;
  auto with_fit = [&](double fit) {
    const std::vector<double> c = costs(g, [&](double lon, double lat, double yaw) {
      return peak(n, config.ndt_nominal_cost_per_point, 0.0, 0.0, 0.0, t, 0.5)(lon, lat, yaw) +
             n * (fit - 1.0) * config.ndt_nominal_cost_per_point;
    });
    return decide(g, CostVolume{c, c}, PointCounts{n, n, 0, 0}, Mode::NdtOnly, config).ndt;
  };
  const Distribution good = with_fit(1.0), worse = with_fit(1.5);
  // Variance grows with the temperature, 1.5^2 times, until the grid's edge cuts it off.
  EXPECT_GT(worse.covariance(1, 1), 1.8 * good.covariance(1, 1));
  EXPECT_GT(good.peak_probability, 2.0 * worse.peak_probability);
}

}  // namespace
}  // namespace milepost::lidar_localizer
