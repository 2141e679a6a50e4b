// Host side of the bare-metal test (docs/embedded.md): writes, for one horizon N,
//   - the built-in quadrotor problem as a problem file (scripts/export_header.py turns it into the
//     firmware's float header), and
//   - a header with the u0 of every step of the loops of loops.hpp, solved in double on the host:
//     the values the firmware's float solves must match.
// Before writing, it checks that loops.hpp flies the library's scenarios: its oracle is
// lbmpc::quadrotor's, and its loops give the same u0 as lbmpc::run_scenario to 1e-9 (hover,
// steps; hover with the varying oracle). Any disagreement is an error (exit status 1).
// With `soft` (the firmware's soft solvers, docs/embedded.md): the quadrotor with its terminal rows
// soft (weight quadrotor::kSoftL1), the loops of kSoftLoops (with the gust), and the checks that the
// soft answers of the three reference loops are the hard ones (1e-9: the exact penalty) and that
// the gust loop turns the hard problem infeasible at some of its states.
//
//   lbmpc_firmware_reference N PROBLEM.json REFERENCE.hpp [soft]
//   lbmpc_firmware_reference system SYSTEM.json PROBLEM.json REFERENCE.hpp [STEPS]   (system_reference.cpp)
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "loops.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace {

using Loop = firmware::Loop;
using Quad = firmware::QuadrotorLoop<double>;

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "lbmpc_firmware_reference: " << message << "\n";
  std::exit(1);
}

// The u0 of every step of `loop`, flown as loops.hpp says with the double interior point (and,
// when `states` is given, every step's data).
std::vector<Eigen::Vector3d> fly(const lbmpc::Problem& problem, Loop loop,
                                 std::vector<lbmpc::StepData>* states = nullptr) {
  lbmpc::SparseIpmSolver solver;
  if (lbmpc::Error e = solver.setup(problem); !e.ok()) fail("setup: " + e.message);
  lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
  double x[Quad::n], target[Quad::n];
  Quad::initial_state(loop, x);
  std::vector<Eigen::Vector3d> u0;
  for (int k = 0; k < firmware::loop_steps(loop); ++k) {
    Quad::disturb(loop, k, x);
    Quad::oracle(Quad::oracle_factor(loop, k), step.L.data(), step.M.data(), step.t.data());
    Quad::target(loop, k, target);
    step.x_hat = Eigen::Map<const Eigen::VectorXd>(x, Quad::n);
    step.set_constant_reference(Eigen::Map<const Eigen::VectorXd>(target, Quad::n));
    if (lbmpc::Error e = solver.update(step); !e.ok()) fail("update: " + e.message);
    if (solver.solve() != lbmpc::SolveStatus::Solved)
      fail(std::string(firmware::loop_name(loop)) + ": step " + std::to_string(k) + " not solved");
    const Eigen::Vector3d u = solver.solution().u.col(0);
    u0.push_back(u);
    if (states) states->push_back(step);
    Quad::advance(problem.A.data(), problem.B.data(), problem.s.data(), u.data(), x);
  }
  return u0;
}

// loops.hpp's oracle against lbmpc::quadrotor's.
void check_oracle() {
  const lbmpc::Problem p = lbmpc::quadrotor::problem(1);
  lbmpc::StepData library = lbmpc::StepData::zeros(p.dims), ours = lbmpc::StepData::zeros(p.dims);
  for (double factor : {1.0, 0.8, 1.17}) {
    lbmpc::quadrotor::set_constant_oracle(library, factor);
    Quad::oracle(factor, ours.L.data(), ours.M.data(), ours.t.data());
    if (library.L != ours.L || library.M != ours.M || library.t != ours.t)
      fail("loops.hpp: the oracle differs from lbmpc::quadrotor::set_constant_oracle");
  }
}

// loops.hpp's loop against the library's scenario of the same name.
void check_against_scenario(int N, Loop loop, const std::vector<Eigen::Vector3d>& u0) {
  lbmpc::ScenarioSettings s;
  s.scenario = loop == Loop::Steps ? lbmpc::Scenario::Steps : lbmpc::Scenario::Hover;
  s.oracle = loop == Loop::HoverVarying ? lbmpc::OracleMode::Varying : lbmpc::OracleMode::Constant;
  s.N = N;
  s.steps = firmware::loop_steps(loop);
  s.solver.kind = lbmpc::SolverKind::SparseIpm;
  const lbmpc::ScenarioResult r = lbmpc::run_scenario(s);
  double largest = 0;
  for (std::size_t k = 0; k < u0.size(); ++k) largest = std::max(largest, (r.u0[k] - u0[k]).cwiseAbs().maxCoeff());
  if (r.failures != 0 || !(largest <= 1e-9))
    fail(std::string("loops.hpp: loop ") + firmware::loop_name(loop) + " differs from the library's scenario by " +
         std::to_string(largest));
}

