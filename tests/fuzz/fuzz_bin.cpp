// libFuzzer target: lbmpc::bin_problem_from_bytes. The first bytes choose small dimensions and
// how the rest becomes the file (bin_input.hpp), so the fuzzer reaches past the exact-size check.
// As in fuzz_problem_json.cpp, a parsed small problem is solved once by both solvers.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "bin_input.hpp"
#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace {
[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_bin: %s: %s\n", what, detail.c_str());
  std::abort();
}

template <class Solver>
void solve_once(const lbmpc::Problem& p, const char* name) {
  Solver solver;
  if (const lbmpc::Error e = solver.setup(p); !e.ok()) bug(name, "setup rejected a valid problem: " + e.message);
  if (const lbmpc::Error e = solver.update(lbmpc::StepData::zeros(p.dims)); !e.ok())
    bug(name, "update rejected zero step data: " + e.message);
  (void)solver.solve();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const lbmpc::fuzz::BinInput in = lbmpc::fuzz::bin_input_from_fuzz(data, size);
  lbmpc::Problem p;
  try {
    lbmpc::BinSolverSettings settings;
    p = lbmpc::bin_problem_from_bytes(in.bytes, in.dims, &settings, "fuzz.bin");
  } catch (const lbmpc::InputError& e) {
    const std::string msg = e.what();
    if (msg.empty() || msg.find_first_of("\n\r") != std::string::npos) bug("InputError message not one line", msg);
    return 0;
  } catch (const std::exception& e) {
    bug("exception other than InputError", e.what());
  }
  if (const lbmpc::Error e = p.validate(); !e.ok()) bug("parsed problem does not validate", e.message);
  // The dims are at most 12 each, so every parsed problem is small enough to solve.
  solve_once<lbmpc::SparseIpmSolver>(p, "SparseIpmSolver");
  solve_once<lbmpc::DenseActiveSetSolver>(p, "DenseActiveSetSolver");
  return 0;
}
