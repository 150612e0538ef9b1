#include "milepost/lidar_localizer/posterior.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace milepost::lidar_localizer {

const char* mode_name(Mode mode) {
  switch (mode) {
    case Mode::Fused: return "fused";
    case Mode::NdtOnly: return "ndt-only";
    case Mode::IntensityOnly: return "intensity-only";
  }
  return "?";
}

bool parse_mode(const std::string& text, Mode* mode) {
  for (Mode m : {Mode::Fused, Mode::NdtOnly, Mode::IntensityOnly}) {
    if (text == mode_name(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

const char* reason_name(Reason r) {
  switch (r) {
    case Reason::None: return "none";
    case Reason::TooFewPoints: return "too few points";
    case Reason::OutOfMap: return "out of map";
    case Reason::FlatDistribution: return "flat distribution";
    case Reason::MultiModal: return "multi-modal distribution";
    case Reason::LikelihoodsDisagree: return "likelihoods disagree";
  }
  return "?";
}

std::array<size_t, 3> marginal_peaks(const Distribution& d) {
  const std::vector<float>* pdfs[3] = {&d.lon_pdf, &d.lat_pdf, &d.yaw_pdf};
  std::array<size_t, 3> peak{0, 0, 0};
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<float>& pdf = *pdfs[axis];
    peak[axis] = static_cast<size_t>(std::max_element(pdf.begin(), pdf.end()) - pdf.begin());
  }
  return peak;
}

namespace {

// The mean over the box of hypotheses within `half[axis]` steps of the best one (clipped to the grid).
Eigen::Vector3d box_mean(const PoseGrid& grid, const std::vector<double>& p, size_t best, const int half[3],
                         Eigen::Vector3d* std_dev) {
  const auto [bk, ba, bb] = grid.indices(best);
  const int lo[3] = {std::max(0, ba - half[0]), std::max(0, bb - half[1]), std::max(0, bk - half[2])};
  const int hi[3] = {std::min(grid.n_lon() - 1, ba + half[0]), std::min(grid.n_lat() - 1, bb + half[1]),
                     std::min(grid.n_yaw() - 1, bk + half[2])};
  double w = 0.0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero(), m2 = Eigen::Vector3d::Zero();
  for (int k = lo[2]; k <= hi[2]; ++k) {
    for (int a = lo[0]; a <= hi[0]; ++a) {
      for (int b = lo[1]; b <= hi[1]; ++b) {
        const double q = p[grid.index(k, a, b)];
        const Eigen::Vector3d o(grid.lon_offset(a), grid.lat_offset(b), grid.yaw_offset(k));
        w += q;
        m += q * o;
        m2 += q * o.cwiseProduct(o);
      }
    }
  }
  if (!(w > 0.0)) return Eigen::Vector3d::Zero();
  m /= w;
  *std_dev = (m2 / w - m.cwiseProduct(m)).cwiseMax(0.0).cwiseSqrt();
  return m;
}

Distribution from_energy(const PoseGrid& grid, const std::vector<double>& energy, const std::vector<double>& cost,
                         const PosteriorConfig& config,
                         const std::array<bool, 3>& flat_unless_edge_peaked = {false, false, false}) {
  Distribution d;
  const size_t n = energy.size();
  d.p.resize(n);
  const double e_min = *std::min_element(energy.begin(), energy.end());
  double sum = 0.0;
  for (size_t h = 0; h < n; ++h) sum += d.p[h] = std::exp(-(energy[h] - e_min));
  double sum_sq = 0.0;
  d.lon_pdf.assign(grid.n_lon(), 0.0f);
  d.lat_pdf.assign(grid.n_lat(), 0.0f);
  d.yaw_pdf.assign(grid.n_yaw(), 0.0f);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k = 0; k < grid.n_yaw(); ++k) {
    for (int a = 0; a < grid.n_lon(); ++a) {
      for (int b = 0; b < grid.n_lat(); ++b) {
        const size_t h = grid.index(k, a, b);
        const double p = d.p[h] /= sum;
        sum_sq += p * p;
        mean += p * Eigen::Vector3d(grid.lon_offset(a), grid.lat_offset(b), grid.yaw_offset(k));
        d.lon_pdf[a] += static_cast<float>(p);
        d.lat_pdf[b] += static_cast<float>(p);
        d.yaw_pdf[k] += static_cast<float>(p);
      }
    }
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int k = 0; k < grid.n_yaw(); ++k) {
    for (int a = 0; a < grid.n_lon(); ++a) {
      for (int b = 0; b < grid.n_lat(); ++b) {
        const Eigen::Vector3d o = Eigen::Vector3d(grid.lon_offset(a), grid.lat_offset(b), grid.yaw_offset(k)) - mean;
        cov += d.p[grid.index(k, a, b)] * o * o.transpose();
      }
    }
  }
  // Flat: judged on the spread over the grid, before the calibration below shrinks it (a uniform
  // distribution's standard deviation is 0.58 of the half range).
  const Eigen::Vector3d half(grid.config().longitudinal_range_m, grid.config().lateral_range_m,
                             grid.config().yaw_range_deg * M_PI / 180.0);
  Eigen::Vector3d scale(config.covariance_scale_longitudinal, config.covariance_scale_lateral, config.covariance_scale_yaw);
  Eigen::Vector3d comparison_scale(config.disagreement_scale_longitudinal, config.disagreement_scale_lateral,
                                   config.disagreement_scale_yaw);
  const Eigen::Vector3d step(grid.lon_step(), grid.lat_step(), grid.yaw_step());
  const Eigen::Vector3d flat_std(config.flat_longitudinal_std_m, config.flat_lateral_std_m,
                                 config.flat_yaw_std_deg * M_PI / 180.0);
  const std::array<size_t, 3> peaks = marginal_peaks(d);
  for (int axis = 0; axis < 3; ++axis) {
    d.spread[axis] = std::sqrt(cov(axis, axis));
    const bool edge_peaked = peaks[axis] == 0 || peaks[axis] + 1 == static_cast<size_t>(grid.steps(axis));
    d.flat_axis[axis] = (flat_unless_edge_peaked[axis] && !edge_peaked) ||
                        (half[axis] > 0.0 && d.spread[axis] > config.flat_fraction * half[axis]);
    d.uninformative_axis[axis] = half[axis] > 0.0 && d.spread[axis] > config.uninformative_fraction * half[axis];
    d.flat = d.flat || d.flat_axis[axis];
    if (d.flat_axis[axis]) {  // the calibrations are of peaked axes
      scale[axis] = std::max(1.0, scale[axis]);
      comparison_scale[axis] = std::max(1.0, comparison_scale[axis]);
    }
  }
  d.best = static_cast<size_t>(std::max_element(d.p.begin(), d.p.end()) - d.p.begin());
  const auto [pk, pa, pb] = grid.indices(d.best);
  const int at[3] = {pa, pb, pk};
  // The energy's second difference at the peak along `axis`; 0 at the grid's edge.
  auto peak_curvature = [&](int axis, double* slope) {
    if (at[axis] == 0 || at[axis] + 1 == grid.steps(axis)) return 0.0;
    auto energy_at = [&](int delta) {
      int idx[3] = {pa, pb, pk};
      idx[axis] += delta;
      return energy[grid.index(idx[2], idx[0], idx[1])];
    };
    const double em = energy_at(-1), e0 = energy_at(0), ep = energy_at(1);
    *slope = em - ep;
    return em - 2.0 * e0 + ep;
  };
  Eigen::Matrix3d reported = cov;
  Eigen::Vector3d floor_fraction = Eigen::Vector3d::Constant(config.resolution_floor);
  const bool by_curvature[3] = {config.curvature_variance_longitudinal, config.curvature_variance_lateral,
                                config.curvature_variance_yaw};
  for (int axis = 0; axis < 3; ++axis) {
    double slope = 0.0;
    const double curvature = peak_curvature(axis, &slope);
    if (!by_curvature[axis] || d.flat_axis[axis] || !(d.spread[axis] < step[axis]) || !(curvature > 0.0)) continue;
    const double variance = step[axis] * step[axis] / curvature;
    const double grid_variance = reported(axis, axis);
    if (grid_variance > 0.0) {
      const double f = std::sqrt(variance / grid_variance);
      reported.row(axis) *= f;
      reported.col(axis) *= f;
    } else {
      reported(axis, axis) = variance;
    }
    floor_fraction[axis] = config.curvature_resolution_floor;
  }
  auto calibrated = [&](const Eigen::Vector3d& factors, const Eigen::Vector3d& floor_fraction,
                        const Eigen::Matrix3d& base) {
    const Eigen::Vector3d root = factors.cwiseSqrt();
    Eigen::Matrix3d c = root.asDiagonal() * base * root.asDiagonal();
    const Eigen::Vector3d floor = floor_fraction.cwiseProduct(step);
    c.diagonal() += floor.cwiseProduct(floor);
    return c;
  };
  Eigen::Matrix3d comparison =
      calibrated(comparison_scale, Eigen::Vector3d::Constant(config.disagreement_resolution_floor), cov);
  cov = calibrated(scale, floor_fraction, reported);
  d.mean = mean;
  d.estimate = mean;
  if (config.peak_window_sigmas > 0.0) {
    int half[3] = {3, 3, 3};
    Eigen::Vector3d local_std = Eigen::Vector3d::Zero();
    Eigen::Vector3d local = box_mean(grid, d.p, d.best, half, &local_std);
    for (int axis = 0; axis < 3; ++axis) {
      if (!(step[axis] > 0.0)) continue;
      half[axis] = std::max(3, static_cast<int>(std::ceil(config.peak_window_sigmas * local_std[axis] / step[axis])));
    }
    local = box_mean(grid, d.p, d.best, half, &local_std);
    for (int axis = 0; axis < 3; ++axis) {
      if (!d.flat_axis[axis]) d.estimate[axis] = local[axis];
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!d.uninformative_axis[axis]) continue;
    for (Eigen::Matrix3d* c : {&cov, &comparison}) {
      c->row(axis).setZero();
      c->col(axis).setZero();
      (*c)(axis, axis) = flat_std[axis] * flat_std[axis];
    }
    d.estimate[axis] = 0.0;
  }
  d.covariance = cov;
  d.comparison_covariance = comparison;
  d.peak_probability = d.p[d.best];
  d.effective_samples = 1.0 / sum_sq;
  if (config.subgrid_peak) {
    const double offset[3] = {grid.lon_offset(pa), grid.lat_offset(pb), grid.yaw_offset(pk)};
    for (int axis = 0; axis < 3; ++axis) {
      if (d.flat_axis[axis] || !(d.spread[axis] < step[axis])) continue;
      double slope = 0.0;
      const double curvature = peak_curvature(axis, &slope);  // 0 at the grid's edge: no vertex to fit
      const double shift = curvature > 0.0 ? std::clamp(0.5 * slope / curvature, -0.5, 0.5) : 0.0;
      d.estimate[axis] = offset[axis] + shift * step[axis];
    }
  }
  if (!cost.empty()) {
    const auto [lo, hi] = std::minmax_element(cost.begin(), cost.end());
    d.best_cost = *lo;
    d.worst_cost = *hi;
  }
  // A second mode: a local maximum (over its 26 neighbours) at least `secondary_mode_ratio` of the
  // peak and at least `secondary_mode_distance` steps from it.
  const auto [bk, ba, bb] = grid.indices(d.best);
  const double floor_p = config.secondary_mode_ratio * d.peak_probability;
  for (int k = 0; k < grid.n_yaw() && !d.multi_modal; ++k) {
    for (int a = 0; a < grid.n_lon() && !d.multi_modal; ++a) {
      for (int b = 0; b < grid.n_lat(); ++b) {
        const double p = d.p[grid.index(k, a, b)];
        if (p < floor_p) continue;
        const int dist = std::max({std::abs(k - bk), std::abs(a - ba), std::abs(b - bb)});
        if (dist < config.secondary_mode_distance) continue;
        if (grid.all_neighbours(grid.index(k, a, b), [&](size_t n) { return d.p[n] <= p; })) {
          d.multi_modal = true;
          break;
        }
      }
    }
  }
  return d;
}

double chi2_between(const Distribution& a, const Distribution& b) {
  const Eigen::Vector3d d = a.mean - b.mean;
  return d.dot((a.comparison_covariance + b.comparison_covariance).ldlt().solve(d));
}

double chi2_from_centre(const Distribution& a) { return a.mean.dot(a.covariance.ldlt().solve(a.mean)); }

}  // namespace

Distribution distribution(const PoseGrid& grid, const std::vector<double>& cost, double temperature,
                          const PosteriorConfig& config) {
  std::vector<double> energy(cost.size());
  for (size_t h = 0; h < cost.size(); ++h) energy[h] = cost[h] / temperature;
  return from_energy(grid, energy, cost, config);
}

Distribution distribution(const PoseGrid& grid, const std::vector<double>& cost_a, double temperature_a,
                          const std::vector<double>& cost_b, double temperature_b, const PosteriorConfig& config,
                          const std::array<bool, 3>& flat_unless_edge_peaked) {
  std::vector<double> energy(cost_a.size()), cost(cost_a.size());
  for (size_t h = 0; h < cost_a.size(); ++h) {
    energy[h] = cost_a[h] / temperature_a + cost_b[h] / temperature_b;
    cost[h] = cost_a[h] + cost_b[h];
  }
  return from_energy(grid, energy, cost, config, flat_unless_edge_peaked);
}

Temperatures temperatures(const CostVolume& costs, const PointCounts& counts, const PosteriorConfig& config) {
  auto misfit = [](const std::vector<double>& cost, uint32_t n, double nominal) {
    if (cost.empty() || n == 0) return 1.0;
    return *std::min_element(cost.begin(), cost.end()) / n / nominal;
  };
  Temperatures t;
  t.ndt_misfit = misfit(costs.ndt, counts.ndt, config.ndt_nominal_cost_per_point);
  t.intensity_misfit = misfit(costs.intensity, counts.intensity, config.intensity_nominal_cost_per_point);
  auto temper = [&](double m) { return std::pow(std::max(1.0, m), config.misfit_tempering_power); };
  t.ndt = config.ndt_temperature_per_point * std::max<uint32_t>(counts.ndt, 1) * temper(t.ndt_misfit);
  t.intensity = config.intensity_temperature_per_point * std::max<uint32_t>(counts.intensity, 1) * temper(t.intensity_misfit);
  return t;
}

Posterior decide(const PoseGrid& grid, const CostVolume& costs, const PointCounts& counts, Mode mode,
                 const PosteriorConfig& config) {
  Posterior post;
  const Temperatures temps = temperatures(costs, counts, config);
  post.ndt_misfit = temps.ndt_misfit;
  post.intensity_misfit = temps.intensity_misfit;
  post.ndt_temperature = temps.ndt;
  post.intensity_temperature = temps.intensity;
  const double t_ndt = temps.ndt, t_int = temps.intensity;
  post.ndt = distribution(grid, costs.ndt, t_ndt, config);
  post.intensity = distribution(grid, costs.intensity, t_int, config);
  // The fusion is flat on an axis where neither likelihood informs (fused_needs_an_informative_likelihood),
  // unless it peaks on the grid's edge: a mode beyond the window, which the grid grows to find.
  std::array<bool, 3> neither_informs{false, false, false};
  for (int axis = 0; axis < 3; ++axis) {
    neither_informs[axis] = config.fused_needs_an_informative_likelihood && post.ndt.uninformative_axis[axis] &&
                            post.intensity.uninformative_axis[axis];
  }
  post.fused = distribution(grid, costs.ndt, t_ndt, costs.intensity, t_int, config, neither_informs);
  post.disagreement = chi2_between(post.ndt, post.intensity);

  const bool use_ndt = mode != Mode::IntensityOnly, use_int = mode != Mode::NdtOnly;
  post.source = mode == Mode::Fused     ? Posterior::Source::Fused
                : mode == Mode::NdtOnly ? Posterior::Source::Ndt
                                        : Posterior::Source::Intensity;

  auto set = [&](Status s, Reason r) {
    if (static_cast<int>(s) > static_cast<int>(post.status)) {
      post.status = s;
      post.reason = r;
    }
  };
  if ((use_ndt && counts.ndt < config.min_ndt_points) || (use_int && counts.intensity < config.min_intensity_points)) {
    set(msg::STATUS_LOST, Reason::TooFewPoints);
  }
  auto off_map = [&](uint32_t unmatched, uint32_t used) {
    return used > 0 && static_cast<double>(unmatched) > config.max_unmatched_fraction * used;
  };
  // Off the map: most points fall where the map holds nothing. With both likelihoods off, the
  // scan is outside the map: LOST. In the fusion, one off alone is a changed place, not a place
  // beyond the map (a mown verge leaves the NDT points where the map saw grass, at the ground it
  // never saw): the other carries the pose, its flat axes say what it does not know, and the
  // status is DEGRADED. Taking it for LOST threw away a lateral position known to a centimetre
  // for nine seconds of mown verge, while the ESKF drifted 0.3 m across the road.
  const bool ndt_off = use_ndt && off_map(counts.ndt_unmatched, counts.ndt);
  const bool intensity_off = use_int && off_map(counts.intensity_unmatched, counts.intensity);
  if (mode == Mode::Fused ? ndt_off && intensity_off : ndt_off || intensity_off) {
    set(msg::STATUS_LOST, Reason::OutOfMap);
  } else if (ndt_off || intensity_off) {
    set(msg::STATUS_DEGRADED, Reason::OutOfMap);
  }
  if (mode == Mode::Fused && !post.ndt.flat && !post.intensity.flat && post.disagreement > config.disagreement_chi2) {
    // Environment changes usually fool one likelihood at a time, and the fooled one fits worse
    // than usual: the better fit decides; with equal fits, the one nearer the prior.
    if (std::abs(post.ndt_misfit - post.intensity_misfit) > 0.1) {
      post.source = post.ndt_misfit < post.intensity_misfit ? Posterior::Source::Ndt : Posterior::Source::Intensity;
    } else {
      post.source = chi2_from_centre(post.ndt) <= chi2_from_centre(post.intensity) ? Posterior::Source::Ndt
                                                                                   : Posterior::Source::Intensity;
    }
    set(msg::STATUS_DEGRADED, Reason::LikelihoodsDisagree);
    // The better fit is a guess between two confident answers: the covariance covers the other's
    // estimate as well (the spread of the two-component mixture), so a filter that takes the pose
    // is not locked onto the wrong one.
    Distribution& chosen = post.source == Posterior::Source::Ndt ? post.ndt : post.intensity;
    const Distribution& other = post.source == Posterior::Source::Ndt ? post.intensity : post.ndt;
    const Eigen::Vector3d gap = other.estimate - chosen.estimate;
    chosen.covariance += gap * gap.transpose();
  }
  if (post.chosen().flat) set(msg::STATUS_DEGRADED, Reason::FlatDistribution);
  if (post.chosen().multi_modal) set(msg::STATUS_DEGRADED, Reason::MultiModal);
  return post;
}

}  // namespace milepost::lidar_localizer
