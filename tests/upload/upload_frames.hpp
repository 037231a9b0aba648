#pragma once
// Frames a host sends in an upload, and the answers a board sent, for the upload tests.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "firmware/control/pool.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/upload/upload_server.hpp"
#include "hal/crc32.hpp"

namespace sb::fw::test {

inline constexpr int kSession = proto::kHostNode;

inline std::uint32_t pool_crc_of(std::span<const std::uint8_t> record) {
  PoolRecord r;
  parse_pool_record(record, RestLengthLimits{}, r);
  return r.pool.crc32;
}

inline hal::CanFrame begin_frame(std::span<const std::uint8_t> record, std::uint8_t targets,
                                 int session = kSession) {
  PoolRecord r;
  parse_pool_record(record, RestLengthLimits{}, r);
  proto::UploadBeginMsg m{.session = session,
                          .targets = targets,
                          .size = static_cast<std::uint16_t>(record.size()),
                          .pool_version = static_cast<std::uint16_t>(r.pool.version & 0xFFFFu),
                          .pool_crc32 = r.pool.crc32};
  hal::CanFrame f;
  proto::encode(m, f);
  return f;
}

inline hal::CanFrame data_frame(std::span<const std::uint8_t> record, int seq, bool ack_request,
                                int session = kSession) {
  proto::UploadDataMsg m{
      .session = session, .sequence = static_cast<std::uint8_t>(seq), .ack_request = ack_request};
  const std::size_t offset = static_cast<std::size_t>(seq - 1) * proto::kUploadDataBytes;
  for (std::size_t i = 0; i < m.data.size() && offset + i < record.size(); ++i)
    m.data[i] = record[offset + i];
  hal::CanFrame f;
  proto::encode(m, f);
  return f;
}

inline hal::CanFrame end_frame(std::span<const std::uint8_t> record, int session = kSession) {
  proto::UploadEndMsg m{.session = session,
                        .transfer_crc32 = crc32(record),
                        .frames = static_cast<std::uint8_t>(upload_frames_for(record.size()))};
  hal::CanFrame f;
  proto::encode(m, f);
  return f;
}

template <typename Msg, typename Port>
std::vector<Msg> sent_of(const Port& can) {
  std::vector<Msg> out;
  for (std::size_t i = 0; i < can.sent.size(); ++i) {
    Msg m;
    if (proto::decode(can.sent[i], m)) out.push_back(m);
  }
  return out;
}

}  // namespace sb::fw::test
