#include "milepost/lidar_localizer/localizer.hpp"

#include "milepost/common/angles.hpp"
#include "prefetcher.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace milepost::lidar_localizer {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Per axis (longitudinal, lateral, yaw): the index of the outermost hypothesis where the marginal
// peaks, when the distribution is not flat on that axis (Distribution::flat_axis); otherwise -1.
// Such a mode may lie beyond the grid.
std::array<int, 3> edge_peaks(const Distribution& d) {
  std::array<int, 3> edge{-1, -1, -1};
  const size_t bins[3] = {d.lon_pdf.size(), d.lat_pdf.size(), d.yaw_pdf.size()};
  const std::array<size_t, 3> peak = marginal_peaks(d);
  for (int axis = 0; axis < 3; ++axis) {
    const size_t n = bins[axis];
    if (n < 2 || d.flat_axis[axis]) continue;
    if (peak[axis] == 0 || peak[axis] + 1 == n) edge[axis] = static_cast<int>(peak[axis]);
  }
  return edge;
}

// The pose at offsets (longitudinal, lateral, yaw) from the grid's centre, along the grid's axes;
// its height along the attitude's plane, where the hypotheses moved on it.
LocalPose pose_at(const PoseGrid& grid, const Attitude& att, const ScoringConfig& scoring, const Eigen::Vector3d& offsets) {
  const Eigen::Vector2d xy = grid.center() + offsets.x() * grid.forward() + offsets.y() * grid.left();
  const double z = att.z + hypothesis_slopes(grid, att, scoring).dot(xy - grid.center());
  return {xy.x(), xy.y(), z, att.roll, att.pitch, grid.heading() + offsets.z()};
}

// Up to `count` local maxima of `weight` over the grid (no neighbour, the 26 around it, is
// higher), best first, each at least `distance` steps (Chebyshev) from every better one kept and
// within `floor` (a log ratio) of the best.
std::vector<size_t> separated_peaks(const PoseGrid& grid, const std::vector<double>& weight, size_t count, double distance,
                                    double floor) {
  std::vector<size_t> maxima;
  for (size_t h = 0; h < grid.size(); ++h) {
    // Ties go to the lower index, so a plateau yields one maximum.
    if (grid.all_neighbours(h, [&](size_t n) { return weight[n] < weight[h] || (weight[n] == weight[h] && n > h); })) {
      maxima.push_back(h);
    }
  }
  std::sort(maxima.begin(), maxima.end(), [&](size_t x, size_t y) { return weight[x] > weight[y] || (weight[x] == weight[y] && x < y); });
  std::vector<size_t> kept;
  for (size_t h : maxima) {
    if (kept.size() >= count) break;
    if (!kept.empty() && weight[h] < weight[kept.front()] + floor) break;
    const auto [k, a, b] = grid.indices(h);
    bool apart = true;
    for (size_t o : kept) {
      const auto [ko, ao, bo] = grid.indices(o);
      apart = apart && std::max({std::abs(k - ko), std::abs(a - ao), std::abs(b - bo)}) >= distance;
    }
    if (apart) kept.push_back(h);
  }
  return kept;
}

// At most n of the points, an even stride through them (the samples are in spatial order: a
// prefix would be one side of the vehicle).
BodyPoints every_nth(const BodyPoints& in, size_t n) {
  if (in.size() <= n) return in;
  BodyPoints out;
  for (size_t i = 0; i < n; ++i) {
    const size_t j = i * in.size() / n;
    out.push_back(in.x[j], in.y[j], in.z[j], in.intensity[j]);
  }
  return out;
}

}  // namespace

LidarLocalizer::LidarLocalizer(const LocalizerConfig& config, const mapping::TileGrid& grid, TileSource tiles)
    : config_(config), grid_(grid), tiles_(std::move(tiles)), scorer_(PoseScorer::kernel_named(config.scoring.kernel)) {
  if (!parse_mode(config.mode, &mode_)) throw std::invalid_argument("LidarLocalizer: unknown mode '" + config.mode + "'");
  PoseGrid check(config.grid, Eigen::Vector2d::Zero(), 0.0);  // throws on a bad grid
  (void)check;
  prefetcher_ = std::make_unique<Prefetcher>(*this);
}

LidarLocalizer::~LidarLocalizer() = default;

