#pragma once
// The base-face estimate over time: debounces the known contact bits, applies decide_face, and
// holds the last face for a bounded time when the data says nothing (airborne, bouncing, or too
// little known to name a face).
//
// Brief landings. Unknown means the muscles hold, and a robot that holds changes nothing, so an
// unknown state can last for ever: seen when the robot rests on four endcaps, one of them so
// lightly loaded that its bit flickers and no pattern stays for the debounce (e.g. {1,3,5,7}
// naming face {1,3,5} for a sample at a time, {1,3,7} in between, which fits no face). So the
// estimator also counts, while the estimate is unknown, raw samples (complete data only) in which
// exactly one face is fully in contact. A face named so in debounce_samples of them, each within
// landing_window_us of the one before, is taken at the last of them (when it is fully down).
#include <cstdint>

#include "firmware/state/contact_assembler.hpp"
#include "firmware/state/face_rule.hpp"

namespace sb::fw {

struct FaceEstimatorConfig {
  int debounce_samples = 3;
  std::uint32_t hold_timeout_us = 1'000'000;
  std::uint32_t landing_window_us = 2'000'000;
};

enum class FaceStatus : std::uint8_t {
  kUnknown,  // no face
  kOnFace,   // the latest accepted pattern supports the face
  kHolding,  // no current evidence; the face is kept until hold_timeout_us after the last support
};

struct FaceEstimate {
  int face = kNoFace;
  FaceStatus status = FaceStatus::kUnknown;
  constexpr bool known() const { return face != kNoFace; }
  constexpr bool operator==(const FaceEstimate&) const = default;
};

class FaceEstimator {
 public:
  explicit FaceEstimator(FaceEstimatorConfig config);

  FaceEstimate update(const ContactSnapshot& snapshot, std::uint64_t now_us);
  FaceEstimate estimate() const { return {face_, status_}; }
  // Takes `face` as the estimate when the accepted contact word supports it just as well as the
  // current one (decide_face with `face` as the last face keeps it). Returns whether it did.
  bool follow(int face, std::uint64_t now_us);
  // The contact word (known bits only) and known mask last accepted by the debouncer, and whether
  // there is one.
  std::uint16_t accepted_contacts() const { return pending_word_; }
  std::uint16_t accepted_known() const { return pending_known_; }
  bool has_accepted() const { return pending_count_ >= debounce_samples_; }

 private:
  FaceEstimate hold(std::uint64_t now_us);
  void note_landing(std::uint16_t word, std::uint16_t known, std::uint64_t now_us);
  // The debouncer and decide_face on one sample.
  void apply_debounced(std::uint16_t word, std::uint16_t known, std::uint64_t now_us);
  // Takes the landed face if the estimate is unknown and it has landed often enough.
  void take_landed_face(std::uint64_t now_us);

  int debounce_samples_;
  std::uint32_t hold_timeout_us_;
  std::uint16_t pending_word_ = 0;
  std::uint16_t pending_known_ = 0;
  int pending_count_ = 0;
  int face_ = kNoFace;
  FaceStatus status_ = FaceStatus::kUnknown;
  std::uint64_t supported_us_ = 0;
  std::uint32_t landing_window_us_;
  int landed_face_ = kNoFace;
  int landed_count_ = 0;
  std::uint64_t landed_us_ = 0;
};

}  // namespace sb::fw
