#include "sim_hal/canopen/sdo_server.hpp"

namespace sb::sim {

namespace co = fw::canopen;
using co::SdoAbort;

namespace {

constexpr std::uint8_t cs_byte(co::SdoServerCs scs) {
  return static_cast<std::uint8_t>(static_cast<std::uint8_t>(scs) << co::kSdoCsShift);
}

void put_u32(SdoPayload& p, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) p[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint32_t get_u32(const SdoPayload& p, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[at + i]) << (8 * i);
  return v;
}

SdoPayload with_multiplexer(std::uint8_t byte0, std::uint16_t index, std::uint8_t sub) {
  SdoPayload p{};
  p[0] = byte0;
  p[1] = static_cast<std::uint8_t>(index & 0xFFu);
  p[2] = static_cast<std::uint8_t>(index >> 8);
  p[3] = sub;
  return p;
}

}  // namespace

SdoPayload SdoServer::abort_payload(std::uint16_t index, std::uint8_t sub, SdoAbort code) {
  SdoPayload p = with_multiplexer(cs_byte(co::SdoServerCs::kAbort), index, sub);
  put_u32(p, 4, static_cast<std::uint32_t>(code));
  return p;
}

SdoPayload SdoServer::stray_segment() {
  // A segment of no transfer (or of the other direction): the abort names the transfer in
  // progress, or no object (0, 0) when there is none.
  if (phase_ == Phase::kIdle) {
    index_ = 0;
    sub_ = 0;
  }
  return fail(SdoAbort::kCommandSpecifierInvalid);
}

SdoPayload SdoServer::fail(SdoAbort code) {
  phase_ = Phase::kIdle;
  return abort_payload(index_, sub_, code);
}

std::optional<SdoPayload> SdoServer::on_request(const SdoPayload& req, std::uint64_t now_us) {
  last_activity_us_ = now_us;
  const auto ccs = static_cast<std::uint8_t>(req[0] >> co::kSdoCsShift);
  const auto index = static_cast<std::uint16_t>(req[1] | req[2] << 8);
  const std::uint8_t sub = req[3];
  switch (ccs) {
    case static_cast<std::uint8_t>(co::SdoClientCs::kAbort):
      phase_ = Phase::kIdle;
      return std::nullopt;
    case static_cast<std::uint8_t>(co::SdoClientCs::kInitiateDownload):
    case static_cast<std::uint8_t>(co::SdoClientCs::kInitiateUpload): {
      // A new initiate ends the transfer in progress (its client gave up on it); the server
      // keeps one transfer at a time.
      phase_ = Phase::kIdle;
      index_ = index;
      sub_ = sub;
      if (hook_) {
        if (SdoResult r = hook_(index, sub)) return fail(*r);
      }
      return ccs == static_cast<std::uint8_t>(co::SdoClientCs::kInitiateDownload)
                 ? initiate_download(req, index, sub)
                 : initiate_upload(index, sub);
    }
    case static_cast<std::uint8_t>(co::SdoClientCs::kDownloadSegment):
      if (phase_ != Phase::kDownloading) return stray_segment();
      return download_segment(req);
    case static_cast<std::uint8_t>(co::SdoClientCs::kUploadSegment):
      if (phase_ != Phase::kUploading) return stray_segment();
      return upload_segment(req);
    default:  // block transfers (5, 6) and 7: not offered
      if (phase_ == Phase::kIdle) {
        index_ = index;
        sub_ = sub;
      }
      return fail(SdoAbort::kCommandSpecifierInvalid);
  }
}

std::optional<SdoPayload> SdoServer::on_tick(std::uint64_t now_us) {
  if (phase_ == Phase::kIdle) return std::nullopt;
  if (now_us - last_activity_us_ <= static_cast<std::uint64_t>(timeout_ms_) * 1000u) {
    return std::nullopt;
  }
  return fail(SdoAbort::kTimeout);
}

SdoPayload SdoServer::initiate_download(const SdoPayload& req, std::uint16_t index,
                                        std::uint8_t sub) {
  const OdEntry* entry = od_.find(index, sub);
  if (entry == nullptr) {
    return fail(od_.has_index(index) ? SdoAbort::kSubIndexDoesNotExist
                                     : SdoAbort::kObjectDoesNotExist);
  }
  if (entry->access == OdAccess::kConst || entry->access == OdAccess::kReadOnly) {
    return fail(SdoAbort::kReadOnly);
  }
  const bool expedited = (req[0] & co::kSdoExpedited) != 0;
  const bool size_indicated = (req[0] & co::kSdoSizeIndicated) != 0;
  const SdoPayload ok = with_multiplexer(cs_byte(co::SdoServerCs::kInitiateDownload), index, sub);
  if (expedited) {
    // e = 1, s = 0: the size is not given; the object's own size is taken.
    std::size_t size = size_indicated ? 4u - ((req[0] >> 2) & 0x3u) : entry->size_bytes;
    if (size == 0 || size > 4) size = 4;
    const std::vector<std::uint8_t> bytes(req.begin() + 4, req.begin() + 4 + size);
    if (SdoResult r = od_.write(index, sub, bytes)) return fail(*r);
    return ok;
  }
  size_indicated_.reset();
  if (size_indicated) {
    const std::uint32_t size = get_u32(req, 4);
    if (entry->size_bytes != 0 && size > entry->size_bytes) return fail(SdoAbort::kLengthTooHigh);
    if (entry->size_bytes != 0 && size < entry->size_bytes) return fail(SdoAbort::kLengthTooLow);
    size_indicated_ = size;
  }
  buffer_.clear();
  toggle_ = 0;
  phase_ = Phase::kDownloading;
  return ok;
}

SdoPayload SdoServer::download_segment(const SdoPayload& req) {
  if ((req[0] & co::kSdoToggle) != toggle_) return fail(SdoAbort::kToggleNotAlternated);
  const std::size_t unused = (req[0] >> 1) & 0x7u;
  buffer_.insert(buffer_.end(), req.begin() + 1, req.begin() + 8 - static_cast<long>(unused));
  if (size_indicated_ && buffer_.size() > *size_indicated_) return fail(SdoAbort::kLengthTooHigh);
  SdoPayload ok{};
  ok[0] = static_cast<std::uint8_t>(cs_byte(co::SdoServerCs::kDownloadSegment) | toggle_);
  toggle_ ^= co::kSdoToggle;
  if ((req[0] & co::kSdoLastSegment) == 0) return ok;
  phase_ = Phase::kIdle;
  if (size_indicated_ && buffer_.size() != *size_indicated_) {
    return fail(SdoAbort::kLengthMismatch);
  }
  if (SdoResult r = od_.write(index_, sub_, buffer_)) return fail(*r);
  return ok;
}

SdoPayload SdoServer::initiate_upload(std::uint16_t index, std::uint8_t sub) {
  if (SdoResult r = od_.read(index, sub, buffer_)) return fail(*r);
  if (buffer_.size() <= 4) {
    const auto unused = static_cast<std::uint8_t>(4 - buffer_.size());
    SdoPayload p = with_multiplexer(
        static_cast<std::uint8_t>(cs_byte(co::SdoServerCs::kInitiateUpload) | unused << 2 |
                                  co::kSdoExpedited | co::kSdoSizeIndicated),
        index, sub);
    for (std::size_t i = 0; i < buffer_.size(); ++i) p[4 + i] = buffer_[i];
    return p;
  }
  SdoPayload p = with_multiplexer(
      static_cast<std::uint8_t>(cs_byte(co::SdoServerCs::kInitiateUpload) | co::kSdoSizeIndicated),
      index, sub);
  put_u32(p, 4, static_cast<std::uint32_t>(buffer_.size()));
  upload_pos_ = 0;
  toggle_ = 0;
  phase_ = Phase::kUploading;
  return p;
}

SdoPayload SdoServer::upload_segment(const SdoPayload& req) {
  if ((req[0] & co::kSdoToggle) != toggle_) return fail(SdoAbort::kToggleNotAlternated);
  const std::size_t n = std::min<std::size_t>(7, buffer_.size() - upload_pos_);
  const bool last = upload_pos_ + n == buffer_.size();
  SdoPayload p{};
  p[0] = static_cast<std::uint8_t>(cs_byte(co::SdoServerCs::kUploadSegment) | toggle_ |
                                   (7 - n) << 1 | (last ? co::kSdoLastSegment : 0));
  for (std::size_t i = 0; i < n; ++i) p[1 + i] = buffer_[upload_pos_ + i];
  upload_pos_ += n;
  toggle_ ^= co::kSdoToggle;
  if (last) phase_ = Phase::kIdle;
  return p;
}

}  // namespace sb::sim
