#include "sim_hal/lockstep/agreement_meter.hpp"

#include <algorithm>
#include <bit>

#include "firmware/state/contact_assembler.hpp"
#include "firmware/state/face_rule.hpp"
#include "firmware/topology/faces.hpp"

namespace sb::sim {

int AgreementMeter::rest_truth(int face_down, std::uint16_t contact_bits, bool at_rest) {
  if (face_down >= 0 && face_down < topo::kFaces &&
      contact_bits == topo::face_node_mask(face_down)) {
    return face_down;
  }
  // Three endcaps are the fewest a rest needs; fewer means a pivot, which is a flop under way.
  constexpr int kRestContacts = 3;
  return at_rest && std::popcount(contact_bits) >= kRestContacts ? kFacelessRest : kUnknownFace;
}

void AgreementMeter::update(int rest_face, const std::array<int, topo::kRods>& faces,
                            const std::array<bool, topo::kRods>& alive,
                            std::uint16_t contact_bits) {
  if (rest_face == kUnknownFace || rest_face != rest_face_) rest_streak_ = 0;
  rest_face_ = rest_face;
  if (rest_face == kUnknownFace) {
    wrong_run_ = 0;
    return;
  }
  if (++rest_streak_ <= settle_cycles_) return;

  // A rest on more endcaps than one face's: every face fully down is a right answer (a rest on
  // two faces, or a face and one more endcap); with none, the rest is faceless.
  const std::uint32_t right = rest_face == kFacelessRest
                                  ? fw::faces_fitting(contact_bits, fw::kAllNodesMask)
                                  : (1u << rest_face);
  bool any_alive = false;
  bool wrong = false;
  bool unknown = false;
  for (int s = 0; s < topo::kRods; ++s) {
    if (!alive[static_cast<std::size_t>(s)]) continue;
    any_alive = true;
    const int f = faces[static_cast<std::size_t>(s)];
    if (f == kUnknownFace) {
      unknown = true;
    } else if (((right >> f) & 1u) == 0) {
      wrong = true;
    }
  }
  if (!any_alive) return;
  ++stats_.counted_cycles;
  if (right == 0) {
    wrong_run_ = 0;
    ++stats_.faceless_rest_cycles;
    ++stats_.unknown_cycles;
    return;
  }
  if (wrong) {
    ++stats_.wrong_cycles;
    stats_.longest_wrong_run = std::max(stats_.longest_wrong_run, ++wrong_run_);
    return;
  }
  wrong_run_ = 0;
  if (unknown) {
    ++stats_.unknown_cycles;
  } else {
    ++stats_.agreed_cycles;
  }
}

}  // namespace sb::sim
