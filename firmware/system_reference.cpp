// Host side of the bare-metal test of a designed system (docs/embedded.md, "Any designed system
// on board"): `lbmpc_firmware_reference system SYSTEM.json PROBLEM.json REFERENCE.hpp [STEPS [REACH]]`
// reads a system file (docs/systems.md), designs its problem as every `--system` run does
// (lbmpc::system_problem) and writes
//   - the problem file (scripts/export_header.py or `lbmpc export` turn it into the firmware's
//     float header), and
//   - a header with the loops' data (firmware::SystemLoopData: initial state, references, learned
//     entries) and the u0 of every step of the loops of system_loops.hpp (STEPS each, default
//     300), solved in double on the host: the values the firmware's float solves must match (and
//     the targets loop's last state, which the example controller must reach).
// REACH (default 1) scales every target's distance from the initial state: a system whose own
// references never make a row active on the nominal model (the mass chain's: inputs up to 0.98 N
// of 1 N over its 1500 steps) gets reference changes that do.
// Before writing, it checks that system_loops.hpp flies the library's loop: the u0 of both loops
// equal lbmpc::fly_system's to 1e-9 (the system's reference loop on the nominal plant, as
// `lbmpc scenario --system` flies it; the varying loop with an lbmpc::Oracle that moves the
// entries as system_loops.hpp says), and that the targets loop makes some row active. Any
// disagreement is an error (exit status 1).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "lbmpc/io.hpp"
#include "lbmpc/sim/system.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "system_loops.hpp"

namespace {

using firmware::SystemLoop;
using firmware::SystemLoopData;

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "lbmpc_firmware_reference system: " << message << "\n";
  std::exit(1);
}

// SystemLoopData's arrays, owned.
struct LoopArrays {
  std::vector<double> x0, targets, lower, upper, prior;
  std::vector<int> run_starts, entry, row, col;
  SystemLoopData view(int n, int m, int steps) const {
    return {n,           m,           steps,       x0.data(),    static_cast<int>(run_starts.size()),
            run_starts.data(), targets.data(), static_cast<int>(entry.size()), entry.data(), row.data(),
            col.data(),  lower.data(), upper.data(), prior.data()};
  }
};

// The system's loop data for `steps` steps: its references as runs of one target, its learned
// entries with the constant oracle's values.
LoopArrays loop_arrays(const lbmpc::SystemSpec& system, const lbmpc::Problem& problem, int steps) {
  LoopArrays a;
  a.x0.assign(system.x0.data(), system.x0.data() + system.x0.size());
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd target = lbmpc::system_reference(system, k);
    const int n = static_cast<int>(target.size());
    if (k > 0 && Eigen::Map<const Eigen::VectorXd>(a.targets.data() + a.targets.size() - n, n) == target) continue;
    a.run_starts.push_back(k);
    a.targets.insert(a.targets.end(), target.data(), target.data() + n);
  }
  const std::unique_ptr<lbmpc::Oracle> oracle = lbmpc::make_system_oracle(system, problem);
  const lbmpc::ParameterStructure& structure = oracle->structure();
  for (int i = 0; i < structure.size(); ++i) {
    const lbmpc::LearnedParameter& p = structure.parameters[static_cast<std::size_t>(i)];
    a.entry.push_back(static_cast<int>(p.kind == lbmpc::ParameterKind::A   ? firmware::Entry::L
                                       : p.kind == lbmpc::ParameterKind::B ? firmware::Entry::M
                                                                           : firmware::Entry::t));
    a.row.push_back(p.row);
    a.col.push_back(p.kind == lbmpc::ParameterKind::Offset ? 0 : p.col);
    a.lower.push_back(p.lower);
    a.upper.push_back(p.upper);
    a.prior.push_back(oracle->estimate()(i));
  }
  return a;
}

// Rows of the step's answer that hold with equality (to 1e-6): input and state rows of the stages.
int active_rows(const lbmpc::Problem& problem, const lbmpc::Solution& solution) {
  int active = 0;
  for (int i = 0; i < problem.dims.N; ++i) {
    const lbmpc::StageConstraints& st = problem.stages[static_cast<std::size_t>(i)];
    active += ((st.Fu * solution.u.col(i) - st.fu).array() >= -1e-6 * (1 + st.fu.array().abs())).count();
    active += ((st.Fx * solution.xb.col(i) - st.fx).array() >= -1e-6 * (1 + st.fx.array().abs())).count();
  }
  return active;
}

struct Flown {
  std::vector<Eigen::VectorXd> u0;
  int active_steps = 0;       // steps whose answer has an active row
  std::vector<double> final;  // the state after the last step
};

