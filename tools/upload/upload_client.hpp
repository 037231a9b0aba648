#pragma once
// The host's side of the policy-pool upload (the board's is firmware/upload/upload_server.hpp):
// one record to a set of boards at once. The data frames are sent once for all of them; each
// board acknowledges every block, and the next block starts after the slowest board's last good
// frame, so a board that missed frames gets them again while the others drop the duplicates.
//
// No transport and no clock of its own: the caller passes the time and every upload reply it
// receives, and sends the frames the client returns. Every wait is bounded: a stage that gets no
// answer is repeated up to max_retries times, then the board is reported timed out (and sent an
// upload_cancel). A board that aborts is reported with its reason; the others carry on.
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/control/pool.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/upload/upload_codes.hpp"
#include "hal/can_frame.hpp"

namespace sb::upload {

struct UploadClientConfig {
  int session = fw::proto::kHostNode;      // this host's node id: the frames' instance
  std::uint32_t ack_timeout_us = 200'000;  // begin and block acks: a board answers within a cycle
  // end -> stored (signature check and fsync); below the boards' 1 s frame timeout, so a lost
  // end is repeated before a board gives the transfer up.
  std::uint32_t store_timeout_us = 500'000;
  int max_retries = 5;        // repeats in a row without an answer before a board is timed out
  int max_block_frames = 16;  // the boards may ask for fewer
};

enum class BoardOutcome : std::uint8_t { kPending, kOk, kAborted, kTimedOut };

struct BoardResult {
  int strut = 0;
  BoardOutcome outcome = BoardOutcome::kPending;
  fw::upload::AbortReason reason = fw::upload::AbortReason::kNone;  // when aborted
  std::uint8_t detail = 0;                                          // the abort's detail
  int last_good = 0;                                                // frames the board confirmed
  int retries = 0;                                                  // stages repeated for it
};

const char* to_string(BoardOutcome o);
// "ok", "aborted: refused (unsigned)", "aborted: busy (held by session 11)", "timed out in ..."
std::string describe(const BoardResult& r);

class UploadClient {
 public:
  // `record`: the store record, as the boards will keep it; `struts`: the boards to write.
  UploadClient(std::vector<std::uint8_t> record, const std::vector<int>& struts,
               const UploadClientConfig& config = {});

  // The upload_begin to every board; returns the frames to send.
  std::vector<hal::CanFrame> start(std::uint64_t now_us);
  // A frame received from the bus (anything not an answer to this session is ignored).
  std::vector<hal::CanFrame> on_frame(const hal::CanFrame& frame, std::uint64_t now_us);
  // Timeouts; call regularly (every few ms).
  std::vector<hal::CanFrame> poll(std::uint64_t now_us);

  bool done() const;
  bool all_ok() const;
  const std::vector<BoardResult>& results() const { return boards_; }
  // Share of the record every still-pending board has confirmed, 0..1.
  double progress() const;
  int frame_count() const { return frames_; }  // data frames of the record
  std::uint64_t frames_sent() const { return frames_sent_; }

 private:
  enum class Stage : std::uint8_t { kBegin, kData, kEnd, kDone };

  struct Board {
    bool answered = false;  // in the current stage / round
    int block_frames = 0;
    int misses = 0;  // stages repeated in a row without an answer
  };

  bool pending(int i) const { return boards_[i].outcome == BoardOutcome::kPending; }
  int index_of(int strut) const;
  void send_begin(std::uint8_t targets, std::vector<hal::CanFrame>& out);
  void send_block(std::uint64_t now_us, std::vector<hal::CanFrame>& out);
  void send_end(std::uint64_t now_us, std::vector<hal::CanFrame>& out);
  void cancel(int i, fw::upload::AbortReason reason, std::vector<hal::CanFrame>& out);
  // After an answer or a failure: moves on once every pending board answered.
  void advance(std::uint64_t now_us, std::vector<hal::CanFrame>& out);
  void emit(const hal::CanFrame& f, std::vector<hal::CanFrame>& out);

  std::vector<std::uint8_t> record_;
  UploadClientConfig config_;
  fw::PoolRecord parsed_{};
  int frames_ = 0;
  std::vector<BoardResult> boards_;
  std::vector<Board> state_;
  Stage stage_ = Stage::kBegin;
  std::uint64_t deadline_us_ = 0;
  int block_to_ = 0;  // last frame of the block in flight
  std::uint64_t frames_sent_ = 0;
};

}  // namespace sb::upload
