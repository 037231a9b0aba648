// The host's UploadClient against boards' UploadServers over the in-process bus (sim_hal/bus):
// six boards at once, with dropped, late and corrupted frames; a silent board; a board that
// refuses; two hosts at once. Every board ends with exactly the record sent, or nothing new,
// and the client says which.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "firmware/protocol/bus_load.hpp"
#include "sim_hal/bus/in_process_bus.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tools/upload/upload_client.hpp"

namespace sb::upload {
namespace {

using fw::test::fake_key;
using fw::test::fake_signed_record;
using fw::test::FakeStore;
using fw::test::FakeVerifier;
using fw::upload::AbortReason;

const hal::PublicKey kRobot = fake_key(1);
constexpr std::uint64_t kCycle_us = 10'000;

struct BoardRig {
  BoardRig(int strut, hal::CanPort& port)
      : server(strut, port, store, trust, fw::RestLengthLimits{}, fw::UploadConfig{}) {
    trust.verifier = &verifier;
    trust.robot_key = kRobot;
  }
  FakeStore store;
  FakeVerifier verifier;
  fw::PoolTrust trust;
  fw::UploadServer server;
  bool alive = true;
  bool rolling = false;
};

struct Host {
  Host(std::vector<std::uint8_t> record, const std::vector<int>& struts, int session, int host_port)
      : client(std::move(record), struts, UploadClientConfig{.session = session}),
        port(host_port) {}
  UploadClient client;
  int port;
  bool started = false;
};

// Port 0..5: the boards; 6 and 7: hosts.
class UploadBus : public testing::Test {
 protected:
  explicit UploadBus(sim::BusFaults faults = {}) : bus(8, 1234, faults) {
    const hal::CanFilter requests{0x380, 0x780};  // class 7
    const hal::CanFilter replies{0x400, 0x780};   // class 8
    for (int r = 0; r < 6; ++r) {
      bus.port(r).set_filters(std::span(&requests, 1));
      boards.push_back(std::make_unique<BoardRig>(r, bus.port(r)));
    }
    bus.port(6).set_filters(std::span(&replies, 1));
    bus.port(7).set_filters(std::span(&replies, 1));
  }

  void send_all(int port, const std::vector<hal::CanFrame>& frames) {
    for (const hal::CanFrame& f : frames) bus.port(port).send(f, 0);
  }

  // One control cycle: the hosts, then every board, then the bus delivers.
  void cycle(const std::vector<Host*>& hosts) {
    for (Host* h : hosts) {
      if (!h->started) {
        send_all(h->port, h->client.start(now));
        h->started = true;
      }
      hal::CanFrame f;
      while (bus.port(h->port).poll(f) == hal::CanStatus::kOk) {
        send_all(h->port, h->client.on_frame(f, now));
      }
      send_all(h->port, h->client.poll(now));
    }
    for (int r = 0; r < 6; ++r) {
      BoardRig& b = *boards[r];
      hal::CanFrame f;
      while (bus.port(r).poll(f) == hal::CanStatus::kOk) {
        if (b.alive) b.server.on_frame(f, now);
      }
      if (b.alive) b.server.step(now, !b.rolling);
    }
    now += kCycle_us;
    bus.deliver(now);
  }

  // Runs cycles until every host is done (or the limit); returns the cycles run.
  int run(const std::vector<Host*>& hosts, int max_cycles = 2000) {
    for (int c = 0; c < max_cycles; ++c) {
      cycle(hosts);
      if (std::all_of(hosts.begin(), hosts.end(), [](Host* h) { return h->client.done(); })) {
        return c + 1;
      }
    }
    return max_cycles;
  }

  bool holds(int strut, std::span<const std::uint8_t> rec) const {
    const FakeStore& s = boards[strut]->store;
    return s.sizes[0] == rec.size() && std::equal(rec.begin(), rec.end(), s.slots[0].begin());
  }
  bool untouched(int strut) const {
    return boards[strut]->store.sizes[0] == 0 && boards[strut]->store.sizes[1] == 0;
  }

  std::vector<std::uint8_t> record_of(std::uint32_t version) const {
    const auto r =
        fake_signed_record(fw::make_pool(version, fw::test::ramp_targets(0.64f, 0.004f)), kRobot);
    return {r.begin(), r.end()};
  }

