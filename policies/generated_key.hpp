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
// The build's generated test key (SUPERBALL_ROBOT_PUBLIC_KEY left empty): an image that trusts it
// is for tests only, and says so (`strut-fw --version`, the package manifest).
extern const bool kRobotKeyIsTestKey;

}  // namespace sb::policies