std::vector<std::shared_ptr<const mapping::Tile>> LidarLocalizer::window_tiles(const mapping::TileIndex& center,
                                                                            const std::function<void()>& pause) const {
  const int r = config_.local_map.tile_radius;
  std::vector<std::shared_ptr<const mapping::Tile>> tiles;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (pause) pause();
      if (auto t = tiles_({center.x + dx, center.y + dy})) tiles.push_back(std::move(t));
    }
  }
  return tiles;
}

bool LidarLocalizer::height_fits(const LocalMap& map, double z) const {
  const int layer = map.layer_of(static_cast<float>(z - map.origin().z()));
  return layer > 2 && layer < map.nz() - 3;
}

const LocalMap& LidarLocalizer::window_for(const Prior& prior, LocalizationResult::Window* how) {
  const Eigen::Vector3d& position = prior.position;
  const mapping::TileIndex center = grid_.index_of(position.x(), position.y());
  const auto tiles = window_tiles(center);
  // A new window on a new centre tile, when a tile that was missing has arrived, or when the
  // vehicle's height has left the window's layers. The prefetched one serves if it was built from
  // the same tiles; its content does not depend on when it was built.
  if (!local_map_ || local_map_->center() != center || tiles.size() != window_tiles_ ||
      !height_fits(*local_map_, position.z())) {
    std::shared_ptr<const LocalMap> next;
    bool waited = false;
    std::optional<Prefetcher::Built> pre = prefetcher_->take(center, &waited);
    if (pre && pre->map && pre->tiles == tiles.size() && height_fits(*pre->map, position.z())) {
      next = std::move(pre->map);
      *how = waited ? LocalizationResult::Window::PrefetchWaited : LocalizationResult::Window::Prefetched;
    } else {
      next = std::make_shared<LocalMap>(tiles, grid_, center, position.z(), config_.local_map);
      *how = LocalizationResult::Window::Built;
    }
    prefetcher_->retire(std::move(local_map_));
    local_map_ = std::move(next);
    window_tiles_ = tiles.size();
  }
  const double lookahead = config_.local_map.prefetch_lookahead_s;
  if (lookahead > 0.0) {
    const double c = std::cos(prior.yaw), s = std::sin(prior.yaw);
    const Eigen::Vector3d& v = prior.velocity_body;
    const Eigen::Vector2d travel = lookahead * Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
    // The first tile the path enters (the lookahead may reach beyond it), in 1 m steps.
    const int steps = static_cast<int>(std::ceil(travel.norm()));
    for (int i = 1; i <= steps; ++i) {
      const Eigen::Vector2d p = position.head<2>() + travel * (static_cast<double>(i) / steps);
      const mapping::TileIndex next = grid_.index_of(p.x(), p.y());
      if (next != center) {
        prefetcher_->request(next, position.z());
        break;
      }
    }
  }
  return *local_map_;
}

// One pass of a grid window (the configured grid, or a re-centred one) around (center, heading) at
// the attitude of out->optimization: the costs, the decision, and the growth beyond an edge where
// the distribution peaks.
struct LidarLocalizer::Pass {
  PoseGrid grid;
  CostVolume costs;
};

