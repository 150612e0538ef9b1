#pragma once
// The threads of the localizer's parallel steps (deskew and crop, the two samplers, the placement,
// the lattice and the kernels of the pose scoring), kept from scan to scan: no thread is created
// per scan. run(n, work) calls work(0) on the caller's thread and work(1) ... work(n - 1) on the
// pool's, and returns when every call has returned; the first exception is rethrown there. The
// pool grows to n - 1 threads the first time n is asked for. One job at a time, from one thread.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace milepost::lidar_localizer {

class WorkerPool {
 public:
  WorkerPool() = default;
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void run(int n, const std::function<void(int)>& work);
  // Threads of the pool (the caller's not counted).
  size_t size() const;

 private:
  void serve(int index);

  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  const std::function<void(int)>* work_ = nullptr;
  int active_ = 0;          // the job's n: pool threads 1 .. n - 1 take part
  uint64_t generation_ = 0;  // one per job
  int pending_ = 0;          // pool threads still in the job
  std::exception_ptr error_;
  bool stop_ = false;
};

}  // namespace milepost::lidar_localizer
