#include "firmware/state/face_estimator.hpp"

#include <algorithm>

#include "firmware/common/freshness.hpp"

namespace sb::fw {

FaceEstimator::FaceEstimator(FaceEstimatorConfig config)
    : debounce_samples_(config.debounce_samples < 1 ? 1 : config.debounce_samples),
      hold_timeout_us_(config.hold_timeout_us),
      landing_window_us_(config.landing_window_us) {}

void FaceEstimator::note_landing(std::uint16_t word, std::uint16_t known, std::uint64_t now_us) {
  // Only landings while unknown count: a face the robot stood on before it went unknown (e.g.
  // before it was thrown) is no evidence of where it is now.
  if (status_ != FaceStatus::kUnknown) {
    landed_face_ = kNoFace;
    landed_count_ = 0;
    return;
  }
  if (known != kAllNodesMask) return;
  const int face = only_face_in_contact(word);
  if (face == kNoFace) return;
  const bool again = face == landed_face_ && fresh(landed_us_, now_us, landing_window_us_);
  landed_count_ = again ? std::min(landed_count_ + 1, debounce_samples_) : 1;
  landed_face_ = face;
  landed_us_ = now_us;
}

void FaceEstimator::take_landed_face(std::uint64_t now_us) {
  if (status_ != FaceStatus::kUnknown || landed_count_ < debounce_samples_) return;
  face_ = landed_face_;
  status_ = FaceStatus::kOnFace;
  supported_us_ = now_us;
}

FaceEstimate FaceEstimator::hold(std::uint64_t now_us) {
  if (face_ != kNoFace && older_than(supported_us_, now_us, hold_timeout_us_)) {
    face_ = kNoFace;
  }
  status_ = face_ == kNoFace ? FaceStatus::kUnknown : FaceStatus::kHolding;
  return estimate();
}

FaceEstimate FaceEstimator::update(const ContactSnapshot& snapshot, std::uint64_t now_us) {
  // The debounced sample is the known bits and which bits are known: a strut that stays missing
  // leaves the pair steady, so the other five keep debouncing; a strut going missing or coming
  // back changes the pair and restarts the count.
  const auto known = static_cast<std::uint16_t>(snapshot.known & kAllNodesMask);
  const auto word = static_cast<std::uint16_t>(snapshot.contacts & known);
  note_landing(word, known, now_us);
  apply_debounced(word, known, now_us);
  take_landed_face(now_us);
  return estimate();
}

void FaceEstimator::apply_debounced(std::uint16_t word, std::uint16_t known, std::uint64_t now_us) {
  if (pending_count_ > 0 && word == pending_word_ && known == pending_known_) {
    if (pending_count_ < debounce_samples_) ++pending_count_;
  } else {
    pending_word_ = word;
    pending_known_ = known;
    pending_count_ = 1;
  }
  if (pending_count_ < debounce_samples_) {
    hold(now_us);
    return;
  }
  const FaceDecision d = decide_face(pending_word_, pending_known_, face_);
  switch (d.evidence) {
    case FaceEvidence::kFace:
      face_ = d.face;
      status_ = FaceStatus::kOnFace;
      supported_us_ = now_us;
      return;
    case FaceEvidence::kUnknown:
      face_ = kNoFace;
      status_ = FaceStatus::kUnknown;
      return;
    case FaceEvidence::kNone:
      hold(now_us);
      return;
  }
}

bool FaceEstimator::follow(int face, std::uint64_t now_us) {
  if (face == kNoFace || pending_count_ < debounce_samples_) return false;
  const FaceDecision d = decide_face(pending_word_, pending_known_, face);
  if (d.evidence == FaceEvidence::kFace && d.face == face) {
    face_ = face;
    status_ = FaceStatus::kOnFace;
    supported_us_ = now_us;
    return true;
  }
  return false;
}

}  // namespace sb::fw
