#pragma once
// The LiDAR localizer pipeline (the paper's Algorithm 1): preprocessing, initial optimization of
// z/roll/pitch, pose-sampling MLE over x/y/yaw, posterior and status. One config struct; the node,
// the CLI and the offline runner are thin wrappers around LidarLocalizer.
#include "milepost/lidar_localizer/initial_optimization.hpp"
#include "milepost/lidar_localizer/local_map.hpp"
#include "milepost/lidar_localizer/pose_grid.hpp"
#include "milepost/lidar_localizer/pose_scoring.hpp"
#include "milepost/lidar_localizer/posterior.hpp"
#include "milepost/lidar_localizer/preprocessing.hpp"
#include "milepost/lidar_localizer/refinement.hpp"
#include "milepost/mapping/tile.hpp"

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace milepost::lidar_localizer {

// The search window follows the prior's uncertainty: a prior whose along- or across-road std
// (the ESKF's covariance) reaches beyond the grid gets a coarse pass over a window that covers it
// first, whose peak (of the likelihood alone) centres the normal grid; so a state that drifted
// while the road said nothing is re-acquired once it shows structure again.
struct SearchWindowConfig {
  bool follow_prior = true;
  double sigmas = 3.0;                    // the window's half range in prior standard deviations
  double max_longitudinal_range_m = 3.0;  // the widest window
  double max_lateral_range_m = 1.5;
  double max_yaw_range_deg = 1.5;
  // A peak farther from the grid's centre than this fraction of the configured half range (on an
  // axis that is not flat) has its height and attitude optimized again there, and the grid is
  // scored again around it: the answer then does not depend on where in the window the prior was.
  double recentre_fraction = 0.35;
  int max_recentres = 1;
  // The re-centred grid keeps the grid's step and, on an axis where the peak's spread times
  // `recentre_sigmas` fits in it, this fraction of its hypotheses (a flat or wide axis keeps them
  // all): the peak is known by then, only its neighbourhood is scored again.
  double recentre_window_fraction = 0.5;
  double recentre_sigmas = 3.0;

  template <typename S>
  static void describe(S& s) {
    using C = SearchWindowConfig;
    s.field("follow_prior", &C::follow_prior, "widen the search window with the prior's uncertainty");
    s.field("sigmas", &C::sigmas, "window half range in prior standard deviations").range(0.5, 10.0);
    s.field("max_longitudinal_range_m", &C::max_longitudinal_range_m, "widest longitudinal half range, m").range(0.1, 10.0);
    s.field("max_lateral_range_m", &C::max_lateral_range_m, "widest lateral half range, m").range(0.1, 10.0);
    s.field("max_yaw_range_deg", &C::max_yaw_range_deg, "widest yaw half range, deg").range(0.1, 10.0);
    s.field("recentre_fraction", &C::recentre_fraction,
            "a peak this far from the centre (fraction of the half range) is scored again around itself").range(0.05, 2.0);
    s.field("max_recentres", &C::max_recentres, "times the grid is scored again around its peak").range(0, 3);
    s.field("recentre_window_fraction", &C::recentre_window_fraction,
            "hypotheses per axis of the re-centred grid, as a fraction of the grid's (same step)").range(0.1, 1.0);
    s.field("recentre_sigmas", &C::recentre_sigmas,
            "an axis is narrowed when the peak's spread times this fits in the narrowed half range").range(1.0, 10.0);
  }
};

struct LocalizerConfig {
  std::string mode = "fused";  // fused | ndt-only | intensity-only
  CropConfig crop;
  SamplerConfig sampler;
  InitialOptimizationConfig optimization;
  PoseGridConfig grid;
  // A first, wide pass when the prior is poor (the ESKF just started from GNSS: about 1 m and a few
  // degrees): the same number of hypotheses over a larger range, whose mean centres the normal pass.
  PoseGridConfig initialization_grid{20, 20, 20, 3.0, 3.0, 5.0};
  // Points the wide passes score (an even stride through each sample): they only have to find
  // the mode, and over their range the fast kernels cost about seven times the normal pass's.
  int initialization_ndt_points = 2000;
  int initialization_intensity_points = 10000;
  // A coarse pass's grid is too coarse to rank its modes: its steps (0.3 m) are wider than the
  // peak of the true pose (a few cm laterally), so which mode has a hypothesis near its top is
  // chance. Its best separated local maxima, up to this many, are each scored again on a grid a
  // third as wide around itself, at the height and attitude optimized there, and the one with the
  // most posterior mass centres the search (the runner-up's share decides whether it is several).
  int search_candidates = 3;
  // When the chosen distribution peaks on the grid's outermost hypotheses of an axis, the pose may
  // lie beyond the grid, whose truncated posterior would then understate both the error and the
  // spread: the grid grows by this fraction of its configured size beyond that edge (only the new
  // hypotheses are scored), at most edge_extensions times. By quarters, twice, the grid reaches as
  // far as one half would, with the same errors over the four simulated clips, and where one
  // quarter suffices (most growths) it adds 2000 hypotheses instead of 4000.
  int edge_extensions = 2;
  double edge_extension_fraction = 0.25;
  SearchWindowConfig search;
  ScoringConfig scoring;
  PosteriorConfig posterior;
  RefinementConfig refinement;
  LocalMapConfig local_map;

  // Describes every key for the YAML loader (config::Schema); templated so the library does not
  // depend on the loader.
  template <typename S>
  static void describe(S& s);
};

// The prior of one scan: the ESKF's state interpolated to the scan time (world = UTM, ENU).
struct Prior {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  Eigen::Vector3d velocity_body = Eigen::Vector3d::Zero();          // for deskewing, m/s
  Eigen::Vector3d angular_velocity_body = Eigen::Vector3d::Zero();  // rad/s
  // The prior's own uncertainty (0: unknown). The wide search weighs its hypotheses with it: on a
  // homogeneous highway the longitudinal likelihood has several modes metres apart.
  double position_std_m = 0.0;
  double yaw_std_rad = 0.0;
  // The same along the body's x and y axes (0: unknown): the search window widens with them.
  double longitudinal_std_m = 0.0;
  double lateral_std_m = 0.0;
};

struct StageTimes {
  double preprocess_ms = 0.0, map_ms = 0.0, optimization_ms = 0.0, sampling_ms = 0.0, posterior_ms = 0.0,
         refinement_ms = 0.0, total_ms = 0.0;
  PoseScorer::PhaseTimes sampling;  // the pose sampling's own phases
};

struct LocalizationResult {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  // Over the right perturbation at the reported pose, order x, y, z, roll, pitch, yaw.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  Status status = msg::STATUS_LOST;
  Reason reason = Reason::None;
  Mode mode = Mode::Fused;
  Posterior posterior;
  std::optional<PoseGrid> grid;
  PointCounts counts;
  PreprocessStats preprocess;
  InitialOptimizationResult optimization;
  // The refinement below the grid step, where it ran and was kept (refined).
  RefinementResult refinement;
  bool refined = false;
  StageTimes times;
  uint32_t input_points = 0;
  bool wide_search = false;
  bool coarse_pass = false;  // the window followed a prior wider than the grid (SearchWindowConfig)
  int extensions = 0;  // grid extensions for an edge peak (edge_extensions)
  int candidates = 0;  // modes of the coarse pass scored again around themselves (search_candidates)
  int recentres = 0;   // passes scored again around their peak (SearchWindowConfig::recentre_fraction)
  // How this scan got its map window: the one in use, the prefetched one (ready, or finished while
  // the scan waited), or one built on the scan's path.
  enum class Window { Kept, Prefetched, PrefetchWaited, Built } window = Window::Kept;
};

// Where tiles come from: a TileCache lookup in the node (never blocks; nullptr until loaded), a
// synchronous reader offline. Called from the scan's thread and from the window prefetcher's, so
// it must be safe to call concurrently.
using TileSource = std::function<std::shared_ptr<const mapping::Tile>(const mapping::TileIndex&)>;

class LidarLocalizer {
 public:
  // Throws std::invalid_argument on a bad mode or grid.
  LidarLocalizer(const LocalizerConfig& config, const mapping::TileGrid& grid, TileSource tiles);
  ~LidarLocalizer();  // stops the window prefetcher
  LidarLocalizer(const LidarLocalizer&) = delete;
  LidarLocalizer& operator=(const LidarLocalizer&) = delete;

  const LocalizerConfig& config() const { return config_; }
  Mode mode() const { return mode_; }
  // `seed` varies the random samples per scan (the node uses the scan stamp) while staying repeatable.
  // `wide_search`: run the initialization grid first (for a prior known to be poor).
  LocalizationResult localize(RawScan scan, const Prior& prior, uint64_t seed, bool wide_search = false);
  // The window in use (rebuilt when the vehicle enters another tile or a missing tile arrives).
  const LocalMap* local_map() const { return local_map_.get(); }
  PoseScorer& scorer() { return scorer_; }

 private:
  struct Prefetcher;
  // `pause` (the prefetcher's) is called before each tile is looked up: a tile may be read from disk.
  std::vector<std::shared_ptr<const mapping::Tile>> window_tiles(const mapping::TileIndex& center,
                                                                 const std::function<void()>& pause = {}) const;
  bool height_fits(const LocalMap& map, double z) const;
  // The steps of localize(), in order: the scan's two samples, the height and attitude, the
  // search (coarse search, fine pass, re-centring), the refinement, the reported pose.
  struct Samples {
    BodyPoints ndt;        // for the LM and the refinement, whatever the mode
    BodyPoints intensity;
  };
  Samples sample_scan(RawScan* scan, const Prior& prior, uint64_t seed, PreprocessStats* stats);
  InitialOptimizationResult initial_attitude(const LocalMap& map, LocalPose pose, const BodyPoints& ndt_points,
                                             bool wide_search) const;
  struct Pass;
  Pass search(const LocalMap& map, const Prior& prior, const Eigen::Vector2d& prior_xy, bool wide_search,
              const Samples& points, std::optional<Distribution>* coarse, LocalizationResult* out);
  void report_pose(const LocalMap& map, const LocalPose& pose, const Eigen::Vector3d& offsets,
                   const Distribution* coarse, LocalizationResult* out) const;
  // Within the search: one pass of the configured grid around a pose with its edge growth, and
  // the wide or prior-following coarse search that centres it.
  Pass fine_pass(const LocalMap& map, const PoseGridConfig& window, const Eigen::Vector2d& center, double heading,
                 const BodyPoints& ndt, const BodyPoints& intensity, LocalizationResult* out);
  PoseGridConfig recentred_window(const Distribution& peak) const;
  std::optional<Distribution> coarse_search(const LocalMap& map, const Prior& prior, const Eigen::Vector2d& prior_xy,
                                            bool wide_search, const BodyPoints& lm_points, const BodyPoints& ndt,
                                            const BodyPoints& intensity, Eigen::Vector2d* center, double* heading,
                                            LocalizationResult* out);
  const LocalMap& window_for(const Prior& prior, LocalizationResult::Window* how);
  std::optional<RefinementResult> refine(const LocalMap& map, const PoseGrid& grid, const LocalPose& start,
                                         const BodyPoints& ndt_points, const LocalizationResult& out) const;

  LocalizerConfig config_;
  Mode mode_;
  mapping::TileGrid grid_;
  TileSource tiles_;
  std::shared_ptr<const LocalMap> local_map_;
  size_t window_tiles_ = 0;
  PoseScorer scorer_;
  std::unique_ptr<Prefetcher> prefetcher_;
};

template <typename S>
void LocalizerConfig::describe(S& s) {
  s.field("mode", &LocalizerConfig::mode, "which likelihoods decide: fused, ndt-only or intensity-only")
      .one_of({"fused", "ndt-only", "intensity-only"});
  s.section("crop", &LocalizerConfig::crop, "points kept from the scan (body frame)");
  s.section("sampler", &LocalizerConfig::sampler, "the two point samplers");
  s.section("optimization", &LocalizerConfig::optimization, "initial optimization of z, roll, pitch (Ceres LM)");
  s.section("grid", &LocalizerConfig::grid, "hypothesis grid of the pose sampling");
  s.section("initialization_grid", &LocalizerConfig::initialization_grid, "the wide first pass for a poor prior");
  s.field("initialization_ndt_points", &LocalizerConfig::initialization_ndt_points, "NDT points of the wide passes")
      .range(100, 100000);
  s.field("initialization_intensity_points", &LocalizerConfig::initialization_intensity_points,
          "intensity points of the wide passes").range(100, 1000000);
  s.field("search_candidates", &LocalizerConfig::search_candidates,
          "modes of a coarse pass scored again around themselves, the one with the most mass kept (1: the best hypothesis)")
      .range(1, 8);
  s.field("edge_extensions", &LocalizerConfig::edge_extensions,
          "times the grid grows beyond an edge where the distribution peaks")
      .range(0, 5);
  s.field("edge_extension_fraction", &LocalizerConfig::edge_extension_fraction,
          "each growth, as a fraction of the grid's configured steps on that axis")
      .range(0.05, 2.0);
  s.section("search", &LocalizerConfig::search, "the search window: following the prior's uncertainty, re-centring");
  s.section("scoring", &LocalizerConfig::scoring, "likelihood costs");
  s.section("posterior", &LocalizerConfig::posterior, "probabilities, covariance and status");
  s.section("refinement", &LocalizerConfig::refinement, "the sampled pose refined below the grid step (NDT Gauss-Newton)");
  s.section("local_map", &LocalizerConfig::local_map, "the map window around the vehicle");
}

}  // namespace milepost::lidar_localizer
