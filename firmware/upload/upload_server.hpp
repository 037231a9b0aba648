#pragma once
// The board's side of the policy-pool upload (frames in protocol/message_table.hpp, classes 7-8),
// after CANopen's SDO block download:
//
//   host                         board
//   upload_begin(targets, size,  -> checks size, that no other session holds it, that the robot
//     version, pool CRC)            holds; upload_ack(begun, block_frames) or upload_abort
//   upload_data 1..n, the last   -> copies frame k to bytes 7(k-1).. when k is the next one
//     of a block ack_request        expected; duplicates and frames after a gap are dropped;
//                                   an ack_request is answered upload_ack(block, last_good)
//   (host resends from last_good + 1)
//   upload_end(transfer CRC, n)  -> CRC and count of what arrived, then, if the robot still
//                                   holds, on the background worker (never in the step): the
//                                   record must parse, be the one begin announced, pass
//                                   check_pool_record; then store_pool_record into the inactive
//                                   slot; a later step() answers upload_ack(stored)
//
// One transfer at a time (a second session gets abort "busy" with the holder's session); a
// holder silent for UploadConfig::frame_timeout_us is dropped (abort "timeout"). Only the bytes
// received are written, exactly as received. Fixed buffers; nothing allocates, throws or waits
// (sends never wait for the transmit queue: a lost answer costs the host a retry, not the board a
// cycle). Activation is not here: a stored pool runs only once activated.
//
// pool_query (superball pools) is answered here too: one pool_slot frame per store slot, one slot
// per cycle, judged by the same checks as a boot. The answers come from a summary of the slots
// made on the background worker (a store read and a signature check per slot), at the first
// step() and again after every upload's write and every store_changed(); so a query costs step()
// no store read and no signature check, and a flood of them (StrutNode rate-limits them too)
// cannot cost a deadline. A query that arrives while the summary is being made is answered once
// it is. A query during an answer marks every slot again; slots are answered in turn, so none
// starves.
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/config.hpp"
#include "firmware/control/pool.hpp"
#include "firmware/control/pool_trust.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/upload/upload_codes.hpp"
#include "hal/background_worker.hpp"
#include "hal/can_port.hpp"
#include "hal/policy_store.hpp"

namespace sb::fw {

// Most upload_data frames a record may take (the sequence number's 7 bits) and the bytes a
// transfer may carry (a store slot).
inline constexpr int kMaxUploadFrames = 127;
inline constexpr std::size_t kMaxUploadBytes = hal::kPolicySlotBytes;
static_assert(kMaxUploadBytes <= static_cast<std::size_t>(kMaxUploadFrames) *
                                     static_cast<std::size_t>(proto::kUploadDataBytes));

constexpr int upload_frames_for(std::size_t bytes) {
  return static_cast<int>((bytes + proto::kUploadDataBytes - 1) / proto::kUploadDataBytes);
}

struct UploadStats {
  std::uint32_t begun = 0;
  std::uint32_t stored = 0;
  std::uint32_t aborted = 0;  // aborts this board sent (busy ones included)
  std::uint32_t duplicates = 0;
  std::uint32_t out_of_order = 0;
  std::uint32_t tx_failures = 0;
  upload::AbortReason last_abort = upload::AbortReason::kNone;
  PoolError last_pool_error = PoolError::kOk;  // of the last kRefused
  std::uint32_t last_stored_version = 0;       // of the last record stored
  std::uint32_t last_stored_crc32 = 0;
  int last_stored_slot = -1;
};

class UploadServer {
 public:
  // `trust` is the board's (StrutNode::pool_trust()), read when a record is checked, so a key
  // adopted at init() counts.
  UploadServer(int strut, hal::CanPort& can, hal::PolicyStore& store, const PoolTrust& trust,
               const RestLengthLimits& limits, const UploadConfig& config);

  // Handles an upload_begin / data / end / cancel frame; false for any other frame.
  bool on_frame(const hal::CanFrame& frame, std::uint64_t now_us);

  // Once per control cycle: the holder's timeout, and the check and write of a complete record.
  // `may_write`: the robot holds (no muscle is being driven), so a pool may be written; it is
  // also what the next upload_begin is judged by.
  void step(std::uint64_t now_us, bool may_write);

