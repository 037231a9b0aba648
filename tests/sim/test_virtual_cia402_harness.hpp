#pragma once
// A bench for one virtual CiA 402 drive: frames in as the spec lays them out, byte for byte, and
// the drive's answers collected. The tests write the spec's values literally, not through the
// shared constants, so that a wrong constant fails them.
#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <vector>

#include "sim_hal/canopen/virtual_cia402_drive.hpp"

namespace sb::sim::testing {

inline hal::CanFrame frame(std::uint16_t id, std::initializer_list<std::uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

inline std::vector<std::uint8_t> bytes_of(const hal::CanFrame& f) {
  return {f.data.begin(), f.data.begin() + f.dlc};
}

struct DriveBench {
  explicit DriveBench(const VirtualDriveConfig& config = {}) : drive(config), n(config.node_id) {
    drive.tick(now_us, boot);
  }

  std::vector<hal::CanFrame> send(const hal::CanFrame& f) {
    std::vector<hal::CanFrame> out;
    drive.on_frame(f, now_us, out);
    return out;
  }
  std::vector<hal::CanFrame> tick() {
    std::vector<hal::CanFrame> out;
    drive.tick(now_us, out);
    return out;
  }
  // Advances the clock in steps, ticking each; returns everything sent.
  std::vector<hal::CanFrame> run_ms(int ms, int step_ms = 1) {
    std::vector<hal::CanFrame> all;
    for (int t = 0; t < ms; t += step_ms) {
      now_us += static_cast<std::uint64_t>(step_ms) * 1000u;
      drive.tick(now_us, all);
    }
    return all;
  }

  // One SDO request on 0x600 + n; exactly one answer on 0x580 + n expected (anything else the
  // drive sends with it, e.g. an EMCY raised earlier, goes to others).
  std::vector<std::uint8_t> sdo(std::initializer_list<std::uint8_t> request) {
    std::vector<hal::CanFrame> answers;
    for (const hal::CanFrame& f : send(frame(static_cast<std::uint16_t>(0x600 + n), request))) {
      (f.id == 0x580 + n ? answers : others).push_back(f);
    }
    EXPECT_EQ(answers.size(), 1u);
    if (answers.empty()) return {};
    EXPECT_EQ(answers[0].dlc, 8);
    return bytes_of(answers[0]);
  }
  static std::uint8_t lo(std::uint16_t v) { return static_cast<std::uint8_t>(v & 0xFF); }
  static std::uint8_t hi(std::uint16_t v) { return static_cast<std::uint8_t>(v >> 8); }
  static std::uint8_t b(std::uint32_t v, int i) { return static_cast<std::uint8_t>(v >> (8 * i)); }

  // Expedited downloads with the size indicated (0x2F, 0x2B, 0x23: 1, 2, 4 bytes).
  std::vector<std::uint8_t> write8(std::uint16_t index, std::uint8_t sub, std::uint8_t v) {
    return sdo({0x2F, lo(index), hi(index), sub, v, 0, 0, 0});
  }
  std::vector<std::uint8_t> write16(std::uint16_t index, std::uint8_t sub, std::uint16_t v) {
    return sdo({0x2B, lo(index), hi(index), sub, lo(v), hi(v), 0, 0});
  }
  std::vector<std::uint8_t> write32(std::uint16_t index, std::uint8_t sub, std::uint32_t v) {
    return sdo({0x23, lo(index), hi(index), sub, b(v, 0), b(v, 1), b(v, 2), b(v, 3)});
  }
  std::vector<std::uint8_t> read(std::uint16_t index, std::uint8_t sub) {
    return sdo({0x40, lo(index), hi(index), sub, 0, 0, 0, 0});
  }
  // The expedited download's confirmation: 0x60, index, sub, four zero bytes.
  static std::vector<std::uint8_t> ok(std::uint16_t index, std::uint8_t sub) {
    return {0x60, lo(index), hi(index), sub, 0, 0, 0, 0};
  }
  static std::vector<std::uint8_t> abort(std::uint16_t index, std::uint8_t sub,
                                         std::uint32_t code) {
    return {0x80, lo(index), hi(index), sub, b(code, 0), b(code, 1), b(code, 2), b(code, 3)};
  }
  void expect_write16(std::uint16_t index, std::uint8_t sub, std::uint16_t v) {
    EXPECT_EQ(write16(index, sub, v), ok(index, sub));
  }
  void controlword(std::uint16_t cw) { expect_write16(0x6040, 0, cw); }
  std::uint16_t statusword() {
    const std::vector<std::uint8_t> r = read(0x6041, 0);
    EXPECT_EQ(r[0], 0x4B);  // expedited upload, 2 bytes
    return static_cast<std::uint16_t>(r[4] | r[5] << 8);
  }
  std::uint32_t read_u32(std::uint16_t index, std::uint8_t sub) {
    const std::vector<std::uint8_t> r = read(index, sub);
    return static_cast<std::uint32_t>(r[4] | r[5] << 8 | r[6] << 16 |
                                      static_cast<std::uint32_t>(r[7]) << 24);
  }

  std::vector<hal::CanFrame> nmt(std::uint8_t command, std::uint8_t node) {
    return send(frame(0x000, {command, node}));
  }
  std::vector<hal::CanFrame> sync() { return send(frame(0x080, {})); }

  VirtualCia402Drive drive;
  std::uint8_t n;
  std::uint64_t now_us = 0;
  std::vector<hal::CanFrame> boot;    // what the first tick sent
  std::vector<hal::CanFrame> others;  // frames sent beside SDO answers
};

}  // namespace sb::sim::testing
