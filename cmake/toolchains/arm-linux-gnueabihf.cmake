# 32-bit ARM strut boards (Debian armhf: ARMv7-A, VFPv3-D16, Thumb-2; 32-bit long).
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(SUPERBALL_TRIPLET arm-linux-gnueabihf)
set(SUPERBALL_QEMU qemu-arm)
# 64-bit time_t and off_t (glibc >= 2.34): SocketCAN's receive stamps (SCM_TIMESTAMP), timespec
# and file offsets do not overflow in January 2038. glibc turns the kernel's 32-bit stamp into
# the 64-bit one where the kernel (or qemu-user 7.2) lacks SO_TIMESTAMP_NEW.
set(CMAKE_C_FLAGS_INIT "-D_TIME_BITS=64 -D_FILE_OFFSET_BITS=64")
set(CMAKE_CXX_FLAGS_INIT "-D_TIME_BITS=64 -D_FILE_OFFSET_BITS=64")
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
