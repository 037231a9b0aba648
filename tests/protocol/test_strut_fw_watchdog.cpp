// strut-fw's watchdog and real-time setup: when a kick is due (with a fake watchdog), the systemd
// backend against a real notification socket this test binds, the device backend's magic close,
// --watchdog / --rt-priority, and mlockall / SCHED_FIFO refused in one line each.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../hal/temp_dir.hpp"
#include "firmware/app/args.hpp"
#include "firmware/app/board_watchdog.hpp"
#include "firmware/app/cycle_pacer.hpp"
#include "firmware/app/realtime.hpp"
#include "firmware/app/watchdog_kicker.hpp"
#include "hal/linux/dev_watchdog.hpp"
#include "hal/linux/systemd_watchdog.hpp"

namespace sb::fw::app {
namespace {

class FakeWatchdog final : public hal::Watchdog {
 public:
  bool kick() override {
    ++kicks;
    return kick_works;
  }
  void stop() override { ++stops; }
  int kicks = 0;
  int stops = 0;
  bool kick_works = true;
};

TEST(WatchdogKicker, KicksOnTimeCyclesAtMostOncePerInterval) {
  FakeWatchdog wd;
  WatchdogKicker k(&wd, 100'000);
  k.on_cycle_start(1'000'000, true);
  EXPECT_EQ(wd.kicks, 1) << "the first on-time cycle kicks";
  k.on_cycle_start(1'099'999, true);
  EXPECT_EQ(wd.kicks, 1) << "1 us short of the interval: no kick";
  k.on_cycle_start(1'100'000, true);
  EXPECT_EQ(wd.kicks, 2) << "at the interval: a kick";
  EXPECT_EQ(k.kicks(), 2u);
  EXPECT_EQ(k.withheld(), 0u);
}

TEST(WatchdogKicker, ALateCycleWithholdsTheKick) {
  FakeWatchdog wd;
  WatchdogKicker k(&wd, 100'000);
  k.on_cycle_start(0, true);
  // Overrunning for ever: every cycle starts late, so the watchdog starves and restarts the board.
  for (std::uint64_t t = 100'000; t < 1'000'000; t += 10'000) k.on_cycle_start(t, false);
  EXPECT_EQ(wd.kicks, 1);
  EXPECT_EQ(k.withheld(), 90u);
  k.on_cycle_start(1'000'000, true);
  EXPECT_EQ(wd.kicks, 2) << "back on time: kicks again at once";
}

TEST(WatchdogKicker, CountsFailedKicksAndToleratesNoWatchdog) {
  FakeWatchdog wd;
  wd.kick_works = false;
  WatchdogKicker k(&wd, 0);
  k.on_cycle_start(0, true);
  k.on_cycle_start(10, true);
  EXPECT_EQ(k.failed_kicks(), 2u);
  EXPECT_EQ(k.kicks(), 0u);
  WatchdogKicker none(nullptr, 0);
  none.on_cycle_start(0, true);
  none.on_cycle_start(0, false);
  EXPECT_EQ(none.kicks() + none.failed_kicks() + none.withheld(), 0u);
}

TEST(WatchdogKicker, IntervalIsAQuarterOfTheTimeoutAtMost100Ms) {
  EXPECT_EQ(watchdog_kick_interval_us(0), kMaxWatchdogKickInterval_us) << "timeout unknown";
  EXPECT_EQ(watchdog_kick_interval_us(400'000), 100'000u);
  EXPECT_EQ(watchdog_kick_interval_us(399'996), 99'999u);
  EXPECT_EQ(watchdog_kick_interval_us(30'000'000), 100'000u);
}

TEST(CyclePacer, SaysWhetherTheCycleBeforeKeptItsDeadline) {
  CyclePacer p(10'000, 0);
  EXPECT_TRUE(p.on_cycle_start(10'000 + 10'000)) << "exactly one period late is not a miss";
  EXPECT_FALSE(p.on_cycle_start(20'000 + 10'001)) << "one period and 1 us late is";
}

// A datagram socket where systemd would listen, named in NOTIFY_SOCKET for the test's duration.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& address) : address_(address) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, address.data(), address.size());
    if (address[0] == '@') a.sun_path[0] = '\0';
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address.size());
    bound_ = fd_ >= 0 && bind(fd_, reinterpret_cast<const sockaddr*>(&a), len) == 0;
    timeval tv{1, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    setenv(hal::SystemdWatchdog::kSocketVariable, address.c_str(), 1);
  }
  ~NotifySocket() {
    unsetenv(hal::SystemdWatchdog::kSocketVariable);
    if (fd_ >= 0) close(fd_);
    if (address_[0] == '/') unlink(address_.c_str());
  }
  bool bound() const { return bound_; }
  std::string receive() const {
    char buf[256];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("<nothing>");
  }

 private:
  std::string address_;
  int fd_ = -1;
  bool bound_ = false;
};

TEST(SystemdWatchdog, SpeaksTheNotifyProtocolOnAPathSocket) {
  test::TempDir dir;
  NotifySocket systemd(dir.file("notify").string());
  ASSERT_TRUE(systemd.bound());
  hal::SystemdWatchdogOpenResult r = hal::SystemdWatchdog::open_from_environment();
  ASSERT_TRUE(r.watchdog) << r.error.message();
  EXPECT_TRUE(r.watchdog->notify("READY=1"));
  EXPECT_EQ(systemd.receive(), "READY=1");
  EXPECT_TRUE(r.watchdog->kick());
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
  r.watchdog->stop();
  EXPECT_EQ(systemd.receive(), "STOPPING=1");
}

TEST(SystemdWatchdog, SpeaksTheNotifyProtocolOnAnAbstractSocket) {
  const std::string name = "@sb-test-notify-" + std::to_string(getpid());
  NotifySocket systemd(name);
  ASSERT_TRUE(systemd.bound());
  BoardWatchdog wd;
  hal::OpenError error;
  WatchdogChoice choice;
  ASSERT_TRUE(parse_watchdog_choice("systemd", choice));
  ASSERT_TRUE(wd.open(choice, stderr, error)) << error.message();
  EXPECT_STREQ(wd.kind(), "systemd");
  wd.ready();
  EXPECT_EQ(systemd.receive(), "READY=1");
  WatchdogKicker k(wd.get(), 100'000);
  k.on_cycle_start(0, true);
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
  EXPECT_EQ(k.kicks(), 1u);
}

TEST(SystemdWatchdog, AKickNobodyHearsFailsAndBadAddressesAreRefused) {
  test::TempDir dir;
  hal::SystemdWatchdogOpenResult r = hal::SystemdWatchdog::open(dir.file("gone").c_str());
  ASSERT_TRUE(r.watchdog);
  EXPECT_FALSE(r.watchdog->kick()) << "no socket bound there";
  for (const char* bad : {"", "x", "relative/path"}) {
    hal::SystemdWatchdogOpenResult b = hal::SystemdWatchdog::open(bad);
    EXPECT_FALSE(b.watchdog) << bad;
    EXPECT_NE(std::string(b.error.message()).find("NOTIFY_SOCKET"), std::string::npos);
  }
  unsetenv(hal::SystemdWatchdog::kSocketVariable);
  hal::SystemdWatchdogOpenResult unset = hal::SystemdWatchdog::open_from_environment();
  EXPECT_FALSE(unset.watchdog);
  EXPECT_NE(std::string(unset.error.message()).find("NOTIFY_SOCKET is not set"), std::string::npos);
}

TEST(SystemdWatchdog, TimeoutOnlyWhenItNamesThisProcess) {
  setenv("WATCHDOG_USEC", "2000000", 1);
  unsetenv("WATCHDOG_PID");
  EXPECT_EQ(hal::SystemdWatchdog::interval_us_from_environment(), 2'000'000u);
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  EXPECT_EQ(hal::SystemdWatchdog::interval_us_from_environment(), 2'000'000u);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);
  EXPECT_EQ(hal::SystemdWatchdog::interval_us_from_environment(), 0u) << "another process's";
  unsetenv("WATCHDOG_PID");
  setenv("WATCHDOG_USEC", "12x", 1);
  EXPECT_EQ(hal::SystemdWatchdog::interval_us_from_environment(), 0u);
  unsetenv("WATCHDOG_USEC");
  EXPECT_EQ(hal::SystemdWatchdog::interval_us_from_environment(), 0u);
}

TEST(DevWatchdog, MagicCloseOnStopAndAFailedKickOnANonWatchdog) {
  test::TempDir dir;
  const std::string path = dir.file("wd").string();
  { std::ofstream(path).put('\0'); }
  std::filesystem::resize_file(path, 0);
  hal::DevWatchdogOpenResult r = hal::DevWatchdog::open(path.c_str());
  ASSERT_TRUE(r.watchdog) << r.error.message();
  EXPECT_FALSE(r.watchdog->kick()) << "WDIOC_KEEPALIVE on a plain file: ENOTTY";
  EXPECT_EQ(r.watchdog->timeout_s(), 0);
  r.watchdog->stop();
  std::ifstream in(path);
  const std::string written((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(written, "V") << "the magic close disarms a real watchdog";
  EXPECT_FALSE(r.watchdog->kick()) << "closed";
}

TEST(BoardWatchdog, ExplicitModesFailClearlyAutoFallsBackInOneLine) {
  test::TempDir dir;
  const std::string missing = "dev:" + dir.file("watchdog").string();
  WatchdogChoice choice;
  ASSERT_TRUE(parse_watchdog_choice(missing.c_str(), choice));
  BoardWatchdog dev;
  hal::OpenError error;
  EXPECT_FALSE(dev.open(choice, stderr, error));
  EXPECT_NE(std::string(error.message()).find("cannot open watchdog"), std::string::npos);

  // auto: no device, no systemd -> one line, no watchdog, not an error.
  unsetenv(hal::SystemdWatchdog::kSocketVariable);
  choice.mode = WatchdogMode::kAuto;
  std::FILE* log = std::tmpfile();
  BoardWatchdog none;
  EXPECT_TRUE(none.open(choice, log, error));
  EXPECT_EQ(none.get(), nullptr);
  EXPECT_STREQ(none.kind(), "none");
  std::rewind(log);
  char line[512] = {};
  ASSERT_NE(std::fgets(line, sizeof line, log), nullptr);
  EXPECT_NE(std::string(line).find("strut-fw: no watchdog ("), std::string::npos) << line;
  EXPECT_EQ(std::fgetc(log), EOF) << "one line";
  std::fclose(log);

  // auto: no device, systemd there -> systemd.
  NotifySocket systemd(dir.file("notify").string());
  BoardWatchdog fallback;
  EXPECT_TRUE(fallback.open(choice, stderr, error));
  EXPECT_STREQ(fallback.kind(), "systemd");
}

TEST(WatchdogChoice, ParsesEveryModeAndRefusesOthers) {
  WatchdogChoice c;
  EXPECT_TRUE(parse_watchdog_choice("none", c));
  EXPECT_EQ(c.mode, WatchdogMode::kNone);
  EXPECT_TRUE(parse_watchdog_choice("dev", c));
  EXPECT_EQ(c.mode, WatchdogMode::kDevice);
  EXPECT_STREQ(c.device_path, "/dev/watchdog");
  EXPECT_TRUE(parse_watchdog_choice("dev:/dev/watchdog1", c));
  EXPECT_STREQ(c.device_path, "/dev/watchdog1");
  for (const char* bad : {"", "dev:", "Auto", "systemd ", "yes"}) {
    EXPECT_FALSE(parse_watchdog_choice(bad, c)) << bad;
  }
}

std::string parse_error(std::vector<const char*> argv, StrutFwArgs& out) {
  argv.insert(argv.begin(), {"strut-fw", "--bus", "vcan0", "--strut", "0"});
  char error[256] = {};
  const ArgsOutcome o =
      parse_args(static_cast<int>(argv.size()), argv.data(), out, error, sizeof error);
  return o == ArgsOutcome::kRun ? std::string() : std::string(error);
}

TEST(StrutFwArgs, WatchdogAndRtPriorityAtBothSidesOfTheirBounds) {
  StrutFwArgs a;
  EXPECT_EQ(parse_error({}, a), "");
  EXPECT_EQ(a.watchdog.mode, WatchdogMode::kNone) << "default: no watchdog";
  EXPECT_EQ(a.rt_priority, 0) << "default: normal scheduling";
  EXPECT_EQ(parse_error({"--watchdog", "auto", "--rt-priority", "99"}, a), "");
  EXPECT_EQ(a.watchdog.mode, WatchdogMode::kAuto);
  EXPECT_EQ(a.rt_priority, 99);
  EXPECT_EQ(parse_error({"--rt-priority=1"}, a), "");
  EXPECT_EQ(a.rt_priority, 1);
  EXPECT_EQ(parse_error({"--rt-priority", "0"}, a), "");
  EXPECT_NE(parse_error({"--rt-priority", "100"}, a).find("--rt-priority must be 0 (off) or 1..99"),
            std::string::npos);
  EXPECT_NE(parse_error({"--rt-priority", "-1"}, a).find("--rt-priority must be"),
            std::string::npos);
  EXPECT_NE(parse_error({"--watchdog", "sometimes"}, a).find("--watchdog must be"),
            std::string::npos);
}

TEST(Realtime, PriorityZeroChangesNothing) {
  std::FILE* log = std::tmpfile();
  const RealtimeOutcome o = enter_realtime(0, log);
  EXPECT_FALSE(o.memory_locked || o.fifo);
  EXPECT_EQ(std::ftell(log), 0L) << "and says nothing";
  std::fclose(log);
}

// In a child that may neither lock memory nor raise its priority (an unprivileged user with
// RLIMIT_MEMLOCK and RLIMIT_RTPRIO at 0): one line each, and the process carries on.
TEST(Realtime, RefusedIsOneLineEachNotAnExit) {
#if SB_TESTS_UNDER_EMULATOR
  GTEST_SKIP()
      << "qemu-user: a forked child dies before it runs (set_robust_list); tested natively";
#endif
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipe_fd[0]);
    const rlimit zero{0, 0};
    setrlimit(RLIMIT_MEMLOCK, &zero);
    setrlimit(RLIMIT_RTPRIO, &zero);
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(3);
    std::FILE* log = fdopen(pipe_fd[1], "w");
    const RealtimeOutcome o = enter_realtime(10, log);
    std::fflush(log);
    const bool ok = !o.memory_locked && !o.fifo && o.mlock_errno != 0 && o.sched_errno == EPERM &&
                    sched_getscheduler(0) == SCHED_OTHER;
    _exit(ok ? 0 : 4);
  }
  close(pipe_fd[1]);
  std::string out;
  char buf[256];
  for (ssize_t n; (n = read(pipe_fd[0], buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  close(pipe_fd[0]);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_NE(out.find("strut-fw: mlockall not permitted ("), std::string::npos) << out;
  EXPECT_NE(out.find("strut-fw: SCHED_FIFO 10 not permitted (EPERM), running at normal priority\n"),
            std::string::npos)
      << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 2) << out;
}

// Where permitted (root here, or a user with the limits): both take effect, and nothing is said.
TEST(Realtime, PermittedLocksAndRunsFifoSilently) {
#if SB_TESTS_UNDER_EMULATOR
  GTEST_SKIP()
      << "qemu-user: a forked child dies before it runs (set_robust_list); tested natively";
#endif
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Raising the limits needs CAP_SYS_RESOURCE; a container may grant the rest without it.
    const rlimit unlimited{RLIM_INFINITY, RLIM_INFINITY};
    const rlimit rtprio{20, 20};
    setrlimit(RLIMIT_MEMLOCK, &unlimited);
    setrlimit(RLIMIT_RTPRIO, &rtprio);
    std::FILE* log = std::tmpfile();
    const RealtimeOutcome o = enter_realtime(20, log);
    if (!o.memory_locked || !o.fifo) _exit(77);
    sched_param p{};
    sched_getparam(0, &p);
    const bool ok = o.memory_locked && o.fifo && sched_getscheduler(0) == SCHED_FIFO &&
                    p.sched_priority == 20 && std::ftell(log) == 0;
    _exit(ok ? 0 : 4);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77)
    GTEST_SKIP() << "not permitted here (see RefusedIsOneLineEachNotAnExit)";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace sb::fw::app
