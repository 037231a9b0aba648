#include "tools/upload/command_client.hpp"

#include <algorithm>

namespace sb::upload {

using fw::command::Command;
using fw::command::Result;

std::string describe(const CommandBoardResult& r) {
  switch (r.outcome) {
    case CommandOutcome::kPending:
      return "pending";
    case CommandOutcome::kTimedOut:
      return "timed out";
    case CommandOutcome::kNotAsked:
      return "not asked (another board did not answer the counter query)";
    case CommandOutcome::kCounterExhausted:
      return "not sent: the counter answered (" + std::to_string(r.counter) +
             ") is near its end; a forged answer, or a store to renew";
    case CommandOutcome::kAnswered:
      break;
  }
  if (r.result == Result::kDone) return r.detail == 1 ? "done" : "done (already so)";
  std::string s = std::string("refused: ") + fw::command::to_string(r.result);
  if (r.result == Result::kReplayed) s += " (holds counter " + std::to_string(r.counter) + ")";
  if (r.result == Result::kBusy) s += " (held by session " + std::to_string(r.detail) + ")";
  if (r.result == Result::kEstopAsserted) s += " (a stop source still repeats its estop frame)";
  if (r.result == Result::kCounterJump) s += " (holds counter " + std::to_string(r.counter) + ")";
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
    if (s < 0 || s >= 6 || index_of(s) >= 0) continue;
    boards_.push_back(CommandBoardResult{.strut = s});
    misses_.push_back(0);
    answered_query_.push_back(false);
    query_counter_.push_back(0);
  }
  command_.targets = targets();
  if (boards_.empty()) stage_ = Stage::kDone;
}

int CommandClient::index_of(int strut) const {
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    if (boards_[i].strut == strut) return static_cast<int>(i);
  }
  return -1;
}

std::uint8_t CommandClient::targets() const {
  std::uint8_t t = 0;
  for (const CommandBoardResult& b : boards_) t = static_cast<std::uint8_t>(t | (1u << b.strut));
  return t;
}

bool CommandClient::all_done() const {
  return done() && std::all_of(boards_.begin(), boards_.end(),
                               [](const CommandBoardResult& b) { return b.done(); });
}

void CommandClient::send_query(std::uint8_t targets, std::vector<hal::CanFrame>& out) {
  hal::CanFrame f;
  if (fw::proto::encode(
          fw::proto::CommandBeginMsg{.session = config_.session,
                                     .command = static_cast<std::uint8_t>(Command::kQueryCounter),
                                     .targets = targets},
          f)) {
    out.push_back(f);
    ++frames_sent_;
  }
}

void CommandClient::send_command(std::vector<hal::CanFrame>& out) {
  out.insert(out.end(), frames_.begin(), frames_.end());
  frames_sent_ += frames_.size();
}

std::vector<hal::CanFrame> CommandClient::start(std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  if (stage_ == Stage::kDone) return out;
  send_query(command_.targets, out);
  deadline_us_ = now_us + config_.reply_timeout_us;
  return out;
}

void CommandClient::after_answer(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  for (const CommandBoardResult& b : boards_) {
    if (b.outcome == CommandOutcome::kPending) return;
  }
  if (stage_ == Stage::kCommand) {
    stage_ = Stage::kDone;
    return;
  }
  // Every board told its counter: one above the highest, so that every board takes it.
  std::uint32_t highest = 0;
  for (const CommandBoardResult& b : boards_) highest = std::max(highest, b.counter);
  if (highest >= fw::command::kLastCounter) {
    for (CommandBoardResult& b : boards_) b.outcome = CommandOutcome::kCounterExhausted;
    stage_ = Stage::kDone;
    return;
  }
  for (CommandBoardResult& b : boards_) {
    b.outcome = CommandOutcome::kPending;
    b.result = Result::kNone;
  }
  std::fill(misses_.begin(), misses_.end(), 0);
  command_.counter = highest + 1;
  const fw::command::CommandRecord record = fw::command::command_record(command_);
  fw::command::encode_command_frames(command_, signer_(record), frames_);
  stage_ = Stage::kCommand;
  send_command(out);
  deadline_us_ = now_us + config_.reply_timeout_us;
}

std::vector<hal::CanFrame> CommandClient::on_frame(const hal::CanFrame& frame,
                                                   std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  fw::proto::CommandReplyMsg m;
  if (stage_ == Stage::kDone || !fw::proto::decode(frame, m)) return out;
  const int i = index_of(m.strut);
  if (i < 0 || m.session != config_.session) return out;
  CommandBoardResult& b = boards_[i];
  const auto result = static_cast<Result>(m.result);
  if (result == Result::kCounter && answered_query_[i] && m.counter != query_counter_[i]) {
    b.conflicting_answers = true;
  }
  if (b.outcome != CommandOutcome::kPending) return out;
  if (stage_ == Stage::kQuery) {
    if (result != Result::kCounter) return out;
  } else {
    // Only the answer to this command: same command and counter (replayed and counter_jump name
    // the board's).
    if (m.command != static_cast<std::uint8_t>(command_.command)) return out;
    if (result != Result::kReplayed && result != Result::kCounterJump &&
        m.counter != command_.counter) {
      return out;
    }
    if (result == Result::kBusy) return out;  // asked again at the next round
  }
  b.outcome = CommandOutcome::kAnswered;
  b.result = result;
  b.detail = m.detail;
  b.counter = m.counter;
  if (stage_ == Stage::kQuery) {
    answered_query_[i] = true;
    query_counter_[i] = m.counter;
  }
  misses_[i] = 0;
  after_answer(now_us, out);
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
    if (++misses_[i] > config_.max_retries) {
      b.outcome = CommandOutcome::kTimedOut;
      silent_to_query = silent_to_query || stage_ == Stage::kQuery;
      continue;
    }
    missing = static_cast<std::uint8_t>(missing | (1u << b.strut));
  }
  if (silent_to_query) {
    // Without every board's counter nothing is signed: none of them is asked.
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
