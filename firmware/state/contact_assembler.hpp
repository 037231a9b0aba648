#pragma once
// Assembles the robot's 12-bit contact word: this board's two bits from its own sensors, the
// other ten from the other boards' status frames, each strut's bits known only while fresh.
#include <array>
#include <cstdint>

#include "firmware/common/freshness.hpp"
#include "firmware/topology/geometry.hpp"

namespace sb::fw {

inline constexpr std::uint16_t kAllNodesMask = (1u << topo::kNodes) - 1u;

constexpr std::uint16_t strut_node_mask(int strut) {
  return static_cast<std::uint16_t>(3u << (2 * strut));
}

struct ContactSnapshot {
  std::uint16_t contacts = 0;  // bit n: endcap n touches the ground (only meaningful where known)
  std::uint16_t known = 0;     // bit n: endcap n's bit is fresh and valid
  constexpr bool complete() const { return known == kAllNodesMask; }
  constexpr bool operator==(const ContactSnapshot&) const = default;
};

class ContactAssembler {
 public:
  ContactAssembler(int own_strut, std::uint32_t status_timeout_us);

  // This board's sensors, read this cycle.
  void set_own(bool contact_lo, bool contact_hi, bool valid, std::uint64_t now_us);
  // Another strut's status frame, received at rx_us. Frames for the own strut are ignored: the
  // board trusts its sensors over the bus.
  void on_status(int strut, bool contact_lo, bool contact_hi, bool valid, std::uint64_t rx_us);

  ContactSnapshot snapshot(std::uint64_t now_us) const;
  // Bit r: strut r's bits are unknown (stale, never received, or reported invalid).
  std::uint8_t unknown_struts(std::uint64_t now_us) const;

 private:
  struct StrutBits {
    bool contact_lo = false;
    bool contact_hi = false;
    bool valid = false;
    RxStamp rx;
  };
  static void set(StrutBits& s, bool contact_lo, bool contact_hi, bool valid, std::uint64_t rx_us);
  bool fresh(const StrutBits& s, std::uint64_t now_us) const;

  int own_strut_;
  std::uint32_t status_timeout_us_;
  std::array<StrutBits, topo::kRods> struts_{};
};

}  // namespace sb::fw
