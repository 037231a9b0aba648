#include "firmware/upload/upload_server.hpp"

#include <algorithm>
#include <span>

#include "firmware/common/freshness.hpp"
#include "hal/crc32.hpp"

namespace sb::fw {

using upload::AbortReason;
using upload::AckKind;

UploadServer::UploadServer(int strut, hal::CanPort& can, hal::PolicyStore& store,
                           const PoolTrust& trust, const RestLengthLimits& limits,
                           const UploadConfig& config)
    : strut_(strut), can_(can), store_(store), trust_(trust), limits_(limits), config_(config) {
  if (config_.block_frames < 1) config_.block_frames = 1;
  if (config_.block_frames > kMaxUploadFrames) config_.block_frames = kMaxUploadFrames;
}

bool UploadServer::on_frame(const hal::CanFrame& frame, std::uint64_t now_us) {
  const proto::MessageDesc* m = proto::find_message(frame.id);
  if (m == nullptr) return false;
  switch (m->key) {
    case proto::MsgId::kUploadBegin: {
      proto::UploadBeginMsg msg;
      if (proto::decode(frame, msg)) on_begin(msg, now_us);
      return true;
    }
    case proto::MsgId::kUploadData: {
      proto::UploadDataMsg msg;
      if (proto::decode(frame, msg)) on_data(msg, now_us);
      return true;
    }
    case proto::MsgId::kUploadEnd: {
      proto::UploadEndMsg msg;
      if (proto::decode(frame, msg)) on_end(msg, now_us);
      return true;
    }
    case proto::MsgId::kUploadCancel: {
      proto::UploadCancelMsg msg;
      // Too late once the write has begun: it ends, and is answered, as it would have.
      if (proto::decode(frame, msg) && msg.session == holder() && state_ != State::kWriting &&
          (msg.targets & (1u << strut_)) != 0) {
        stats_.last_abort = AbortReason::kCancelled;
        drop();
      }
      return true;
    }
    case proto::MsgId::kPoolQuery: {
      proto::PoolQueryMsg msg;
      if (proto::decode(frame, msg) && (msg.targets & (1u << strut_)) != 0) {
        query_pending_ = (1u << hal::kPolicySlots) - 1u;
      }
      return true;
    }
    default:
      return false;
  }
}

void UploadServer::on_begin(const proto::UploadBeginMsg& m, std::uint64_t now_us) {
  // A begin repeated for the boards that missed it does not name the ones already under way, but
  // shows that their host is alive; a host releases a board with upload_cancel.
  if ((m.targets & (1u << strut_)) == 0) {
    if (m.session == holder()) last_rx_us_ = now_us;
    return;
  }
  if (busy() && m.session != session_) {
    abort(m.session, AbortReason::kBusy, static_cast<std::uint8_t>(session_));
    return;
  }
  // The record is being checked and written (the worker reads the buffer): answered when done.
  if (state_ == State::kStoring || state_ == State::kWriting) return;
  if (m.size == 0 || m.size > kMaxUploadBytes) {
    if (m.session == holder()) drop();
    abort(m.session, AbortReason::kBadSize, 0);
    return;
  }
  if (!may_write_) {
    if (m.session == holder()) drop();
    abort(m.session, AbortReason::kRolling, 0);
    return;
  }
  // A new transfer, or the holder starting its own over.
  state_ = State::kReceiving;
  session_ = m.session;
  size_ = m.size;
  frames_ = upload_frames_for(m.size);
  next_ = 1;
  announced_version_ = m.pool_version;
  announced_crc32_ = m.pool_crc32;
  last_rx_us_ = now_us;
  buffer_.fill(0);
  ++stats_.begun;
  send_ack(AckKind::kBegun);
}

void UploadServer::on_data(const proto::UploadDataMsg& m, std::uint64_t now_us) {
  if (state_ != State::kReceiving || m.session != session_) return;
  last_rx_us_ = now_us;
  if (m.sequence == 0 || m.sequence > frames_) {
    abort(session_, AbortReason::kBadSequence, m.sequence);
    return;
  }
  if (m.sequence < next_) {
    ++stats_.duplicates;
  } else if (m.sequence > next_) {
    ++stats_.out_of_order;  // after a gap: dropped, the host resends from last_good + 1
  } else {
    const std::size_t offset = static_cast<std::size_t>(m.sequence - 1) *
                               static_cast<std::size_t>(proto::kUploadDataBytes);
    for (std::size_t i = 0; i < m.data.size() && offset + i < size_; ++i) {
      buffer_[offset + i] = m.data[i];
    }
    ++next_;
  }
  if (m.ack_request) send_ack(AckKind::kBlock);
}

void UploadServer::on_end(const proto::UploadEndMsg& m, std::uint64_t now_us) {
  if (state_ != State::kReceiving || m.session != session_) return;
  last_rx_us_ = now_us;
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(buffer_.data(), size_));
  if (next_ != frames_ + 1 || m.frames != frames_ || m.transfer_crc32 != crc) {
    abort(session_, AbortReason::kCrcMismatch, 0);
    return;
  }
  state_ = State::kStoring;  // checked and written in step(): signatures and storage take time
}

