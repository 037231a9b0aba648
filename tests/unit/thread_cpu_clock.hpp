#pragma once
// The calling thread's CPU time: what a cost bound in a test measures, because, unlike the wall
// clock, it does not grow while other processes have the CPU.
#include <time.h>

namespace sb::test {

inline double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace sb::test