LidarLocalizer::Pass LidarLocalizer::fine_pass(const LocalMap& map, const PoseGridConfig& window,
                                               const Eigen::Vector2d& center, double heading, const BodyPoints& ndt,
                                               const BodyPoints& intensity, LocalizationResult* out) {
  Pass pass{PoseGrid(window, center, heading), {}};
  const Attitude& att = out->optimization.attitude;
  scorer_.score(map, pass.grid, att, ndt, intensity, config_.scoring, &pass.costs);
  out->counts.ndt = static_cast<uint32_t>(ndt.size());
  out->counts.intensity = static_cast<uint32_t>(intensity.size());
  // Unmatched points at the best hypothesis of the summed costs (each likelihood's own best is in
  // its diagnostics), then the decision.
  auto assess = [&] {
    std::vector<double> sum(pass.costs.ndt.size());
    for (size_t h = 0; h < sum.size(); ++h) sum[h] = pass.costs.ndt[h] + pass.costs.intensity[h];
    const size_t best = static_cast<size_t>(std::min_element(sum.begin(), sum.end()) - sum.begin());
    const auto [k, a, b] = pass.grid.indices(best);
    const UnmatchedCounts u = count_unmatched(map, pass.grid, att, config_.scoring, k, a, b, ndt, intensity);
    out->counts.ndt_unmatched = u.ndt;
    out->counts.intensity_unmatched = u.intensity;
    out->posterior = decide(pass.grid, pass.costs, out->counts, mode_, config_.posterior);
  };
  const auto decided = Clock::now();
  assess();
  // The first decision is the posterior stage's (StageTimes); an edge growth's is the sampling's.
  out->times.posterior_ms += ms_since(decided);
  out->extensions = 0;
  while (out->extensions < config_.edge_extensions) {
    const std::array<int, 3> edge = edge_peaks(out->posterior.chosen());
    if (edge[0] < 0 && edge[1] < 0 && edge[2] < 0) break;
    const int axis = edge[1] >= 0 ? 1 : edge[2] >= 0 ? 2 : 0;
    // The grid grows by a fraction of its configured size beyond that edge, at the same attitude and
    // translation axes, so the scored hypotheses keep their costs and only the new ones are scored.
    const int configured[3] = {config_.grid.longitudinal_steps, config_.grid.lateral_steps, config_.grid.yaw_steps};
    const int extra = std::max(1, static_cast<int>(std::lround(config_.edge_extension_fraction * configured[axis])));
    const GridExtension ext = extend_grid(pass.grid, axis, edge[axis] == 0 ? -1 : 1, extra);
    CostVolume added;
    scorer_.score(map, ext.added, att, ndt, intensity, config_.scoring, &added);
    pass.costs = merge_extension(pass.grid, pass.costs, ext, added);
    pass.grid = ext.combined;
    assess();
    ++out->extensions;
  }
  return pass;
}

// Around a known peak: the grid's step, and on each axis whose spread the window holds
// `recentre_sigmas` times over, `recentre_window_fraction` of its hypotheses.
PoseGridConfig LidarLocalizer::recentred_window(const Distribution& peak) const {
  const SearchWindowConfig& w = config_.search;
  PoseGridConfig window = config_.grid;
  int* steps[3] = {&window.longitudinal_steps, &window.lateral_steps, &window.yaw_steps};
  double* range[3] = {&window.longitudinal_range_m, &window.lateral_range_m, &window.yaw_range_deg};
  const double to_grid_unit[3] = {1.0, 1.0, 180.0 / M_PI};
  for (int axis = 0; axis < 3; ++axis) {
    const int n = *steps[axis];
    const int m = std::max(3, static_cast<int>(std::lround(w.recentre_window_fraction * n)));
    if (n < 2 || m >= n || peak.flat_axis[axis]) continue;
    const double step = 2.0 * *range[axis] / (n - 1);
    const double narrowed = step * (m - 1) / 2.0;
    if (w.recentre_sigmas * peak.spread[axis] * to_grid_unit[axis] > narrowed) continue;
    *steps[axis] = m;
    *range[axis] = narrowed;
  }
  return window;
}

