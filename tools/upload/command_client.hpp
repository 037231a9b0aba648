#pragma once
// The host's side of the signed commands (the board's is firmware/command/command_server.hpp):
// one command to a set of boards at once.
//
//   1. command_begin(query_counter) to the boards; each answers the highest counter it took;
//   2. the command record (signed_command.hpp) with counter = the highest answer + 1, signed by
//      the caller's signer, goes out as its 12 frames, once for all boards;
//   3. each board answers command_reply(result). A board that does not answer gets the same
//      frames again (same counter: a board that carried it out answers the same again, and does
//      nothing twice); "busy" is retried the same way.
//
// No transport and no clock of its own, like UploadClient. Every wait is bounded (reply_timeout
// per round, max_retries rounds); a board silent to the query stops the command before anything
// is signed, so either every addressed board is asked or none is.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "firmware/command/command_codes.hpp"
#include "firmware/command/signed_command.hpp"
#include "firmware/protocol/messages.hpp"
#include "hal/can_frame.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::upload {

using CommandSigner = std::function<hal::Signature(std::span<const std::uint8_t>)>;

struct CommandClientConfig {
  int session = fw::proto::kHostNode;
  std::uint32_t reply_timeout_us = 200'000;  // a board answers within a cycle or two
  int max_retries = 4;                       // repeats without an answer before a timeout
};

// kCounterExhausted: not sent, the boards' counter is within kMaxCounterStep of its end (a forged
// answer to the query, or a store whose counters are used up).
enum class CommandOutcome : std::uint8_t {
  kPending,
  kAnswered,
  kTimedOut,
  kNotAsked,
  kCounterExhausted
};

struct CommandBoardResult {
  int strut = 0;
  CommandOutcome outcome = CommandOutcome::kPending;
  fw::command::Result result = fw::command::Result::kNone;  // when answered
  std::uint8_t detail = 0;
  std::uint32_t counter = 0;  // the board's answer to the query, then to the command
  int retries = 0;
  // Another answer to the counter query with another counter came for this board: some node
  // forges its frames (answers are unsigned); the first one was taken.
  bool conflicting_answers = false;
  bool done() const {
    return outcome == CommandOutcome::kAnswered && result == fw::command::Result::kDone;
  }
  bool changed() const { return done() && detail == 1; }
};

// "done", "done (already so)", "refused: replayed (holds counter 12)", "timed out", ...
std::string describe(const CommandBoardResult& r);

class CommandClient {
 public:
  // `pool_version` / `pool_crc32` for kActivate; 0 otherwise.
  CommandClient(fw::command::Command command, std::uint32_t pool_version, std::uint32_t pool_crc32,
                const std::vector<int>& struts, CommandSigner signer,
                const CommandClientConfig& config = {});

  std::vector<hal::CanFrame> start(std::uint64_t now_us);
  std::vector<hal::CanFrame> on_frame(const hal::CanFrame& frame, std::uint64_t now_us);
  std::vector<hal::CanFrame> poll(std::uint64_t now_us);

  bool done() const { return stage_ == Stage::kDone; }
  bool all_done() const;  // every board carried it out
  const std::vector<CommandBoardResult>& results() const { return boards_; }
  std::uint32_t counter() const { return command_.counter; }
  std::uint64_t frames_sent() const { return frames_sent_; }

 private:
  enum class Stage : std::uint8_t { kQuery, kCommand, kDone };

  int index_of(int strut) const;
  std::uint8_t targets() const;
  void send_query(std::uint8_t targets, std::vector<hal::CanFrame>& out);
  void send_command(std::vector<hal::CanFrame>& out);
  void after_answer(std::uint64_t now_us, std::vector<hal::CanFrame>& out);

  CommandSigner signer_;
  CommandClientConfig config_;
  fw::command::SignedCommand command_{};
  std::array<hal::CanFrame, fw::command::kCommandFrames> frames_{};
  std::vector<CommandBoardResult> boards_;
  std::vector<int> misses_;
  std::vector<bool> answered_query_;
  std::vector<std::uint32_t> query_counter_;
  Stage stage_ = Stage::kQuery;
  std::uint64_t deadline_us_ = 0;
  std::uint64_t frames_sent_ = 0;
};

}  // namespace sb::upload
