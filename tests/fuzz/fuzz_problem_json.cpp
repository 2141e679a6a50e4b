// libFuzzer target: lbmpc::problem_from_json. Any outcome other than a valid problem or an
// InputError with a one-line message aborts (libFuzzer then saves the input). A parsed problem
// that is small is also set up and solved once by both solvers, which must accept it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace {

[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_problem_json: %s: %s\n", what, detail.c_str());
  std::abort();
}

// Keeps one iteration in the millisecond range; larger problems are only parsed and validated.
bool small(const lbmpc::Problem& p) {
  return p.dims.n * p.dims.N <= 200 && p.dims.total_inequalities() <= 400;
}

template <class Solver>
void solve_once(const lbmpc::Problem& p, const char* name) {
  Solver solver;
  if (const lbmpc::Error e = solver.setup(p); !e.ok()) bug(name, "setup rejected a valid problem: " + e.message);
  if (const lbmpc::Error e = solver.update(lbmpc::StepData::zeros(p.dims)); !e.ok())
    bug(name, "update rejected zero step data: " + e.message);
  (void)solver.solve();  // any status is fine; it must just return
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lbmpc::Problem p;
  try {
    p = lbmpc::problem_from_json(text);
  } catch (const lbmpc::InputError& e) {
    const std::string msg = e.what();
    if (msg.empty() || msg.find_first_of("\n\r") != std::string::npos) bug("InputError message not one line", msg);
    return 0;
  } catch (const std::exception& e) {
    bug("exception other than InputError", e.what());
  }
  if (const lbmpc::Error e = p.validate(); !e.ok()) bug("parsed problem does not validate", e.message);
  if (small(p)) {
    solve_once<lbmpc::SparseIpmSolver>(p, "SparseIpmSolver");
    solve_once<lbmpc::DenseActiveSetSolver>(p, "DenseActiveSetSolver");
  }
  return 0;
}
