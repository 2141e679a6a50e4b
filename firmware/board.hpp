#pragma once
// What the test program needs of the board: a clock that counts instructions under QEMU's
// -icount shift=0, and a gauge of the stack's high-water mark.
#include <cstdint>

namespace firmware {

// SysTick's clock on QEMU's MPS2 boards (hw/arm/mps2.c clocks the processor of every MPS2 image,
// AN386's M4 and AN500's M7 alike, at its SYSCLK of 25 MHz), and what a tick is worth under
// -icount shift=0 (one instruction per nanosecond of virtual time).
inline constexpr std::uint64_t kClockHz = 25000000;
inline constexpr std::uint64_t kInstructionsPerTick = 1000000000 / kClockHz;

// Starts SysTick on the processor clock (startup.cpp calls it before main).
void start_clock() noexcept;
// Clock ticks since start_clock(), 64 bits (the 24-bit SysTick's wraps are counted in its
// interrupt). main.cpp checks kInstructionsPerTick on a loop of known length.
std::uint64_t ticks() noexcept;

// Fills the unused part of the stack (below the current stack pointer) with a pattern.
void paint_stack() noexcept;
// Bytes of stack used since the last paint_stack(): the lowest word that lost the pattern.
std::uint32_t stack_used() noexcept;
// Bytes of stack reserved by the linker script.
std::uint32_t stack_size() noexcept;
// Bytes of stack in use now: from the top down to the current stack pointer.
std::uint32_t stack_depth() noexcept;

}  // namespace firmware
