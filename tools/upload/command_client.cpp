#include "tools/upload/command_client.hpp"

#include <algorithm>
#include <map>

namespace sb::upload {

using fw::command::Command;
using fw::command::Result;

std::string describe(const CommandBoardResult& r) {
  std::string s;
  switch (r.outcome) {
    case CommandOutcome::kPending:
      return "pending";
    case CommandOutcome::kTimedOut:
      return "timed out";
    case CommandOutcome::kNotAsked:
      return "not asked (another board gave no challenge, or named another robot)";
    case CommandOutcome::kOtherRobot:
      s = "not sent: the board names robot " + std::to_string(r.robot_id) +
          ", not the robot commanded";
      break;
    case CommandOutcome::kAnswered:
      s = r.result != Result::kDone ? std::string("refused: ") + fw::command::to_string(r.result)
          : r.detail == 1           ? "done"
                                    : "done (already so)";
      break;
  }
  if (r.outcome == CommandOutcome::kAnswered) {
    if (r.result == Result::kStaleChallenge) {
      s += " (not the challenge it holds: a replay, a record for another board, or expired)";
    }
    if (r.result == Result::kBusy) s += " (held by session " + std::to_string(r.detail) + ")";
    if (r.result == Result::kEstopAsserted) s += " (a stop source still repeats its estop frame)";
    if (r.result == Result::kNoEntropy) s += " (it cannot draw a challenge; it takes no command)";
    if (r.result == Result::kWrongRobot) s += " (it belongs to another robot)";
  }
  if (r.conflicting_answers) s += "; another node answered for this board too (forged frames)";
  return s;
}

CommandClient::CommandClient(Command command, std::uint32_t pool_version, std::uint32_t pool_crc32,
                             const std::vector<int>& struts, CommandSigner signer,
                             const CommandClientConfig& config)
    : signer_(std::move(signer)), config_(config) {
  command_.command = command;
  command_.session = static_cast<std::uint8_t>(config_.session);
  command_.pool_version = pool_version;
  command_.pool_crc32 = pool_crc32;
  for (int s : struts) {
    if (s < 0 || s >= topo::kRods || index_of(s) >= 0) continue;
    boards_.push_back(CommandBoardResult{.strut = s});
    state_.emplace_back();
  }
  if (boards_.empty()) stage_ = Stage::kDone;
}

int CommandClient::index_of(int strut) const {
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    if (boards_[i].strut == strut) return static_cast<int>(i);
  }
  return -1;
}

bool CommandClient::all_done() const {
  return done() && std::all_of(boards_.begin(), boards_.end(),
                               [](const CommandBoardResult& b) { return b.done(); });
}

void CommandClient::send_query(std::uint8_t targets, std::vector<hal::CanFrame>& out) {
  hal::CanFrame f;
  if (fw::proto::encode(
          fw::proto::CommandBeginMsg{.session = config_.session,
                                     .command = static_cast<std::uint8_t>(Command::kQueryChallenge),
                                     .targets = targets},
          f)) {
    out.push_back(f);
    ++frames_sent_;
  }
}

void CommandClient::send_command(std::vector<hal::CanFrame>& out) {
  out.insert(out.end(), frames_.begin(), frames_.begin() + frame_count_);
  frames_sent_ += static_cast<std::uint64_t>(frame_count_);
}

std::vector<hal::CanFrame> CommandClient::start(std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  if (stage_ == Stage::kDone) return out;
  std::uint8_t targets = 0;
  for (const CommandBoardResult& b : boards_) {
    targets = static_cast<std::uint8_t>(targets | (1u << b.strut));
  }
  send_query(targets, out);
  deadline_us_ = now_us + config_.reply_timeout_us;
  return out;
}

void CommandClient::sign_and_send(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  command_.targets = 0;
  command_.challenges.fill(0);
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    CommandBoardResult& b = boards_[i];
    if (b.outcome != CommandOutcome::kPending) continue;
    b.challenge = state_[i].candidates[state_[i].next].challenge;
    command_.targets = static_cast<std::uint8_t>(command_.targets | (1u << b.strut));
    command_.challenges[static_cast<std::size_t>(b.strut)] = b.challenge;
    state_[i].misses = 0;
  }
  const fw::command::CommandRecord record = fw::command::command_record(command_);
  frame_count_ = fw::command::encode_command_frames(command_, signer_(record), frames_);
  stage_ = Stage::kCommand;
  send_command(out);
  deadline_us_ = now_us + config_.reply_timeout_us;
}