// The search that centres the fine grid: the wide passes for a poor prior (the ESKF just started
// from GNSS), or one coarse pass over a window that covers a prior wider than the grid. Each pass's
// peak is where the height and attitude are optimized again. Returns the first pass's distribution
// (its modes, for the status), or nothing when no search ran.
std::optional<Distribution> LidarLocalizer::coarse_search(const LocalMap& map, const Prior& prior,
                                                          const Eigen::Vector2d& prior_xy, bool wide_search,
                                                          const BodyPoints& lm_points, const BodyPoints& ndt,
                                                          const BodyPoints& intensity, Eigen::Vector2d* center,
                                                          double* heading, LocalizationResult* out) {
  PoseGridConfig pass = config_.initialization_grid;
  if (!wide_search) {
    const SearchWindowConfig& w = config_.search;
    if (!w.follow_prior) return std::nullopt;
    pass = config_.grid;
    auto widen = [&](double configured, double std, double widest) {
      return std::max(configured, std::min(widest, w.sigmas * std));
    };
    pass.longitudinal_range_m = widen(config_.grid.longitudinal_range_m, prior.longitudinal_std_m, w.max_longitudinal_range_m);
    pass.lateral_range_m = widen(config_.grid.lateral_range_m, prior.lateral_std_m, w.max_lateral_range_m);
    pass.yaw_range_deg = widen(config_.grid.yaw_range_deg, prior.yaw_std_rad * 180.0 / M_PI, w.max_yaw_range_deg);
    // A window within a fifth of the grid's gains nothing the fine grid and its edge growth miss.
    if (pass.longitudinal_range_m < 1.2 * config_.grid.longitudinal_range_m &&
        pass.lateral_range_m < 1.2 * config_.grid.lateral_range_m && pass.yaw_range_deg < 1.2 * config_.grid.yaw_range_deg) {
      return std::nullopt;
    }
    out->coarse_pass = true;
  }
  // Coarse to fine with fewer points (they only find the mode): the coarse grid, then a grid a
  // third as wide around each of its best modes (a wide grid can hold several: the best, not the
  // mean), whose best hypothesis centres the normal pass.
  const BodyPoints wide_ndt = every_nth(ndt, static_cast<size_t>(config_.initialization_ndt_points));
  const BodyPoints wide_int = every_nth(intensity, static_cast<size_t>(config_.initialization_intensity_points));
  const PointCounts counts{static_cast<uint32_t>(wide_ndt.size()), static_cast<uint32_t>(wide_int.size()), 0, 0};
  // At a start from GNSS: likelihood times the prior's Gaussian (the prior is independent of the
  // scan there); a window that follows the ESKF's uncertainty weighs by the likelihood alone.
  const bool weigh_by_prior = wide_search && prior.position_std_m > 0.0 && prior.yaw_std_rad > 0.0;
  auto log_prior = [&](const PoseGrid& grid, const Eigen::Vector2d& c, double hd, size_t h) {
    if (!weigh_by_prior) return 0.0;
    const auto [k, a, b] = grid.indices(h);
    const Eigen::Vector2d o = c - prior_xy + grid.offset(a, b);
    const double dyaw = hd - prior.yaw + grid.yaw_offset(k);
    return -0.5 * (o.squaredNorm() / (prior.position_std_m * prior.position_std_m) +
                   dyaw * dyaw / (prior.yaw_std_rad * prior.yaw_std_rad));
  };
  CostVolume costs;
  const PoseGrid grid(pass, *center, *heading);
  scorer_.score(map, grid, out->optimization.attitude, wide_ndt, wide_int, config_.scoring, &costs);
  const Posterior p = decide(grid, costs, counts, mode_, config_.posterior);
  std::optional<Distribution> first = p.chosen();
  std::vector<double> weight(grid.size());
  for (size_t h = 0; h < grid.size(); ++h) weight[h] = std::log(std::max(p.chosen().p[h], 1e-300)) + log_prior(grid, *center, *heading, h);

  // The candidates: the best separated local maxima of the weighed distribution, each scored again
  // on a grid a third as wide around itself (the next level) at its own height and attitude.
  const std::vector<size_t> peaks = separated_peaks(grid, weight, static_cast<size_t>(std::max(1, config_.search_candidates)),
                                                    config_.posterior.secondary_mode_distance, std::log(1e-3));
  // One mode of a window that follows the prior: its best hypothesis centres the normal pass.
  if (!wide_search && peaks.size() == 1) {
    const auto [k, a, b] = grid.indices(peaks.front());
    *center += grid.offset(a, b);
    *heading += grid.yaw_offset(k);
    const Attitude& att = out->optimization.attitude;
    out->optimization = optimize_height_attitude(map, {center->x(), center->y(), att.z, att.roll, att.pitch, *heading},
                                                 lm_points, config_.optimization);
    return first;
  }
  PoseGridConfig next = pass;
  next.longitudinal_range_m /= 3.0;
  next.lateral_range_m /= 3.0;
  next.yaw_range_deg /= 3.0;
  const Temperatures temps = temperatures(costs, counts, config_.posterior);
  struct Candidate {
    InitialOptimizationResult optimization;  // at the coarse peak
    double log_mass = -std::numeric_limits<double>::infinity();
    Eigen::Vector2d best_center;  // of its grid's best hypothesis
    double best_heading = 0.0;
  };
  std::vector<Candidate> candidates;
  const Attitude start_attitude = out->optimization.attitude;
  for (size_t peak : peaks) {
    Candidate c;
    const auto [k, a, b] = grid.indices(peak);
    const Eigen::Vector2d at = *center + grid.offset(a, b);
    const double at_heading = *heading + grid.yaw_offset(k);
    c.optimization = optimize_height_attitude(
        map, {at.x(), at.y(), start_attitude.z, start_attitude.roll, start_attitude.pitch, at_heading}, lm_points,
        config_.optimization);
    const PoseGrid g(next, at, at_heading);
    scorer_.score(map, g, c.optimization.attitude, wide_ndt, wide_int, config_.scoring, &costs);
    // log sum exp(-E - prior term), E the costs over the first level's temperatures (the same for
    // every candidate: their masses compare).
    std::vector<double> e(g.size());
    double top = -std::numeric_limits<double>::infinity();
    size_t best = 0;
    for (size_t h = 0; h < g.size(); ++h) {
      e[h] = -(costs.ndt[h] / temps.ndt + costs.intensity[h] / temps.intensity) + log_prior(g, at, at_heading, h);
      if (e[h] > top) {
        top = e[h];
        best = h;
      }
    }
    double sum = 0.0;
    for (double v : e) sum += std::exp(v - top);
    c.log_mass = top + std::log(sum);
    const auto [kb, ab, bb] = g.indices(best);
    c.best_center = at + g.offset(ab, bb);
    c.best_heading = at_heading + g.yaw_offset(kb);
    candidates.push_back(c);
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) { return x.log_mass > y.log_mass; });
  const Candidate& chosen = candidates.front();
  // Several modes when a runner-up holds a share of the mass the status calls a second mode.
  first->multi_modal = candidates.size() > 1 &&
                       candidates[1].log_mass - chosen.log_mass > std::log(config_.posterior.secondary_mode_ratio);
  out->candidates = static_cast<int>(candidates.size());
  *center = chosen.best_center;
  *heading = chosen.best_heading;
  const Attitude& att = chosen.optimization.attitude;
  out->optimization = optimize_height_attitude(map, {center->x(), center->y(), att.z, att.roll, att.pitch, *heading},
                                               lm_points, config_.optimization);
  return first;
}

