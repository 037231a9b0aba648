// Reset and exception vectors of strut-m4: set up C++ (copy .data, zero .bss, run the static
// constructors), turn the FPU on (the core is built for -mfloat-abi=hard), run the image, and
// report its status to the emulator through semihosting.
#include <cstddef>
#include <cstdint>

#include "firmware/baremetal/semihosting.hpp"

extern "C" {
extern std::uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end, __stack_top;
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int strut_m4_main();  // main.cpp: ISO C++ forbids calling main itself
void Reset_Handler();
[[noreturn]] void Fault_Handler();
}

namespace {
// Coprocessor access control: full access to CP10 and CP11, the single-precision FPU.
volatile std::uint32_t& cpacr() {
  return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
}
}  // namespace

extern "C" void Reset_Handler() {
  cpacr() |= (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");
  const std::uint32_t* src = &__data_load;
  for (std::uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
  for (auto* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  sb::baremetal::semihost_exit(strut_m4_main());
}

// Any fault ends the run with a distinct status instead of hanging the emulator.
extern "C" [[noreturn]] void Fault_Handler() {
  sb::baremetal::semihost_write("strut-m4: fault\n");
  sb::baremetal::semihost_exit(99);
}

// Classes with virtual destructors carry "deleting" destructors in their vtables, and those name
// operator delete although nothing is ever allocated. Defining it here keeps newlib's malloc (and
// so any heap) out of the image; reaching it would be a bug, so it stops like a fault.
void operator delete(void* /*p*/) noexcept {
  Fault_Handler();
}
void operator delete(void* /*p*/, std::size_t /*bytes*/) noexcept {
  Fault_Handler();
}

// The vector table: initial stack pointer, reset, then NMI, HardFault, MemManage, BusFault,
// UsageFault; the rest (SVC, PendSV, SysTick, interrupts) are never enabled here.
using Vector = void (*)();
__attribute__((section(".vectors"), used)) const Vector kVectors[16] = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    Fault_Handler,
    Fault_Handler,
    Fault_Handler,
    Fault_Handler,
    Fault_Handler,
};
