#pragma once
// Whether the boards' face estimates agree with the ground truth, measured where the robot lies
// still long enough for the boards to have seen it: on one face (the caller decides what that
// means: its contacts, or also at rest), or at rest on a contact set that is no single face (three
// endcaps of no face, two faces at once). The latter is never agreement: it is counted as unknown,
// so that a robot stuck on no face shows in the figure instead of vanishing from it. The settle
// time covers the pipeline a contact change travels through (a board's next sample, the face
// debounce, the status frame to the others; in HIL also the server's sample and real-time jitter);
// without it every landing would count as a few wrong cycles. The lockstep runner's state_accuracy
// and the HIL server's state_agreement are both this meter, so the two figures mean the same thing.
#include <array>
#include <cstdint>

#include "firmware/topology/geometry.hpp"

namespace sb::sim {

// The settle time of both loops: longer than the boards' debounce (3 samples) plus the one-cycle
// bus latency, so a board still wrong after it on one face has estimated the state wrongly.
inline constexpr double kAgreementSettle_s = 0.1;

struct AgreementStats {
  std::uint64_t counted_cycles = 0;  // at rest on a face, settled, at least one board alive
  std::uint64_t agreed_cycles = 0;   // every alive board's face is the truth
  std::uint64_t wrong_cycles = 0;    // some alive board holds a known face that is not the truth
  std::uint64_t unknown_cycles = 0;  // no board wrong, but some alive board's face is unknown,
                                     // or the robot rests on no face (faceless_rest_cycles)
  std::uint64_t faceless_rest_cycles = 0;  // at rest on a contact set that is no single face
  int longest_wrong_run = 0;               // consecutive counted cycles with a wrong face
  double agreement() const {
    return counted_cycles > 0
               ? static_cast<double>(agreed_cycles) / static_cast<double>(counted_cycles)
               : 1.0;
  }
};

class AgreementMeter {
 public:
  static constexpr int kUnknownFace = -1;
  // The truth is a rest on contacts that are no face: counted, as unknown.
  static constexpr int kFacelessRest = -2;
  // A board's reported face as the meter takes it: anything but 0..19 is unknown.
  static constexpr int face_or_unknown(int face) {
    return face >= 0 && face < topo::kFaces ? face : kUnknownFace;
  }

  // The truth both loops feed update(): the face when the contacts are exactly its three endcaps,
  // kFacelessRest when the robot is at rest on three or more endcaps that are no face, else
  // kUnknownFace (in the air, pivoting mid-flop).
  static int rest_truth(int face_down, std::uint16_t contact_bits, bool at_rest);

  explicit AgreementMeter(int settle_cycles) : settle_cycles_(settle_cycles) {}

  // rest_face: rest_truth() of this cycle.
  // faces[s]: strut s's latest estimate (kUnknownFace when unknown), used when alive[s].
  // contact_bits: the ground truth's; a kFacelessRest with a face fully down among them (two
  // faces, or a face and one more endcap) is judged against those faces instead.
  void update(int rest_face, const std::array<int, topo::kRods>& faces,
              const std::array<bool, topo::kRods>& alive, std::uint16_t contact_bits = 0);
  void reset() { *this = AgreementMeter(settle_cycles_); }

  const AgreementStats& stats() const { return stats_; }

 private:
  int settle_cycles_;
  int rest_face_ = kUnknownFace;
  int rest_streak_ = 0;
  int wrong_run_ = 0;
  AgreementStats stats_{};
};

}  // namespace sb::sim
