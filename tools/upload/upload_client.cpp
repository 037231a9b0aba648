#include "tools/upload/upload_client.hpp"

#include <algorithm>

#include "firmware/upload/upload_server.hpp"
#include "hal/crc32.hpp"

namespace sb::upload {

using fw::upload::AbortReason;
using fw::upload::AckKind;

const char* to_string(BoardOutcome o) {
  switch (o) {
    case BoardOutcome::kPending:
      return "pending";
    case BoardOutcome::kOk:
      return "ok";
    case BoardOutcome::kAborted:
      return "aborted";
    case BoardOutcome::kTimedOut:
      return "timed out";
  }
  return "?";
}

std::string describe(const BoardResult& r) {
  std::string s = to_string(r.outcome);
  if (r.outcome == BoardOutcome::kAborted) {
    s += std::string(": ") + fw::upload::to_string(r.reason);
    if (r.reason == AbortReason::kBusy) {
      s += " (held by session " + std::to_string(r.detail) + ")";
    } else if (r.reason == AbortReason::kRefused) {
      s += std::string(" (") + fw::to_string(static_cast<fw::PoolError>(r.detail)) + ")";
    } else if (r.reason == AbortReason::kBadSequence) {
      s += " (frame " + std::to_string(r.detail) + ")";
    }
  }
  if (r.outcome == BoardOutcome::kTimedOut || r.outcome == BoardOutcome::kAborted) {
    s += ", " + std::to_string(r.last_good) + " frames confirmed";
  }
  return s;
}

UploadClient::UploadClient(std::vector<std::uint8_t> record, const std::vector<int>& struts,
                           const UploadClientConfig& config)
    : record_(std::move(record)), config_(config) {
  fw::parse_pool_record(record_, fw::RestLengthLimits{}, parsed_);
  frames_ = fw::upload_frames_for(record_.size());
  config_.max_block_frames = std::clamp(config_.max_block_frames, 1, fw::kMaxUploadFrames);
  for (int s : struts) {
    if (index_of(s) >= 0) continue;
    boards_.push_back(BoardResult{.strut = s});
    state_.push_back(Board{});
  }
  if (boards_.empty()) stage_ = Stage::kDone;
}

int UploadClient::index_of(int strut) const {
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    if (boards_[i].strut == strut) return static_cast<int>(i);
  }
  return -1;
}

bool UploadClient::done() const {
  return stage_ == Stage::kDone;
}

bool UploadClient::all_ok() const {
  return done() && std::all_of(boards_.begin(), boards_.end(),
                               [](const BoardResult& b) { return b.outcome == BoardOutcome::kOk; });
}

double UploadClient::progress() const {
  int least = frames_;
  bool any = false;
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    if (!pending(static_cast<int>(i))) continue;
    any = true;
    least = std::min(least, boards_[i].last_good);
  }
  if (!any || frames_ == 0) return 1.0;
  // The end stage (check and write) counts as the last step.
  const double sent = static_cast<double>(least) / frames_;
  return stage_ == Stage::kEnd ? 0.99 : 0.98 * sent;
}

void UploadClient::emit(const hal::CanFrame& f, std::vector<hal::CanFrame>& out) {
  out.push_back(f);
  ++frames_sent_;
}

std::vector<hal::CanFrame> UploadClient::start(std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  if (stage_ == Stage::kDone) return out;
  std::uint8_t targets = 0;
  for (const BoardResult& b : boards_) {
    if (b.strut >= 0 && b.strut < 6) targets = static_cast<std::uint8_t>(targets | (1u << b.strut));
  }
  stage_ = Stage::kBegin;
  send_begin(targets, out);
  deadline_us_ = now_us + config_.ack_timeout_us;
  return out;
}

void UploadClient::send_begin(std::uint8_t targets, std::vector<hal::CanFrame>& out) {
  fw::proto::UploadBeginMsg m;
  m.session = config_.session;
  m.targets = targets;
  m.size = static_cast<std::uint16_t>(record_.size());
  m.pool_version = static_cast<std::uint16_t>(parsed_.pool.version & 0xFFFFu);
  m.pool_crc32 = parsed_.pool.crc32;
  hal::CanFrame f;
  if (fw::proto::encode(m, f)) emit(f, out);
}

void UploadClient::send_block(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  int from = frames_ + 1;
  int block = config_.max_block_frames;
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    if (!pending(static_cast<int>(i))) continue;
    from = std::min(from, boards_[i].last_good + 1);
    if (state_[i].block_frames > 0) block = std::min(block, state_[i].block_frames);
    state_[i].answered = false;
  }
  block_to_ = std::min(frames_, from + block - 1);
  for (int seq = from; seq <= block_to_; ++seq) {
    fw::proto::UploadDataMsg m;
    m.session = config_.session;
    m.sequence = static_cast<std::uint8_t>(seq);
    m.ack_request = seq == block_to_;
    const std::size_t offset = static_cast<std::size_t>(seq - 1) * fw::proto::kUploadDataBytes;
    for (std::size_t k = 0; k < m.data.size() && offset + k < record_.size(); ++k) {
      m.data[k] = record_[offset + k];
    }
    hal::CanFrame f;
    if (fw::proto::encode(m, f)) emit(f, out);
  }
  stage_ = Stage::kData;
  deadline_us_ = now_us + config_.ack_timeout_us;
}

