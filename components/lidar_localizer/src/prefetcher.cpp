#include "prefetcher.hpp"

#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <functional>

namespace milepost::lidar_localizer {

LidarLocalizer::Prefetcher::~Prefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void LidarLocalizer::Prefetcher::request(const mapping::TileIndex& center, double z) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (wanted_ && *wanted_ == center) return;
  wanted_ = center;
  z_ = z;
  pending_ = true;
  result_.reset();
  wake_.notify_all();
}

std::optional<LidarLocalizer::Prefetcher::Built> LidarLocalizer::Prefetcher::take(const mapping::TileIndex& center, bool* waited) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!wanted_ || *wanted_ != center) return std::nullopt;
  if (pending_) {
    pending_ = false;
    wanted_.reset();
    return std::nullopt;
  }
  if (building_) {
    set_policy(SCHED_OTHER);
    urgent_ = true;  // the scan waits for it: no more pauses
    wake_.notify_all();
    if (waited) *waited = true;
  }
  wake_.wait(lock, [&] { return !building_; });
  wanted_.reset();
  std::optional<Built> out = std::move(result_);
  result_.reset();
  return out;
}

void LidarLocalizer::Prefetcher::scan_started() {
  std::lock_guard<std::mutex> lock(mutex_);
  scanning_ = true;
}

void LidarLocalizer::Prefetcher::scan_finished() {
  std::lock_guard<std::mutex> lock(mutex_);
  scanning_ = false;
  wake_.notify_all();
}

void LidarLocalizer::Prefetcher::retire(std::shared_ptr<const LocalMap> map) {
  if (!map) return;
  std::lock_guard<std::mutex> lock(mutex_);
  retired_.push_back(std::move(map));
  wake_.notify_all();
}

void LidarLocalizer::Prefetcher::set_policy(int policy) {
  sched_param p{};
  p.sched_priority = 0;
  sched_setscheduler(tid_, policy, &p);
}

void LidarLocalizer::Prefetcher::run() {
  tid_ = static_cast<pid_t>(syscall(SYS_gettid));
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || pending_ || retired_.size() > 1; });
    if (stop_) return;
    if (retired_.size() > 1) {  // one is kept for its storage
      std::vector<std::shared_ptr<const LocalMap>> drop(retired_.begin(), retired_.end() - 1);
      retired_.erase(retired_.begin(), retired_.end() - 1);
      lock.unlock();
      drop.clear();
      lock.lock();
      continue;
    }
    std::shared_ptr<const LocalMap> storage;
    if (!retired_.empty() && retired_.back().use_count() == 1) {
      storage = std::move(retired_.back());
      retired_.clear();
    }
    const mapping::TileIndex center = *wanted_;
    const double z = z_;
    pending_ = false;
    building_ = true;
    urgent_ = false;
    lock.unlock();
    set_policy(SCHED_IDLE);
    Built built;
    const std::function<void()> pause = [this] {
      std::unique_lock<std::mutex> l(mutex_);
      wake_.wait(l, [&] { return !scanning_ || urgent_ || stop_; });
    };
    try {
      const auto tiles = owner_.window_tiles(center, pause);
      built.tiles = tiles.size();
      // Every window is made non-const (make_shared<LocalMap>), so taking one back is legal.
      LocalMap* reuse = storage ? const_cast<LocalMap*>(storage.get()) : nullptr;
      built.map = std::make_shared<LocalMap>(tiles, owner_.grid_, center, z, owner_.config_.local_map, reuse, pause);
    } catch (const std::exception&) {
      built.map.reset();
    }
    lock.lock();
    building_ = false;
    if (!pending_ && wanted_ && *wanted_ == center) result_ = std::move(built);
    wake_.notify_all();
  }
}

}  // namespace milepost::lidar_localizer
