// The localizer's worker pool: every index runs once per job on its own thread, the threads are
// kept from job to job, and an exception in any of them reaches the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "milepost/lidar_localizer/worker_pool.hpp"

namespace milepost::lidar_localizer {
namespace {

TEST(WorkerPool, EveryIndexRunsOnceOnItsOwnThreadAndTheThreadsAreKept) {
  WorkerPool pool;
  std::set<std::thread::id> first_ids;
  for (int job = 0; job < 200; ++job) {
    std::vector<int> calls(3, 0);
    std::vector<std::thread::id> ids(3);
    pool.run(3, [&](int w) {
      ++calls[static_cast<size_t>(w)];
      ids[static_cast<size_t>(w)] = std::this_thread::get_id();
    });
    EXPECT_EQ(calls, (std::vector<int>{1, 1, 1}));
    EXPECT_EQ(ids[0], std::this_thread::get_id());
    EXPECT_EQ(std::set<std::thread::id>(ids.begin(), ids.end()).size(), 3u);
    if (job == 0) first_ids.insert(ids.begin() + 1, ids.end());
    EXPECT_EQ(std::set<std::thread::id>(ids.begin() + 1, ids.end()), first_ids) << "job " << job;
  }
  EXPECT_EQ(pool.size(), 2u);
}

TEST(WorkerPool, ASmallerJobUsesFewerThreadsAndOneRunsOnTheCaller) {
  WorkerPool pool;
  std::atomic<int> sum{0};
  pool.run(4, [&](int w) { sum += w + 1; });
  EXPECT_EQ(sum.load(), 10);
  sum = 0;
  pool.run(2, [&](int w) { sum += w + 1; });
  EXPECT_EQ(sum.load(), 3);
  std::thread::id id;
  pool.run(1, [&](int) { id = std::this_thread::get_id(); });
  EXPECT_EQ(id, std::this_thread::get_id());
  EXPECT_EQ(pool.size(), 3u);
}

TEST(WorkerPool, AnExceptionOnAPoolThreadReachesTheCallerAndThePoolGoesOn) {
  WorkerPool pool;
  EXPECT_THROW(pool.run(2, [](int w) {
    if (w == 1) throw std::runtime_error("worker");
  }),
               std::runtime_error);
  EXPECT_THROW(pool.run(2, [](int w) {
    if (w == 0) throw std::invalid_argument("caller");
  }),
               std::invalid_argument);
  std::atomic<int> runs{0};
  pool.run(2, [&](int) { ++runs; });
  EXPECT_EQ(runs.load(), 2);
}

}  // namespace
}  // namespace milepost::lidar_localizer
