#include "milepost/common/executor.hpp"

#include <algorithm>

namespace milepost {

void Executor::post(Task task) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back(std::move(task));
  }
  cv_.notify_one();
}

int Executor::add_timer(std::chrono::nanoseconds period, Task task) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int id = next_timer_id_++;
  timers_.push_back({id, Clock::now() + period, period, std::move(task)});
  cv_.notify_one();
  return id;
}

void Executor::cancel_timer(int id) {
  std::lock_guard<std::mutex> lock(mutex_);
  timers_.erase(std::remove_if(timers_.begin(), timers_.end(),
                               [id](const Timer& t) { return t.id == id; }),
                timers_.end());
}

bool Executor::run_one(Clock::time_point deadline, bool wait) {
  Task task;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      if (stopped_) return false;
      if (!tasks_.empty()) {
        task = std::move(tasks_.front());
        tasks_.pop_front();
        break;
      }
      auto next = std::min_element(timers_.begin(), timers_.end(),
                                   [](const Timer& a, const Timer& b) { return a.due < b.due; });
      const auto now = Clock::now();
      if (next != timers_.end() && next->due <= now) {
        task = next->task;
        // Fixed rate without bursts: skip missed periods rather than run them back to back.
        next->due += next->period;
        if (next->due <= now) next->due = now + next->period;
        break;
      }
      if (!wait || now >= deadline) return false;
      auto until = deadline;
      if (next != timers_.end() && next->due < until) until = next->due;
      cv_.wait_until(lock, until);
    }
  }
  task();
  return true;
}

void Executor::run() {
  while (!stopped()) run_one(Clock::time_point::max(), true);
}

size_t Executor::run_ready() {
  size_t n = 0;
  while (run_one(Clock::now(), false)) ++n;
  return n;
}

bool Executor::run_until(const std::function<bool()>& done, std::chrono::nanoseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!done()) {
    if (stopped() || Clock::now() >= deadline) return done();
    run_one(std::min(deadline, Clock::now() + std::chrono::milliseconds(20)), true);
  }
  return true;
}

void Executor::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  cv_.notify_all();
}

bool Executor::stopped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stopped_;
}

size_t Executor::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return tasks_.size();
}

}  // namespace milepost
