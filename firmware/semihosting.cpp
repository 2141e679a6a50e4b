#include "semihosting.hpp"

#include <cmath>

namespace firmware {

namespace {

// Semihosting call: operation in r0, argument in r1, result in r0 (Arm's "bkpt 0xAB" for M-profile).
int semihost(int operation, const void* argument) noexcept {
  register int r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

constexpr int kWrite0 = 0x04;
constexpr int kExit = 0x18;
constexpr int kGetCommandLine = 0x15;
// Reasons of SYS_EXIT: QEMU exits 0 for an application exit and 1 for any other reason.
constexpr std::uintptr_t kApplicationExit = 0x20026;
constexpr std::uintptr_t kRunTimeError = 0x20023;

}  // namespace

void write(const char* text) noexcept { semihost(kWrite0, text); }

bool command_line(char* buffer, int size) noexcept {
  struct {
    char* buffer;
    int size;
  } block{buffer, size};
  return semihost(kGetCommandLine, &block) == 0;
}

void exit(bool success) noexcept {
  semihost(kExit, reinterpret_cast<const void*>(success ? kApplicationExit : kRunTimeError));
  for (;;) {
  }
}

Line& Line::operator<<(const char* text) noexcept {
  while (*text) put(*text++);
  return *this;
}

Line& Line::operator<<(unsigned long long value) noexcept {
  char digits[24];
  int count = 0;
  do {
    digits[count++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value);
  while (count) put(digits[--count]);
  return *this;
}

Line& Line::operator<<(long long value) noexcept {
  if (value < 0) put('-');
  return *this << (value < 0 ? 0ULL - static_cast<unsigned long long>(value) : static_cast<unsigned long long>(value));
}

Line& Line::number(double value, int digits) noexcept {
  digits = digits < 1 ? 1 : digits > 17 ? 17 : digits;
  if (std::isnan(value)) return *this << "nan";
  if (std::isinf(value)) return *this << (value < 0 ? "-inf" : "inf");
  if (value < 0) {
    put('-');
    value = -value;
  }
  // Scaling by tens instead of log10 and pow keeps libm's double pow and log (about 5 KB of
  // flash) out of every program that prints; the few ulps the repeated scaling can lose do not
  // show in the digits printed (5 by default).
  int exponent = 0;
  if (value != 0) {
    while (value >= 10) {
      value /= 10;
      ++exponent;
    }
    while (value < 1) {
      value *= 10;
      --exponent;
    }
  }
  // the mantissa's digits, rounded
  double power = 1;  // 10^(digits - 1)
  for (int i = 1; i < digits; ++i) power *= 10;
  long long scaled = std::llround(value * power);
  if (scaled >= std::llround(power * 10)) {
    scaled /= 10;
    ++exponent;
  }
  char text[24] = {};
  for (int i = digits - 1; i >= 0; --i) {
    text[i] = static_cast<char>('0' + scaled % 10);
    scaled /= 10;
  }
  put(text[0]);
  if (digits > 1) put('.');
  for (int i = 1; i < digits; ++i) put(text[i]);
  put('e');
  return *this << exponent;
}

void Line::end() noexcept {
  buffer_[size_++] = '\n';
  buffer_[size_] = '\0';
  write(buffer_);
  size_ = 0;
}

}  // namespace firmware
