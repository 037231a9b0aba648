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
  // Unknown bits could complete any face, so an incomplete word is no evidence and restarts the
  // debounce count.
  if (!snapshot.complete()) {
    pending_count_ = 0;
    return hold(now_us);
  }
  if (pending_count_ > 0 && snapshot.contacts == pending_word_) {
    if (pending_count_ < debounce_samples_) ++pending_count_;
  } else {
    pending_word_ = snapshot.contacts;
    pending_count_ = 1;
  }
  if (pending_count_ < debounce_samples_) return hold(now_us);

  const FaceDecision d = decide_face(pending_word_, face_);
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

}  // namespace sb::fw
