#include "tools/cli/hil_children.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>

#include "hal/linux/monotonic_clock.hpp"

extern char** environ;

namespace sb::cli {
namespace {

// Owns the posix_spawn attribute objects for one call.
struct SpawnSetup {
  posix_spawn_file_actions_t actions{};
  posix_spawnattr_t attr{};
  SpawnSetup() {
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attr);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
};

}  // namespace

pid_t spawn_process(const std::vector<std::string>& argv, const std::string& output_path) {
  if (argv.empty()) throw std::runtime_error("spawn: no program given");
  if (access(argv[0].c_str(), X_OK) != 0) {
    throw std::runtime_error(argv[0] + ": cannot execute: " + std::strerror(errno));
  }
  SpawnSetup s;
  posix_spawn_file_actions_addopen(&s.actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&s.actions, STDOUT_FILENO, output_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&s.actions, STDOUT_FILENO, STDERR_FILENO);
  // The parent's SIGINT/SIGTERM handlers must not be inherited as "ignored", and no signal may
  // stay blocked in the board process.
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigaddset(&defaults, SIGPIPE);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&s.attr, &defaults);
  posix_spawnattr_setsigmask(&s.attr, &none);
  posix_spawnattr_setpgroup(&s.attr, 0);
  posix_spawnattr_setflags(&s.attr,
                           POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETPGROUP);

  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &s.actions, &s.attr, args.data(), environ);
  if (rc != 0) throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(rc));
  return pid;
}

std::string describe_wait_status(int status) {
  if (status < 0) return "unknown";
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

double cpu_seconds(const rusage& u) {
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

bool try_reap(pid_t pid, ChildEnd& end) {
  int st = 0;
  rusage usage{};
  if (wait4(pid, &st, WNOHANG, &usage) != pid) return false;
  end.status = st;
  end.cpu_s = cpu_seconds(usage);
  return true;
}

std::vector<ChildEnd> terminate_processes(const std::vector<pid_t>& pids, double grace_s) {
  std::vector<ChildEnd> status(pids.size());
  std::vector<bool> done(pids.size(), false);
  for (pid_t p : pids) kill(p, SIGTERM);
  const std::uint64_t deadline_us =
      hal::monotonic_now_us() + static_cast<std::uint64_t>(grace_s * 1e6);
  while (true) {
    bool all = true;
    for (std::size_t i = 0; i < pids.size(); ++i) {
      if (!done[i]) done[i] = try_reap(pids[i], status[i]);
      all = all && done[i];
    }
    if (all || hal::monotonic_now_us() >= deadline_us) break;
    usleep(10'000);
  }
  for (std::size_t i = 0; i < pids.size(); ++i) {
    if (done[i]) continue;
    kill(pids[i], SIGKILL);
    int st = 0;
    rusage usage{};
    if (wait4(pids[i], &st, 0, &usage) == pids[i]) status[i] = {st, cpu_seconds(usage)};
  }
  return status;
}

ChildGuard::~ChildGuard() {
  if (!pids_.empty()) terminate_processes(pids_, grace_s_);
}

void ChildGuard::forget(pid_t pid) {
  pids_.erase(std::remove(pids_.begin(), pids_.end(), pid), pids_.end());
}

}  // namespace sb::cli
