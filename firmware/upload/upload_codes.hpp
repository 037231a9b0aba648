#pragma once
// The codes the policy-pool upload frames carry (upload_ack kind, upload_abort / upload_cancel
// reason), shared by the board's UploadServer, the host's UploadClient and the protocol docs.
#include <cstdint>

namespace sb::fw::upload {

enum class AckKind : std::uint8_t {
  kBegun = 1,   // upload_begin accepted: send frames 1.. in blocks of at most block_frames
  kBlock = 2,   // answer to an ack_request: frames up to last_good arrived
  kStored = 3,  // upload_end: the record checked out and is in the inactive slot
};

enum class AbortReason : std::uint8_t {
  kNone = 0,
  kBusy = 1,          // another session holds the board; detail = its session
  kBadSequence = 2,   // a frame number beyond the record; detail = the number
  kBadSize = 3,       // size 0 or larger than a store slot
  kCrcMismatch = 4,   // upload_end's CRC or frame count differs from what arrived
  kRefused = 5,       // check_pool_record or the store refused; detail = the PoolError
  kNotAnnounced = 6,  // the record's version or pool CRC is not the one upload_begin named
  kRolling = 7,       // the robot rolls; pools change only while it holds
  kTimeout = 8,       // the other side fell silent longer than its timeout
  kCancelled = 9,     // the host gave up (upload_cancel)
};

inline constexpr int kAbortReasons = 10;

constexpr const char* to_string(AbortReason r) {
  switch (r) {
    case AbortReason::kNone:
      return "none";
    case AbortReason::kBusy:
      return "busy";
    case AbortReason::kBadSequence:
      return "bad_sequence";
    case AbortReason::kBadSize:
      return "bad_size";
    case AbortReason::kCrcMismatch:
      return "crc_mismatch";
    case AbortReason::kRefused:
      return "refused";
    case AbortReason::kNotAnnounced:
      return "not_announced";
    case AbortReason::kRolling:
      return "rolling";
    case AbortReason::kTimeout:
      return "timeout";
    case AbortReason::kCancelled:
      return "cancelled";
  }
  return "?";
}

constexpr const char* to_string(AckKind k) {
  switch (k) {
    case AckKind::kBegun:
      return "begun";
    case AckKind::kBlock:
      return "block";
    case AckKind::kStored:
      return "stored";
  }
  return "?";
}

}  // namespace sb::fw::upload