void UploadClient::send_end(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  fw::proto::UploadEndMsg m;
  m.session = config_.session;
  m.transfer_crc32 = sb::crc32(record_);
  m.frames = static_cast<std::uint8_t>(frames_);
  hal::CanFrame f;
  if (fw::proto::encode(m, f)) emit(f, out);
  stage_ = Stage::kEnd;
  deadline_us_ = now_us + config_.store_timeout_us;
}

void UploadClient::cancel(int i, AbortReason reason, std::vector<hal::CanFrame>& out) {
  fw::proto::UploadCancelMsg m;
  m.session = config_.session;
  m.targets = static_cast<std::uint8_t>(1u << boards_[i].strut);
  m.reason = static_cast<std::uint8_t>(reason);
  hal::CanFrame f;
  if (fw::proto::encode(m, f)) emit(f, out);
}

void UploadClient::advance(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  bool any_pending = false;
  int least = frames_;
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    if (!pending(static_cast<int>(i))) continue;
    any_pending = true;
    if (!state_[i].answered) return;  // still waiting for this one
    least = std::min(least, boards_[i].last_good);
  }
  if (!any_pending) {
    stage_ = Stage::kDone;
    return;
  }
  if (stage_ == Stage::kEnd) return;  // every pending board answered: none is left pending
  if (least >= frames_) {
    for (Board& b : state_) b.answered = false;
    send_end(now_us, out);
  } else {
    send_block(now_us, out);
  }
}

std::vector<hal::CanFrame> UploadClient::on_frame(const hal::CanFrame& frame,
                                                  std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  if (stage_ == Stage::kDone) return out;
  fw::proto::UploadAckMsg ack;
  fw::proto::UploadAbortMsg abort;
  if (fw::proto::decode(frame, ack)) {
    const int i = index_of(ack.strut);
    if (i < 0 || ack.session != config_.session || !pending(i)) return out;
    const auto kind = static_cast<AckKind>(ack.kind);
    const bool expected = (stage_ == Stage::kBegin && kind == AckKind::kBegun) ||
                          (stage_ == Stage::kData && kind == AckKind::kBlock) ||
                          (stage_ == Stage::kEnd && kind == AckKind::kStored);
    if (!expected) return out;
    BoardResult& r = boards_[i];
    Board& b = state_[i];
    if (kind == AckKind::kBegun) {
      r.last_good = 0;
      b.block_frames = ack.block_frames;
    } else {
      r.last_good = std::clamp<int>(ack.last_good, r.last_good, frames_);
    }
    if (kind == AckKind::kStored) r.outcome = BoardOutcome::kOk;
    b.answered = true;
    b.misses = 0;
    advance(now_us, out);
  } else if (fw::proto::decode(frame, abort)) {
    const int i = index_of(abort.strut);
    if (i < 0 || abort.session != config_.session || !pending(i)) return out;
    BoardResult& r = boards_[i];
    r.outcome = BoardOutcome::kAborted;
    r.reason = static_cast<AbortReason>(abort.reason);
    r.detail = abort.detail;
    r.last_good = std::max<int>(r.last_good, abort.last_good);
    advance(now_us, out);
  }
  return out;
}

std::vector<hal::CanFrame> UploadClient::poll(std::uint64_t now_us) {
  std::vector<hal::CanFrame> out;
  if (stage_ == Stage::kDone || now_us < deadline_us_) return out;
  std::uint8_t missing = 0;
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    const int k = static_cast<int>(i);
    if (!pending(k) || state_[i].answered) continue;
    ++boards_[i].retries;
    if (++state_[i].misses > config_.max_retries) {
      boards_[i].outcome = BoardOutcome::kTimedOut;
      cancel(k, AbortReason::kTimeout, out);
      continue;
    }
    missing = static_cast<std::uint8_t>(missing | (1u << boards_[i].strut));
  }
  if (missing == 0) {
    advance(now_us, out);
    return out;
  }
  switch (stage_) {
    case Stage::kBegin:
      send_begin(missing, out);
      deadline_us_ = now_us + config_.ack_timeout_us;
      break;
    case Stage::kData:
      send_block(now_us, out);
      break;
    case Stage::kEnd:
      send_end(now_us, out);
      break;
    case Stage::kDone:
      break;
  }
  return out;
}

}  // namespace sb::upload
