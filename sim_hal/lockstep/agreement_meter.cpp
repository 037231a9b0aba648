#include "sim_hal/lockstep/agreement_meter.hpp"

#include <algorithm>
#include <bit>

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
                            const std::array<bool, topo::kRods>& alive) {
  if (rest_face == kUnknownFace || rest_face != rest_face_) rest_streak_ = 0;
  rest_face_ = rest_face;
  if (rest_face == kUnknownFace) {
    wrong_run_ = 0;
    return;
  }
  if (++rest_streak_ <= settle_cycles_) return;

  bool any_alive = false;
  bool wrong = false;
  bool unknown = false;
  for (int s = 0; s < topo::kRods; ++s) {
    if (!alive[static_cast<std::size_t>(s)]) continue;
    any_alive = true;
    const int f = faces[static_cast<std::size_t>(s)];
    if (f == kUnknownFace) {
      unknown = true;
    } else if (f != rest_face) {
      wrong = true;
    }
  }
  if (!any_alive) return;
  ++stats_.counted_cycles;
  if (rest_face == kFacelessRest) {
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
