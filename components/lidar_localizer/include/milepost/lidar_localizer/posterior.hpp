#pragma once
// From the two cost volumes to a pose with honest uncertainty (DESIGN.md section 4, step 5):
// probabilities proportional to exp(-L / T), the weighted mean and covariance of the hypothesis
// offsets, each likelihood's marginals for diagnostics, and a status a downstream filter can trust.
#include <milepost/msg/Common.h>

#include "milepost/common/status.hpp"
#include "milepost/lidar_localizer/pose_grid.hpp"
#include "milepost/lidar_localizer/pose_scoring.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace milepost::lidar_localizer {

enum class Mode { Fused, NdtOnly, IntensityOnly };
const char* mode_name(Mode mode);
bool parse_mode(const std::string& text, Mode* mode);  // "fused", "ndt-only", "intensity-only"

// The status is the graph's (idl/Common.idl LocalizationStatus; status_name in common/status.hpp).
using Status = msg::LocalizationStatus;
enum class Reason { None, TooFewPoints, OutOfMap, FlatDistribution, MultiModal, LikelihoodsDisagree };
const char* reason_name(Reason r);

struct PosteriorConfig {
  // T = temperature_per_point * points used: the costs of neighbouring points are correlated (the
  // same map error seen by many), so the plain product of per-point likelihoods is overconfident.
  // Calibrated on simulated clips so that the reported covariance matches the error (NEES).
  double ndt_temperature_per_point = 0.05;
  double intensity_temperature_per_point = 0.05;
  // The posterior's spread (or, across the road and in yaw on an axis sharper than a grid step,
  // its curvature) is the shape of the uncertainty; these variance factors (longitudinal,
  // lateral, yaw) make its size match the error of the refined pose (pooled per-axis NEES near 1
  // over ten seed-1 and seed-2 clips of every category of the 1000 m catalog).
  double covariance_scale_longitudinal = 0.2;
  double covariance_scale_lateral = 0.07;
  double covariance_scale_yaw = 0.035;
  // Standard deviation floor, as a fraction of the grid step: a posterior concentrated on one
  // hypothesis still knows the pose only to about the grid's resolution (the refinement resolves
  // it below the step). Where the variance is the curvature's, its own floor.
  double resolution_floor = 0.05;
  double curvature_resolution_floor = 0.02;
  // On an axis sharper than a grid step, the grid's spread says more about where the peak fell
  // between two hypotheses than about its width (a peak on a hypothesis: near 0; between two:
  // half a step). There the variance is the curvature's: step^2 over the second difference of
  // the energy at the peak (a Gaussian's, at any width), its correlations kept. The spread over
  // the grid put urban's lateral error (1.3 mm RMS) and highway's (4.5 mm) under one 5.3 mm
  // standard deviation; the curvature's factors per category are within 0.6-1.4x of the pooled
  // ones across the road and in yaw. Along the road the likelihood is often a row of peaks (the
  // dashes' period, a sign's posts), whose spread the grid holds and the peak's curvature does
  // not: with the curvature there too, the ESKF followed the lone peaks, longitudinal RMSE 0.029
  // m on typical highway instead of 0.025 and 0.051 m on terrain instead of 0.033.
  bool curvature_variance_longitudinal = false;
  bool curvature_variance_lateral = true;
  bool curvature_variance_yaw = true;
  // A likelihood that fits worse than usual (mean cost per point above its nominal level: the
  // place changed since mapping, e.g. mown grass for NDT, new paint for intensity) is tempered by
  // (mean / nominal)^power, so the fusion leans on the one that still fits. Nominal levels are the
  // typical-highway means of the simulated catalog.
  double ndt_nominal_cost_per_point = 3.5;
  double intensity_nominal_cost_per_point = 2.0;
  double misfit_tempering_power = 2.0;
  uint32_t min_ndt_points = 300;
  uint32_t min_intensity_points = 1000;
  // More points off the map at the best hypothesis: out of map (LOST when both likelihoods of the
  // fusion are, DEGRADED when one is).
  double max_unmatched_fraction = 0.7;
  double flat_fraction = 0.4;             // std above this fraction of the half range: flat
  // What an uninformative axis reports: a likelihood about as flat over the window as a uniform
  // one (spread above this fraction of the half range; uniform: 0.58) says nothing about where
  // in (or beyond) the window the pose lies, and its spread over the grid (cut off by the window,
  // centred on the prior) would hand the prior back to the filter as a measurement. So it reports
  // the flat_*_std below, no correlation, and the grid's centre. A flat axis below this keeps
  // its uncalibrated spread over the grid, the least its error can be. The default is the flat
  // threshold itself: at 0.5, poses with a spread of 0.4-0.5 of the half range (the window's cut
  // of a likelihood wider than it) went to the ESKF as 0.45 m measurements at the prior, ten a
  // second, and on urban_9 held a start 2 m ahead for the whole clip.
  double uninformative_fraction = 0.4;
  // The fusion is flat on an axis where neither likelihood informs (both spreads above the
  // uninformative fraction) and its own peak lies inside the grid (a peak on the edge is a mode
  // beyond the window, for the grid's growth to find): status DEGRADED, spread uncalibrated.
  // Two such likelihoods multiply into a spread just below the threshold, and the calibration
  // then shrank it to a confident 0.23 m beside a drifting prior: on occlusion_1 seed 1 such
  // poses, OK through a 9 s occlusion, kept the ESKF at OK while it drifted 0.8 m, with 23 % of
  // its failed frames flagged.
  bool fused_needs_an_informative_likelihood = true;
  double flat_longitudinal_std_m = 5.0;
  double flat_lateral_std_m = 5.0;
  double flat_yaw_std_deg = 5.0;
  // The estimate on an axis whose spread is below one grid step is the vertex of the parabola
  // through the energies of the peak and its two neighbours (sub-grid), not the weighted mean,
  // which snaps a sharp posterior to the nearest hypotheses.
  bool subgrid_peak = true;
  // The estimate on a peaked axis is the mean over the peak's neighbourhood: a box around the best
  // hypothesis of this many of its local standard deviations (at least 3 steps) per axis. Over the
  // whole grid, the floor of a bounded likelihood (hypotheses every point fits about as badly),
  // centred on the grid's centre, would pull the mean back toward the prior. 0: the whole grid.
  double peak_window_sigmas = 4.0;
  double disagreement_chi2 = 16.27;       // chi-square(3) at 0.999 between the two likelihoods' means
  // The means it compares are of the grid, neither refined below its step: their errors hold the
  // grid's resolution, which the reported covariance (of the refined pose) no longer does. The
  // test weighs them with a calibration of its own, the one its threshold was set with.
  double disagreement_scale_longitudinal = 0.4;
  double disagreement_scale_lateral = 0.5;
  double disagreement_scale_yaw = 0.13;
  double disagreement_resolution_floor = 0.1;
  double secondary_mode_ratio = 0.3;      // a separate local maximum this likely vs the peak: multi-modal
  double secondary_mode_distance = 3.0;   // in grid steps (Chebyshev), to count as separate

