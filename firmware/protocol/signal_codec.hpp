#pragma once
// Generic, table-driven frame codec: every bit position comes from a SignalDesc, so a message is
// packed by walking its descriptor instead of by hand-written shifts per frame.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#include "firmware/protocol/message_table.hpp"
#include "hal/can_frame.hpp"

namespace sb::fw::proto {

using Payload = std::array<std::uint8_t, hal::kMaxDataBytes>;
// One raw (integer, unscaled) value per signal, in the descriptor's signal order.
using RawSignals = std::array<std::int64_t, kMaxSignals>;

constexpr std::uint64_t low_bits_mask(int bits) {
  return bits >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1u);
}

constexpr std::uint64_t load_le(const Payload& data) {
  if (!std::is_constant_evaluated() && std::endian::native == std::endian::little) {
    std::uint64_t word = 0;
    std::memcpy(&word, data.data(), sizeof word);
    return word;
  }
  std::uint64_t word = 0;
  for (int i = hal::kMaxDataBytes - 1; i >= 0; --i) word = (word << 8) | data[i];
  return word;
}

constexpr void store_le(std::uint64_t word, Payload& data) {
  if (!std::is_constant_evaluated() && std::endian::native == std::endian::little) {
    std::memcpy(data.data(), &word, sizeof word);
    return;
  }
  for (int i = 0; i < hal::kMaxDataBytes; ++i) {
    data[i] = static_cast<std::uint8_t>(word & 0xFFu);
    word >>= 8;
  }
}

constexpr std::int64_t raw_min(const SignalDesc& s) {
  return s.is_signed ? -static_cast<std::int64_t>(low_bits_mask(s.bit_length - 1)) - 1 : 0;
}
constexpr std::int64_t raw_max(const SignalDesc& s) {
  return static_cast<std::int64_t>(low_bits_mask(s.is_signed ? s.bit_length - 1 : s.bit_length));
}

// The payload is handled as one little-endian word, so a signal is a shift and a mask.
constexpr std::uint64_t insert_signal(std::uint64_t word, const SignalDesc& s, std::int64_t raw) {
  const std::uint64_t mask = low_bits_mask(s.bit_length) << s.start_bit;
  return (word & ~mask) | ((static_cast<std::uint64_t>(raw) << s.start_bit) & mask);
}

constexpr std::int64_t extract_signal(std::uint64_t word, const SignalDesc& s) {
  std::uint64_t v = (word >> s.start_bit) & low_bits_mask(s.bit_length);
  if (s.is_signed && s.bit_length < 64 && ((v >> (s.bit_length - 1)) & 1u) != 0) {
    v |= ~low_bits_mask(s.bit_length);
  }
  return static_cast<std::int64_t>(v);
}

// Writes raw (two's complement for signed signals, truncated to the signal's width).
constexpr void pack_signal(const SignalDesc& s, std::int64_t raw, Payload& data) {
  store_le(insert_signal(load_le(data), s, raw), data);
}

constexpr std::int64_t unpack_signal(const SignalDesc& s, const Payload& data) {
  return extract_signal(load_le(data), s);
}

// Rounds to the nearest raw step (halves away from zero) and saturates at the signal's range;
// NaN becomes 0.
inline std::int64_t physical_to_raw(const SignalDesc& s, double physical) {
  if (!(physical == physical)) return 0;
  const double x = (physical - s.offset) / s.scale;
  const double lo = static_cast<double>(raw_min(s));
  const double hi = static_cast<double>(raw_max(s));
  if (x <= lo) return raw_min(s);
  if (x >= hi) return raw_max(s);
  return static_cast<std::int64_t>(std::llround(x));
}

constexpr double raw_to_physical(const SignalDesc& s, std::int64_t raw) {
  return static_cast<double>(raw) * s.scale + s.offset;
}

// Builds the frame of instance `instance` (e.g. the strut id); false if there is no such instance.
constexpr bool pack_message(const MessageDesc& m, int instance, const RawSignals& raw,
                            hal::CanFrame& out) {
  if (instance < 0 || instance >= m.node_count) return false;
  out = hal::CanFrame{};
  out.id = m.can_id(instance);
  out.dlc = m.dlc;
  std::uint64_t word = 0;
  for (int i = 0; i < m.signal_count(); ++i) word = insert_signal(word, m.signals[i], raw[i]);
  store_le(word, out.data);
  return true;
}

// Decodes a frame of message m; false when the id is not m's or the frame is too short.
constexpr bool unpack_message(const MessageDesc& m, const hal::CanFrame& frame, RawSignals& raw,
                              int& instance) {
  const int k = m.instance_of(frame.id);
  if (k < 0 || frame.dlc < m.dlc || frame.dlc > hal::kMaxDataBytes) return false;
  raw = RawSignals{};
  const std::uint64_t word = load_le(frame.data);
  for (int i = 0; i < m.signal_count(); ++i) raw[i] = extract_signal(word, m.signals[i]);
  instance = k;
  return true;
}

// The same two, for a message known at compile time: every signal's shift and mask become
// constants, which is what the firmware's per-cycle frames use (each board decodes five status
// frames a cycle). A test checks they agree with the table-walking versions.
namespace detail {
template <MsgId M, std::size_t... I>
constexpr std::uint64_t pack_word(const RawSignals& raw, std::index_sequence<I...> /*unused*/) {
  std::uint64_t word = 0;
  ((word = insert_signal(word, message(M).signals[I], raw[I])), ...);
  return word;
}
template <MsgId M, std::size_t... I>
constexpr void unpack_word(std::uint64_t word, RawSignals& raw,
                           std::index_sequence<I...> /*unused*/) {
  ((raw[I] = extract_signal(word, message(M).signals[I])), ...);
}
}  // namespace detail

template <MsgId M>
constexpr bool pack_message(int instance, const RawSignals& raw, hal::CanFrame& out) {
  constexpr const MessageDesc& m = message(M);
  if (instance < 0 || instance >= m.node_count) return false;
  out = hal::CanFrame{};
  out.id = m.can_id(instance);
  out.dlc = m.dlc;
  store_le(detail::pack_word<M>(raw, std::make_index_sequence<m.signal_count()>{}), out.data);
  return true;
}

template <MsgId M>
constexpr bool unpack_message(const hal::CanFrame& frame, RawSignals& raw, int& instance) {
  constexpr const MessageDesc& m = message(M);
  const int k = m.instance_of(frame.id);
  if (k < 0 || frame.dlc < m.dlc || frame.dlc > hal::kMaxDataBytes) return false;
  raw = RawSignals{};
  detail::unpack_word<M>(load_le(frame.data), raw, std::make_index_sequence<m.signal_count()>{});
  instance = k;
  return true;
}

}  // namespace sb::fw::proto