void CommandClient::after_answer(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  for (const CommandBoardResult& b : boards_) {
    if (b.outcome == CommandOutcome::kPending) return;
  }
  if (stage_ == Stage::kCommand) {
    // A board that calls the challenge signed stale (or the signature bad: a forged nonce frame
    // may have changed it) gets the command again with the next challenge it was said to hold.
    bool again = false;
    for (std::size_t i = 0; i < boards_.size(); ++i) {
      CommandBoardResult& b = boards_[i];
      if (b.result != Result::kStaleChallenge && b.result != Result::kBadSignature) continue;
      Board& s = state_[i];
      std::size_t k = s.next + 1;
      while (k < s.candidates.size() && !of_robot(s.candidates[k])) ++k;
      if (k >= s.candidates.size()) continue;
      s.next = k;
      b.outcome = CommandOutcome::kPending;
      b.result = Result::kNone;
      again = true;
    }
    if (again) {
      sign_and_send(now_us, out);
    } else {
      stage_ = Stage::kDone;
    }
    return;
  }
  // Every board answered the query. The robot: the operator's, else the one most boards named.
  bool refused = false;
  std::map<int, int> named;
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    if (boards_[i].result == Result::kNoEntropy) refused = true;
    if (!state_[i].candidates.empty()) ++named[state_[i].candidates.front().robot_id];
  }
  int robot = config_.robot_id;
  if (robot == kAnyRobot) {
    int most = 0;
    for (const auto& [id, count] : named) {
      if (count > most) {
        robot = id;
        most = count;
      }
    }
  }
  command_.robot_id = static_cast<std::uint16_t>(robot);
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    Board& s = state_[i];
    const auto it = std::find_if(s.candidates.begin(), s.candidates.end(),
                                 [this](const Candidate& c) { return of_robot(c); });
    if (s.candidates.empty()) continue;  // it cannot draw one: said already
    if (it == s.candidates.end()) {
      boards_[i].outcome = CommandOutcome::kOtherRobot;
      refused = true;
    } else {
      s.next = static_cast<std::size_t>(it - s.candidates.begin());
    }
  }
  if (refused) {
    for (CommandBoardResult& b : boards_) {
      if (b.outcome == CommandOutcome::kAnswered && b.result == Result::kNone) {
        b.outcome = CommandOutcome::kNotAsked;
      }
    }
    stage_ = Stage::kDone;
    return;
  }
  for (CommandBoardResult& b : boards_) b.outcome = CommandOutcome::kPending;
  sign_and_send(now_us, out);
}

void CommandClient::on_challenge(const fw::proto::CommandChallengeMsg& m, std::uint64_t now_us,
                                 std::vector<hal::CanFrame>& out) {
  const int i = index_of(m.strut);
  if (i < 0 || m.challenge == 0) return;
  CommandBoardResult& b = boards_[static_cast<std::size_t>(i)];
  Board& s = state_[static_cast<std::size_t>(i)];
  const Candidate c{.challenge = m.challenge, .robot_id = m.robot_id};
  const bool known = std::any_of(
      s.candidates.begin(), s.candidates.end(),
      [&c](const Candidate& k) { return k.challenge == c.challenge && k.robot_id == c.robot_id; });
  if (known) return;
  if (!s.candidates.empty()) b.conflicting_answers = true;
  // Kept even after the command went out: a forger answers before the board does, so the real
  // challenge may come only once the forged one was signed; it is signed next if that is stale.
  if (s.candidates.size() >= kMaxCandidates) return;
  s.candidates.push_back(c);
  if (stage_ != Stage::kQuery || b.outcome != CommandOutcome::kPending) return;
  b.outcome = CommandOutcome::kAnswered;
  b.robot_id = m.robot_id;
  s.misses = 0;
  after_answer(now_us, out);
}

void CommandClient::on_reply(const fw::proto::CommandReplyMsg& m, std::uint64_t now_us,
                             std::vector<hal::CanFrame>& out) {
  const int i = index_of(m.strut);
  if (i < 0 || m.session != config_.session) return;
  CommandBoardResult& b = boards_[static_cast<std::size_t>(i)];
  if (b.outcome != CommandOutcome::kPending) return;
  const auto result = static_cast<Result>(m.result);
  if (stage_ == Stage::kQuery) {
    if (m.command != static_cast<std::uint8_t>(Command::kQueryChallenge) ||
        result != Result::kNoEntropy) {
      return;
    }
  } else {
    // Only the answer to this command: same command, and the challenge it named for the board.
    if (m.command != static_cast<std::uint8_t>(command_.command)) return;
    if (m.challenge_tag != static_cast<std::uint32_t>(b.challenge)) return;
    if (result == Result::kBusy) return;  // asked again at the next round
  }
  b.outcome = CommandOutcome::kAnswered;
  b.result = result;
  b.detail = m.detail;
  state_[static_cast<std::size_t>(i)].misses = 0;
  after_answer(now_us, out);
}

std::vector<hal::CanFrame> CommandClient::on_frame(const hal::CanFrame& frame,
                                                   std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  if (stage_ == Stage::kDone) return out;
  fw::proto::CommandChallengeMsg challenge;
  fw::proto::CommandReplyMsg reply;
  if (fw::proto::decode(frame, challenge)) {
    on_challenge(challenge, now_us, out);
  } else if (fw::proto::decode(frame, reply)) {
    on_reply(reply, now_us, out);
  }
  return out;
}

std::vector<hal::CanFrame> CommandClient::poll(std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  if (stage_ == Stage::kDone || now_us < deadline_us_) return out;
  std::uint8_t missing = 0;
  bool silent_to_query = false;
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    CommandBoardResult& b = boards_[i];
    if (b.outcome != CommandOutcome::kPending) continue;
    ++b.retries;
    if (++state_[i].misses > config_.max_retries) {
      b.outcome = CommandOutcome::kTimedOut;
      silent_to_query = silent_to_query || stage_ == Stage::kQuery;
      continue;
    }
    missing = static_cast<std::uint8_t>(missing | (1u << b.strut));
  }
  if (silent_to_query) {
    // Without every board's challenge nothing is signed: none of them is asked.
    for (CommandBoardResult& b : boards_) {
      if (b.outcome != CommandOutcome::kTimedOut) b.outcome = CommandOutcome::kNotAsked;
    }
    stage_ = Stage::kDone;
    return out;
  }
  if (missing == 0) {
    after_answer(now_us, out);
    return out;
  }
  if (stage_ == Stage::kQuery) {
    send_query(missing, out);
  } else {
    send_command(out);
  }
  deadline_us_ = now_us + config_.reply_timeout_us;
  return out;
}

}  // namespace sb::upload
