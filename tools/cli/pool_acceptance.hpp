#pragma once
// What `pool verify` and `upload` both ask of a pool file before they say ok or send a frame:
// would a board with this trust take it? The same check a board makes (fw::check_pool_record).
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/control/pool_trust.hpp"
#include "policies/pool_file.hpp"

namespace sb::cli {

// The file's store record when a board would accept it; otherwise throws std::runtime_error
// "<refused_prefix>: <why> (signer <key id>)", the signer only when the file carries one.
std::vector<std::uint8_t> record_a_board_accepts(const policies::PoolFile& file,
                                                 const fw::PoolTrust& trust,
                                                 const std::string& refused_prefix);

}  // namespace sb::cli
