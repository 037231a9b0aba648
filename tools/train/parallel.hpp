#pragma once
// Runs jobs 0..n-1 on a few threads. Each job writes only its own result slot, so what is
// computed never depends on the thread count or on which thread took which job.
#include <functional>

namespace sb::train {

// job(i) for every i in [0, n), on `threads` threads (<= 0: all hardware threads). on_done
// (optional) is called after each job with the count finished so far, serialised under a lock.
// The first exception a job throws is rethrown here after every thread has stopped.
void parallel_for(int n, int threads, const std::function<void(int)>& job,
                  const std::function<void(int)>& on_done = nullptr);

int resolve_threads(int threads);

}  // namespace sb::train
