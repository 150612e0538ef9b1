// milepost-lidar-localizer: the LiDAR localizer node. /sensors/lidar/points and the prior
// (/localization/eskf, or /ground_truth/pose plus noise where no ESKF runs) in,
// /localization/lidar_pose out, stamped with the scan time. Scans are localized on a worker thread,
// so DDS callbacks never wait; when the worker falls behind, the oldest waiting scan is dropped and
// counted.
#include "milepost/common/node_main.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/lidar_localizer/localizer.hpp"
#include "milepost/lidar_localizer/node_config.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/lidar_localizer/scan_localizer.hpp"
#include "milepost/mapping/tile_cache.hpp"

#include <chrono>
#include <condition_variable>
#include <optional>
#include <thread>

namespace milepost {
namespace {

using namespace lidar_localizer;


int run(Node& node, const LidarLocalizerNodeConfig& cfg, const cli::ArgParser&) {
  if (cfg.map_dir.empty()) throw config::ConfigError("<config>", 0, "map_dir", "is required (the map directory)");
  mapping::TileCacheOptions cache_options;
  cache_options.radius_m = cfg.map_radius_m;
  cache_options.max_tiles = static_cast<size_t>(cfg.map_max_tiles);
  mapping::TileCache cache(cfg.map_dir, cache_options);
  ScanLocalizer scans(cfg, cache.grid(), [&cache](const mapping::TileIndex& i) { return cache.find(i); });
  PriorHistory& history = scans.history();
  auto pub = node.advertise<msg::LidarPose>(topics::kLidarPose, find_topic(topics::kLidarPose)->qos);
  Counter& received = node.counter("scans received");
  Counter& dropped = node.counter("scans dropped (worker behind)");
  Counter& no_prior = node.counter("scans without a prior");
  Counter& published = node.counter("lidar poses published");
  Counter& bad_scans = node.counter("scans rejected (malformed)");
  Counter& stale_prior = node.counter("prior samples rejected (out of order)");
  Counter& ok = node.counter("status OK");
  Counter& degraded = node.counter("status DEGRADED");
  Counter& lost = node.counter("status LOST");
  Counter& wide_searches = node.counter("wide searches (poor prior)");

  std::mutex mutex;
  std::condition_variable wake;
  std::optional<msg::PointCloud> pending;
  bool stop = false;

  if (cfg.prior_source == "eskf") {
    node.subscribe<msg::Pva>(topics::kEskf, find_topic(topics::kEskf)->qos, [&](const msg::Pva& p) {
      if (!history.add(state_from_pva(p))) stale_prior++;
    }, 200);
  } else {
    node.subscribe<msg::GroundTruth>(topics::kGroundTruth, find_topic(topics::kGroundTruth)->qos, [&](const msg::GroundTruth& g) {
      if (!history.add(state_from_truth(g))) stale_prior++;
    }, 200);
  }
  node.subscribe<msg::PointCloud>(topics::kLidarPoints, find_topic(topics::kLidarPoints)->qos, [&](const msg::PointCloud& c) {
    received++;
    std::lock_guard<std::mutex> lock(mutex);
    if (pending) dropped++;
    pending = c;
    wake.notify_one();
  }, 2);

  std::thread worker([&] {
    PriorNoiseSource noise(cfg.ground_truth_noise);
    bool first = true;
    msg::LidarPose out;
    for (;;) {
      msg::PointCloud cloud;
      {
        std::unique_lock<std::mutex> lock(mutex);
        wake.wait(lock, [&] { return stop || pending.has_value(); });
        if (stop) return;
        cloud = std::move(*pending);
        pending.reset();
      }
      const TimeNs stamp = from_msg_time(cloud.header().stamp());
      // Also while the ESKF has published nothing: its first sample may be on the way, and a paced
      // replay must see the prior an offline run sees.
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(cfg.prior_wait_s);
      while (history.newest() < stamp && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      // The node's own steps around the shared per-scan path: the ground-truth prior's noise,
      // and the map window moved to the prior (waited for at the first scan).
      auto prepare = [&](Prior& prior) {
        if (cfg.prior_source == "ground_truth") prior = PriorNoiseSource::apply(prior, noise.next());
        cache.update(prior.position.x(), prior.position.y());
        if (first) {
          first = false;
          const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(cfg.startup_map_wait_s);
          const mapping::TileIndex center = cache.grid().index_of(prior.position.x(), prior.position.y());
          while (std::chrono::steady_clock::now() < until && cache.manifest().find(center) && !cache.is_loaded(center)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the neighbours, nearest first
        }
      };
      ScanOutcome r;
      try {
        r = scans.process(cloud, static_cast<uint64_t>(dropped.load()), &out, prepare);
      } catch (const std::exception& e) {
        bad_scans++;
        LOG_WARN << "scan " << cloud.header().seq() << ": " << e.what();
        continue;
      }
      if (!r.has_prior) {
        no_prior++;
        if (pub->publish(out)) published++;
        lost++;
        continue;
      }
      if (r.wide_search) wide_searches++;
      if (pub->publish(out)) published++;
      (r.status == msg::STATUS_OK ? ok : r.status == msg::STATUS_DEGRADED ? degraded : lost)++;
    }
  });

  node.every(1.0, [&] {
    const auto st = cache.stats();
    node.set_value("tiles resident", std::to_string(st.resident));
    node.set_value("tile misses", std::to_string(st.misses));
    node.set_health(lost.load() > 0 && ok.load() == 0 ? msg::DIAG_WARN : msg::DIAG_OK,
                    "OK " + std::to_string(ok.load()) + ", DEGRADED " + std::to_string(degraded.load()) + ", LOST " +
                        std::to_string(lost.load()));
  });
  node.spin();
  {
    std::lock_guard<std::mutex> lock(mutex);
    stop = true;
  }
  wake.notify_all();
  worker.join();
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  milepost::NodeMainSpec spec;
  spec.program = "milepost-lidar-localizer";
  spec.component = "lidar_localizer";
  spec.summary =
      "Dual-likelihood LiDAR localizer (NDT + intensity, pose-sampling MLE). Subscribes /sensors/lidar/points and "
      "/localization/eskf (or /ground_truth/pose with prior_source: ground_truth); publishes /localization/lidar_pose.";
  return milepost::run_node<milepost::lidar_localizer::LidarLocalizerNodeConfig>(argc, argv, spec, milepost::run);
}
