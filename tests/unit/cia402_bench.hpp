#pragma once
// A drive bus of four scripted CiA 402 drives for the master's tests: each drive has a list of
// exchanges (the request the master must send, byte for byte, and the frames the drive answers),
// written from the CiA 301/402 specs' frame layouts; a frame the script does not expect is
// recorded as a failure. On SYNC, a drive whose TPDO the test switched on answers with the
// statusword, position and current the test set. Answers arrive at the next cycle, as on a bus
// whose frames the board reads at the start of its cycle. Not the sim_hal virtual drive: nothing
// here models a drive, the test says what the drive answers.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <initializer_list>
#include <numbers>
#include <string>
#include <vector>

#include "firmware/drives/cia402/cia402_drive_bank.hpp"
#include "firmware/strut_node.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::cia402::test {

inline hal::CanFrame frame(std::uint16_t id, std::initializer_list<int> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  int i = 0;
  for (int b : bytes) f.data[static_cast<std::size_t>(i++)] = static_cast<std::uint8_t>(b);
  return f;
}

inline std::string show(const hal::CanFrame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%03X#", f.id);
  for (int i = 0; i < f.dlc; ++i) n += std::snprintf(buf + n, sizeof buf - n, "%02X", f.data[i]);
  return buf;
}

struct Exchange {
  hal::CanFrame request;
  std::vector<hal::CanFrame> replies;
};

// SDO frames of node n (CiA 301 §7.2.4.3): expedited download of `size` bytes and its answer,
// expedited upload and a 4-byte answer, and an abort.
inline hal::CanFrame sdo_frame(int base, int node, int b0, int index, int sub, std::uint32_t v) {
  return frame(static_cast<std::uint16_t>(base + node),
               {b0, index & 0xFF, index >> 8, sub, static_cast<int>(v & 0xFF),
                static_cast<int>((v >> 8) & 0xFF), static_cast<int>((v >> 16) & 0xFF),
                static_cast<int>(v >> 24)});
}
inline Exchange download(int node, int index, int sub, int size, std::uint32_t v) {
  const int b0 = size == 1 ? 0x2F : size == 2 ? 0x2B : 0x23;
  return {sdo_frame(0x600, node, b0, index, sub, v), {sdo_frame(0x580, node, 0x60, index, sub, 0)}};
}
inline Exchange upload(int node, int index, int sub, std::uint32_t answer) {
  return {sdo_frame(0x600, node, 0x40, index, sub, 0),
          {sdo_frame(0x580, node, 0x43, index, sub, answer)}};
}
inline hal::CanFrame sdo_abort(int base, int node, int index, int sub, std::uint32_t code) {
  return sdo_frame(base, node, 0x80, index, sub, code);
}
inline Exchange nmt(int node, int cs) {
  return {frame(0x000, {cs, node}), {}};
}

// The numbers the bring-up must write, from the formulas (not the code under test).
struct Expected {
  std::uint32_t profile_velocity;
  std::int32_t min_counts;
  std::int32_t max_counts;
};
inline Expected expected(const DriveConfig& c, const RestLengthLimits& l) {
  const double cpm = static_cast<double>(c.gear_ratio) *
                     static_cast<double>(c.encoder_counts_per_motor_rev) /
                     (2.0 * std::numbers::pi * static_cast<double>(c.spool_radius_m));
  return {static_cast<std::uint32_t>(std::llround(static_cast<double>(c.speed_limit_mps) * cpm)),
          static_cast<std::int32_t>(std::ceil(static_cast<double>(l.min_m) * cpm)),
          static_cast<std::int32_t>(std::floor(static_cast<double>(l.max_m) * cpm))};
}

