#pragma once
// The codes the signed-command frames carry (command_begin command, command_reply result),
// shared by the board's CommandServer, the host's CommandClient and the protocol docs.
#include <cstdint>

namespace sb::fw::command {

enum class Command : std::uint8_t {
  kNone = 0,
  kQueryCounter = 1,  // unsigned and harmless: the board answers with the highest counter it took
  kActivate = 2,      // run the held pool of the named version and CRC, from now and after boots
  kRollBack = 3,      // back to the slot activated before the active one (or the built-in pool)
  kBuiltin = 4,       // the built-in pool
  kClearFaults = 5,   // release the e-stop latch, forget the fault history and a given-up recovery
};
inline constexpr int kCommandCount = 6;

enum class Result : std::uint8_t {
  kNone = 0,
  kDone = 1,            // carried out; detail 1 when what the board runs changed
  kCounter = 2,         // answer to kQueryCounter
  kBusy = 3,            // another session's command is being received; detail = its session
  kReplayed = 4,        // counter not above the highest accepted one (a replayed frame sequence)
  kBadSignature = 5,    // not signed by a key the board trusts (robot key or rotated key)
  kNotHeld = 6,         // activate: no valid slot holds that version and CRC; roll back: nothing to
  kRolling = 7,         // the robot rolls; pools change only while it holds
  kStoreFailed = 8,     // the store could not keep the counter or the activation; nothing changed
  kTimeout = 9,         // the rest of the command did not arrive in time
  kBadCommand = 10,     // an unknown command code
  kEstopAsserted = 11,  // clear faults: a stop source still repeats its estop frame
  kCounterJump = 12,    // counter more than kMaxCounterStep above the highest accepted one
};
inline constexpr int kResultCount = 13;

// A board takes a counter at most this far above the highest one it accepted, and keeps nothing
// of a command that asks for more: a forged answer to a counter query (which is unsigned) cannot
// make the host sign a counter that would leave the board nothing to accept afterwards.
inline constexpr std::uint32_t kMaxCounterStep = 1u << 16;
// The host signs no counter above this: a board near the end of its counters says so instead.
inline constexpr std::uint32_t kLastCounter = 0xFFFFFFFFu - kMaxCounterStep;

constexpr const char* to_string(Command c) {
  switch (c) {
    case Command::kNone:
      return "none";
    case Command::kQueryCounter:
      return "query_counter";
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
    case Result::kCounter:
      return "counter";
    case Result::kBusy:
      return "busy";
    case Result::kReplayed:
      return "replayed";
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
    case Result::kCounterJump:
      return "counter_jump";
  }
  return "?";
}

}  // namespace sb::fw::command