void UploadServer::step(std::uint64_t now_us, bool may_write) {
  may_write_ = may_write;
  const bool worker_idle = worker_->idle();
  if (state_ == State::kWriting) {
    if (worker_idle) finish_store();
    return;
  }
  if (summary_running_ && worker_idle) publish_summary();
  if (!worker_idle) return;  // another job (a command's, the summary) owns the store
  if (summary_stale_) {
    start_summary();
    if (!worker_->idle()) return;  // the summary job runs: the store is the worker's
  }
  // From the summary: no store read, no signature check here.
  if (query_pending_ != 0 && have_summary_ && !summary_stale_ && !summary_running_) {
    answer_query();
  }
  if (state_ == State::kStoring) {
    store_record();
    return;
  }
  if (state_ == State::kReceiving && older_than(last_rx_us_, now_us, config_.frame_timeout_us)) {
    abort(session_, AbortReason::kTimeout, 0);
  }
}

void UploadServer::store_record() {
  if (!may_write_) {
    abort(session_, AbortReason::kRolling, 0);
    return;
  }
  job_abort_ = AbortReason::kNone;
  job_error_ = PoolError::kOk;
  job_slot_ = -1;
  job_summary_made_ = false;
  if (worker_->start(job_)) state_ = State::kWriting;                // else: again next cycle
  if (state_ == State::kWriting && worker_->idle()) finish_store();  // an inline worker
}

void UploadServer::check_and_store() {
  const std::span<const std::uint8_t> bytes(buffer_.data(), size_);
  // An unsigned record is judged below, by the same check the write makes.
  const PoolError parsed = parse_pool_record(bytes, limits_, job_record_);
  if (parsed != PoolError::kOk && parsed != PoolError::kUnsigned) {
    job_error_ = parsed;
    job_abort_ = AbortReason::kRefused;
    return;
  }
  if ((job_record_.pool.version & 0xFFFFu) != announced_version_ ||
      job_record_.pool.crc32 != announced_crc32_) {
    job_abort_ = AbortReason::kNotAnnounced;
    return;
  }
  job_slot_ = inactive_slot(store_);
  job_error_ = store_pool_record(store_, job_slot_, bytes, limits_, trust_);
  if (job_error_ != PoolError::kOk) job_abort_ = AbortReason::kRefused;
  // Written, or tried to (a failed write may drop the slot from the activation order): the
  // pool_query answers are made again here, on the worker, while the store is still its.
  make_summary(job_summary_);
  job_summary_made_ = true;
}

void UploadServer::finish_store() {
  state_ = State::kStoring;  // the holder's, until answered
  // The job made the summary after its write: the answers follow it from now on.
  if (job_summary_made_) {
    job_summary_made_ = false;
    publish_summary();
  }
  if (job_abort_ != AbortReason::kNone) {
    if (job_abort_ == AbortReason::kRefused) stats_.last_pool_error = job_error_;
    abort(session_, job_abort_,
          job_abort_ == AbortReason::kRefused ? static_cast<std::uint8_t>(job_error_) : 0);
    return;
  }
  ++stats_.stored;
  stats_.last_stored_version = job_record_.pool.version;
  stats_.last_stored_crc32 = job_record_.pool.crc32;
  stats_.last_stored_slot = job_slot_;
  send_ack(AckKind::kStored);
  drop();
}

void UploadServer::start_summary() {
  if (!worker_->start(summary_job_)) return;  // stale still: tried again next cycle
  summary_stale_ = false;
  summary_running_ = true;
  if (worker_->idle()) publish_summary();  // an inline worker
}

void UploadServer::publish_summary() {
  summary_ = job_summary_;
  have_summary_ = true;
  summary_running_ = false;
}

