#pragma once
// ARM semihosting (bkpt 0xAB on M-profile): the few calls strut-m4 needs to talk to the emulator
// (qemu-system-arm -semihosting), without newlib's stdio.
#include <cstdint>

namespace sb::baremetal {

inline std::uint32_t semihost_call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

inline void semihost_write(const char* text) {
  constexpr std::uint32_t kSysWrite0 = 0x04;
  semihost_call(kSysWrite0, text);
}

[[noreturn]] inline void semihost_exit(int status) {
  // SYS_EXIT with ADP_Stopped_ApplicationExit; the status rides in the extended form's second word.
  constexpr std::uint32_t kSysExit = 0x18;
  const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(status)};
  constexpr std::uint32_t kSysExitExtended = 0x20;
  semihost_call(kSysExitExtended, block);
  semihost_call(kSysExit, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(0x20026u)));
  for (;;) {
  }
}

}  // namespace sb::baremetal
