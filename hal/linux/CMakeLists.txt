# Linux backends of the hal interfaces, the ones the strut boards run: SocketCAN (real or vcan),
# CLOCK_MONOTONIC, the crash-safe file-backed A/B policy store, Ed25519 verification
# (libsodium; Debian libsodium-dev), getrandom(2), the watchdog (/dev/watchdog or systemd's
# notify socket) and the strut's IMU on Linux IIO (sysfs).
add_library(sb_hal_linux STATIC
  open_error.cpp
  monotonic_clock.cpp
  socketcan_open.cpp
  socketcan_port.cpp
  file_policy_store.cpp
  posix_file_ops.cpp
  sodium_signature_verifier.cpp
  getrandom_entropy.cpp
  dev_watchdog.cpp
  systemd_watchdog.cpp
  iio_imu.cpp)
# No exceptions, like the firmware. RTTI stays on: these classes' vtables (and so their typeinfo)
# are emitted here, and host tools and UBSan's vptr check in the tests need that typeinfo.
superball_defaults(sb_hal_linux)
target_compile_options(sb_hal_linux PRIVATE -fno-exceptions)
target_link_libraries(sb_hal_linux PUBLIC sb_hal PRIVATE PkgConfig::SODIUM)
