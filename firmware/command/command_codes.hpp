#pragma once
// The codes the signed-command frames carry (command_begin command, command_reply result),
// shared by the board's CommandServer, the host's CommandClient and the protocol docs.
#include <cstdint>

namespace sb::fw::command {

enum class Command : std::uint8_t {
  kNone = 0,
  kQueryChallenge = 1,  // unsigned and harmless: the board answers command_challenge
  kActivate = 2,        // run the held pool of the named version and CRC, from now and after boots
  kRollBack = 3,        // back to the slot activated before the active one (or the built-in pool)
  kBuiltin = 4,         // the built-in pool
  kClearFaults = 5,  // release the e-stop latch, forget the fault history and a given-up recovery
};
inline constexpr int kCommandCount = 6;

enum class Result : std::uint8_t {
  kNone = 0,
  kDone = 1,            // carried out; detail 1 when what the board runs changed
  kNoEntropy = 2,       // the board cannot draw a challenge, so it takes no signed command
  kBusy = 3,            // not sent: a board has a buffer per session (a host asks again on it)
  kStaleChallenge = 4,  // the record's challenge for this board is not its live one: a replay,
                        // a record made for another board or robot, or expired; ask again
  kBadSignature = 5,    // not signed by a key the board trusts (robot key or rotated key)
  kNotHeld = 6,         // activate: no valid slot holds that version and CRC; roll back: nothing to
  kRolling = 7,         // the robot rolls; pools change only while it holds
  kStoreFailed = 8,     // the store could not keep the activation or the latch; nothing changed
  kTimeout = 9,         // the rest of the command did not arrive in time
  kBadCommand = 10,     // an unknown command code
  kEstopAsserted = 11,  // clear faults: a stop source still repeats its estop frame
  kWrongRobot = 12,     // command_begin names another robot id than the board's
};
inline constexpr int kResultCount = 13;

constexpr const char* to_string(Command c) {
  switch (c) {
    case Command::kNone:
      return "none";
    case Command::kQueryChallenge:
      return "query_challenge";
    case Command::kActivate:
      return "activate";
    case Command::kRollBack:
      return "roll_back";
    case Command::kBuiltin:
      return "builtin";
    case Command::kClearFaults:
      return "clear_faults";
  }
  return "?";
}

constexpr const char* to_string(Result r) {
  switch (r) {
    case Result::kNone:
      return "none";
    case Result::kDone:
      return "done";
    case Result::kNoEntropy:
      return "no_entropy";
    case Result::kBusy:
      return "busy";
    case Result::kStaleChallenge:
      return "stale_challenge";
    case Result::kBadSignature:
      return "bad_signature";
    case Result::kNotHeld:
      return "not_held";
    case Result::kRolling:
      return "rolling";
    case Result::kStoreFailed:
      return "store_failed";
    case Result::kTimeout:
      return "timeout";
    case Result::kBadCommand:
      return "bad_command";
    case Result::kEstopAsserted:
      return "estop_asserted";
    case Result::kWrongRobot:
      return "wrong_robot";
  }
  return "?";
}

}  // namespace sb::fw::command
