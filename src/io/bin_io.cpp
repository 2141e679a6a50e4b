// Reader of the original LBmpcIPM `.bin` format (docs/lbmpc-qp.md): little-endian, int32 n_iter,
// five doubles of solver settings, then the problem matrices column-major. The file stores no
// dimensions, so the caller supplies them and the byte count must match exactly; that is the only
// check that catches being told the wrong dimensions.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>

#include "lbmpc/io.hpp"

namespace lbmpc {
namespace {

// Same bound as the JSON reader; keeps the size arithmetic below far from overflow.
constexpr std::int64_t kMaxDimension = 100000;

[[noreturn]] void fail(const std::string& message) { throw InputError(message); }

std::string describe(const Dimensions& d) {
  return "n=" + std::to_string(d.n) + " m=" + std::to_string(d.m) + " N=" + std::to_string(d.N) +
         " lx=" + std::to_string(d.lx.empty() ? 0 : d.lx[0]) + " lu=" + std::to_string(d.lu.empty() ? 0 : d.lu[0]) +
         " lt=" + std::to_string(d.lt);
}

// Checks that the dimensions fit the format (uniform stage counts) and returns the file size.
std::uint64_t expected_size(const Dimensions& d, const std::string& source) {
  if (const Error e = d.validate(); !e.ok()) fail(source + ": invalid dimensions: " + e.message);
  const int lx = d.lx[0], lu = d.lu[0];
  for (int i = 1; i < d.N; ++i)
    if (d.lx[i] != lx || d.lu[i] != lu)
      fail(source + ": the .bin format needs the same lx and lu at every stage (stage " + std::to_string(i) +
           " has lx=" + std::to_string(d.lx[i]) + " lu=" + std::to_string(d.lu[i]) + ", stage 0 has lx=" +
           std::to_string(lx) + " lu=" + std::to_string(lu) + ")");
  for (const std::int64_t v : {std::int64_t{d.n}, std::int64_t{d.m}, std::int64_t{d.N}, std::int64_t{lx},
                               std::int64_t{lu}, std::int64_t{d.lt}})
    if (v > kMaxDimension)
      fail(source + ": dimensions exceed the limit " + std::to_string(kMaxDimension) + " (" + describe(d) + ")");
  const std::uint64_t n = static_cast<std::uint64_t>(d.n), m = static_cast<std::uint64_t>(d.m),
                      N = static_cast<std::uint64_t>(d.N), ulx = static_cast<std::uint64_t>(lx),
                      ulu = static_cast<std::uint64_t>(lu), lt = static_cast<std::uint64_t>(d.lt);
  const std::uint64_t doubles = 5                                   // reg .. eps_mu
                                + n * n + n * m + n + 2 * n * n + m * m  // A B s Qt Qtf R
                                + N * (ulx * n + ulx + ulu * m + ulu)    // Fx fx Fu fu
                                + lt * n + lt * m + lt + m * n;          // F_xTheta F_theta f_xTheta K
  return 4 + 8 * doubles;
}

[[noreturn]] void size_mismatch(std::uint64_t actual, std::uint64_t expected, const Dimensions& d,
                                const std::string& source) {
  fail(source + ": size " + std::to_string(actual) + " bytes, expected " + std::to_string(expected) + " for " +
       describe(d));
}

template <class T>
T load_le(const char* p) {
  std::array<unsigned char, sizeof(T)> b;
  std::memcpy(b.data(), p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  } else {
    static_assert(std::endian::native == std::endian::little, "mixed-endian hosts are not supported");
  }
  T v;
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

// Sequential reader; the total size was checked up front, so reads never run past the end.
class Cursor {
 public:
  Cursor(const std::string& bytes, const std::string& source) : bytes_(bytes), source_(source) {}

  std::int32_t int32() {
    const auto v = load_le<std::int32_t>(bytes_.data() + pos_);
    pos_ += 4;
    return v;
  }
  double scalar() {
    const double v = load_le<double>(bytes_.data() + pos_);
    pos_ += 8;
    return v;
  }
  // Column-major in the file. Non-finite entries are reported here with their byte offset, which
  // is more use for a corrupt file than Problem::validate's field name alone.
  Eigen::MatrixXd matrix(const std::string& name, Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd x(rows, cols);
    for (Eigen::Index c = 0; c < cols; ++c)
      for (Eigen::Index r = 0; r < rows; ++r) {
        const std::size_t at = pos_;
        x(r, c) = scalar();
        if (!std::isfinite(x(r, c))) {
          const std::string where = cols == 1 ? "[" + std::to_string(r) + "]"
                                              : "[" + std::to_string(r) + "][" + std::to_string(c) + "]";
          fail(source_ + ": " + name + where + " (byte " + std::to_string(at) + "): not a finite number");
        }
      }
    return x;
  }
  Eigen::VectorXd vector(const std::string& name, Eigen::Index size) { return matrix(name, size, 1); }
  std::size_t position() const { return pos_; }

 private:
  const std::string& bytes_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

Problem bin_problem_from_bytes(const std::string& bytes, const Dimensions& dims, BinSolverSettings* settings,
                               const std::string& source) {
  const std::uint64_t expected = expected_size(dims, source);
  if (bytes.size() != expected) size_mismatch(bytes.size(), expected, dims, source);

  const int n = dims.n, m = dims.m, N = dims.N, lx = dims.lx[0], lu = dims.lu[0], lt = dims.lt;
  Cursor in(bytes, source);
  BinSolverSettings s;
  s.n_iter = in.int32();
  s.reg = in.scalar();
  s.reg_Y = in.scalar();
  s.eps_primal = in.scalar();
  s.eps_dual = in.scalar();
  s.eps_mu = in.scalar();

  Problem p;
  p.dims = Dimensions::uniform(n, m, N, lx, lu, lt, dims.j);
  p.A = in.matrix("A", n, n);
  p.B = in.matrix("B", n, m);
  p.s = in.vector("s", n);
  p.Qt = in.matrix("Qt", n, n);
  p.Qtf = in.matrix("Qtf", n, n);
  p.R = in.matrix("R", m, m);
  p.stages.resize(static_cast<std::size_t>(N));
  // Stage blocks are grouped by kind (all Fx, then all fx, ...), not by stage.
  const auto stage = [](const char* field, int i) { return "stages[" + std::to_string(i) + "]." + field; };
  for (int i = 0; i < N; ++i) p.stages[i].Fx = in.matrix(stage("Fx", i), lx, n);
  for (int i = 0; i < N; ++i) p.stages[i].fx = in.vector(stage("fx", i), lx);
  for (int i = 0; i < N; ++i) p.stages[i].Fu = in.matrix(stage("Fu", i), lu, m);
  for (int i = 0; i < N; ++i) p.stages[i].fu = in.vector(stage("fu", i), lu);
  p.terminal.F_xTheta = in.matrix("terminal.F_xTheta", lt, n);
  p.terminal.F_theta = in.matrix("terminal.F_theta", lt, m);
  p.terminal.f_xTheta = in.vector("terminal.f_xTheta", lt);
  p.K = in.matrix("K", m, n);
  if (in.position() != bytes.size())  // the size formula and the read sequence must agree
    fail(source + ": internal error: read " + std::to_string(in.position()) + " of " + std::to_string(bytes.size()) +
         " bytes");

  if (const Error e = p.validate(); !e.ok()) fail(source + ": " + e.message);
  if (settings) *settings = s;
  return p;
}

Problem read_bin_problem(const std::string& path, const Dimensions& dims, BinSolverSettings* settings) {
  // Check the size before reading, so a wrong path to some huge file fails fast.
  const std::uint64_t expected = expected_size(dims, path);
  std::error_code ec;
  const auto actual = std::filesystem::file_size(path, ec);
  if (!ec && actual != expected) size_mismatch(actual, expected, dims, path);
  return bin_problem_from_bytes(read_text_file(path), dims, settings, path);
}

}  // namespace lbmpc
