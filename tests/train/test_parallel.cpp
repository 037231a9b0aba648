// tools/train/parallel: every job runs once, the progress count is serialised, a job's exception
// reaches the caller, and the thread count is the caller's.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "tools/train/parallel.hpp"

namespace {

using sb::train::parallel_for;

TEST(ParallelFor, EveryJobRunsExactlyOnce) {
  for (int threads : {1, 2, 4}) {
    std::vector<std::atomic<int>> runs(97);
    parallel_for(97, threads, [&](int i) { ++runs[static_cast<std::size_t>(i)]; });
    for (const std::atomic<int>& r : runs) EXPECT_EQ(r.load(), 1) << threads << " threads";
  }
}

TEST(ParallelFor, OnDoneCountsOneToNInOrder) {
  std::vector<int> counts;
  parallel_for(
      40, 3, [](int) {}, [&](int done) { counts.push_back(done); });
  ASSERT_EQ(counts.size(), 40u);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(counts[static_cast<std::size_t>(i)], i + 1);
}

TEST(ParallelFor, NothingToDo) {
  bool ran = false;
  parallel_for(0, 2, [&](int) { ran = true; });
  EXPECT_FALSE(ran);
}

TEST(ParallelFor, AJobsExceptionReachesTheCaller) {
  EXPECT_THROW(parallel_for(50, 2,
                            [](int i) {
                              if (i == 17) throw std::runtime_error("job 17");
                            }),
               std::runtime_error);
}

TEST(ParallelFor, UsesNoMoreThreadsThanAskedFor) {
  std::mutex mutex;
  std::set<std::thread::id> ids;
  parallel_for(64, 2, [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const std::lock_guard lock(mutex);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_LE(ids.size(), 2u);
  ids.clear();
  parallel_for(16, 1, [&](int) {
    const std::lock_guard lock(mutex);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids.size(), 1u);
}

}  // namespace