// The whole bring-up of node n as the spec's frames: NMT pre-operational, the three uploads, the
// configuration downloads (with the watch on the board's heartbeat and the reaction to its
// loss), RPDO1 and TPDO1 mapped in CiA 301's order, NMT start.
inline std::vector<Exchange> bringup_script(int n, bool csp, const DriveConfig& c,
                                            const RestLengthLimits& l) {
  const Expected e = expected(c, l);
  return {
      nmt(n, 0x80),
      upload(n, 0x1000, 0, 0x0002'0192),
      upload(n, 0x6502, 0, csp ? 0x0000'0085u : 0x0000'0005u),  // PP|PV|(CSP)
      upload(n, 0x6075, 0, 4000),                               // mA
      download(n, 0x6060, 0, 1, csp ? 8 : 1),
      download(n, 0x6081, 0, 4, e.profile_velocity),
      download(n, 0x607D, 1, 4, static_cast<std::uint32_t>(e.min_counts)),
      download(n, 0x607D, 2, 4, static_cast<std::uint32_t>(e.max_counts)),
      download(n, 0x605A, 0, 2, 2),
      download(n, 0x605E, 0, 2, 2),
      download(n, 0x1017, 0, 2, c.heartbeat_producer_ms),
      // Consumer heartbeat: the board (node 127) in bits 16..23, the watch in ms below.
      download(n, 0x1016, 1, 4, 127u << 16 | c.master_heartbeat_timeout_ms),
      download(n, 0x6007, 0, 2, 3),  // abort connection: quick stop
      download(n, 0x1400, 1, 4, 0x8000'0200u + n),
      download(n, 0x1600, 0, 1, 0),
      download(n, 0x1600, 1, 4, 0x6040'0010),
      download(n, 0x1600, 2, 4, 0x607A'0020),
      download(n, 0x1600, 0, 1, 2),
      download(n, 0x1400, 2, 1, 1),
      download(n, 0x1400, 1, 4, 0x0000'0200u + n),
      download(n, 0x1800, 1, 4, 0x8000'0180u + n),
      download(n, 0x1A00, 0, 1, 0),
      download(n, 0x1A00, 1, 4, 0x6041'0010),
      download(n, 0x1A00, 2, 4, 0x6064'0020),
      download(n, 0x1A00, 3, 4, 0x6078'0010),
      download(n, 0x1A00, 0, 1, 3),
      download(n, 0x1800, 2, 1, 1),
      download(n, 0x1800, 1, 4, 0x0000'0180u + n),
      nmt(n, 0x01),
  };
}

struct Tpdo {
  bool on = false;
  std::uint16_t statusword = 0x0250;  // switch on disabled, voltage enabled, remote
  std::int32_t position = 0;
  std::int16_t current_permille = 0;
};

class DriveBus {
 public:
  static constexpr std::uint64_t kCycle_us = 10'000;

  explicit DriveBus(DriveConfig c = {}, RestLengthLimits l = {})
      : config(c), limits(l), bank(clock, config, limits, 100'000) {}

  // One control cycle: last cycle's answers in, step(), this cycle's frames out to the drives.
  void cycle() {
    for (const hal::CanFrame& f : pending) bank.on_frame(f);
    pending.clear();
    if (node != nullptr) node->step();  // strut-fw's order: the node, then the drive bus
    port.sent.clear();
    bank.step(clock.now_us(), quick_stop, port);
    sent.clear();
    for (std::size_t i = 0; i < port.sent.size(); ++i) sent.push_back(port.sent[i]);
    for (const hal::CanFrame& f : sent) route(f);
    if (cycles % 10 == 0) {  // heartbeats every 100 ms
      for (int k = 0; k < 4; ++k) {
        if (heartbeat_on[k])
          pending.push_back(frame(static_cast<std::uint16_t>(0x701 + k), {nmt_state[k]}));
      }
    }
    ++cycles;
    clock.advance_us(kCycle_us);
  }
  void cycles_n(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }

  void route(const hal::CanFrame& f) {
    if (f.id == 0x000) {
      const int k = f.data[1] - 1;
      if (k < 0 || k > 3) {
        unexpected.push_back("NMT to node " + std::to_string(f.data[1]) + ": " + show(f));
        return;
      }
      match(k, f);
      if (f.data[0] == 0x80) nmt_state[k] = 0x7F;
      if (f.data[0] == 0x01) nmt_state[k] = 0x05;
    } else if (f.id >= 0x601 && f.id <= 0x604) {
      match(f.id - 0x601, f);
    } else if (f.id == 0x080) {
      for (int k = 0; k < 4; ++k) {
        if (!tpdo[k].on) continue;
        const auto p = static_cast<std::uint32_t>(tpdo[k].position);
        const auto c = static_cast<std::uint16_t>(tpdo[k].current_permille);
        pending.push_back(
            frame(static_cast<std::uint16_t>(0x181 + k),
                  {tpdo[k].statusword & 0xFF, tpdo[k].statusword >> 8, static_cast<int>(p & 0xFF),
                   static_cast<int>((p >> 8) & 0xFF), static_cast<int>((p >> 16) & 0xFF),
                   static_cast<int>(p >> 24), c & 0xFF, c >> 8}));
      }
    } else if (f.id >= 0x201 && f.id <= 0x204) {
      // RPDOs: the tests read them from `sent`.
    } else if (f.id == 0x77F) {
      // The board's heartbeat (0x700 + node 127): one byte, its NMT state.
      if (f.dlc != 1 || f.data[0] != 0x05) unexpected.push_back("bad heartbeat " + show(f));
      master_heartbeat_cycles.push_back(cycles);
    } else {
      unexpected.push_back("unexpected frame " + show(f));
    }
  }

  void match(int k, const hal::CanFrame& f) {
    if (script[k].empty() || !(script[k].front().request == f)) {
      unexpected.push_back("node " + std::to_string(k + 1) + " got " + show(f) + ", script wants " +
                           (script[k].empty() ? "nothing" : show(script[k].front().request)));
      return;
    }
    for (const hal::CanFrame& r : script[k].front().replies) pending.push_back(r);
    // A drive starts its heartbeat once 0x1017 is written.
    if ((f.data[0] & 0xE0) == 0x20 && f.data[1] == 0x17 && f.data[2] == 0x10)
      heartbeat_on[k] = true;
    script[k].pop_front();
    ++matched[k];
  }

  void script_bringup(bool csp) {
    for (int k = 0; k < 4; ++k) {
      const auto s = bringup_script(k + 1, csp, config, limits);
      script[k].assign(s.begin(), s.end());
    }
  }
  bool scripts_done() const {
    for (const auto& s : script) {
      if (!s.empty()) return false;
    }
    return true;
  }

  // This cycle's RPDO1 of drive k, or nullptr.
  const hal::CanFrame* rpdo(int k) const {
    for (const hal::CanFrame& f : sent) {
      if (f.id == 0x201 + k) return &f;
    }
    return nullptr;
  }
  int controlword(int k) const {
    const hal::CanFrame* f = rpdo(k);
    return f == nullptr ? -1 : f->data[0] | f->data[1] << 8;
  }
  std::int32_t target(int k) const {
    const hal::CanFrame* f = rpdo(k);
    if (f == nullptr) return -1;
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(f->data[2]) |
                                     static_cast<std::uint32_t>(f->data[3]) << 8 |
                                     static_cast<std::uint32_t>(f->data[4]) << 16 |
                                     static_cast<std::uint32_t>(f->data[5]) << 24);
  }
  // The id of this cycle's last frame but the board's heartbeat (which comes after), or -1.
  int last_id() const {
    for (auto it = sent.rbegin(); it != sent.rend(); ++it) {
      if (it->id != 0x77F) return it->id;
    }
    return -1;
  }
  int count(std::uint16_t id) const {
    int n = 0;
    for (const hal::CanFrame& f : sent) n += f.id == id ? 1 : 0;
    return n;
  }

  // Runs the scripted bring-up to NMT start and switches the TPDOs on at `position`.
  void bring_up(bool csp, std::int32_t position) {
    script_bringup(csp);
    for (int i = 0; i < 200 && !scripts_done(); ++i) cycle();
    ASSERT_TRUE(scripts_done());
    for (int k = 0; k < 4; ++k) {
      tpdo[k].on = true;
      tpdo[k].position = position;
    }
    cycle();  // SYNC: the first TPDOs
  }

  // Walks all four drives with literal statuswords to operation enabled.
  void enable_all() {
    for (const int sw : {0x0250, 0x0231, 0x0233, 0x0237}) {
      for (auto& t : tpdo) t.statusword = static_cast<std::uint16_t>(sw);
      cycle();
    }
    cycle();  // the operation-enabled TPDOs read
  }

  fw::test::FakeClock clock;
  fw::test::FakeCanPort port;
  DriveConfig config;
  RestLengthLimits limits;
  Cia402DriveBank bank;
  bool quick_stop = false;
  StrutNode* node = nullptr;
  std::array<std::deque<Exchange>, 4> script{};
  std::array<int, 4> matched{};
  std::array<Tpdo, 4> tpdo{};
  std::array<bool, 4> heartbeat_on{};
  std::array<int, 4> nmt_state{0x7F, 0x7F, 0x7F, 0x7F};
  std::vector<hal::CanFrame> pending;
  std::vector<hal::CanFrame> sent;
  std::vector<std::string> unexpected;
  std::vector<int> master_heartbeat_cycles;  // the cycle of each board heartbeat
  int cycles = 0;
};

// A StrutNode whose four drives are the bus's bank (strut-fw's wiring), its pool all 0.85 m:
// init() also makes the bus step it before the bank, each cycle.
struct BoardOnBus {
  static Pool flat_pool() {
    PoolTargets targets{};
    for (auto& kind : targets) kind.fill(0.85f);
    return make_pool(1, targets);
  }
  bool init() {
    bus.node = &node;
    return node.init();
  }

  DriveBus bus;
  fw::test::FakeCanPort robot_bus;
  fw::test::FakeStore store;
  fw::test::FakeEndcap e0, e1;
  StrutNode node{0,
                 StrutHardware{robot_bus, bus.clock, bus.bank.drive_pointers(), {&e0, &e1}, store},
                 flat_pool()};
};

}  // namespace sb::fw::cia402::test
