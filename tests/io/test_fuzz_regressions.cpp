// Replays the fuzz seeds (tests/fuzz/corpus/) and every input the fuzzers found
// (tests/fuzz/regressions/) through the readers with the normal build: each must parse to a
// valid problem/step or be rejected with a one-line InputError; nothing else is acceptable.
// A parsed small problem is also solved once by both solvers, as in fuzz_problem_json.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../fuzz/bin_input.hpp"
#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc {
namespace {

namespace fs = std::filesystem;
const fs::path kFuzzDir = fs::path(LBMPC_SOURCE_DIR) / "tests" / "fuzz";
// The dimensions fuzz_step_json.cpp uses (those of tests/data/ref_random_14.json).
const Dimensions kStepDims = Dimensions::uniform(4, 3, 5, 4, 4, 10, 5);

std::vector<fs::path> inputs(const std::string& kind) {
  std::vector<fs::path> files;
  for (const char* set : {"corpus", "regressions"}) {
    const fs::path dir = kFuzzDir / set / kind;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs `parse`; returns true if it parsed. Fails the test on anything but a one-line InputError.
template <class F>
bool parses_or_rejects(F&& parse) {
  try {
    parse();
    return true;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_FALSE(msg.empty());
    EXPECT_EQ(msg.find_first_of("\n\r"), std::string::npos) << "not one line: " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
  } catch (...) {
    ADD_FAILURE() << "expected InputError, got a non-std exception";
  }
  return false;
}

template <class Solver>
void solve_once(const Problem& p) {
  Solver solver;
  const Error setup = solver.setup(p);
  ASSERT_TRUE(setup.ok()) << setup.message;
  const Error update = solver.update(StepData::zeros(p.dims));
  ASSERT_TRUE(update.ok()) << update.message;
  (void)solver.solve();  // any status; it must return
}

void expect_usable(const Problem& p) {
  const Error e = p.validate();
  ASSERT_TRUE(e.ok()) << e.message;
  if (p.dims.n * p.dims.N <= 200 && p.dims.total_inequalities() <= 400) {
    solve_once<SparseIpmSolver>(p);
    solve_once<DenseActiveSetSolver>(p);
  }
}

TEST(FuzzRegressions, ProblemJson) {
  const auto files = inputs("problem");
  EXPECT_FALSE(files.empty());
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Problem p;
    if (parses_or_rejects([&] { p = problem_from_json(bytes_of(f)); })) expect_usable(p);
  }
}

TEST(FuzzRegressions, StepJson) {
  const auto files = inputs("step");
  EXPECT_FALSE(files.empty());
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    StepData s;
    if (parses_or_rejects([&] { s = step_from_json(bytes_of(f), kStepDims); })) {
      const Error e = s.validate(kStepDims);
      EXPECT_TRUE(e.ok()) << e.message;
    }
  }
}

TEST(FuzzRegressions, Bin) {
  const auto files = inputs("bin");
  EXPECT_FALSE(files.empty());
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const std::string raw = bytes_of(f);
    const fuzz::BinInput in = fuzz::bin_input_from_fuzz(reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size());
    Problem p;
    if (parses_or_rejects([&] { p = bin_problem_from_bytes(in.bytes, in.dims, nullptr, f.filename().string()); }))
      expect_usable(p);
  }
}

// The seeds are meant to cover both outcomes; if none parsed, the corpus lost its valid files.
TEST(FuzzRegressions, CorpusHasValidSeeds) {
  const auto count = [](const std::string& kind, const auto& parse) {
    int parsed = 0;
    for (const auto& f : inputs(kind)) {
      if (f.parent_path().parent_path().filename() != "corpus") continue;
      try {
        parse(bytes_of(f));
        ++parsed;
      } catch (const std::exception&) {
      }
    }
    return parsed;
  };
  EXPECT_GE(count("problem", [](const std::string& t) { (void)problem_from_json(t); }), 3);
  EXPECT_GE(count("step", [](const std::string& t) { (void)step_from_json(t, kStepDims); }), 3);
  EXPECT_GE(count("bin", [](const std::string& raw) {
              const auto in = fuzz::bin_input_from_fuzz(reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size());
              (void)bin_problem_from_bytes(in.bytes, in.dims);
            }),
            2);
}

}  // namespace
}  // namespace lbmpc
