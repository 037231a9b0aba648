# Shared part of the Debian cross toolchains for the strut boards' ARM Linux (included by
# aarch64-linux-gnu.cmake and arm-linux-gnueabihf.cmake, which set SUPERBALL_TRIPLET first).
# Compilers: Debian g++-<triplet>; libraries: Debian multiarch (libsodium-dev:<arch>);
# tests run under Debian qemu-user with the cross libc as its root (-L /usr/<triplet>).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${SUPERBALL_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${SUPERBALL_TRIPLET}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${SUPERBALL_TRIPLET})

# pkg-config must see the target's .pc files only, never the host's.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${SUPERBALL_TRIPLET}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# The cross libc (libc6-dev-<arch>-cross) lives in /usr/<triplet>, multiarch packages in
# /usr/lib/<triplet>; host programs (qemu, generators) are found on the host.
set(CMAKE_FIND_ROOT_PATH /usr/${SUPERBALL_TRIPLET})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# The sysroot's /lib first (the guest path qemu maps into it): where the target's multiarch libc
# is installed too (libsodium-dev:<arch> pulls it in), qemu maps a path into the sysroot only if
# the file exists there, so ld.so came from the cross libc and libc.so.6 from /lib/<triplet>, two
# glibc builds whose private ABI differs: fork() and pthread_create() then hung or crashed.
# tools/cli/board_emulation.cpp starts emulated HIL boards the same way.
set(CMAKE_CROSSCOMPILING_EMULATOR
    ${SUPERBALL_QEMU};-L;/usr/${SUPERBALL_TRIPLET};-E;LD_LIBRARY_PATH=/lib)
