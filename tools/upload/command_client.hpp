#pragma once
// The host's side of the signed commands (the board's is firmware/command/command_server.hpp):
// one command to a set of boards at once.
//
//   1. command_begin(query_challenge) to the boards; each answers command_challenge (its
//      challenge and robot id);
//   2. the command record (signed_command.hpp) naming the robot and every target's challenge,
//      signed by the caller's signer, goes out as its frames, once for all boards;
//   3. each board answers command_reply(result). A board that does not answer gets the same
//      frames again (a board that carried it out answers the same again, and does nothing twice);
//      "busy" is retried the same way.
//
// Answers are unsigned, so another node may answer for a board too: every distinct challenge a
// board is said to hold is kept (up to kMaxCandidates), and a board that calls the one signed
// stale gets the command again, signed with the next. No transport and no clock of its own, like
// UploadClient; every wait is bounded. A board silent to the query (or one that cannot draw a
// challenge, or names another robot) stops the command before anything is signed, so either
// every addressed board is asked or none is.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "firmware/command/command_codes.hpp"
#include "firmware/command/signed_command.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/topology/geometry.hpp"
#include "hal/can_frame.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::upload {

using CommandSigner = std::function<hal::Signature(std::span<const std::uint8_t>)>;

inline constexpr int kAnyRobot = -1;

struct CommandClientConfig {
  int session = fw::proto::kHostNode;
  // The robot the operator means (its boards' command.robot_id); kAnyRobot: the one the boards
  // name, as long as they all name the same.
  int robot_id = kAnyRobot;
  std::uint32_t reply_timeout_us = 200'000;  // a board answers within a cycle or two
  int max_retries = 4;                       // repeats without an answer before a timeout
};

enum class CommandOutcome : std::uint8_t {
  kPending,
  kAnswered,
  kTimedOut,
  kNotAsked,    // another board did not give a challenge: nothing was signed
  kOtherRobot,  // the board names another robot than the one commanded: nothing was signed
};

struct CommandBoardResult {
  int strut = 0;
  CommandOutcome outcome = CommandOutcome::kPending;
  fw::command::Result result = fw::command::Result::kNone;  // when answered
  std::uint8_t detail = 0;
  int robot_id = kAnyRobot;     // the one the board named (its first answer)
  std::uint64_t challenge = 0;  // the one the last command sent named for it
  int retries = 0;
  // Another answer to the query with another challenge or robot came for this board: some node
  // forges its frames (answers are unsigned).
  bool conflicting_answers = false;
  bool done() const {
    return outcome == CommandOutcome::kAnswered && result == fw::command::Result::kDone;
  }
  bool changed() const { return done() && detail == 1; }
};

// "done", "done (already so)", "refused: stale_challenge (...)", "timed out", ...
std::string describe(const CommandBoardResult& r);

class CommandClient {
 public:
  static constexpr std::size_t kMaxCandidates = 4;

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
  int robot_id() const { return command_.robot_id; }
  std::uint64_t frames_sent() const { return frames_sent_; }

 private:
  enum class Stage : std::uint8_t { kQuery, kCommand, kDone };

  struct Candidate {
    std::uint64_t challenge = 0;
    int robot_id = 0;
  };
  struct Board {
    std::vector<Candidate> candidates;  // in the order heard
    std::size_t next = 0;               // the candidate the next command names
    int misses = 0;
  };

  int index_of(int strut) const;
  void on_challenge(const fw::proto::CommandChallengeMsg& m, std::uint64_t now_us,
                    std::vector<hal::CanFrame>& out);
  void on_reply(const fw::proto::CommandReplyMsg& m, std::uint64_t now_us,
                std::vector<hal::CanFrame>& out);
  void send_query(std::uint8_t targets, std::vector<hal::CanFrame>& out);
  // Signs and sends the command to the boards pending in it, each naming its next candidate.
  void sign_and_send(std::uint64_t now_us, std::vector<hal::CanFrame>& out);
  void send_command(std::vector<hal::CanFrame>& out);
  void after_answer(std::uint64_t now_us, std::vector<hal::CanFrame>& out);
  // Whether the candidate is of the robot commanded (decided once every board answered).
  bool of_robot(const Candidate& c) const { return c.robot_id == command_.robot_id; }

  CommandSigner signer_;
  CommandClientConfig config_;
  fw::command::SignedCommand command_{};
  fw::command::CommandFrames frames_{};
  int frame_count_ = 0;
  std::vector<CommandBoardResult> boards_;
  std::vector<Board> state_;
  Stage stage_ = Stage::kQuery;
  std::uint64_t deadline_us_ = 0;
  std::uint64_t frames_sent_ = 0;
};

}  // namespace sb::upload