  template <typename S>
  static void describe(S& s) {
    using C = PosteriorConfig;
    s.field("ndt_temperature_per_point", &C::ndt_temperature_per_point, "NDT temperature per point used").range(1e-6, 1e3);
    s.field("intensity_temperature_per_point", &C::intensity_temperature_per_point, "intensity temperature per point used").range(1e-6, 1e3);
    s.field("covariance_scale_longitudinal", &C::covariance_scale_longitudinal, "variance factor along x").range(1e-4, 1e4);
    s.field("covariance_scale_lateral", &C::covariance_scale_lateral, "variance factor along y").range(1e-4, 1e4);
    s.field("covariance_scale_yaw", &C::covariance_scale_yaw, "variance factor in yaw").range(1e-4, 1e4);
    s.field("resolution_floor", &C::resolution_floor, "std floor as a fraction of the grid step").range(0.0, 1.0);
    s.field("curvature_resolution_floor", &C::curvature_resolution_floor,
            "std floor as a fraction of the grid step where the variance is the curvature's").range(0.0, 1.0);
    s.field("curvature_variance_longitudinal", &C::curvature_variance_longitudinal,
            "along x on an axis sharper than a step, the variance from the energy's curvature at the peak");
    s.field("curvature_variance_lateral", &C::curvature_variance_lateral,
            "along y on an axis sharper than a step, the variance from the energy's curvature at the peak");
    s.field("curvature_variance_yaw", &C::curvature_variance_yaw,
            "in yaw on an axis sharper than a step, the variance from the energy's curvature at the peak");
    s.field("ndt_nominal_cost_per_point", &C::ndt_nominal_cost_per_point, "typical NDT cost per point at the best pose").range(0.01, 1000.0);
    s.field("intensity_nominal_cost_per_point", &C::intensity_nominal_cost_per_point, "typical intensity cost per point at the best pose").range(0.01, 1000.0);
    s.field("misfit_tempering_power", &C::misfit_tempering_power, "tempering exponent of a worse-than-usual fit (0: off)").range(0.0, 10.0);
    s.field("min_ndt_points", &C::min_ndt_points, "fewer NDT points: LOST").range(0u, 100000u);
    s.field("min_intensity_points", &C::min_intensity_points, "fewer intensity points: LOST").range(0u, 1000000u);
    s.field("max_unmatched_fraction", &C::max_unmatched_fraction, "share of points off the map beyond which a likelihood is out of map").range(0.0, 1.0);
    s.field("flat_fraction", &C::flat_fraction, "std over half range beyond which a distribution is flat").range(0.01, 1.0);
    s.field("uninformative_fraction", &C::uninformative_fraction,
            "std over half range beyond which an axis says nothing (reports flat_*_std)").range(0.01, 1.0);
    s.field("fused_needs_an_informative_likelihood", &C::fused_needs_an_informative_likelihood,
            "the fusion is flat on an axis where neither likelihood informs");
    s.field("flat_longitudinal_std_m", &C::flat_longitudinal_std_m, "std a flat longitudinal axis reports, m").range(0.01, 1e4);
    s.field("flat_lateral_std_m", &C::flat_lateral_std_m, "std a flat lateral axis reports, m").range(0.01, 1e4);
    s.field("flat_yaw_std_deg", &C::flat_yaw_std_deg, "std a flat yaw axis reports, deg").range(0.01, 180.0);
    s.field("subgrid_peak", &C::subgrid_peak, "estimate a sharp axis at the parabola vertex through the peak, below the grid step");
    s.field("peak_window_sigmas", &C::peak_window_sigmas,
            "the estimate is the mean within this many local stds of the peak (0: over the whole grid)").range(0.0, 100.0);
    s.field("disagreement_chi2", &C::disagreement_chi2, "chi-square between the likelihoods beyond which they disagree").range(0.1, 1e4);
    s.field("disagreement_scale_longitudinal", &C::disagreement_scale_longitudinal,
            "variance factor along x of the means the disagreement test compares").range(1e-4, 1e4);
    s.field("disagreement_scale_lateral", &C::disagreement_scale_lateral,
            "variance factor along y of the means the disagreement test compares").range(1e-4, 1e4);
    s.field("disagreement_scale_yaw", &C::disagreement_scale_yaw,
            "variance factor in yaw of the means the disagreement test compares").range(1e-4, 1e4);
    s.field("disagreement_resolution_floor", &C::disagreement_resolution_floor,
            "std floor of those means as a fraction of the grid step").range(0.0, 1.0);
    s.field("secondary_mode_ratio", &C::secondary_mode_ratio, "second peak / first peak for multi-modal").range(0.0, 1.0);
    s.field("secondary_mode_distance", &C::secondary_mode_distance, "grid steps between peaks for multi-modal").range(1.0, 100.0);
  }
};