// The sampled pose refined below the grid step (refinement.hpp) on the axes the chosen
// distribution is peaked on; nullopt where there is nothing to refine (a LOST scan, the pose from
// the intensity likelihood alone, every axis flat) or the refined pose left the peak.
std::optional<RefinementResult> LidarLocalizer::refine(const LocalMap& map, const PoseGrid& grid, const LocalPose& start,
                                                       const BodyPoints& ndt_points,
                                                       const LocalizationResult& out) const {
  const RefinementConfig& rc = config_.refinement;
  const Posterior& post = out.posterior;
  if (!rc.enabled || post.status == msg::STATUS_LOST || mode_ == Mode::IntensityOnly ||
      post.source == Posterior::Source::Intensity || ndt_points.size() < 6) {
    return std::nullopt;
  }
  const Distribution& d = post.chosen();
  RefinementProblem problem;
  problem.start = start;
  problem.heading = grid.heading();
  for (int axis = 0; axis < 3; ++axis) problem.free[axis] = !d.flat_axis[axis];
  if (!problem.free[0] && !problem.free[1] && !problem.free[2]) return std::nullopt;
  // The temperature of the whole NDT sample, for the share of it the refinement uses.
  const size_t used = rc.points == 0 ? ndt_points.size() : std::min<size_t>(rc.points, ndt_points.size());
  problem.ndt_temperature = post.ndt_temperature * static_cast<double>(used) / static_cast<double>(ndt_points.size());
  const double steps[3] = {grid.lon_step(), grid.lat_step(), grid.yaw_step()};
  if (mode_ == Mode::Fused && post.source == Posterior::Source::Fused) {
    // The intensity likelihood as the Gaussian of its distribution, per axis: its estimate and
    // spread, the spread no finer than half a grid step (the lattice snaps its lookups to the
    // hypotheses: it resolves nothing below one), none on an axis it says nothing about.
    for (int axis = 0; axis < 3; ++axis) {
      if (post.intensity.uninformative_axis[axis]) continue;
      const double sigma = std::max(post.intensity.spread[axis], 0.5 * steps[axis]);
      problem.intensity_mean[axis] = post.intensity.estimate[axis] - d.estimate[axis];
      problem.intensity_information(axis, axis) = 1.0 / (sigma * sigma);
    }
  }
  const RefinementResult r = refine_pose(map, problem, ndt_points, config_.scoring, rc);
  // Within the peak's neighbourhood, and inside the grid: beyond it the likelihood was not
  // sampled (the edge growth looks there).
  const double first[3] = {grid.lon_offset(0), grid.lat_offset(0), grid.yaw_offset(0)};
  const double last[3] = {grid.lon_offset(grid.n_lon() - 1), grid.lat_offset(grid.n_lat() - 1),
                          grid.yaw_offset(grid.n_yaw() - 1)};
  for (int axis = 0; axis < 3; ++axis) {
    const double limit = std::max(rc.min_shift_steps * steps[axis], rc.max_shift_sigmas * d.spread[axis]);
    const double at = d.estimate[axis] + r.offset[axis];
    if (std::abs(r.offset[axis]) > limit || at < first[axis] || at > last[axis]) return std::nullopt;
  }
  return r;
}

