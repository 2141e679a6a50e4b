#pragma once
// Turns raw fuzz bytes into a call of lbmpc::bin_problem_from_bytes. Shared by the fuzzer
// (fuzz_bin.cpp) and the regression test, so a saved input replays exactly as it was fuzzed.
//
// Input layout: a 9-byte header, then the payload.
//   bytes 0..6  n, m, N, lx, lu, lt, j (each reduced to a small range, see below)
//   byte  7     mode % 3: 0 payload as is (exercises the size check),
//                         1 payload zero-padded / truncated to the expected size,
//                         2 a valid baseline file of the expected size with the payload
//                           written over it from double index byte 8 (reaches the matrices
//                           and Problem::validate, which zero padding rarely gets past)
//   byte  8     overlay start for mode 2
// Missing header bytes count as 0.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>

#include "lbmpc/problem.hpp"

namespace lbmpc::fuzz {

struct BinInput {
  Dimensions dims;
  std::string bytes;  // what bin_problem_from_bytes is given
};

constexpr std::size_t kBinHeader = 9;

// The file size for uniform dims, as in src/io/bin_io.cpp (docs/file-formats.md): int32 n_iter,
// five doubles of settings, then the matrices. Only called with the small dims made below.
inline std::size_t bin_doubles(int n, int m, int N, int lx, int lu, int lt) {
  const std::size_t un = n, um = m, uN = N, ulx = lx, ulu = lu, ult = lt;
  return 5 + un * un + un * um + un + 2 * un * un + um * um + uN * (ulx * un + ulx + ulu * um + ulu) +
         ult * un + ult * um + ult + um * un;
}

// Little-endian double at byte offset `at` (the file's byte order).
inline void put_le_double(std::string& bytes, std::size_t at, double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, 8);
  for (int b = 0; b < 8; ++b) bytes[at + b] = static_cast<char>((u >> (8 * b)) & 0xff);
}

// A file that parses: identity weights, zero dynamics, constraints 0 <= 1, F_theta = [I; 0]
// (full column rank needs lt >= m; with lt < m the baseline is rejected, which is fine too).
inline std::string bin_baseline(int n, int m, int N, int lx, int lu, int lt) {
  std::string b(4 + 8 * bin_doubles(n, m, N, lx, lu, lt), '\0');
  std::size_t at = 4 + 5 * 8;  // n_iter = 0 and settings = 0 are fine
  const auto skip = [&](std::size_t count) { at += 8 * count; };
  const auto fill = [&](std::size_t count, double x) {
    for (std::size_t k = 0; k < count; ++k, at += 8) put_le_double(b, at, x);
  };
  const auto identity = [&](int rows, int cols) {  // column-major
    for (int c = 0; c < cols; ++c)
      for (int r = 0; r < rows; ++r, at += 8) put_le_double(b, at, r == c ? 1.0 : 0.0);
  };
  skip(std::size_t(n) * n + std::size_t(n) * m + n);  // A B s
  identity(n, n);                                      // Qt
  identity(n, n);                                      // Qtf
  identity(m, m);                                      // R
  skip(std::size_t(N) * lx * n);                       // Fx
  fill(std::size_t(N) * lx, 1.0);                      // fx
  skip(std::size_t(N) * lu * m);                       // Fu
  fill(std::size_t(N) * lu, 1.0);                      // fu
  skip(std::size_t(lt) * n);                           // F_xTheta
  identity(lt, m);                                     // F_theta
  fill(std::size_t(lt), 1.0);                          // f_xTheta; K stays zero
  return b;
}

inline BinInput bin_input_from_fuzz(const std::uint8_t* data, std::size_t size) {
  std::uint8_t h[kBinHeader] = {};
  std::memcpy(h, data, std::min(size, kBinHeader));
  // Sizes 1..12 (0..12 for the row counts) keep one iteration fast; j may fall outside 1..N so
  // the dims check is fuzzed too.
  const int n = 1 + h[0] % 12, m = 1 + h[1] % 12, N = 1 + h[2] % 12;
  const int lx = h[3] % 13, lu = h[4] % 13, lt = h[5] % 13, j = h[6] % (N + 2);
  BinInput in{Dimensions::uniform(n, m, N, lx, lu, lt, j), {}};
  const std::string payload = size > kBinHeader
                                  ? std::string(reinterpret_cast<const char*>(data) + kBinHeader, size - kBinHeader)
                                  : std::string();
  const std::size_t expected = 4 + 8 * bin_doubles(n, m, N, lx, lu, lt);
  switch (h[7] % 3) {
    case 0:
      in.bytes = payload;
      break;
    case 1:
      in.bytes = payload;
      in.bytes.resize(expected, '\0');
      break;
    default: {
      in.bytes = bin_baseline(n, m, N, lx, lu, lt);
      const std::size_t start = std::min(expected, 4 + 8 * std::size_t(h[8]));
      std::memcpy(in.bytes.data() + start, payload.data(), std::min(payload.size(), expected - start));
      break;
    }
  }
  return in;
}

}  // namespace lbmpc::fuzz
