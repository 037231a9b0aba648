#pragma once
// Exact on-wire length of a classic CAN data frame with an 11-bit id, including bit stuffing, so
// that bus load is measured from the frames actually sent rather than a worst-case estimate.
#include <cstdint>

#include "firmware/protocol/bus_load.hpp"
#include "hal/can_frame.hpp"

namespace sb::sim {

// Bits from start-of-frame to the end of intermission: SOF..CRC (stuffed) + CRC delimiter, ACK
// slot, ACK delimiter, 7 EOF bits and 3 intermission bits.
int can_frame_bits_on_wire(const hal::CanFrame& frame);

// The bus's bitrate is the protocol's.
inline constexpr double kCanBitrate_bps = fw::proto::kBitrate_bps;

}  // namespace sb::sim
