#include "milepost/common/executor.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>

namespace milepost {
namespace {

TEST(Executor, TasksPostedFromOtherThreadsRunOnTheExecutorThreadInOrder) {
  Executor ex;
  std::vector<int> order;
  std::set<std::thread::id> threads;
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) {
      ex.post([&, i] {
        order.push_back(i);
        threads.insert(std::this_thread::get_id());
      });
    }
    ex.post([&] { ex.stop(); });
  });
  ex.run();
  producer.join();
  ASSERT_EQ(order.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(order[i], i);
  ASSERT_EQ(threads.size(), 1u);
  EXPECT_EQ(*threads.begin(), std::this_thread::get_id());
}

TEST(Executor, TimersFireRepeatedlyUntilCancelled) {
  Executor ex;
  int ticks = 0;
  int id = 0;
  id = ex.add_timer(std::chrono::milliseconds(5), [&] {
    if (++ticks == 3) ex.cancel_timer(id);
  });
  ex.run_until([&] { return ticks >= 3; }, std::chrono::seconds(5));
  EXPECT_EQ(ticks, 3);
  ex.run_until([] { return false; }, std::chrono::milliseconds(30));
  EXPECT_EQ(ticks, 3);
}

TEST(Executor, StopFromAnotherThreadEndsRun) {
  Executor ex;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ex.stop();
  });
  ex.run();
  stopper.join();
  EXPECT_TRUE(ex.stopped());
}

TEST(Executor, RunReadyDoesNotWait) {
  Executor ex;
  int n = 0;
  ex.post([&] { ++n; });
  ex.post([&] { ++n; });
  EXPECT_EQ(ex.run_ready(), 2u);
  EXPECT_EQ(ex.run_ready(), 0u);
  EXPECT_EQ(n, 2);
}

}  // namespace
}  // namespace milepost
