#include "firmware/drives/cia402/sdo_client.hpp"

namespace sb::fw::cia402 {
namespace {

constexpr std::uint8_t cs_byte(std::uint8_t cs) {
  return static_cast<std::uint8_t>(cs << canopen::kSdoCsShift);
}
constexpr std::uint8_t ccs(canopen::SdoClientCs c) {
  return cs_byte(static_cast<std::uint8_t>(c));
}
constexpr std::uint8_t scs_of(std::uint8_t byte0) {
  return static_cast<std::uint8_t>(byte0 >> canopen::kSdoCsShift);
}
constexpr std::uint8_t scs(canopen::SdoServerCs c) {
  return static_cast<std::uint8_t>(c);
}

std::uint32_t le32(const std::uint8_t* b) {
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

void put_mux(hal::CanFrame& f, std::uint16_t index, std::uint8_t sub) {
  f.data[1] = static_cast<std::uint8_t>(index & 0xFF);
  f.data[2] = static_cast<std::uint8_t>(index >> 8);
  f.data[3] = sub;
}

bool mux_is(const hal::CanFrame& f, std::uint16_t index, std::uint8_t sub) {
  return (f.data[1] | f.data[2] << 8) == index && f.data[3] == sub;
}

}  // namespace

void SdoClient::configure(std::uint8_t node, std::uint32_t timeout_us, int retries) {
  node_ = node;
  timeout_us_ = timeout_us;
  retries_ = retries < 0 ? 0 : retries;
}

void SdoClient::begin(std::uint16_t index, std::uint8_t sub) {
  status_ = SdoStatus::kBusy;
  phase_ = Phase::kInitiate;
  index_ = index;
  sub_ = sub;
  toggle_ = false;
  send_due_ = true;
  sent_ = false;
  tries_ = 0;
  value_ = 0;
  abort_code_ = 0;
  data_size_ = 0;
  expected_size_ = 0;
}

bool SdoClient::upload(std::uint16_t index, std::uint8_t sub) {
  if (status_ == SdoStatus::kBusy) return false;
  is_upload_ = true;
  begin(index, sub);
  return true;
}

bool SdoClient::download(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                         std::uint8_t size) {
  if (status_ == SdoStatus::kBusy || size < 1 || size > 4) return false;
  is_upload_ = false;
  download_value_ = value;
  download_size_ = size;
  begin(index, sub);
  return true;
}

void SdoClient::request_frame(hal::CanFrame& f) const {
  f = hal::CanFrame{};
  f.id = static_cast<std::uint16_t>(canopen::kCobSdoRxBase + node_);
  f.dlc = 8;
  if (phase_ == Phase::kSegment) {
    f.data[0] = static_cast<std::uint8_t>(ccs(canopen::SdoClientCs::kUploadSegment) |
                                          (toggle_ ? canopen::kSdoToggle : 0));
    return;
  }
  put_mux(f, index_, sub_);
  if (is_upload_) {
    f.data[0] = ccs(canopen::SdoClientCs::kInitiateUpload);
    return;
  }
  const auto unused = static_cast<std::uint8_t>(4 - download_size_);
  f.data[0] = static_cast<std::uint8_t>(ccs(canopen::SdoClientCs::kInitiateDownload) | unused << 2 |
                                        canopen::kSdoExpedited | canopen::kSdoSizeIndicated);
  for (int i = 0; i < download_size_; ++i)
    f.data[4 + i] = static_cast<std::uint8_t>(download_value_ >> (8 * i));
}

void SdoClient::finish_abort(std::uint32_t code, bool tell_drive) {
  status_ = SdoStatus::kAborted;
  abort_code_ = code;
  send_due_ = false;
  ++counters_.aborts;
  if (tell_drive) {
    abort_due_ = true;
    abort_to_send_ = code;
  }
}

void SdoClient::take_data(const std::uint8_t* bytes, std::uint32_t n) {
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t at = data_size_ + i;
    if (at < kMaxData) data_[at] = bytes[i];
    if (at < 4) value_ |= static_cast<std::uint32_t>(bytes[i]) << (8 * at);
  }
  data_size_ += n;
}

void SdoClient::on_initiate_upload(const hal::CanFrame& f) {
  const std::uint8_t b0 = f.data[0];
  if ((b0 & canopen::kSdoExpedited) != 0) {
    // Without the size bit the spec leaves the size open; a 402 object is then 4 bytes.
    const std::uint32_t n = (b0 & canopen::kSdoSizeIndicated) != 0 ? 4u - ((b0 >> 2) & 0x3u) : 4u;
    take_data(&f.data[4], n);
    status_ = SdoStatus::kDone;
    return;
  }
  expected_size_ = (b0 & canopen::kSdoSizeIndicated) != 0 ? le32(&f.data[4]) : 0;
  phase_ = Phase::kSegment;
  toggle_ = false;
  send_due_ = true;
  sent_ = false;
}

void SdoClient::on_upload_segment(const hal::CanFrame& f) {
  const std::uint8_t b0 = f.data[0];
  if (((b0 & canopen::kSdoToggle) != 0) != toggle_) {
    finish_abort(static_cast<std::uint32_t>(canopen::SdoAbort::kToggleNotAlternated), true);
    return;
  }
  const std::uint32_t n = 7u - ((b0 >> 1) & 0x7u);
  take_data(&f.data[1], n);
  if ((b0 & canopen::kSdoLastSegment) == 0) {
    toggle_ = !toggle_;
    send_due_ = true;
    sent_ = false;
    return;
  }
  if (expected_size_ != 0 && expected_size_ != data_size_) {
    finish_abort(static_cast<std::uint32_t>(canopen::SdoAbort::kLengthMismatch), true);
    return;
  }
  status_ = SdoStatus::kDone;
}

bool SdoClient::on_frame(const hal::CanFrame& f) {
  if (f.id != canopen::kCobSdoTxBase + node_) return false;
  // Only an answer to a request on the bus counts; a late answer to a timed-out try of the same
  // request is as good as the retry's.
  if (status_ != SdoStatus::kBusy || send_due_ || f.dlc < 8) return true;
  const std::uint8_t s = scs_of(f.data[0]);
  if (s == scs(canopen::SdoServerCs::kAbort)) {
    if (phase_ == Phase::kSegment || mux_is(f, index_, sub_)) finish_abort(le32(&f.data[4]), false);
    return true;
  }
  if (phase_ == Phase::kInitiate) {
    if (!mux_is(f, index_, sub_)) return true;  // another object's answer: not ours
    if (is_upload_ && s == scs(canopen::SdoServerCs::kInitiateUpload)) {
      on_initiate_upload(f);
    } else if (!is_upload_ && s == scs(canopen::SdoServerCs::kInitiateDownload)) {
      status_ = SdoStatus::kDone;
    } else {
      finish_abort(static_cast<std::uint32_t>(canopen::SdoAbort::kCommandSpecifierInvalid), true);
    }
    return true;
  }
  if (s == scs(canopen::SdoServerCs::kUploadSegment)) {
    on_upload_segment(f);
  } else {
    finish_abort(static_cast<std::uint32_t>(canopen::SdoAbort::kCommandSpecifierInvalid), true);
  }
  return true;
}

void SdoClient::step(std::uint64_t now_us, hal::CanPort& port) {
  if (status_ == SdoStatus::kBusy && sent_ && !send_due_ && now_us - sent_us_ >= timeout_us_) {
    ++counters_.timeouts;
    abort_due_ = true;
    abort_to_send_ = static_cast<std::uint32_t>(canopen::SdoAbort::kTimeout);
    if (tries_ < retries_) {
      ++tries_;
      phase_ = Phase::kInitiate;
      toggle_ = false;
      value_ = 0;
      data_size_ = 0;
      send_due_ = true;
      sent_ = false;
    } else {
      status_ = SdoStatus::kTimedOut;
      abort_code_ = static_cast<std::uint32_t>(canopen::SdoAbort::kTimeout);
    }
  }
  if (abort_due_) {
    hal::CanFrame f;
    f.id = static_cast<std::uint16_t>(canopen::kCobSdoRxBase + node_);
    f.dlc = 8;
    f.data[0] = ccs(canopen::SdoClientCs::kAbort);
    put_mux(f, index_, sub_);
    for (int i = 0; i < 4; ++i)
      f.data[4 + i] = static_cast<std::uint8_t>(abort_to_send_ >> (8 * i));
    if (port.send(f, 0) == hal::CanStatus::kOk) {
      abort_due_ = false;
    } else {
      ++counters_.send_failures;
      return;  // the abort goes first, or the drive would take the retry as part of the old one
    }
  }
  if (status_ == SdoStatus::kBusy && send_due_) {
    hal::CanFrame f;
    request_frame(f);
    if (port.send(f, 0) == hal::CanStatus::kOk) {
      send_due_ = false;
      sent_ = true;
      sent_us_ = now_us;
    } else {
      ++counters_.send_failures;
    }
  }
}

namespace {
struct AbortText {
  std::uint32_t code;
  const char* text;
};
// Table 22's texts; a table rather than a switch, so a code added to SdoAbort needs no edit here.
constexpr AbortText kAbortTexts[] = {
    {static_cast<std::uint32_t>(canopen::SdoAbort::kToggleNotAlternated),
     "toggle bit not alternated"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kTimeout), "SDO protocol timed out"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kCommandSpecifierInvalid),
     "command specifier not valid or unknown"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kUnsupportedAccess),
     "unsupported access to an object"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kWriteOnly),
     "attempt to read a write only object"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kReadOnly),
     "attempt to write a read only object"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kObjectDoesNotExist),
     "object does not exist in the object dictionary"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kCannotMapToPdo),
     "object cannot be mapped to the PDO"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kPdoLengthExceeded),
     "the number and length of the objects to be mapped would exceed PDO length"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kGeneralIncompatibility),
     "general internal incompatibility in the device"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kLengthMismatch),
     "data type does not match, length of service parameter does not match"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kLengthTooHigh),
     "data type does not match, length of service parameter too high"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kLengthTooLow),
     "data type does not match, length of service parameter too low"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kSubIndexDoesNotExist),
     "sub-index does not exist"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kInvalidValue), "invalid value for parameter"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kValueTooHigh),
     "value of parameter written too high"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kValueTooLow),
     "value of parameter written too low"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kGeneralError), "general error"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kCannotStore),
     "data cannot be transferred or stored to the application"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kCannotStoreLocalControl),
     "data cannot be transferred or stored because of local control"},
    {static_cast<std::uint32_t>(canopen::SdoAbort::kCannotStoreDeviceState),
     "data cannot be transferred or stored because of the present device state"},
    {0x0609'0036, "maximum value is less than minimum value"},
};
}  // namespace

const char* sdo_abort_text(std::uint32_t code) {
  for (const AbortText& a : kAbortTexts) {
    if (a.code == code) return a.text;
  }
  return "unknown abort code";
}

}  // namespace sb::fw::cia402