// The deskewed, cropped scan sampled twice: voxel-grid NDT points and road-band intensity points.
LidarLocalizer::Samples LidarLocalizer::sample_scan(RawScan* scan, const Prior& prior, uint64_t seed,
                                                    PreprocessStats* stats) {
  const BodyPoints kept = deskew_and_crop(scan, prior.velocity_body, prior.angular_velocity_body, config_.crop, stats,
                                         config_.scoring.threads, &scorer_.pool());
  const uint64_t s = splitmix(config_.sampler.seed, seed);  // per-scan seeds that differ in every bit
  Samples out;
  // The two samplers are independent: with a second scoring thread, the intensity one runs beside.
  auto sample_intensity = [&] {
    out.intensity = sample_grid_2d(road_band(kept, config_.sampler.intensity_max_range_m, config_.sampler.intensity_max_z_m),
                                   config_.sampler.intensity_grid_m, config_.sampler.intensity_points, splitmix(s, 1));
  };
  auto sample_ndt = [&] { out.ndt = sample_voxel_grid(kept, config_.sampler.ndt_voxel_m, config_.sampler.ndt_points, s); };
  if (config_.scoring.threads > 1) {
    scorer_.pool().run(2, [&](int w) { w == 1 ? sample_intensity() : sample_ndt(); });
  } else {
    sample_intensity();
    sample_ndt();
  }
  return out;
}

// z, roll and pitch come from the NDT layer in every mode: the intensity layer has no height.
// With a poor prior the association is wrong and so would be the optimized attitude: the wide
// passes keep the prior's and optimize after each.
InitialOptimizationResult LidarLocalizer::initial_attitude(const LocalMap& map, LocalPose pose,
                                                           const BodyPoints& ndt_points, bool wide_search) const {
  if (!wide_search) return optimize_height_attitude(map, pose, ndt_points, config_.optimization);
  // The prior's height may be metres off (GNSS altitude): take the road's height under the
  // vehicle from the map (base_link sits on the road).
  double ground = 0.0;
  if (map.ground_height(static_cast<float>(pose.x), static_cast<float>(pose.y), 6.0f, &ground)) pose.z = ground;
  InitialOptimizationResult held;
  held.attitude = {pose.z, pose.roll, pose.pitch};
  return held;
}

// The coarse search that centres the fine grid, the fine pass, and the passes re-centred where the
// peak lies far from the prior: the height and attitude held for every hypothesis were optimized at
// the centre, and the window's edges are the centre's.
LidarLocalizer::Pass LidarLocalizer::search(const LocalMap& map, const Prior& prior, const Eigen::Vector2d& prior_xy,
                                            bool wide_search, const Samples& points, std::optional<Distribution>* coarse,
                                            LocalizationResult* out) {
  const BodyPoints empty;
  const BodyPoints& use_ndt = mode_ == Mode::IntensityOnly ? empty : points.ndt;
  const BodyPoints& use_int = mode_ == Mode::NdtOnly ? empty : points.intensity;
  Eigen::Vector2d center = prior_xy;
  double heading = prior.yaw;
  *coarse = coarse_search(map, prior, prior_xy, wide_search, points.ndt, use_ndt, use_int, &center, &heading, out);
  Pass pass = fine_pass(map, config_.grid, center, heading, use_ndt, use_int, out);
  const Eigen::Vector3d half(config_.grid.longitudinal_range_m, config_.grid.lateral_range_m,
                             config_.grid.yaw_range_deg * M_PI / 180.0);
  while (out->recentres < config_.search.max_recentres) {
    const Distribution& d = out->posterior.chosen();
    bool far = false;
    for (int axis = 0; axis < 3; ++axis) {
      far = far || (!d.flat_axis[axis] && std::abs(d.estimate[axis]) > config_.search.recentre_fraction * half[axis]);
    }
    if (!far) break;
    const LocalPose peak = pose_at(pass.grid, out->optimization.attitude, config_.scoring, d.estimate);
    center = {peak.x, peak.y};
    heading = peak.yaw;
    const PoseGridConfig window = recentred_window(d);
    out->optimization = optimize_height_attitude(map, peak, points.ndt, config_.optimization);
    pass = fine_pass(map, window, center, heading, use_ndt, use_int, out);
    ++out->recentres;
  }
  return pass;
}

