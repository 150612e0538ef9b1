#pragma once
// The node's single-threaded executor. DDS listener threads only post work here; every
// subscription callback and timer runs on the one thread that calls run(), so component
// libraries never see a DDS thread and need no locks.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <queue>
#include <vector>

namespace milepost {

class Executor {
 public:
  using Clock = std::chrono::steady_clock;
  using Task = std::function<void()>;

  // Thread-safe: queue a task (FIFO).
  void post(Task task);
  // Thread-safe: a periodic task on the executor thread (wall-clock period; for heartbeats and
  // live publishing, never for estimation). Returns a timer id.
  int add_timer(std::chrono::nanoseconds period, Task task);
  void cancel_timer(int id);

  // Runs tasks and timers until stop(). Returns at once if stop() was already called.
  void run();
  // Runs what is ready now (tasks, due timers) without waiting; returns the count run.
  size_t run_ready();
  // Runs until `done()` is true, stop() is called or `timeout` passes; true if done() held.
  bool run_until(const std::function<bool()>& done, std::chrono::nanoseconds timeout);
  // Thread-safe and async-signal-free (called from the shutdown thread).
  void stop();
  bool stopped() const;
  size_t pending() const;

 private:
  struct Timer {
    int id;
    Clock::time_point due;
    std::chrono::nanoseconds period;
    Task task;
  };
  // Runs one task or due timer; waits up to `deadline` for one. False when nothing ran.
  bool run_one(Clock::time_point deadline, bool wait);

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Task> tasks_;
  std::vector<Timer> timers_;
  int next_timer_id_ = 1;
  bool stopped_ = false;
};

}  // namespace milepost
