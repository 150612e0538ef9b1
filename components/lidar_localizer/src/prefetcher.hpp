#pragma once
// The localizer's window prefetcher (an internal part of LidarLocalizer).
#include <sys/types.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "milepost/lidar_localizer/localizer.hpp"

namespace milepost::lidar_localizer {

// The next window, built on a thread of its own under SCHED_IDLE, and only between scans: it
// waits while a scan is localized (at slices of the tile reads and of the build), because beside
// the scan's threads it took their caches and memory bandwidth even on a core they left free (on
// the paper rig one such scan's kernels took 46 ms instead of 25). Scans are 100 ms apart and take
// about half of that, so the build finishes in the gaps. At nice 10 it had taken a tenth of a core
// from the pose sampling. A scan entering the tile before the build is done builds the window
// itself, or lets the build under way finish at normal priority and without pauses.
// It also takes back the window the scan's thread has finished with (tens of MB): the next build
// writes into its arrays, since faulting in fresh pages slowed the scans running beside it.
struct LidarLocalizer::Prefetcher {
  struct Built {
    std::shared_ptr<const LocalMap> map;  // null when the build threw: the scan's path builds and reports
    size_t tiles = 0;
  };

  explicit Prefetcher(const LidarLocalizer& owner) : owner_(owner), thread_([this] { run(); }) {}
  ~Prefetcher();

  void request(const mapping::TileIndex& center, double z);

  // The window requested for `center`; nullopt if another was requested or the build has not
  // started (the caller builds it: that is no slower). A build under way is finished at normal
  // priority, since an idle-priority thread on a loaded machine would hardly run.
  std::optional<Built> take(const mapping::TileIndex& center, bool* waited);

  // A scan is being localized between these two: builds wait.
  void scan_started();
  void scan_finished();

  void retire(std::shared_ptr<const LocalMap> map);

 private:
  void set_policy(int policy);  // best effort: a thread that cannot change stays as it is
  void run();

  const LidarLocalizer& owner_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false, pending_ = false, building_ = false, scanning_ = false, urgent_ = false;
  std::optional<mapping::TileIndex> wanted_;
  double z_ = 0.0;
  std::atomic<pid_t> tid_{0};
  std::optional<Built> result_;
  std::vector<std::shared_ptr<const LocalMap>> retired_;
  std::thread thread_;  // last: starts once the members above exist
};

}  // namespace milepost::lidar_localizer
