# 64-bit ARM strut boards (Debian arm64).
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(SUPERBALL_TRIPLET aarch64-linux-gnu)
set(SUPERBALL_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
