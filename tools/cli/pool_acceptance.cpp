#include "tools/cli/pool_acceptance.hpp"

#include <stdexcept>

#include "policies/pool_signing.hpp"

namespace sb::cli {

std::vector<std::uint8_t> record_a_board_accepts(const policies::PoolFile& file,
                                                 const fw::PoolTrust& trust,
                                                 const std::string& refused_prefix) {
  std::vector<std::uint8_t> bytes = policies::pool_record_bytes(file);
  const fw::PoolError e = fw::check_pool_record(bytes, fw::RestLengthLimits{}, trust);
  if (e != fw::PoolError::kOk) {
    throw std::runtime_error(refused_prefix + ": " + fw::to_string(e) +
                             (file.signature
                                  ? " (signer " + policies::key_id_hex(file.signature->key_id) + ")"
                                  : std::string()));
  }
  return bytes;
}

}  // namespace sb::cli