void UploadServer::answer_query() {
  for (int i = 0; i < hal::kPolicySlots; ++i) {
    const int slot = (query_turn_ + i) % hal::kPolicySlots;
    const unsigned bit = 1u << slot;
    if ((query_pending_ & bit) == 0) continue;
    query_pending_ &= ~bit;
    query_turn_ = (slot + 1) % hal::kPolicySlots;
    hal::CanFrame frame;
    const SlotAnswer& a = summary_[static_cast<std::size_t>(slot)];
    if (proto::encode(a.slot, frame)) send(frame);
    if (proto::encode(a.origin, frame)) send(frame);
    return;
  }
}

void UploadServer::make_summary(Summary& out) {
  for (int slot = 0; slot < hal::kPolicySlots; ++slot) {
    proto::PoolSlotMsg& m = out[static_cast<std::size_t>(slot)].slot;
    m = proto::PoolSlotMsg{};
    m.strut = strut_;
    m.slot = static_cast<std::uint8_t>(slot);
    m.role = slot == store_.active_slot()     ? proto::SlotRole::kActive
             : slot == store_.previous_slot() ? proto::SlotRole::kPrevious
                                              : proto::SlotRole::kInactive;
    // Judged as a boot judges it (read_stored_pool); a record refused for its signer still names
    // its pool.
    PoolRecord record;
    PoolError state = PoolError::kEmpty;
    const std::size_t n = std::min(store_.read(slot, query_scratch_), query_scratch_.size());
    if (n > 0) {
      const std::span<const std::uint8_t> bytes(query_scratch_.data(), n);
      state = check_pool_record(bytes, limits_, trust_, &record);
      if (state != PoolError::kOk) {
        const PoolError parsed = parse_pool_record(bytes, limits_, record);
        if (parsed != PoolError::kOk && parsed != PoolError::kUnsigned) record = PoolRecord{};
      }
    }
    m.state = static_cast<std::uint8_t>(state);
    m.pool_version = record.pool.version & 0xFFFFFFu;
    m.pool_crc32 = record.pool.crc32;
    // Who signed it (which of the keys the board trusts, if any) and where it came from.
    proto::PoolSlotOriginMsg& o = out[static_cast<std::size_t>(slot)].origin;
    o = proto::PoolSlotOriginMsg{};
    o.strut = strut_;
    o.slot = m.slot;
    const KeyId& id = record.signature.key_id;
    const bool unsigned_record =
        std::all_of(id.begin(), id.end(), [](std::uint8_t b) { return b == 0; });
    o.signer = unsigned_record                     ? proto::SlotSigner::kNone
               : id == key_id_of(trust_.robot_key) ? proto::SlotSigner::kRobotKey
               : trust_.has_rotated_key && id == key_id_of(trust_.rotated.key)
                   ? proto::SlotSigner::kRotatedKey
                   : proto::SlotSigner::kOther;
    for (std::size_t i = 0; i < o.signer_id.size(); ++i) o.signer_id[i] = id[i];
    for (std::size_t i = 0; i < o.origin.size(); ++i)
      o.origin[i] = record.provenance.origin_kind[i];
  }
}

void UploadServer::send_ack(AckKind kind) {
  proto::UploadAckMsg m;
  m.strut = strut_;
  m.session = static_cast<std::uint8_t>(session_);
  m.kind = static_cast<std::uint8_t>(kind);
  m.last_good = last_good();
  m.block_frames = static_cast<std::uint8_t>(config_.block_frames);
  hal::CanFrame frame;
  if (proto::encode(m, frame)) send(frame);
}

void UploadServer::abort(int session, AbortReason reason, std::uint8_t detail) {
  proto::UploadAbortMsg m;
  m.strut = strut_;
  m.session = static_cast<std::uint8_t>(session);
  m.reason = static_cast<std::uint8_t>(reason);
  m.detail = detail;
  m.last_good = session == holder() ? last_good() : 0;
  hal::CanFrame frame;
  if (proto::encode(m, frame)) send(frame);
  ++stats_.aborted;
  stats_.last_abort = reason;
  if (session == holder()) drop();
}

void UploadServer::drop() {
  state_ = State::kIdle;
  session_ = -1;
  size_ = 0;
  frames_ = 0;
  next_ = 1;
}

void UploadServer::send(const hal::CanFrame& frame) {
  if (can_.send(frame, 0) != hal::CanStatus::kOk) ++stats_.tx_failures;
}

}  // namespace sb::fw
