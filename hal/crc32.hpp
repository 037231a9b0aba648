#pragma once
// CRC-32 (IEEE 802.3 / ISO-HDLC: reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF),
// the one zlib, Python's binascii.crc32 and most host tools compute, so pools can be checked off
// the board with standard tools. In hal because the stores' own files carry it too (the firmware
// and the backends both use it; it depends on nothing).
#include <array>
#include <cstdint>
#include <span>

namespace sb {

constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[i] = c;
  }
  return table;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();

// Continues a running CRC; start from crc32_init() and finish with crc32_final().
constexpr std::uint32_t crc32_init() {
  return 0xFFFFFFFFu;
}
constexpr std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes) crc = kCrc32Table[(crc ^ b) & 0xFFu] ^ (crc >> 8);
  return crc;
}
constexpr std::uint32_t crc32_final(std::uint32_t crc) {
  return crc ^ 0xFFFFFFFFu;
}

constexpr std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  return crc32_final(crc32_update(crc32_init(), bytes));
}

}  // namespace sb
