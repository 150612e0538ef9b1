// milepost-bench-localizer: time per stage and per scan of the LiDAR localizer on a simulated
// highway clip, for the paper's configuration (as deployed, in one pass, and from poor priors) and a
// lighter one; one scan through the brute-force reference for comparison; and the same scans through PCL's NDT at
// Autoware's defaults, the matcher the paper compares against.
#include "milepost/common/angles.hpp"
#include "milepost/common/cli.hpp"
#include "milepost/common/config.hpp"
#include "milepost/common/memory.hpp"
#include "milepost/common/text.hpp"
#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/lidar_localizer/drive_evaluation.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/lidar_localizer/tile_source.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/sim/clip.hpp"

#include <milepost/msg/serialization.hpp>

#include <Eigen/Dense>

#if MILEPOST_BENCH_WITH_PCL
#include <pcl/filters/random_sample.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace milepost {
namespace {

namespace fs = std::filesystem;
using namespace lidar_localizer;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())) - 1))];
}

struct Row {
  std::string name;
  std::vector<double> v;
};

// The first scan reads and decodes the map's tiles from disk (the node's tile cache does that in
// the background, ahead of the vehicle): the columns after "p99" leave it out.
void print_rows(const std::vector<Row>& rows) {
  std::printf("  %-26s %9s %9s   %s\n", "stage", "median", "p99", "p99 and max after the first scan");
  for (const auto& r : rows) {
    const std::vector<double> rest(r.v.size() > 1 ? r.v.begin() + 1 : r.v.end(), r.v.end());
    std::printf("  %-26s %7.2f ms %6.2f ms   %6.2f ms %6.2f ms\n", r.name.c_str(), percentile(r.v, 0.5), percentile(r.v, 0.99),
                percentile(rest, 0.99), rest.empty() ? 0.0 : *std::max_element(rest.begin(), rest.end()));
  }
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
constexpr double kDeg = M_PI / 180.0;

// Priors as deployed: the truth plus noise of the size of the ESKF's error at scan time on the
// catalog benchmark (its worst category's RMSE, about 0.04 m along the road, 0.015 m across,
// 0.015 deg), reporting no uncertainty of their own (the ESKF's few centimetres never widen the
// window). On the catalog 1 % of the scans are re-centred, most of them just after the GNSS start.
DriveEvaluationOptions deployed_priors() {
  DriveEvaluationOptions opt;
  opt.noise.longitudinal_m = 0.04;
  opt.noise.lateral_m = 0.015;
  opt.noise.vertical_m = 0.02;
  opt.noise.yaw_deg = 0.015;
  opt.noise.roll_pitch_deg = 0.01;
  opt.prior_reports_noise = false;
  return opt;
}

// Priors off by the drive evaluation's noise (0.3 m / 0.2 m / 0.2 deg, milepost-localize --drive's):
// the peak lies far from the prior on most scans, which are scored a second time around it.
DriveEvaluationOptions poor_priors() {
  DriveEvaluationOptions opt;
  opt.prior_reports_noise = false;
  return opt;
}

// The scans evaluate_drive localizes, with the same priors, so the matchers below see the same inputs.
std::vector<DriveScan> read_drive_scans(const std::string& drive, size_t max_scans) {
  DriveEvaluationOptions opt = poor_priors();
  opt.max_scans = max_scans;
  std::vector<DriveScan> out;
  for_each_drive_scan(drive, opt, [&](DriveScan& d) {
    out.push_back(std::move(d));
    return true;
  });
  return out;
}

// The brute-force reference (score_reference) against PoseScorer on one scan at the paper's
// configuration: the same map window, grid, attitude and point samples.
void bench_reference(const std::string& map, const DriveScan& d) {
  const LocalizerConfig config;  // the paper's configuration
  DirectoryTileSource tiles(map);
  LidarLocalizer localizer(config, tiles.grid(), tiles);
  const LocalizationResult r = localizer.localize(d.scan, d.prior, static_cast<uint64_t>(d.stamp));
  const LocalMap& window = *localizer.local_map();
  RawScan scan = d.scan;
  deskew(d.prior.velocity_body, d.prior.angular_velocity_body, &scan);
  const BodyPoints kept = crop(scan.points, config.crop);
  const BodyPoints ndt = sample_voxel_grid(kept, config.sampler.ndt_voxel_m, config.sampler.ndt_points, 1);
  const BodyPoints intensity =
      sample_grid_2d(road_band(kept, config.sampler.intensity_max_range_m, config.sampler.intensity_max_z_m),
                     config.sampler.intensity_grid_m, config.sampler.intensity_points, 2);  // the localizer's band
  const PoseGrid& grid = *r.grid;
  const Attitude& att = r.optimization.attitude;

  CostVolume ref, fast;
  auto t = Clock::now();
  score_reference(window, grid, att, ndt, intensity, config.scoring, &ref);
  const double ref_ms = ms_since(t);
  std::vector<double> fast_ms;
  for (int i = 0; i < 5; ++i) {
    t = Clock::now();
    localizer.scorer().score(window, grid, att, ndt, intensity, config.scoring, &fast);
    fast_ms.push_back(ms_since(t));
  }
  double ndt_diff = 0.0, int_diff = 0.0;
  for (size_t h = 0; h < ref.ndt.size(); ++h) {
    ndt_diff = std::max(ndt_diff, std::abs(ref.ndt[h] - fast.ndt[h]) / std::max(1.0, std::abs(ref.ndt[h])));
    int_diff = std::max(int_diff, std::abs(ref.intensity[h] - fast.intensity[h]) / std::max(1.0, std::abs(ref.intensity[h])));
  }
  std::printf("\nbrute-force reference, one scan, paper configuration (%zu hypotheses x (%zu NDT + %zu intensity points, "
              "as many as the scan has up to 5000 + 30000))\n",
              grid.size(), ndt.size(), intensity.size());
  std::printf("  score_reference (one thread)   %9.1f ms\n", ref_ms);
  std::printf("  PoseScorer (%d threads, %s) %6.2f ms median of 5  -> %.0fx faster\n", config.scoring.threads,
              localizer.scorer().kernel() == PoseScorer::Kernel::Avx512 ? "AVX-512" : "portable",
              percentile(fast_ms, 0.5), ref_ms / percentile(fast_ms, 0.5));
  std::printf("  largest relative cost difference: NDT %.2e, intensity %.2e\n", ndt_diff, int_diff);
}

#if MILEPOST_BENCH_WITH_PCL
// The mapping drive's points placed with the ground truth at each point's own time (as the map
// builder places them), relative to `origin` so float keeps millimetres, on a 0.2 m voxel grid
// (the usual density of an Autoware pointcloud_map.pcd).
pcl::PointCloud<pcl::PointXYZ>::Ptr mapping_drive_cloud(const std::string& mcap_path, const Eigen::Vector3d& origin,
                                                        const mapping::DriveMapOptions& opt, size_t* raw_points) {
  const TruthTrack truth(mcap_path);
  auto dense = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  mcap::IndexedReader reader(mcap_path);
  mcap::ReadMessagesOptions ro;
  ro.topics = {topics::kLidarPoints};
  msg::PointCloud cloud;
  reader.read_messages(ro, [&](const mcap::MessageView& v) {
    msg::deserialize(v.message.data, cloud, "a " + topics::kLidarPoints + " message in " + mcap_path);
    const RawScan s = scan_from_msg(cloud);
    const TimeNs stamp = from_msg_time(cloud.header().stamp());
    float last = std::nanf("");
    bool have = false;
    TruthSample pose;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    for (size_t i = 0; i < s.points.size(); ++i) {
      if (!(s.time_offset[i] == last)) {  // neighbours share a firing time: one interpolation each
        last = s.time_offset[i];
        have = truth.at(stamp + static_cast<TimeNs>(std::llround(static_cast<double>(last) * 1e9)), &pose);
        if (have) R = pose.orientation.toRotationMatrix();
      }
      const Eigen::Vector3d body(s.points.x[i], s.points.y[i], s.points.z[i]);
      if (!have || !body.allFinite() || body.norm() > opt.max_range_m) continue;
      const Eigen::Vector3d w = pose.position + R * body;
      if (w.z() - pose.position.z() > opt.max_height_m) continue;
      const Eigen::Vector3d l = w - origin;
      dense->push_back(pcl::PointXYZ(static_cast<float>(l.x()), static_cast<float>(l.y()), static_cast<float>(l.z())));
    }
    return true;
  });
  *raw_points = dense->size();
  auto target = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(0.2f, 0.2f, 0.2f);
  grid.setInputCloud(dense);
  grid.filter(*target);
  return target;
}

// PCL's NormalDistributionsTransform at Autoware's ndt_scan_matcher defaults on the same scans and
// priors: resolution 2.0 m, step size 0.1, transformation epsilon 0.01, 30 iterations; the source
// is the scan (deskewed with the truth's motion and cropped as the localizer crops it) on a 3 m
// voxel grid, then a random 1500 points.
void bench_pcl_ndt(const std::string& clip, const std::vector<DriveScan>& scans) {
  const std::string mapping_mcap = (fs::path(clip) / "mapping.mcap").string();
  if (!fs::exists(mapping_mcap)) {
    std::printf("\nPCL NDT: skipped, %s is absent (the target is built from the mapping drive)\n", mapping_mcap.c_str());
    return;
  }
  const Eigen::Vector3d origin = scans.front().truth.position.array().round().matrix();
  auto t = Clock::now();
  size_t raw = 0;
  const mapping::DriveMapOptions map_options;  // the map builder's range and height limits
  const auto target = mapping_drive_cloud(mapping_mcap, origin, map_options, &raw);
  pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
  ndt.setResolution(2.0f);
  ndt.setStepSize(0.1);
  // Autoware's trans_epsilon 0.01 stops when a step moves less than 0.01 m (ndt_omp compares the
  // step's norm); PCL >= 1.12 compares the squared translation of the step, so the same rule is 1e-4
  // here (0.01 would stop after the first step, which the 0.1 step size keeps below 0.1 m).
  ndt.setTransformationEpsilon(0.01 * 0.01);
  ndt.setMaximumIterations(30);
  ndt.setInputTarget(target);
  const double target_ms = ms_since(t);

  const CropConfig crop_config;
  std::vector<double> filter_ms, align_ms, iterations, lat, lon, yaw;
  size_t converged = 0;
  for (const DriveScan& d : scans) {
    t = Clock::now();
    RawScan scan = d.scan;
    deskew(d.truth.velocity_body, d.truth.angular_velocity_body, &scan);
    const BodyPoints kept = crop(scan.points, crop_config);
    auto body = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    body->reserve(kept.size());
    for (size_t i = 0; i < kept.size(); ++i) body->push_back(pcl::PointXYZ(kept.x[i], kept.y[i], kept.z[i]));
    auto voxels = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setLeafSize(3.0f, 3.0f, 3.0f);
    vg.setInputCloud(body);
    vg.filter(*voxels);
    auto source = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::RandomSample<pcl::PointXYZ> rs;
    rs.setSample(1500);
    rs.setSeed(static_cast<unsigned int>(d.stamp % 1000003));
    rs.setInputCloud(voxels);
    rs.filter(*source);
    filter_ms.push_back(ms_since(t));

    Eigen::Matrix4f guess = Eigen::Matrix4f::Identity();
    guess.block<3, 3>(0, 0) = quaternion_from_rpy(d.prior.roll, d.prior.pitch, d.prior.yaw).toRotationMatrix().cast<float>();
    guess.block<3, 1>(0, 3) = (d.prior.position - origin).cast<float>();
    pcl::PointCloud<pcl::PointXYZ> aligned;
    t = Clock::now();
    ndt.setInputSource(source);
    ndt.align(aligned, guess);
    align_ms.push_back(ms_since(t));
    iterations.push_back(ndt.getFinalNumIteration());
    if (ndt.hasConverged()) ++converged;

    const Eigen::Matrix4d T = ndt.getFinalTransformation().cast<double>();
    const Eigen::Matrix3d R_gt = d.truth.orientation.toRotationMatrix();
    const Eigen::Vector3d e = R_gt.transpose() * (T.block<3, 1>(0, 3) + origin - d.truth.position);
    lon.push_back(e.x());
    lat.push_back(e.y());
    yaw.push_back(wrap_angle(roll_pitch_yaw(Eigen::Quaterniond(T.block<3, 3>(0, 0))).z() -
                       roll_pitch_yaw(d.truth.orientation).z()) / kDeg);
  }
  auto rmse = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
  };
  auto max_abs = [](const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  };
  std::printf("\nPCL %d.%d.%d NormalDistributionsTransform at Autoware's defaults (%zu scans, one thread)\n",
              PCL_MAJOR_VERSION, PCL_MINOR_VERSION, PCL_REVISION_VERSION, scans.size());
  std::printf("  target: the mapping drive's own points (%zu, placed with the ground truth), 0.2 m voxel grid -> %zu points\n"
              "          for the whole clip (every pose's 80 m surroundings), built once in %.0f ms (not counted)\n",
              raw, target->size(), target_ms);
  std::printf("  source: cropped scan, 3 m voxel grid, random 1500 points; resolution 2 m, step 0.1, epsilon 0.01 m, 30 iterations\n");
  std::printf("  %-26s %9s %9s\n", "stage", "median", "p99");
  std::printf("  %-26s %7.2f ms %6.2f ms\n", "source filters", percentile(filter_ms, 0.5), percentile(filter_ms, 0.99));
  std::printf("  %-26s %7.2f ms %6.2f ms\n", "align", percentile(align_ms, 0.5), percentile(align_ms, 0.99));
  std::printf("  iterations median %.0f, max %.0f; converged %zu of %zu\n", percentile(iterations, 0.5),
              percentile(iterations, 1.0), converged, scans.size());
  std::printf("  error vs ground truth: lateral RMSE %.3f m (max %.3f), longitudinal RMSE %.3f m (max %.3f), yaw RMSE %.3f deg (max %.3f)\n",
              rmse(lat), max_abs(lat), rmse(lon), max_abs(lon), rmse(yaw), max_abs(yaw));
}
#endif

