// Example 03: problems and steps as JSON files.
//
// Writes the quadrotor problem (N = 5) and one step (hover at 2 m, reference 1 m, constant oracle)
// to problem.json and step.json in a temporary directory, reads them back, solves with the
// sparse solver and prints u0. These are the files `lbmpc solve problem.json step.json` takes
// (docs/file-formats.md describes them). Exits 1 if the solve fails or if the files changed the
// answer (the JSON keeps every double exactly, so u0 must equal the in-memory problem's).
//
// Usage: example_03_files [DIR]   (with DIR, the files are written there and kept)
//
// Python twin: 03_files.py (which also runs the `lbmpc solve` command on the same files).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>  // getpid: a temporary directory of our own

#include <lbmpc/io.hpp>
#include <lbmpc/quadrotor.hpp>
#include <lbmpc/sparse_ipm.hpp>

namespace fs = std::filesystem;

// Writes `text` to `path`; throws if it cannot.
static void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw lbmpc::InputError(path.string() + ": cannot write");
}

// Solves the QP of `problem` and `step` with the sparse solver; returns u0 (empty if not solved).
static Eigen::VectorXd solve(const lbmpc::Problem& problem, const lbmpc::StepData& step) {
  lbmpc::SparseIpmSolver solver;
  lbmpc::throw_if_error(solver.setup(problem));
  lbmpc::throw_if_error(solver.update(step));
  if (solver.solve() != lbmpc::SolveStatus::Solved) return {};
  return solver.solution().u0();
}

int main(int argc, char** argv) {
  // The data, built in memory as in example 01.
  const lbmpc::Problem problem = lbmpc::quadrotor::problem(5);
  lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
  lbmpc::quadrotor::set_constant_oracle(step);
  step.x_hat = lbmpc::quadrotor::hover_state(-2.0);
  step.set_constant_reference(lbmpc::quadrotor::hover_state(-1.0));

  // 1. Write both files into DIR, or into a fresh temporary directory removed at the end.
  const bool keep = argc > 1;
  const fs::path dir = keep ? fs::path(argv[1])
                            : fs::temp_directory_path() / ("lbmpc_example_03_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_file(dir / "problem.json", lbmpc::problem_to_json(problem));
  write_file(dir / "step.json", lbmpc::step_to_json(step));
  std::printf("wrote %s and step.json\n", (dir / "problem.json").string().c_str());

  // 2. Read them back. The step reader needs the dimensions, which come from the problem.
  //    Both readers validate and throw lbmpc::InputError naming the file and field on bad input.
  const lbmpc::Problem read_problem = lbmpc::read_problem_file((dir / "problem.json").string());
  const lbmpc::StepData read_step = lbmpc::read_step_file((dir / "step.json").string(), read_problem.dims);
  if (!keep) fs::remove_all(dir);

  // 3. Solve the QP from the files, and the one in memory for comparison.
  const Eigen::VectorXd u0 = solve(read_problem, read_step);
  const Eigen::VectorXd u0_memory = solve(problem, step);
  if (u0.size() == 0 || u0_memory.size() == 0) {
    std::printf("FAILED: the solve did not solve\n");
    return 1;
  }
  std::printf("u0 = [%.12f, %.12f, %.12f]\n", u0(0), u0(1), u0(2));
  const double difference = (u0 - u0_memory).cwiseAbs().maxCoeff();
  std::printf("max |u0 (files) - u0 (memory)| = %.3e\n", difference);
  if (difference > 1e-12) {
    std::printf("FAILED: the files changed the answer\n");
    return 1;
  }
  return 0;
}
