#include "sim_hal/lockstep/virtual_hardware.hpp"

#include <algorithm>

namespace sb::sim {

void VirtualMuscleDrive::command_rest_length(float target_m) {
  robot_.command_rest_length(cable_, static_cast<double>(target_m));
}

hal::MuscleFeedback VirtualMuscleDrive::feedback() const {
  const CableState c = robot_.cable(cable_);
  hal::MuscleFeedback f;
  f.rest_length_m = static_cast<float>(c.rest_length_m);
  f.length_m = static_cast<float>(c.length_m);
  f.tension_N = static_cast<float>(c.tension_N);
  f.stalled = c.stalled;
  f.valid = true;
  f.stamp_us = robot_.time_us();
  return f;
}

std::size_t MemoryPolicyStore::read(int slot, std::span<std::uint8_t> out) const {
  if (slot < 0 || slot >= hal::kPolicySlots) return 0;
  const auto& bytes = slots_[static_cast<std::size_t>(slot)];
  const std::size_t n = std::min(bytes.size(), out.size());
  std::copy_n(bytes.begin(), n, out.begin());
  return bytes.size();
}

bool MemoryPolicyStore::write(int slot, std::span<const std::uint8_t> bytes) {
  if (slot < 0 || slot >= hal::kPolicySlots || bytes.size() > hal::kPolicySlotBytes) return false;
  slots_[static_cast<std::size_t>(slot)].assign(bytes.begin(), bytes.end());
  return true;
}

bool MemoryPolicyStore::activate(int slot) {
  if (slot < 0 || slot >= hal::kPolicySlots) return false;
  active_ = slot;
  return true;
}

}  // namespace sb::sim
