#pragma once
// What a board is doing to get the robot out of a stable situation the pools do not cover, as it
// reports it in its status frame (signal `recovery`) and counts it in its telemetry.
#include <array>
#include <cstdint>
#include <string_view>

namespace sb::fw {

enum class RecoveryKind : std::uint8_t {
  kNone = 0,
  kFacelessRest = 1,   // fresh, stable contacts that name no face: move toward the neutral shape
  kTwoFaceRest = 2,    // a rest on two faces at once: take one by a rule on the shared word
  kAmbiguousFace = 3,  // a strut silent and two faces fit the other bits: guess, check, switch
  kStalledFlop = 4,    // the face did not change for too long: release, try the next edge
};
inline constexpr int kRecoveryKinds = 5;

constexpr std::string_view recovery_name(RecoveryKind k) {
  switch (k) {
    case RecoveryKind::kNone:
      return "none";
    case RecoveryKind::kFacelessRest:
      return "faceless_rest";
    case RecoveryKind::kTwoFaceRest:
      return "two_face_rest";
    case RecoveryKind::kAmbiguousFace:
      return "ambiguous_face";
    case RecoveryKind::kStalledFlop:
      return "stalled_flop";
  }
  return "?";
}

// Per kind (indexed by RecoveryKind): recoveries begun, ended by the robot reaching a face it
// could roll from again, and ended by giving up (the board then holds and says so).
struct RecoveryCounters {
  std::array<std::uint32_t, kRecoveryKinds> started{};
  std::array<std::uint32_t, kRecoveryKinds> succeeded{};
  std::array<std::uint32_t, kRecoveryKinds> gave_up{};
};

}  // namespace sb::fw