// The u0 of every step of `loop`, flown as system_loops.hpp says with the double interior point.
Flown fly(const lbmpc::Problem& problem, const SystemLoopData& d, SystemLoop loop) {
  lbmpc::SparseIpmSolver solver;
  if (lbmpc::Error e = solver.setup(problem); !e.ok()) fail("setup: " + e.message);
  lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
  std::vector<double> x(d.x0, d.x0 + d.n);
  Flown flown;
  for (int k = 0; k < d.steps; ++k) {
    firmware::system_oracle(d, loop, k, step.L.data(), step.M.data(), step.t.data());
    step.x_hat = Eigen::Map<const Eigen::VectorXd>(x.data(), d.n);
    step.set_constant_reference(Eigen::Map<const Eigen::VectorXd>(firmware::system_target(d, k), d.n));
    if (lbmpc::Error e = solver.update(step); !e.ok()) fail("update: " + e.message);
    if (solver.solve() != lbmpc::SolveStatus::Solved)
      fail(std::string(firmware::system_loop_name(loop)) + ": step " + std::to_string(k) + " not solved");
    const Eigen::VectorXd u = solver.solution().u.col(0);
    flown.u0.push_back(u);
    flown.active_steps += active_rows(problem, solver.solution()) > 0;
    firmware::system_advance(d.n, d.m, problem.A.data(), problem.B.data(), problem.s.data(), u.data(), x.data());
  }
  flown.final = x;
  return flown;
}

// The varying oracle of system_loops.hpp as an lbmpc::Oracle: the library's loop observes before
// every step but the first, so after k observations the estimate is step k's.
class VaryingOracle final : public lbmpc::Oracle {
 public:
  VaryingOracle(const lbmpc::SystemSpec& system, const lbmpc::Problem& problem, const SystemLoopData& d)
      : Oracle(lbmpc::make_system_oracle(system, problem)->structure(), problem.A, problem.B, problem.s), d_(d) {
    set(0);
  }
  void reset() override { set(0); }
  void observe(const lbmpc::Transition&) override { set(k_ + 1); }
  [[nodiscard]] std::string name() const override { return "varying"; }

 private:
  void set(int k) {
    k_ = k;
    for (int i = 0; i < d_.parameters; ++i) estimate_(i) = firmware::system_entry(d_, SystemLoop::TargetsVarying, i, k);
  }
  const SystemLoopData& d_;
  int k_ = 0;
};

// The loop against lbmpc::fly_system on the same system, problem and oracle.
void check_against_library(const lbmpc::SystemSpec& reference_loop, const lbmpc::Problem& problem,
                           const SystemLoopData& d, SystemLoop loop, const Flown& flown) {
  lbmpc::SystemSpec system = reference_loop;
  system.steps = d.steps;
  lbmpc::SystemFlightSettings settings;
  settings.solver.kind = lbmpc::SolverKind::SparseIpm;
  settings.problem = &problem;
  VaryingOracle varying(system, problem, d);
  if (loop == SystemLoop::TargetsVarying) {
    settings.oracle = &varying;
    system.learning = true;  // a user's oracle is asked to observe only when learning is on
  }
  const lbmpc::SystemFlight flight = lbmpc::fly_system(system, settings);
  double largest = 0;
  for (int k = 0; k < d.steps; ++k)
    largest = std::max(largest, (flight.log.u.col(k) - flown.u0[static_cast<std::size_t>(k)]).cwiseAbs().maxCoeff());
  if (flight.log.failures != 0 || !(largest <= 1e-9))
    fail(std::string("system_loops.hpp: loop ") + firmware::system_loop_name(loop) +
         " differs from lbmpc::fly_system by " + std::to_string(largest) + " (" +
         std::to_string(flight.log.failures) + " failures)");
}

// Every target of the system's references moved to x0 + reach (target - x0), in the file's spec,
// so that the library's loop flies the same references.
void reach_further(lbmpc::SystemSpec& system, double reach) {
  lbmpc::ReferenceSpec& r = system.references;
  const Eigen::VectorXd& x0 = system.x0;
  const auto further = [&](Eigen::VectorXd& target) { target = x0 + reach * (target - x0); };
  if (r.target.size() > 0) further(r.target);
  for (Eigen::VectorXd& target : r.targets) further(target);
  if (r.lower.size() > 0) {
    further(r.lower);
    further(r.upper);
  }
}

std::string literal(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}
template <class T>
std::string list(const std::vector<T>& values) {
  std::string text;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) text += ", ";
    if constexpr (std::is_same_v<T, double>)
      text += literal(values[i]);
    else
      text += std::to_string(values[i]);
  }
  return text;
}
// `inline constexpr TYPE name[size] = {...};`, or a null pointer for no values (a zero-size array
// is not C++).
template <class T>
std::string array(const char* type, const std::string& name, const std::vector<T>& values) {
  if (values.empty()) return std::string("inline constexpr const ") + type + "* " + name + " = nullptr;\n";
  return std::string("inline constexpr ") + type + " " + name + "[" + std::to_string(values.size()) + "] = {" +
         list(values) + "};\n";
}

}  // namespace

