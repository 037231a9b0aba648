#include "tools/train/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <mutex>
#include <thread>

namespace sb::train {

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallel_for(int n, int threads, const std::function<void(int)>& job,
                  const std::function<void(int)>& on_done) {
  if (n <= 0) return;
  std::mutex mutex;
  int done = 0;
  // An arena of its own caps the threads at the caller's count. One job per task: an episode
  // takes milliseconds to seconds, so TBB's chunking would only unbalance the threads. TBB
  // cancels the remaining jobs after a throw and rethrows the first exception here.
  tbb::task_arena arena(std::min(resolve_threads(threads), n));
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, n, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int i = range.begin(); i != range.end(); ++i) {
            job(i);
            if (!on_done) continue;
            const std::lock_guard lock(mutex);
            ++done;
            on_done(done);
          }
        },
        tbb::simple_partitioner());
  });
}

}  // namespace sb::train
