#include "firmware/app/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace sb::fw::app {
namespace {

// "EPERM", so the line names what a person would look up; the text too.
const char* errno_name(int err) {
  const char* name = strerrorname_np(err);
  return name != nullptr ? name : "?";
}

}  // namespace

RealtimeOutcome enter_realtime(int priority, std::FILE* log) {
  RealtimeOutcome out;
  if (priority <= 0) return out;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    out.memory_locked = true;
  } else {
    out.mlock_errno = errno;
    std::fprintf(log, "strut-fw: mlockall not permitted (%s: %s), memory may be paged\n",
                 errno_name(out.mlock_errno), std::strerror(out.mlock_errno));
  }
  sched_param param{};
  param.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
    out.fifo = true;
  } else {
    out.sched_errno = errno;
    std::fprintf(log, "strut-fw: SCHED_FIFO %d not permitted (%s), running at normal priority\n",
                 priority, errno_name(out.sched_errno));
  }
  return out;
}

}  // namespace sb::fw::app
