// Reader of the original `.bin` format, checked entry by entry against an independent Python
// reader's dump of quad_N5.bin (tests/data/quad_bin_check.json), plus the ways a file can be wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "lbmpc/io.hpp"
#include "support/input_error.hpp"

namespace lbmpc {
namespace {

using json = nlohmann::json;
using ::testing::HasSubstr;

const std::string kBinPath = std::string(LBMPC_SOURCE_DIR) + "/data/quad_N5.bin";
const std::string kCheckPath = std::string(LBMPC_TEST_DATA_DIR) + "/quad_bin_check.json";
constexpr std::size_t kBinSize = 16868;
constexpr std::size_t kAOffset = 4 + 5 * 8;  // after n_iter and the five settings

Dimensions quad_dims(int N = 5) { return Dimensions::uniform(10, 3, N, 20, 6, 36, 1); }

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct TempFile {
  std::filesystem::path path;
  explicit TempFile(const std::string& contents) {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() / ("lbmpc_test_bin_" + std::to_string(rd()) + ".bin");
    std::ofstream(path, std::ios::binary) << contents;
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

using test::error_of;

// Little-endian bytes of x, the file's byte order.
void put_double(std::string& bytes, std::size_t offset, double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, 8);
  for (int b = 0; b < 8; ++b) bytes[offset + b] = static_cast<char>((u >> (8 * b)) & 0xff);
}

// Exact comparison with a row-major nested list (or a flat list for a vector).
void expect_equals_json(const Eigen::MatrixXd& x, const json& j, const std::string& name) {
  SCOPED_TRACE(name);
  ASSERT_TRUE(j.is_array());
  if (x.cols() == 1 && !j.empty() && !j.front().is_array()) {
    ASSERT_EQ(static_cast<Eigen::Index>(j.size()), x.rows());
    for (Eigen::Index r = 0; r < x.rows(); ++r) EXPECT_EQ(x(r, 0), j[r].get<double>()) << name << "[" << r << "]";
    return;
  }
  ASSERT_EQ(static_cast<Eigen::Index>(j.size()), x.rows());
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    ASSERT_EQ(static_cast<Eigen::Index>(j[r].size()), x.cols()) << name << " row " << r;
    for (Eigen::Index c = 0; c < x.cols(); ++c)
      EXPECT_EQ(x(r, c), j[r][c].get<double>()) << name << "[" << r << "][" << c << "]";
  }
}

TEST(BinIo, QuadMatchesIndependentReader) {
  if (!std::filesystem::exists(kCheckPath)) GTEST_SKIP() << kCheckPath << " not generated yet";
  BinSolverSettings settings;
  const Problem p = read_bin_problem(kBinPath, quad_dims(), &settings);
  const json ref = json::parse(file_bytes(kCheckPath));

  EXPECT_EQ(settings.n_iter, ref.at("n_iter").get<int>());
  EXPECT_EQ(settings.reg, ref.at("reg").get<double>());
  EXPECT_EQ(settings.reg_Y, ref.at("reg_Y").get<double>());
  EXPECT_EQ(settings.eps_primal, ref.at("eps_primal").get<double>());
  EXPECT_EQ(settings.eps_dual, ref.at("eps_dual").get<double>());
  EXPECT_EQ(settings.eps_mu, ref.at("eps_mu").get<double>());

  expect_equals_json(p.A, ref.at("A"), "A");
  expect_equals_json(p.B, ref.at("B"), "B");
  expect_equals_json(p.s, ref.at("s"), "s");
  expect_equals_json(p.K, ref.at("K"), "K");
  expect_equals_json(p.Qt, ref.at("Qt"), "Qt");
  expect_equals_json(p.Qtf, ref.at("Qtf"), "Qtf");
  expect_equals_json(p.R, ref.at("R"), "R");
  // Every stage is stored separately in the file; in this instance they are all stage 0's.
  ASSERT_EQ(p.stages.size(), 5u);
  for (std::size_t i = 0; i < p.stages.size(); ++i) {
    const std::string st = "stages[" + std::to_string(i) + "].";
    expect_equals_json(p.stages[i].Fx, ref.at("Fx0"), st + "Fx");
    expect_equals_json(p.stages[i].fx, ref.at("fx0"), st + "fx");
    expect_equals_json(p.stages[i].Fu, ref.at("Fu0"), st + "Fu");
    expect_equals_json(p.stages[i].fu, ref.at("fu0"), st + "fu");
  }
  expect_equals_json(p.terminal.F_xTheta, ref.at("F_xTheta"), "F_xTheta");
  expect_equals_json(p.terminal.F_theta, ref.at("F_theta"), "F_theta");
  expect_equals_json(p.terminal.f_xTheta, ref.at("f_xTheta"), "f_xTheta");
}

TEST(BinIo, DimensionsOfResult) {
  const Problem p = read_bin_problem(kBinPath, quad_dims());
  EXPECT_EQ(p.dims.n, 10);
  EXPECT_EQ(p.dims.m, 3);
  EXPECT_EQ(p.dims.N, 5);
  EXPECT_EQ(p.dims.lx, std::vector<int>(5, 20));
  EXPECT_EQ(p.dims.lu, std::vector<int>(5, 6));
  EXPECT_EQ(p.dims.lt, 36);
  EXPECT_EQ(p.dims.j, 1);  // not in the file; taken from the caller
  EXPECT_TRUE(p.validate().ok()) << p.validate().message;
  Dimensions j3 = quad_dims();
  j3.j = 3;
  EXPECT_EQ(read_bin_problem(kBinPath, j3).dims.j, 3);
}

TEST(BinIo, FromBytesEqualsFromFileAndConvertsToJson) {
  const std::string bytes = file_bytes(kBinPath);
  ASSERT_EQ(bytes.size(), kBinSize);
  const Problem a = read_bin_problem(kBinPath, quad_dims());
  const Problem b = bin_problem_from_bytes(bytes, quad_dims());
  EXPECT_EQ(problem_to_json(a), problem_to_json(b));
  // What `lbmpc convert` does: the JSON form reads back to the same problem.
  const Problem c = problem_from_json(problem_to_json(a));
  EXPECT_TRUE((c.A.array() == a.A.array()).all());
  EXPECT_TRUE((c.terminal.F_theta.array() == a.terminal.F_theta.array()).all());
  EXPECT_EQ(problem_to_json(c), problem_to_json(a));
}

TEST(BinIoErrors, SizeMismatchNamesSizes) {
  const std::string bytes = file_bytes(kBinPath);
  const std::string truncated = bytes.substr(0, bytes.size() - 8);
  EXPECT_THAT(error_of([&] { (void)bin_problem_from_bytes(truncated, quad_dims(), nullptr, "quad_N5.bin"); }),
              HasSubstr("quad_N5.bin: size 16860 bytes, expected 16868 for n=10 m=3 N=5 lx=20 lu=6 lt=36"));
  EXPECT_THAT(error_of([&] { (void)bin_problem_from_bytes(bytes + "x", quad_dims()); }),
              HasSubstr("<memory>: size 16869 bytes, expected 16868"));
  EXPECT_THAT(error_of([&] { (void)bin_problem_from_bytes(std::string(), quad_dims()); }),
              HasSubstr("size 0 bytes"));

  const TempFile file(truncated);
  EXPECT_THAT(error_of([&] { (void)read_bin_problem(file.path.string(), quad_dims()); }),
              HasSubstr(file.path.string() + ": size 16860 bytes, expected 16868"));
  // Wrong dimensions from the caller show up as a size mismatch too.
  EXPECT_THAT(error_of([&] { (void)read_bin_problem(kBinPath, quad_dims(6)); }),
              HasSubstr("size 16868 bytes, expected"));
}

TEST(BinIoErrors, MissingFileNamesPath) {
  const std::string path = (std::filesystem::temp_directory_path() / "lbmpc_no_such_file.bin").string();
  EXPECT_THAT(error_of([&] { (void)read_bin_problem(path, quad_dims()); }), HasSubstr(path));
}

TEST(BinIoErrors, NonFiniteEntriesRejected) {
  std::string bytes = file_bytes(kBinPath);
  ASSERT_EQ(bytes.size(), kBinSize);
  put_double(bytes, kAOffset + 8 * (2 * 10 + 1), std::numeric_limits<double>::quiet_NaN());  // A(1, 2)
  const TempFile file(bytes);
  const std::string msg = error_of([&] { (void)read_bin_problem(file.path.string(), quad_dims()); });
  EXPECT_THAT(msg, HasSubstr(file.path.string()));
  EXPECT_THAT(msg, HasSubstr("A[1][2]"));
  EXPECT_THAT(msg, HasSubstr("not a finite number"));

  // The last block (K) too, so an off-by-one in the reading order would show.
  bytes = file_bytes(kBinPath);
  put_double(bytes, kBinSize - 8, std::numeric_limits<double>::infinity());  // K(2, 9), column-major last
  EXPECT_THAT(error_of([&] { (void)bin_problem_from_bytes(bytes, quad_dims()); }), HasSubstr("K[2][9]"));
}

TEST(BinIoErrors, BadDimensions) {
  const std::string bytes = file_bytes(kBinPath);
  Dimensions ragged = quad_dims();
  ragged.lx[3] = 19;
  EXPECT_THAT(error_of([&] { (void)bin_problem_from_bytes(bytes, ragged); }), HasSubstr("same lx and lu"));
  Dimensions zero = quad_dims();
  zero.n = 0;
  EXPECT_THAT(error_of([&] { (void)bin_problem_from_bytes(bytes, zero); }), HasSubstr("n"));
  Dimensions huge = quad_dims();
  huge.lt = 2000000000;
  EXPECT_THAT(error_of([&] { (void)bin_problem_from_bytes(bytes, huge); }), HasSubstr("limit"));
}

}  // namespace
}  // namespace lbmpc
