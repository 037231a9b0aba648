#include "firmware/app/version_banner.hpp"

#include "firmware/app/version_info.hpp"
#include "policies/generated_key.hpp"
#include "policies/generated_pool.hpp"

namespace sb::fw::app {

void write_version(std::FILE* out) {
  const fw::Pool& pool = policies::kBuiltinPool;
  std::fprintf(out, "strut-fw %s\n", kFirmwareVersion);
  std::fprintf(out, "commit: %s\n", kFirmwareCommit[0] != '\0' ? kFirmwareCommit : "unknown");
  std::fprintf(out, "bus firmware_version: 0x%04x\n", static_cast<unsigned>(kFirmwareVersionId));
  std::fprintf(out, "target: %s\n", kFirmwareTarget);
  std::fprintf(out, "pool: version %lu, crc32 0x%08lx (built in, from %s)\n",
               static_cast<unsigned long>(pool.version), static_cast<unsigned long>(pool.crc32),
               policies::kBuiltinPoolSource);
  if (policies::kBuiltinPoolSigner[0] != '\0') {
    std::fprintf(out, "pool signed: yes, key id %s\n", policies::kBuiltinPoolSigner);
  } else {
    std::fprintf(out, "pool signed: no (trusted as part of the image)\n");
  }
  // The key stored pools and signed commands must be signed with. The build's test key has its
  // secret half in the build directory: such an image is for tests, never for a robot.
  if (policies::kRobotKeyIsTestKey) {
    std::fprintf(out, "robot key: TEST KEY (for tests only), key id %s\n",
                 policies::kRobotPublicKeyId);
  } else {
    std::fprintf(out, "robot key: key id %s\n", policies::kRobotPublicKeyId);
  }
}

}  // namespace sb::fw::app
