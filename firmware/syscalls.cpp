// The C library's system hooks on the bare board. The solver must not allocate: the first call of
// malloc (which asks _sbrk for memory) ends the program with an error. The clock of
// std::chrono::steady_clock (which the solver reads for SolveInfo::solve_time_us) is SysTick.
#include <sys/time.h>

#include <cstddef>
#include <cstdint>

#include "board.hpp"
#include "semihosting.hpp"

extern "C" {

void* _sbrk(std::ptrdiff_t) {
  firmware::write("heap use: malloc was called; the solver must not allocate\n");
  firmware::exit(false);
}

int _gettimeofday(struct timeval* tv, void*) {
  const std::uint64_t us = firmware::ticks() / (firmware::kClockHz / 1000000);
  tv->tv_sec = static_cast<time_t>(us / 1000000);
  tv->tv_usec = static_cast<suseconds_t>(us % 1000000);
  return 0;
}

// Static objects live as long as the board runs: their destructors are not registered (newlib's
// table of them would take memory, and malloc past 32 entries).
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }
void* __dso_handle = nullptr;

void _exit(int) {
  firmware::write("exit: the program aborted\n");
  firmware::exit(false);
}

}  // extern "C"
