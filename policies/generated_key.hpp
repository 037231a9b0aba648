#pragma once
// The robot's public key compiled into strut-fw: the key every stored pool must be signed by
// (or by the second key a key record signed by it introduces; firmware/control/pool_trust.hpp).
// Generated at build time from the key file SUPERBALL_ROBOT_PUBLIC_KEY (default: a test key pair
// the build generates into <build>/policies/test-key) by superball-keytable; link sb_robot_key.
#include "hal/signature_verifier.hpp"

namespace sb::policies {

extern const hal::PublicKey kRobotPublicKey;
// The key file, relative to the source tree if inside it, or "build-time test key".
extern const char kRobotPublicKeySource[];
extern const char kRobotPublicKeyId[];  // 16 hex digits, as `superball keys` prints it

}  // namespace sb::policies
