#include "firmware/state/face_estimator.hpp"

namespace sb::fw {

FaceEstimator::FaceEstimator(FaceEstimatorConfig config)
    : debounce_samples_(config.debounce_samples < 1 ? 1 : config.debounce_samples),
      hold_timeout_us_(config.hold_timeout_us) {}

FaceEstimate FaceEstimator::hold(std::uint64_t now_us) {
  if (face_ != kNoFace && now_us > supported_us_ && now_us - supported_us_ > hold_timeout_us_) {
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
  if (pending_count_ > 0 && word == pending_word_ && known == pending_known_) {
    if (pending_count_ < debounce_samples_) ++pending_count_;
  } else {
    pending_word_ = word;
    pending_known_ = known;
    pending_count_ = 1;
  }
  if (pending_count_ < debounce_samples_) return hold(now_us);

  const FaceDecision d = decide_face(pending_word_, pending_known_, face_);
  switch (d.evidence) {
    case FaceEvidence::kFace:
      face_ = d.face;
      status_ = FaceStatus::kOnFace;
      supported_us_ = now_us;
      return estimate();
    case FaceEvidence::kUnknown:
      face_ = kNoFace;
      status_ = FaceStatus::kUnknown;
      return estimate();
    case FaceEvidence::kNone:
      break;
  }
  return hold(now_us);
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
