#pragma once
// One SDO client channel to one drive (CiA 301 §7.2.4): one transfer at a time, driven by the
// control cycle and never blocking. A request is put on the bus by step(); the answer arrives
// through on_frame(); step() judges the timeout. Expedited download and upload, and segmented
// upload (a drive may answer a string object in segments); the first four bytes of the data are
// the value, the first kMaxData bytes are kept.
//
// On a timeout the client sends an SDO abort (0x05040000) and tries the same request again, at
// most `retries` times; an abort from the drive ends the transfer at once (the drive said no).
#include <array>
#include <cstdint>

#include "firmware/drives/cia402/canopen.hpp"
#include "hal/can_frame.hpp"
#include "hal/can_port.hpp"

namespace sb::fw::cia402 {

enum class SdoStatus : std::uint8_t {
  kIdle,
  kBusy,
  kDone,
  kAborted,   // abort_code() says why (the drive's, or ours for a malformed answer)
  kTimedOut,  // every try timed out
};

struct SdoCounters {
  std::uint32_t aborts = 0;    // transfers that ended in an abort (either side's)
  std::uint32_t timeouts = 0;  // tries that timed out (each retry counts)
  std::uint32_t send_failures = 0;
};

class SdoClient {
 public:
  static constexpr std::size_t kMaxData = 32;

  void configure(std::uint8_t node, std::uint32_t timeout_us, int retries);

  // Starts a transfer; false while one is busy. size is 1, 2 or 4 bytes (little endian).
  bool upload(std::uint16_t index, std::uint8_t sub);
  bool download(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size);

  // Takes this drive's SDO answers (0x580 + node); false for any other frame.
  bool on_frame(const hal::CanFrame& frame);
  // Sends what is due (a request, the next segment request, an abort) and judges the timeout.
  void step(std::uint64_t now_us, hal::CanPort& port);

  // Back to idle after the result was read.
  void clear() { status_ = SdoStatus::kIdle; }

  SdoStatus status() const { return status_; }
  std::uint16_t index() const { return index_; }
  std::uint8_t sub() const { return sub_; }
  std::uint32_t value() const { return value_; }
  std::uint32_t abort_code() const { return abort_code_; }
  // Bytes of data the upload carried (it may be more than kMaxData; only those are kept).
  std::uint32_t data_size() const { return data_size_; }
  const std::array<std::uint8_t, kMaxData>& data() const { return data_; }
  const SdoCounters& counters() const { return counters_; }

 private:
  enum class Phase : std::uint8_t { kNone, kInitiate, kSegment };
  void begin(std::uint16_t index, std::uint8_t sub);
  void request_frame(hal::CanFrame& f) const;
  void finish_abort(std::uint32_t code, bool tell_drive);
  void take_data(const std::uint8_t* bytes, std::uint32_t n);
  void on_initiate_upload(const hal::CanFrame& f);
  void on_upload_segment(const hal::CanFrame& f);

  std::uint8_t node_ = 1;
  std::uint32_t timeout_us_ = 50'000;
  int retries_ = 0;

  SdoStatus status_ = SdoStatus::kIdle;
  Phase phase_ = Phase::kNone;
  bool is_upload_ = false;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint32_t download_value_ = 0;
  std::uint8_t download_size_ = 0;
  bool toggle_ = false;
  bool send_due_ = false;   // the current request (initiate or segment) is still to be sent
  bool abort_due_ = false;  // an abort frame to the drive is still to be sent
  std::uint32_t abort_to_send_ = 0;
  bool sent_ = false;
  std::uint64_t sent_us_ = 0;
  int tries_ = 0;

  std::uint32_t value_ = 0;
  std::uint32_t abort_code_ = 0;
  std::uint32_t data_size_ = 0;
  std::uint32_t expected_size_ = 0;  // segmented upload: 0 when the drive did not say
  std::array<std::uint8_t, kMaxData> data_{};
  SdoCounters counters_{};
};

// The spec's text for an abort code (table 22), "unknown abort code" for others.
const char* sdo_abort_text(std::uint32_t code);

}  // namespace sb::fw::cia402
