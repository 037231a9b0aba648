#pragma once
// strut-fw as a real-time process (--rt-priority N): all memory locked (mlockall, current and
// future), so no page fault stalls a cycle, and SCHED_FIFO at priority N, so no ordinary process
// delays it. Each is done where the system permits it (root, CAP_IPC_LOCK / CAP_SYS_NICE, or
// RLIMIT_MEMLOCK / RLIMIT_RTPRIO); where not, one line says so and the board runs without: a
// board that rolls with some jitter is better than one that does not start.
#include <cstdio>

namespace sb::fw::app {

inline constexpr int kMaxRtPriority = 99;  // SCHED_FIFO's range on Linux is 1..99

struct RealtimeOutcome {
  bool memory_locked = false;
  bool fifo = false;
  int mlock_errno = 0;  // why mlockall failed, 0 when it did not
  int sched_errno = 0;  // why sched_setscheduler failed, 0 when it did not
};

// priority 0: nothing is changed. 1..kMaxRtPriority: both, each reported on log when refused.
RealtimeOutcome enter_realtime(int priority, std::FILE* log);

}  // namespace sb::fw::app