  // Where the check and the write run (default: inline, in step()). The store is touched only
  // while the worker is idle; set it before the first frame.
  void set_worker(hal::BackgroundWorker& worker) { worker_ = &worker; }

  // The store changed other than through this server (a command's activation, roll back or
  // built-in pool; init() adopting the store's key): the pool_query summary is made again on the
  // worker, and no query is answered until it is.
  void store_changed() { summary_stale_ = true; }

  bool busy() const { return state_ != State::kIdle; }
  int holder() const { return busy() ? session_ : -1; }
  const UploadStats& stats() const { return stats_; }

 private:
  enum class State : std::uint8_t { kIdle, kReceiving, kStoring, kWriting };

  struct StoreJob final : hal::BackgroundJob {
    explicit StoreJob(UploadServer& s) : server(s) {}
    void run() override { server.check_and_store(); }
    UploadServer& server;
  };
  struct SummaryJob final : hal::BackgroundJob {
    explicit SummaryJob(UploadServer& s) : server(s) {}
    void run() override { server.make_summary(server.job_summary_); }
    UploadServer& server;
  };
  // What a pool_query is answered for one slot.
  struct SlotAnswer {
    proto::PoolSlotMsg slot{};
    proto::PoolSlotOriginMsg origin{};
  };
  using Summary = std::array<SlotAnswer, hal::kPolicySlots>;

  void on_begin(const proto::UploadBeginMsg& m, std::uint64_t now_us);
  void on_data(const proto::UploadDataMsg& m, std::uint64_t now_us);
  void on_end(const proto::UploadEndMsg& m, std::uint64_t now_us);
  void answer_query();
  // On the worker (or at once with an inline one): reads and judges every slot into `out`.
  void make_summary(Summary& out);
  // Starts the summary job; it is published by a later step() (at once with an inline worker).
  void start_summary();
  void publish_summary();
  void store_record();
  // On the worker: the checks and the write; only the job's fields are written.
  void check_and_store();
  void finish_store();
  void send_ack(upload::AckKind kind);
  // Sends the abort to `session` and, when it is the holder's, drops the transfer.
  void abort(int session, upload::AbortReason reason, std::uint8_t detail);
  void drop();
  std::uint8_t last_good() const { return static_cast<std::uint8_t>(next_ - 1); }
  void send(const hal::CanFrame& frame);

  int strut_;
  hal::CanPort& can_;
  hal::PolicyStore& store_;
  const PoolTrust& trust_;
  RestLengthLimits limits_;
  UploadConfig config_;

  State state_ = State::kIdle;
  bool may_write_ = false;  // until the first step() says the robot holds
  int session_ = -1;
  std::uint16_t size_ = 0;
  int frames_ = 0;
  int next_ = 1;  // the frame expected next
  std::uint16_t announced_version_ = 0;
  std::uint32_t announced_crc32_ = 0;
  std::uint64_t last_rx_us_ = 0;
  std::array<std::uint8_t, kMaxUploadBytes> buffer_{};
  // pool_query: the slots still to be answered (bit k: slot k) and the one whose turn is next.
  unsigned query_pending_ = 0;
  int query_turn_ = 0;
  // The answers, and whether they may be sent: made once, not stale, not being made again.
  Summary summary_{};
  bool have_summary_ = false;
  bool summary_stale_ = true;     // made again at the next step() whose worker is idle
  bool summary_running_ = false;  // the summary job was started and is not yet published
  SummaryJob summary_job_{*this};
  // The worker's: the summary job's result, and the scratch buffer it reads slots into.
  Summary job_summary_{};
  std::array<std::uint8_t, hal::kPolicySlotBytes> query_scratch_{};
  UploadStats stats_{};
  hal::BackgroundWorker* worker_ = &hal::inline_worker();
  StoreJob job_{*this};
  // The job's result, read once the worker is idle again.
  upload::AbortReason job_abort_ = upload::AbortReason::kNone;
  PoolError job_error_ = PoolError::kOk;
  int job_slot_ = -1;
  PoolRecord job_record_{};
  bool job_summary_made_ = false;  // the store job wrote: job_summary_ is the store after it
};

}  // namespace sb::fw