// The soft variant of the firmware: the terminal rows soft (the gust's infeasibility is theirs;
// softening the 100 state rows as well would take the board's solver past 64 KB of RAM).
lbmpc::Problem soft_problem(int N) {
  lbmpc::Problem p = lbmpc::quadrotor::soft_problem(N);
  for (lbmpc::StageConstraints& st : p.stages) st.soft_x = lbmpc::SoftRows{};
  return p;
}

// The soft answers of the hard loops are the hard ones (the penalty is exact there), and some step
// of the gust loop is infeasible with the rows hard.
void check_soft(const lbmpc::Problem& soft, Loop loop, const std::vector<Eigen::Vector3d>& u0,
                const std::vector<lbmpc::StepData>& steps) {
  if (loop != Loop::Gust) {
    const std::vector<Eigen::Vector3d> hard = fly(soft.hardened(), loop);
    double largest = 0;
    for (std::size_t k = 0; k < u0.size(); ++k) largest = std::max(largest, (hard[k] - u0[k]).cwiseAbs().maxCoeff());
    if (!(largest <= 1e-9))
      fail(std::string("soft: loop ") + firmware::loop_name(loop) + ": the soft answers differ from the hard ones by " +
           std::to_string(largest));
    return;
  }
  lbmpc::SparseIpmSolver hard;
  if (lbmpc::Error e = hard.setup(soft.hardened()); !e.ok()) fail("setup: " + e.message);
  int infeasible = 0;
  for (const lbmpc::StepData& step : steps) {
    (void)hard.update(step);
    infeasible += hard.solve() == lbmpc::SolveStatus::PrimalInfeasible;
  }
  if (infeasible == 0) fail("soft: the gust loop never makes the hard problem infeasible");
  std::cerr << "lbmpc_firmware_reference: the gust loop's hard problem is infeasible at " << infeasible << " of "
            << steps.size() << " steps\n";
}

std::string literal(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

}  // namespace

// Any designed system (system_reference.cpp), in this program so that one host target serves firmware/.
int system_reference_main(int argc, char** argv);

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "system") return system_reference_main(argc - 1, argv + 1);
  const bool soft = argc == 5 && std::string(argv[4]) == "soft";
  if (argc != 4 && !soft) fail("usage: lbmpc_firmware_reference N PROBLEM.json REFERENCE.hpp [soft]");
  const int N = std::atoi(argv[1]);
  if (N < 1 || N > 1000) fail(std::string("N: must be in 1..1000, got ") + argv[1]);
  const lbmpc::Problem problem = soft ? soft_problem(N) : lbmpc::quadrotor::problem(N);
  check_oracle();
  std::ofstream problem_file(argv[2]);
  problem_file << lbmpc::problem_to_json(problem);
  problem_file.close();
  if (!problem_file) fail(std::string(argv[2]) + ": cannot write");

  std::ofstream out(argv[3]);
  const std::string space = "reference_N" + std::to_string(N) + (soft ? "_soft" : "");
  out << "// Generated by lbmpc_firmware_reference (firmware/reference.cpp): do not edit.\n"
      << "// u0 of every step of the loops of loops.hpp at N = " << N << ", solved in double on the host"
      << (soft ? " (the terminal rows soft)" : "") << ".\n"
      << "#pragma once\n\nnamespace " << space << " {\n\n";
  std::string names;  // of the arrays, in the order of the loops (the firmware indexes u0 by Loop)
  int loops = 0;
  for (Loop loop : soft ? std::vector<Loop>(std::begin(firmware::kSoftLoops), std::end(firmware::kSoftLoops))
                        : std::vector<Loop>(std::begin(firmware::kLoops), std::end(firmware::kLoops))) {
    std::vector<lbmpc::StepData> steps;
    const std::vector<Eigen::Vector3d> u0 = fly(problem, loop, &steps);
    if (soft)
      check_soft(problem, loop, u0, steps);
    else
      check_against_scenario(N, loop, u0);
    ++loops;
    std::string name = std::string(firmware::loop_name(loop)) + "_u0";
    std::replace(name.begin(), name.end(), '-', '_');
    names += (names.empty() ? "" : ", ") + name;
    out << "inline constexpr double " << name << "[" << u0.size() * 3 << "] = {";
    for (std::size_t k = 0; k < u0.size(); ++k)
      for (int i = 0; i < 3; ++i) out << (k || i ? ", " : "") << literal(u0[k](i));
    out << "};\n";
  }
  out << "inline constexpr const double* u0[" << loops << "] = {" << names << "};\n"
      << "\n}  // namespace " << space << "\n";
  out.close();
  if (!out) fail(std::string(argv[3]) + ": cannot write");
  return 0;
}
