#include "firmware/state/contact_assembler.hpp"

namespace sb::fw {

ContactAssembler::ContactAssembler(int own_strut, std::uint32_t status_timeout_us)
    : own_strut_(own_strut), status_timeout_us_(status_timeout_us) {}

void ContactAssembler::set_own(bool contact_lo, bool contact_hi, bool valid, std::uint64_t now_us) {
  if (own_strut_ < 0 || own_strut_ >= topo::kRods) return;
  set(struts_[own_strut_], contact_lo, contact_hi, valid, now_us);
}

void ContactAssembler::on_status(int strut, bool contact_lo, bool contact_hi, bool valid,
                                 std::uint64_t rx_us) {
  if (strut < 0 || strut >= topo::kRods || strut == own_strut_) return;
  set(struts_[strut], contact_lo, contact_hi, valid, rx_us);
}

void ContactAssembler::set(StrutBits& s, bool contact_lo, bool contact_hi, bool valid,
                           std::uint64_t rx_us) {
  s.contact_lo = contact_lo;
  s.contact_hi = contact_hi;
  s.valid = valid;
  s.rx.note(rx_us);
}

bool ContactAssembler::fresh(const StrutBits& s, std::uint64_t now_us) const {
  return s.valid && s.rx.fresh(now_us, status_timeout_us_);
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