// The pose in UTM, its status (DEGRADED where the coarse search saw several modes) and its 6x6
// covariance: x, y, yaw from the chosen distribution, z, roll, pitch from the LM.
void LidarLocalizer::report_pose(const LocalMap& map, const LocalPose& pose, const Eigen::Vector3d& offsets,
                                 const Distribution* coarse, LocalizationResult* out) const {
  out->position = map.origin() + Eigen::Vector3d(pose.x, pose.y, pose.z);
  out->yaw = wrap_angle(pose.yaw);
  out->roll = pose.roll;
  out->pitch = pose.pitch;
  Eigen::Matrix3d cov = out->posterior.chosen().covariance;
  out->status = out->posterior.status;
  out->reason = out->posterior.reason;
  if (coarse && coarse->multi_modal) {
    // The search saw several modes: the fine grid holds one of them. Its spread covers the others.
    for (int axis = 0; axis < 3; ++axis) cov(axis, axis) = std::max(cov(axis, axis), coarse->spread[axis] * coarse->spread[axis]);
    if (out->status == msg::STATUS_OK) {
      out->status = msg::STATUS_DEGRADED;
      out->reason = Reason::MultiModal;
    }
  }
  // Translation offsets were along the centre's axes; the right perturbation is along the reported
  // pose's, turned by the yaw offset.
  const double c = std::cos(-offsets.z()), sn = std::sin(-offsets.z());
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J.topLeftCorner<2, 2>() << c, -sn, sn, c;
  const Eigen::Matrix3d planar = J * cov * J.transpose();
  out->covariance.setZero();
  const int idx[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out->covariance(idx[i], idx[j]) = planar(i, j);
  }
  out->covariance.block<3, 3>(2, 2) = out->optimization.covariance;
}

LocalizationResult LidarLocalizer::localize(RawScan scan, const Prior& prior, uint64_t seed, bool wide_search) {
  const auto t0 = Clock::now();
  struct Scanning {  // the window prefetcher waits until this scan is done
    Prefetcher& p;
    explicit Scanning(Prefetcher& q) : p(q) { p.scan_started(); }
    ~Scanning() { p.scan_finished(); }
  } scanning(*prefetcher_);
  LocalizationResult out;
  out.mode = mode_;
  out.input_points = static_cast<uint32_t>(scan.points.size());

  const Samples points = sample_scan(&scan, prior, seed, &out.preprocess);
  out.times.preprocess_ms = ms_since(t0);

  auto t = Clock::now();
  const LocalMap& map = window_for(prior, &out.window);
  out.times.map_ms = ms_since(t);
  const Eigen::Vector3d local = prior.position - map.origin();

  t = Clock::now();
  out.optimization =
      initial_attitude(map, LocalPose{local.x(), local.y(), local.z(), prior.roll, prior.pitch, prior.yaw}, points.ndt, wide_search);
  out.times.optimization_ms = ms_since(t);

  t = Clock::now();
  out.wide_search = wide_search;
  std::optional<Distribution> coarse;
  const Pass pass = search(map, prior, local.head<2>(), wide_search, points, &coarse, &out);
  out.times.sampling_ms = ms_since(t) - out.times.posterior_ms;
  out.times.sampling = scorer_.last_times();

  t = Clock::now();
  const Distribution& d = out.posterior.chosen();
  LocalPose pose = pose_at(pass.grid, out.optimization.attitude, config_.scoring, d.estimate);
  Eigen::Vector3d offsets = d.estimate;
  if (const std::optional<RefinementResult> refined = refine(map, pass.grid, pose, points.ndt, out)) {
    pose = refined->pose;
    offsets += refined->offset;
    out.refinement = *refined;
    out.refined = true;
  }
  out.times.refinement_ms = ms_since(t);

  t = Clock::now();
  report_pose(map, pose, offsets, coarse ? &*coarse : nullptr, &out);
  out.grid.emplace(pass.grid);
  out.times.posterior_ms += ms_since(t);
  out.times.total_ms = ms_since(t0);
  return out;
}

}  // namespace milepost::lidar_localizer
