#pragma once
// Output and exit of the bare-metal test program through Arm semihosting: QEMU (with
// -semihosting) prints what the program writes and exits with its status. No stdio, no heap.
#include <cstdint>

namespace firmware {

// Writes a NUL-terminated string to the host's console.
void write(const char* text) noexcept;
// The command line QEMU passes (-append), NUL-terminated, into `buffer`; false when there is none.
bool command_line(char* buffer, int size) noexcept;
// Ends the program (and QEMU): exit status 0 on success, 1 otherwise.
[[noreturn]] void exit(bool success) noexcept;

// A line of output assembled in a fixed buffer (text, integers, numbers in scientific notation).
class Line {
 public:
  Line& operator<<(const char* text) noexcept;
  Line& operator<<(long long value) noexcept;
  Line& operator<<(unsigned long long value) noexcept;
  Line& operator<<(long value) noexcept { return *this << static_cast<long long>(value); }
  Line& operator<<(int value) noexcept { return *this << static_cast<long long>(value); }
  Line& operator<<(unsigned long value) noexcept { return *this << static_cast<unsigned long long>(value); }
  Line& operator<<(unsigned value) noexcept { return *this << static_cast<unsigned long long>(value); }
  // `digits` significant digits, e.g. -1.2345e-03
  Line& number(double value, int digits = 5) noexcept;
  // Writes the line with a newline and empties it.
  void end() noexcept;

 private:
  void put(char c) noexcept {
    if (size_ + 2 < static_cast<int>(sizeof buffer_)) buffer_[size_++] = c;
  }
  char buffer_[256] = {};
  int size_ = 0;
};

}  // namespace firmware