// One likelihood's (or the fusion's) distribution over the grid.
struct Distribution {
  std::vector<double> p;  // normalized, grid order
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        // (longitudinal m, lateral m, yaw rad) offsets
  // The reported offsets: the mean, or on an axis sharper than a grid step the sub-grid vertex at
  // the peak (subgrid_peak), or 0 (the centre) on an uninformative axis.
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  // Of the estimate: the calibrated spread (or, on a sharp axis, curvature) with its resolution
  // floor; on a flat axis its uncalibrated spread; on an uninformative one the flat_*_std
  // (uncorrelated).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // Of the mean, for the test of two likelihoods' agreement (PosteriorConfig::disagreement_*).
  Eigen::Matrix3d comparison_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d spread = Eigen::Vector3d::Zero();      // per axis std over the grid, uncalibrated
  size_t best = 0;
  double peak_probability = 0.0;
  double effective_samples = 0.0;  // 1 / sum p^2
  double best_cost = 0.0, worst_cost = 0.0;
  std::vector<float> lon_pdf, lat_pdf, yaw_pdf;
  bool flat = false;                              // some axis is flat
  bool flat_axis[3] = {false, false, false};      // longitudinal, lateral, yaw
  bool uninformative_axis[3] = {false, false, false};  // flat as a uniform: reports flat_*_std
  bool multi_modal = false;
};