int run(int argc, char** argv) {
  cli::ArgParser args("milepost-bench-localizer",
                      "Times the LiDAR localizer per stage on a simulated highway clip (generated unless --clip is "
                      "given): the paper's configuration (8000 hypotheses, 5000 NDT points, 30000 intensity points) "
                      "as deployed (priors off by the ESKF's few centimetres), in one pass (the grid never grows beyond an edge peak) "
                      "and from priors 0.3 m / 0.2 m / 0.2 deg off, and a lighter one, plus one scan through the brute-force "
                      "reference, and the same scans from the poor priors through PCL's NDT at Autoware's defaults (error "
                      "and time per scan).");
  args.option("clip", "DIR", "a clip directory with test.mcap, mapping.mcap and map/ (default: generate one)")
      .option("scans", "N", "scans per configuration", "40")
      .option("work", "DIR", "where a generated clip goes", "/tmp/milepost-bench-localizer")
      .option("warmup", "N",
              "scans localized first with the paper configuration and reported apart: a fresh process grows its "
              "heap and builds its first windows (a node does so once, at start-up)",
              "20")
      .option("rate-hz", "HZ",
              "scans per second at most, as the sensor delivers them (the map window prefetch runs between scans); "
              "0: back to back",
              "10")
      .flag("skip-reference", "do not run the brute-force reference (it takes tens of seconds)")
      .flag("skip-pcl", "do not run PCL's NDT")
      .option("set", "KEY=VALUE",
              "override one localizer config key (as under lidar_localizer.localizer), in every configuration and the warm-up",
              std::nullopt, true);
  if (!args.parse(argc, argv)) return 0;
  const LocalizerConfig base = config::load<LocalizerConfig>("", args.get_all("set"));
  keep_large_blocks_in_heap();  // the nodes' allocation policy (Node does this), so the figures are theirs
  const long long scans_arg = args.get_int("scans");
  if (scans_arg < 1) throw cli::UsageError("--scans: must be at least 1");
  const size_t scans = static_cast<size_t>(scans_arg);
  const long long warmup_arg = args.get_int("warmup");
  if (warmup_arg < 0) throw cli::UsageError("--warmup: must be at least 0");
  const double rate_hz = args.get_double("rate-hz");
  if (!(rate_hz >= 0.0 && rate_hz <= 1000.0)) throw cli::UsageError("--rate-hz: must be within 0..1000");
  std::string clip = args.get_optional("clip").value_or("");
  if (clip.empty()) {
    clip = args.get("work");
    if (!fs::exists(fs::path(clip) / "map" / mapping::kManifestFileName)) {
      std::cout << "generating a 250 m highway clip (paper LiDAR rig) in " << clip << " ...\n";
      sim::ClipOptions o;
      o.length_m = 250.0;
      o.out_dir = clip;
      o.rig_preset = "paper";
      sim::generate_clip_pair(sim::load_scenario(std::string(MILEPOST_SOURCE_DIR) + "/components/sim/scenarios/highway_1.yaml"), o);
      mapping::MapBuilder builder;
      mapping::add_drive(builder, (fs::path(clip) / "mapping.mcap").string(), mapping::DriveMapOptions{});
      mapping::write_map((fs::path(clip) / "map").string(), builder.build(), mapping::ManifestInfo{14, mapping::Hemisphere::North, "unknown", {"mapping.mcap"}, {}});
    }
  }
  const std::string drive = (fs::path(clip) / "test.mcap").string(), map = (fs::path(clip) / "map").string();
  std::cout << "clip " << clip << "; AVX-512 kernels " << (PoseScorer::avx512_available() ? "yes" : "no (portable)") << "; scans "
            << (rate_hz > 0.0 ? "at most " + text::fixed(rate_hz, 1) + " per second (the sensor's rate)" : std::string("back to back"))
            << "\n";

  // Paces the scans at rate_hz: the next one starts one sensor period after this one did, or later.
  auto pacer = [rate_hz] {
    return [rate_hz, next = std::optional<Clock::time_point>()](const FrameError& f) mutable {
      if (rate_hz <= 0.0) return;
      const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
      const Clock::time_point started =
          Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(f.times.total_ms));
      next = std::max(started, next.value_or(started)) + period;
      std::this_thread::sleep_until(*next);
    };
  };
  if (warmup_arg > 0) {
    DriveEvaluationOptions opt = deployed_priors();
    opt.max_scans = static_cast<size_t>(warmup_arg);
    std::vector<double> total;
    auto pace = pacer();
    evaluate_drive(drive, map, base, opt, [&](const FrameError& f, const LocalizationResult&) {
      total.push_back(f.times.total_ms);
      pace(f);
    });
    if (total.empty()) throw std::runtime_error(drive + ": no scan within the ground truth's time span");
    const std::vector<double> rest(total.begin() + 1, total.end());
    std::printf("\nstart-up, a fresh process (paper configuration, %zu scans, not in the figures below): first scan %.1f ms "
                "(its map window built on its path), then median %.1f ms, max %.1f ms\n",
                total.size(), total.front(), rest.empty() ? 0.0 : percentile(rest, 0.5),
                rest.empty() ? 0.0 : *std::max_element(rest.begin(), rest.end()));
  }

  struct Variant {
    std::string name;
    LocalizerConfig config;
    DriveEvaluationOptions priors;
  };
  std::vector<Variant> variants(4, Variant{"", base, deployed_priors()});
  variants[0].name = "paper: 20x20x20 hypotheses, 5000 NDT + 30000 intensity points";
  variants[1].name = "paper, one pass (edge_extensions 0: the grid never grows beyond an edge peak)";
  variants[1].config.edge_extensions = 0;
  variants[2].name = "paper, priors 0.3 m / 0.2 m / 0.2 deg off (most scans re-centred on their peak)";
  variants[2].priors = poor_priors();
  variants[3].name = "light: 10x10x10 hypotheses, 2000 NDT + 10000 intensity points";
  variants[3].config.grid.longitudinal_steps = variants[3].config.grid.lateral_steps = variants[3].config.grid.yaw_steps = 10;
  variants[3].config.sampler.ndt_points = 2000;
  variants[3].config.sampler.intensity_points = 10000;
  for (const auto& var : variants) {
    std::vector<Row> rows{{"preprocess", {}}, {"map window", {}}, {"initial optimization (LM)", {}},
                          {"pose sampling", {}}, {"posterior", {}}, {"refinement", {}}, {"total", {}},
                          {"  sampling: placement", {}}, {"  sampling: lattice", {}}, {"  sampling: kernels", {}}};
    DriveEvaluationOptions opt = var.priors;
    opt.max_scans = scans;
    size_t windows[4] = {0, 0, 0, 0};
    size_t grown = 0, recentred = 0, coarse = 0, refined = 0;
    std::vector<double> ndt_used, intensity_used;
    auto pace = pacer();
    const auto frames = evaluate_drive(drive, map, var.config, opt, [&](const FrameError& f, const LocalizationResult& r) {
      pace(f);
      ++windows[static_cast<int>(r.window)];
      grown += r.extensions > 0 ? 1 : 0;
      recentred += r.recentres > 0 ? 1 : 0;
      coarse += r.coarse_pass ? 1 : 0;
      ndt_used.push_back(r.counts.ndt);
      intensity_used.push_back(r.counts.intensity);
      rows[0].v.push_back(f.times.preprocess_ms);
      rows[1].v.push_back(f.times.map_ms);
      rows[2].v.push_back(f.times.optimization_ms);
      rows[3].v.push_back(f.times.sampling_ms);
      rows[4].v.push_back(f.times.posterior_ms);
      rows[5].v.push_back(f.times.refinement_ms);
      rows[6].v.push_back(f.times.total_ms);
      rows[7].v.push_back(f.times.sampling.placement_ms);
      rows[8].v.push_back(f.times.sampling.lattice_ms);
      rows[9].v.push_back(f.times.sampling.kernels_ms);
      refined += r.refined ? 1 : 0;
    });
    const DriveSummary s = summarize(frames);
    std::printf("\n%s (%zu scans)\n", var.name.c_str(), frames.size());
    std::printf("  points scored per scan (median): %.0f NDT + %.0f intensity (the samplers take all a scan has below their counts)\n",
                percentile(ndt_used, 0.5), percentile(intensity_used, 0.5));
    std::printf("  error vs ground truth: lateral RMSE %.3f m (max %.3f), longitudinal RMSE %.3f m (max %.3f), yaw RMSE %.3f deg (max %.3f)\n",
                s.lateral_rmse, s.lateral_max, s.longitudinal_rmse, s.longitudinal_max, s.yaw_rmse_deg, s.yaw_max_deg);
    print_rows(rows);
    std::printf("  map windows: %zu prefetched (%zu of them waited for), %zu built on the scan's path (the first scan's included)\n",
                windows[1] + windows[2], windows[2], windows[3]);
    std::printf("  grid grown beyond an edge peak (the added hypotheses scored, in the times above): %zu scans\n", grown);
    std::printf("  re-centred on a peak far from the prior: %zu scans; coarse pass for a wide prior: %zu scans\n", recentred, coarse);
    std::printf("  refined below the grid step: %zu scans\n", refined);
  }
  std::cout << "\ntarget (paper configuration): total median <= 46 ms, p99 <= 60 ms" << std::endl;

  const bool reference = !args.has("skip-reference"), pcl = !args.has("skip-pcl");
  if (reference || pcl) {
    const std::vector<DriveScan> drive_scans = read_drive_scans(drive, scans);
    if (drive_scans.empty()) throw std::runtime_error(drive + ": no scan within the ground truth's time span");
    if (reference) bench_reference(map, drive_scans.front());
#if MILEPOST_BENCH_WITH_PCL
    if (pcl) bench_pcl_ndt(clip, drive_scans);
#else
    if (pcl) std::printf("\nPCL NDT: not built (PCL was not found when this benchmark was configured)\n");
#endif
  }
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  return milepost::cli::run_main("milepost-bench-localizer", [&] { return milepost::run(argc, argv); });
}
