# 32-bit ARM strut boards (Debian armhf: ARMv7-A, VFPv3-D16, Thumb-2; 32-bit time_t and long).
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(SUPERBALL_TRIPLET arm-linux-gnueabihf)
set(SUPERBALL_QEMU qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