// exp(-(cost - min) / temperature), normalized; the statistics above.
Distribution distribution(const PoseGrid& grid, const std::vector<double>& cost, double temperature,
                          const PosteriorConfig& config);
// The same for a sum of two costs with their temperatures (the fusion); an axis of
// `flat_unless_edge_peaked` counts as flat whatever its spread, unless its marginal peaks on the
// grid's first or last hypothesis.
Distribution distribution(const PoseGrid& grid, const std::vector<double>& cost_a, double temperature_a,
                          const std::vector<double>& cost_b, double temperature_b, const PosteriorConfig& config,
                          const std::array<bool, 3>& flat_unless_edge_peaked = {false, false, false});
// Per axis (longitudinal, lateral, yaw): the hypothesis index where the marginal peaks.
std::array<size_t, 3> marginal_peaks(const Distribution& d);

struct Posterior {
  Distribution ndt, intensity, fused;
  enum class Source { Fused, Ndt, Intensity };
  Source source = Source::Fused;  // the distribution the pose comes from
  const Distribution& chosen() const {
    return source == Source::Ndt ? ndt : source == Source::Intensity ? intensity : fused;
  }
  Status status = msg::STATUS_OK;
  Reason reason = Reason::None;
  double disagreement = 0.0;  // chi-square distance between the two likelihoods' means
  double ndt_misfit = 1.0, intensity_misfit = 1.0;  // mean best cost per point / nominal
  double ndt_temperature = 1.0, intensity_temperature = 1.0;  // what the costs were divided by
};

struct PointCounts {
  uint32_t ndt = 0, intensity = 0;                  // points used
  uint32_t ndt_unmatched = 0, intensity_unmatched = 0;  // at the fused best hypothesis
};

// The temperatures decide() divides the costs by: temperature_per_point times the points used,
// tempered by a worse-than-usual fit of the volume's best hypothesis.
struct Temperatures {
  double ndt = 1.0, intensity = 1.0;
  double ndt_misfit = 1.0, intensity_misfit = 1.0;
};
Temperatures temperatures(const CostVolume& costs, const PointCounts& counts, const PosteriorConfig& config);

// The decision of DESIGN.md section 4 in the chosen mode: fused multiplies the likelihoods, so a flat
// one contributes little by itself; when both are confident and disagree, the pose comes from the
// one that fits better (with equal fits, the one nearer the prior, the grid's centre, in its own
// uncertainty), the status says so, and its covariance grows by the outer product of the gap to
// the other's estimate (so it covers both).
Posterior decide(const PoseGrid& grid, const CostVolume& costs, const PointCounts& counts, Mode mode,
                 const PosteriorConfig& config);

}  // namespace milepost::lidar_localizer
