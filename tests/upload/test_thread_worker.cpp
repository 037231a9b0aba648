// strut-fw's worker thread (firmware/app/thread_worker.hpp): a job runs away from the caller,
// one at a time, and its writes are visible once idle(); the board's step() goes on while an
// upload's write into a slow store is under way.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "firmware/app/thread_worker.hpp"
#include "firmware/upload/upload_server.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tests/upload/upload_frames.hpp"

namespace sb::fw::test {
namespace {

using Clock = std::chrono::steady_clock;

template <typename Pred>
bool wait_for(Pred pred, std::chrono::milliseconds limit = std::chrono::milliseconds(2000)) {
  const auto end = Clock::now() + limit;
  while (!pred()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

struct SleepyJob final : hal::BackgroundJob {
  void run() override {
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    value = 42;  // plain write: published by the worker's idle()
    ++runs;
  }
  int value = 0;
  std::atomic<int> runs{0};
};

TEST(ThreadWorker, RunsOneJobAwayFromTheCaller) {
  app::ThreadWorker worker;
  EXPECT_TRUE(worker.idle());
  SleepyJob job;
  const auto t0 = Clock::now();
  ASSERT_TRUE(worker.start(job));
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(10)) << "start() does not wait";
  EXPECT_FALSE(worker.idle());
  SleepyJob other;
  EXPECT_FALSE(worker.start(other)) << "one job at a time";
  ASSERT_TRUE(wait_for([&] { return worker.idle(); }));
  EXPECT_EQ(job.value, 42);
  EXPECT_EQ(other.runs.load(), 0);
  ASSERT_TRUE(worker.start(other));
  ASSERT_TRUE(wait_for([&] { return worker.idle(); }));
  EXPECT_EQ(other.runs.load(), 1);
}

TEST(ThreadWorker, DestructionWaitsForTheJobInFlight) {
  SleepyJob job;
  {
    app::ThreadWorker worker;
    ASSERT_TRUE(worker.start(job));
  }
  EXPECT_EQ(job.runs.load(), 1);
}

// A store on slow flash: a write lasts until the test ends it, so whether a step returned during
// a write is a fact, not a guess from its duration (which a busy machine stretches).
class GatedStore final : public hal::PolicyStore {
 public:
  int active_slot() const override { return inner.active_slot(); }
  std::size_t read(int slot, std::span<std::uint8_t> out) const override {
    return inner.read(slot, out);
  }
  bool write(int slot, std::span<const std::uint8_t> bytes) override {
    began = true;
    writing = true;
    // Bounded, so a write run inside step() fails the test instead of hanging it.
    wait_for([&] { return released.load(); }, std::chrono::milliseconds(10'000));
    const bool ok = inner.write(slot, bytes);
    writing = false;
    return ok;
  }
  bool activate(int slot) override { return inner.activate(slot); }
  FakeStore inner;
  std::atomic<bool> began{false}, writing{false}, released{false};
};

TEST(ThreadWorker, ASlowStoreWriteNeverHoldsUpTheStep) {
  FakeCanPort can;
  GatedStore store;
  FakeVerifier verifier;
  PoolTrust trust{.verifier = &verifier, .robot_key = fake_key(1)};
  UploadServer server(2, can, store, trust, RestLengthLimits{}, UploadConfig{});
  app::ThreadWorker worker;
  server.set_worker(worker);
  const auto record = fake_signed_record(make_pool(5, ramp_targets(0.7f, 0.002f)), fake_key(1));
  std::uint64_t now = 1'000'000;
  server.step(now, true);
  server.on_frame(begin_frame(record, 0x3F), now);
  for (int s = 1; s <= upload_frames_for(record.size()); ++s) {
    server.on_frame(data_frame(record, s, s % 16 == 0), now);
  }
  server.on_frame(end_frame(record), now);
  auto cycle = [&] {
    now += 10'000;
    server.step(now, true);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  const auto give_up = Clock::now() + std::chrono::seconds(10);
  while (!store.writing && Clock::now() < give_up) cycle();
  ASSERT_TRUE(store.writing) << (store.began ? "the write ran inside step()"
                                             : "the write never began");
  for (int k = 0; k < 5; ++k) {
    cycle();
    EXPECT_TRUE(store.writing) << "a step returned only once the write ended";
    EXPECT_EQ(server.stats().stored, 0u);
  }
  store.released = true;
  ASSERT_TRUE(wait_for([&] {
    cycle();
    return server.stats().stored == 1;
  })) << "the write never finished";
  EXPECT_EQ(store.inner.sizes[0], record.size());
}

}  // namespace
}  // namespace sb::fw::test
