// Start-up of the bare-metal test program on a Cortex-M4F or Cortex-M7 (QEMU's mps2-an386,
// mps2-an500; the two share this code: same vector table, CPACR and SysTick): the vector table,
// the reset handler (FPU on, .data copied, .bss zeroed, constructors run, main called), faults
// and SysTick. Linked with mps2.ld and without the C library's start files.
#include <cstdint>

#include "board.hpp"
#include "semihosting.hpp"

extern "C" {
extern std::uint32_t __data_start, __data_end, __data_load, __bss_start, __bss_end, __stack_limit, __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
[[noreturn]] void reset_handler();
void fault_handler();
void systick_handler();
}

namespace {

using Handler = void (*)();

// The Cortex-M vector table: initial stack pointer, then the handlers of exceptions 1..15.
struct VectorTable {
  const void* stack_top;
  Handler handlers[15];
};

volatile std::uint32_t& reg(std::uintptr_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }

constexpr std::uintptr_t kCpacr = 0xE000ED88;      // coprocessor access (FPU = CP10, CP11)
constexpr std::uintptr_t kCfsr = 0xE000ED28;       // configurable fault status
constexpr std::uintptr_t kSysTickCtrl = 0xE000E010, kSysTickLoad = 0xE000E014, kSysTickValue = 0xE000E018;
constexpr std::uint32_t kSysTickReload = 0xFFFFFF;  // 24 bits
constexpr std::uint32_t kPaint = 0xA5A5A5A5;

volatile std::uint32_t g_wraps = 0;

}  // namespace

__attribute__((section(".vectors"), used)) const VectorTable g_vector_table = {
    &__stack_top,
    {reset_handler, fault_handler, fault_handler, fault_handler, fault_handler, fault_handler, nullptr, nullptr,
     nullptr, nullptr, fault_handler, fault_handler, nullptr, fault_handler, systick_handler}};

void reset_handler() {
  // full access to CP10 and CP11 before any floating-point instruction
  reg(kCpacr) |= 0xFu << 20;
  asm volatile("dsb\n\tisb" ::: "memory");
  const std::uint32_t* load = &__data_load;
  for (std::uint32_t* p = &__data_start; p < &__data_end;) *p++ = *load++;
  for (std::uint32_t* p = &__bss_start; p < &__bss_end;) *p++ = 0;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  firmware::start_clock();
  firmware::exit(main() == 0);
}

void fault_handler() {
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  firmware::Line line;
  line << "fault: exception " << (ipsr & 0x1FF) << ", CFSR " << static_cast<unsigned>(reg(kCfsr));
  line.end();
  firmware::exit(false);
}

void systick_handler() { g_wraps = g_wraps + 1; }

namespace firmware {

void start_clock() noexcept {
  reg(kSysTickLoad) = kSysTickReload;
  reg(kSysTickValue) = 0;
  reg(kSysTickCtrl) = 0x7;  // processor clock, interrupt on wrap, enabled
  // the counter loads its reload value at its first tick, with no wrap (ticks() would jump)
  while (reg(kSysTickValue) == 0) {
  }
}

std::uint64_t ticks() noexcept {
  std::uint32_t wraps, value;
  do {  // a wrap between the two reads is seen as a change of the count
    wraps = g_wraps;
    value = reg(kSysTickValue);
  } while (wraps != g_wraps);
  return (static_cast<std::uint64_t>(wraps) << 24) + (kSysTickReload - value);
}

void paint_stack() noexcept {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &__stack_limit; p < sp - 16; ++p) *p = kPaint;
}

std::uint32_t stack_used() noexcept {
  const std::uint32_t* p = &__stack_limit;
  while (p < &__stack_top && *p == kPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) - reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t stack_depth() noexcept {
  std::uintptr_t sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) - sp);
}

std::uint32_t stack_size() noexcept {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(&__stack_limit));
}

}  // namespace firmware
