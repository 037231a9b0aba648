#pragma once
// Child processes of `hil run` (the six strut-fw boards): started with posix_spawn in their own
// process group (a terminal's Ctrl-C reaches only the parent, which stops them in order), stdin
// from /dev/null, stdout and stderr appended to a log file. ChildGuard ends whatever is still
// running when it goes out of scope, so no error path leaves orphans behind.
#include <sys/resource.h>
#include <sys/types.h>

#include <string>
#include <vector>

namespace sb::cli {

// Throws std::runtime_error (one line) when the program cannot be started.
pid_t spawn_process(const std::vector<std::string>& argv, const std::string& output_path);

// How a child ended, in words ("exit 0", "signal 9").
std::string describe_wait_status(int status);

struct ChildEnd {
  int status = -1;      // wait status; -1 when the pid was not ours
  double cpu_s = -1.0;  // user + system time it used
};

double cpu_seconds(const rusage& usage);

// Non-blocking: true when pid has ended (and is reaped).
bool try_reap(pid_t pid, ChildEnd& end);

// SIGTERM to each, wait up to grace_s for all of them, then SIGKILL the rest. Returns how each
// ended, in order.
std::vector<ChildEnd> terminate_processes(const std::vector<pid_t>& pids, double grace_s);

class ChildGuard {
 public:
  explicit ChildGuard(double grace_s) : grace_s_(grace_s) {}
  ~ChildGuard();
  ChildGuard(const ChildGuard&) = delete;
  ChildGuard& operator=(const ChildGuard&) = delete;

  void add(pid_t pid) { pids_.push_back(pid); }
  void forget(pid_t pid);  // it was reaped elsewhere
  const std::vector<pid_t>& pids() const { return pids_; }

 private:
  double grace_s_;
  std::vector<pid_t> pids_;
};

}  // namespace sb::cli
