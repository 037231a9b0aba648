#include "firmware/state/contact_assembler.hpp"

namespace sb::fw {

ContactAssembler::ContactAssembler(int own_strut, std::uint32_t status_timeout_us)
    : own_strut_(own_strut), status_timeout_us_(status_timeout_us) {}

void ContactAssembler::set_own(bool contact_lo, bool contact_hi, bool valid, std::uint64_t now_us) {
  if (own_strut_ < 0 || own_strut_ >= topo::kRods) return;
  struts_[own_strut_] = {contact_lo, contact_hi, valid, true, now_us};
}

void ContactAssembler::on_status(int strut, bool contact_lo, bool contact_hi, bool valid,
                                 std::uint64_t rx_us) {
  if (strut < 0 || strut >= topo::kRods || strut == own_strut_) return;
  struts_[strut] = {contact_lo, contact_hi, valid, true, rx_us};
}

bool ContactAssembler::fresh(const StrutBits& s, std::uint64_t now_us) const {
  if (!s.received || !s.valid) return false;
  // A stamp from the future (clock jitter between threads) counts as fresh.
  return now_us <= s.rx_us || now_us - s.rx_us <= status_timeout_us_;
}

ContactSnapshot ContactAssembler::snapshot(std::uint64_t now_us) const {
  ContactSnapshot snap;
  for (int r = 0; r < topo::kRods; ++r) {
    const StrutBits& s = struts_[r];
    if (!fresh(s, now_us)) continue;
    snap.known = static_cast<std::uint16_t>(snap.known | strut_node_mask(r));
    const unsigned bits = (s.contact_lo ? 1u : 0u) | (s.contact_hi ? 2u : 0u);
    snap.contacts = static_cast<std::uint16_t>(snap.contacts | (bits << (2 * r)));
  }
  return snap;
}

std::uint8_t ContactAssembler::unknown_struts(std::uint64_t now_us) const {
  unsigned out = 0;
  for (int r = 0; r < topo::kRods; ++r) {
    if (!fresh(struts_[r], now_us)) out |= 1u << r;
  }
  return static_cast<std::uint8_t>(out);
}

}  // namespace sb::fw