int system_reference_main(int argc, char** argv) {
  if (argc < 4 || argc > 6)
    fail("usage: lbmpc_firmware_reference system SYSTEM.json PROBLEM.json REFERENCE.hpp [STEPS [REACH]]");
  const int steps = argc >= 5 ? std::atoi(argv[4]) : 300;
  if (steps < 1 || steps > 100000) fail(std::string("STEPS: must be in 1..100000, got ") + argv[4]);
  const double reach = argc == 6 ? std::atof(argv[5]) : 1.0;
  if (!(reach > 0 && reach <= 100)) fail(std::string("REACH: must be in (0, 100], got ") + argv[5]);
  lbmpc::SystemSpec system;
  lbmpc::Problem problem;
  try {
    system = lbmpc::read_system_file(argv[1]);
    // the reference loop of `lbmpc scenario --system`: the nominal plant, the oracle at its priors
    lbmpc::use_nominal_plant(system);
    system.learning = false;
    if (system.oracle != lbmpc::OracleKind::None) system.oracle = lbmpc::OracleKind::Constant;
    reach_further(system, reach);
    problem = lbmpc::system_problem(system);
  } catch (const lbmpc::InputError& e) {
    fail(e.what());
  }
  const int n = problem.dims.n, m = problem.dims.m;
  if (n > firmware::kMaxSize || m > firmware::kMaxSize)
    fail("n = " + std::to_string(n) + ", m = " + std::to_string(m) + ": system_loops.hpp holds at most " +
         std::to_string(firmware::kMaxSize));
  std::ofstream problem_file(argv[2]);
  problem_file << lbmpc::problem_to_json(problem);
  problem_file.close();
  if (!problem_file) fail(std::string(argv[2]) + ": cannot write");

  const LoopArrays arrays = loop_arrays(system, problem, steps);
  const SystemLoopData d = arrays.view(n, m, steps);
  std::string tables, names;
  for (SystemLoop loop : firmware::kSystemLoops) {
    const Flown flown = fly(problem, d, loop);
    check_against_library(system, problem, d, loop, flown);
    if (loop == SystemLoop::Targets && flown.active_steps == 0)
      fail("the targets loop never makes a row active: fly more steps (STEPS) or pick other targets");
    std::cerr << "lbmpc_firmware_reference system: " << firmware::system_loop_name(loop) << ": " << steps
              << " steps, a row active at " << flown.active_steps << "\n";
    std::vector<double> u0;
    for (const Eigen::VectorXd& u : flown.u0) u0.insert(u0.end(), u.data(), u.data() + m);
    std::string name = std::string(firmware::system_loop_name(loop)) + "_u0";
    std::replace(name.begin(), name.end(), '-', '_');
    tables += array("double", name, u0);
    if (loop == SystemLoop::Targets) tables += array("double", "targets_final_x", flown.final);  // system_example.cpp
    names += (names.empty() ? "" : ", ") + name;
  }

  std::ofstream out(argv[3]);
  out << "// Generated by lbmpc_firmware_reference system (firmware/system_reference.cpp) from " << argv[1]
      << ": do not edit.\n"
      << "// The loops of system_loops.hpp (" << steps << " steps each) and the u0 of every step, solved in double on "
      << "the host.\n"
      << "#pragma once\n#include \"system_loops.hpp\"\n\nnamespace system_reference {\n\n"
      << "inline constexpr const char* name = \"" << (system.name.empty() ? "system" : system.name) << "\";\n"
      << "inline constexpr double reach = " << literal(reach) << ";  // of the targets from x0\n"
      << array("double", "x0", arrays.x0) << array("int", "run_starts", arrays.run_starts)
      << array("double", "targets", arrays.targets) << array("int", "entry", arrays.entry)
      << array("int", "row", arrays.row) << array("int", "col", arrays.col) << array("double", "lower", arrays.lower)
      << array("double", "upper", arrays.upper) << array("double", "prior", arrays.prior)
      << "inline constexpr firmware::SystemLoopData loop = {" << n << ", " << m << ", " << steps << ", x0, "
      << arrays.run_starts.size() << ", run_starts, targets, " << arrays.entry.size()
      << ", entry, row, col, lower, upper, prior};\n"
      << tables << "inline constexpr const double* u0[" << firmware::kSystemLoopCount << "] = {" << names << "};\n"
      << "\n}  // namespace system_reference\n";
  out.close();
  if (!out) fail(std::string(argv[3]) + ": cannot write");
  return 0;
}
