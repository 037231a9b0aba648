#pragma once
// hal implementations backed directly by the virtual robot, for the in-process lockstep runner:
// the firmware sees motors, endcap sensors, a clock and a policy store exactly as on a board.
#include <array>
#include <cstdint>
#include <vector>

#include "hal/clock.hpp"
#include "hal/endcap_sensor.hpp"
#include "hal/muscle_drive.hpp"
#include "hal/policy_store.hpp"
#include "hal/ram_record.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {

class SimClock final : public hal::Clock {
 public:
  explicit SimClock(const VirtualRobot& robot) : robot_(robot) {}
  std::uint64_t now_us() const override { return robot_.time_us(); }

 private:
  const VirtualRobot& robot_;
};

class VirtualMuscleDrive final : public hal::MuscleDrive {
 public:
  VirtualMuscleDrive(VirtualRobot& robot, int cable) : robot_(robot), cable_(cable) {}
  void command_rest_length(float target_m) override;
  hal::MuscleFeedback feedback() const override;
  int cable() const { return cable_; }

 private:
  VirtualRobot& robot_;
  int cable_;
};

class VirtualEndcapSensor final : public hal::EndcapSensor {
 public:
  VirtualEndcapSensor(const VirtualRobot& robot, int node) : robot_(robot), node_(node) {}
  hal::ContactReading read() const override { return robot_.contact_reading(node_); }

 private:
  const VirtualRobot& robot_;
  int node_;
};

// A board's store held in memory (a simulated board starts with a blank store and so runs its
// built-in pool unless a test fills a slot). It outlives a board killed and restarted in a run,
// as a real board's flash does.
class MemoryPolicyStore final : public hal::PolicyStore {
 public:
  int active_slot() const override { return active_; }
  std::size_t read(int slot, std::span<std::uint8_t> out) const override;
  bool write(int slot, std::span<const std::uint8_t> bytes) override;
  bool activate(int slot) override;
  std::size_t read_safety_record(std::span<std::uint8_t> out) const override {
    return safety_.read(out);
  }
  bool write_safety_record(std::span<const std::uint8_t> bytes) override {
    return safety_.write(bytes);
  }
  bool blank() const override { return !safety_.written(); }

 private:
  std::array<std::vector<std::uint8_t>, hal::kPolicySlots> slots_{};
  int active_ = -1;
  hal::RamRecord<hal::kSafetyRecordMaxBytes> safety_;
};

}  // namespace sb::sim