  std::uint64_t now = 1'000'000;
  sim::InProcessBus bus;
  std::vector<std::unique_ptr<BoardRig>> boards;
};

TEST_F(UploadBus, SixBoardsAtOnceOnACleanBus) {
  const auto record = record_of(501);
  Host host(record, {0, 1, 2, 3, 4, 5}, fw::proto::kHostNode, 6);
  const int cycles = run({&host});
  ASSERT_TRUE(host.client.all_ok());
  for (int r = 0; r < 6; ++r) EXPECT_TRUE(holds(r, record)) << "strut " << r;
  // One stream for all six: begin, 34 data frames, end; the boards add 6 x (1 + 3 + 1) answers.
  EXPECT_EQ(host.client.frames_sent(), 36u);
  EXPECT_EQ(bus.stats().frames_sent, 36u + 6u * 5u);
  // Five round trips (begin, three blocks, end and the write), each two bus cycles in process
  // (a frame sent in a cycle is read in the next).
  EXPECT_LE(cycles, 11);
  // What it adds to the bus, at the worst-case stuffing of the table's bus-load figure: 7680
  // bits, 7.7 ms of a 1 Mbit/s bus spread over the upload's five round trips.
  using fw::proto::worst_case_frame_bits;
  const std::uint64_t worst_bits =
      35 * worst_case_frame_bits(8) + worst_case_frame_bits(5) + 6 * 5 * worst_case_frame_bits(4);
  EXPECT_EQ(worst_bits, 7680u);
  EXPECT_LE(bus.stats().bits_on_wire, worst_bits);
  RecordProperty("bits_on_wire", static_cast<int>(bus.stats().bits_on_wire));
  EXPECT_DOUBLE_EQ(host.client.progress(), 1.0);
}

class LossyUploadBus : public UploadBus {
 protected:
  LossyUploadBus()
      : UploadBus(sim::BusFaults{.drop_probability = 0.05, .late_probability = 0.05}) {}
};

TEST_F(LossyUploadBus, DroppedAndLateFramesAreResentUntilEveryBoardHasTheRecord) {
  const auto record = record_of(502);
  Host host(record, {0, 1, 2, 3, 4, 5}, fw::proto::kHostNode, 6);
  run({&host});
  for (const BoardResult& r : host.client.results()) {
    EXPECT_EQ(r.outcome, BoardOutcome::kOk) << "strut " << r.strut << ": " << describe(r);
  }
  for (int r = 0; r < 6; ++r) EXPECT_TRUE(holds(r, record)) << "strut " << r;
  EXPECT_GT(bus.stats().frames_dropped, 0u);
  EXPECT_GT(host.client.frames_sent(), 36u) << "something was resent";
}

class CorruptingUploadBus : public UploadBus {
 protected:
  CorruptingUploadBus() : UploadBus(sim::BusFaults{.corrupt_probability = 0.03}) {}
};

TEST_F(CorruptingUploadBus, ACorruptedFrameNeverEndsUpInAStore) {
  const auto record = record_of(503);
  Host host(record, {0, 1, 2, 3, 4, 5}, fw::proto::kHostNode, 6);
  run({&host});
  ASSERT_GT(bus.stats().frames_corrupted, 0u);
  for (const BoardResult& r : host.client.results()) {
    if (r.outcome == BoardOutcome::kOk) {
      EXPECT_TRUE(holds(r.strut, record)) << "strut " << r.strut;
    } else {
      EXPECT_TRUE(untouched(r.strut)) << "strut " << r.strut << ": " << describe(r);
    }
  }
}

TEST_F(UploadBus, ASilentBoardTimesOutAndTheOthersStillGetTheRecord) {
  boards[3]->alive = false;
  const auto record = record_of(504);
  Host host(record, {0, 1, 2, 3, 4, 5}, fw::proto::kHostNode, 6);
  run({&host});
  ASSERT_TRUE(host.client.done());
  EXPECT_FALSE(host.client.all_ok());
  for (const BoardResult& r : host.client.results()) {
    if (r.strut == 3) {
      EXPECT_EQ(r.outcome, BoardOutcome::kTimedOut);
    } else {
      EXPECT_EQ(r.outcome, BoardOutcome::kOk) << "strut " << r.strut;
      EXPECT_TRUE(holds(r.strut, record));
    }
  }
  EXPECT_TRUE(untouched(3));
}

TEST_F(UploadBus, ARollingBoardAndAnUnsignedRecordAreReportedWithTheirReason) {
  boards[1]->rolling = true;
  const auto record = record_of(505);
  Host host(record, {0, 1}, fw::proto::kHostNode, 6);
  run({&host});
  const auto& res = host.client.results();
  EXPECT_EQ(res[0].outcome, BoardOutcome::kOk);
  EXPECT_EQ(res[1].outcome, BoardOutcome::kAborted);
  EXPECT_EQ(res[1].reason, AbortReason::kRolling);
  EXPECT_EQ(describe(res[1]).rfind("aborted: rolling", 0), 0u) << describe(res[1]);
  EXPECT_TRUE(untouched(1));

  std::vector<std::uint8_t> unsigned_record(fw::kPoolRecordBytes);
  fw::serialize_pool(fw::make_pool(506, fw::test::ramp_targets(0.64f, 0.004f)), unsigned_record);
  Host second(unsigned_record, {2}, fw::proto::kHostNode, 6);
  run({&second});
  ASSERT_EQ(second.client.results()[0].outcome, BoardOutcome::kAborted);
  EXPECT_EQ(describe(second.client.results()[0]).rfind("aborted: refused (", 0), 0u)
      << describe(second.client.results()[0]);
  EXPECT_TRUE(untouched(2));
}

TEST_F(UploadBus, TwoHostsAtOnceOneGetsBusyWithTheOthersSession) {
  const auto first_record = record_of(507);
  const auto second_record = record_of(508);
  Host a(first_record, {0, 1, 2}, 10, 6);
  Host b(second_record, {2, 3}, 11, 7);
  cycle({&a});  // the first host's begin is on the bus before the second's
  run({&a, &b});
  ASSERT_TRUE(a.client.all_ok());
  const auto& res = b.client.results();
  EXPECT_EQ(res[0].strut, 2);
  EXPECT_EQ(res[0].outcome, BoardOutcome::kAborted);
  EXPECT_EQ(res[0].reason, AbortReason::kBusy);
  EXPECT_EQ(res[0].detail, 10);
  EXPECT_EQ(res[1].outcome, BoardOutcome::kOk);
  EXPECT_TRUE(holds(2, first_record));
  EXPECT_TRUE(holds(3, second_record));
}

}  // namespace
}  // namespace sb::upload
