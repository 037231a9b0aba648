#pragma once
// The CiA 301 SDO server of one node: expedited and segmented download and upload over an object
// dictionary, the toggle bit checked, the spec's abort codes, one transfer at a time and a timeout.
// Requests arrive on 0x600 + node, answers leave on 0x580 + node; this class sees only the 8 data
// bytes of each.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "sim_hal/canopen/object_dictionary.hpp"

namespace sb::sim {

using SdoPayload = std::array<std::uint8_t, 8>;

class SdoServer {
 public:
  // Consulted before every access to an object (a drive's injected "abort during bring-up").
  using AccessHook = std::function<SdoResult(std::uint16_t index, std::uint8_t sub)>;

  SdoServer(ObjectDictionary& od, std::uint32_t timeout_ms) : od_(od), timeout_ms_(timeout_ms) {}

  void set_access_hook(AccessHook hook) { hook_ = std::move(hook); }

  // One request; the answer to send, or nothing (a client's abort is not answered).
  std::optional<SdoPayload> on_request(const SdoPayload& request, std::uint64_t now_us);
  // A segmented transfer silent for longer than the timeout is aborted (0x0504 0000).
  std::optional<SdoPayload> on_tick(std::uint64_t now_us);
  // NMT reset: the transfer in progress is dropped without an answer.
  void reset() { phase_ = Phase::kIdle; }

  bool busy() const { return phase_ != Phase::kIdle; }

  static SdoPayload abort_payload(std::uint16_t index, std::uint8_t sub,
                                  fw::canopen::SdoAbort code);

 private:
  enum class Phase : std::uint8_t { kIdle, kDownloading, kUploading };

  SdoPayload initiate_download(const SdoPayload& req, std::uint16_t index, std::uint8_t sub);
  SdoPayload download_segment(const SdoPayload& req);
  SdoPayload initiate_upload(std::uint16_t index, std::uint8_t sub);
  SdoPayload upload_segment(const SdoPayload& req);
  SdoPayload fail(fw::canopen::SdoAbort code);
  SdoPayload stray_segment();

  ObjectDictionary& od_;
  std::uint32_t timeout_ms_;
  AccessHook hook_;

  Phase phase_ = Phase::kIdle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint8_t toggle_ = 0;  // the toggle bit the next segment must carry (0 or kSdoToggle)
  std::optional<std::uint32_t> size_indicated_;
  std::vector<std::uint8_t> buffer_;
  std::size_t upload_pos_ = 0;
  std::uint64_t last_activity_us_ = 0;
};

}  // namespace sb::sim
