#include "solver_flags.hpp"

#include <charconv>
#include <cmath>

#include "lbmpc/error.hpp"

namespace lbmpc::cli {

const CLI::Validator kFinite(
    [](std::string& text) -> std::string {
      try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (std::isfinite(v)) return {};
      } catch (const std::exception&) {
        return {};  // not a number at all: the option's own conversion reports it
      }
      return "must be a finite number, got " + text;
    },
    "FINITE");

void add_solver_flags(CLI::App& app, SolverFlags& flags) {
  app.add_option("--warm-start", flags.warm_start,
                 "cold, shifted or previous (default: each solver's; sparse-ipm shifted, dense-active-set previous)")
      ->check(CLI::IsMember({"cold", "shifted", "previous"}));
  app.add_option("--max-iterations", flags.max_iterations, "iteration cap (default: each solver's)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_option("--eps", flags.eps, "tolerances eps_primal = eps_dual (= eps_mu) (default: each solver's)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_option("--time-limit-us", flags.time_limit_us,
                 "wall-clock budget per solve in microseconds, checked every iteration (default: none)")
      ->check(kFinite)->check(CLI::NonNegativeNumber);
  app.add_option("--precision", flags.precision,
                 "arithmetic of sparse-ipm: double, or float with float tolerances (eps 1e-5, eps_mu 1e-7) "
                 "(default: double)")
      ->check(CLI::IsMember({"double", "float"}));
  app.add_option("--auto-constrained", flags.auto_constrained,
                 "auto: the solver for steps with active rows: calibrate (time both, pick per step), sparse-ipm "
                 "or dense-active-set (default: calibrate)")
      ->check(CLI::IsMember({"calibrate", "sparse-ipm", "dense-active-set"}));
  app.add_flag("--no-unconstrained-first", flags.no_unconstrained_first,
               "auto: skip the unconstrained Riccati pass (always run the constrained solver)");
  app.add_flag("--no-hot-start", flags.no_hot_start,
               "auto: start the Riccati active set from an empty working set every step, not from the last "
               "step's shifted one");
  app.add_flag("--no-batch-start", flags.no_batch_start,
               "auto: let the rows violated at the start join the Riccati working set one change at a time, "
               "not all at once");
}

std::string solver_names() {
  std::string names;
  for (SolverKind kind : kAllSolverKinds) names += (names.empty() ? "" : ", ") + std::string(to_string(kind));
  return names;
}

namespace {
std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = list.find(',', begin);
    parts.push_back(list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) return parts;
    begin = comma + 1;
  }
}
}  // namespace

SolverKind parse_solver(const std::string& name) {
  const auto kind = solver_kind_from_string(name);
  if (!kind) throw InputError("--solver: unknown solver '" + name + "' (known: " + solver_names() + ")");
  return *kind;
}

std::vector<SolverKind> parse_solver_list(const std::string& list) {
  if (list == "all") return {std::begin(kAllSolverKinds), std::end(kAllSolverKinds)};
  std::vector<SolverKind> kinds;
  for (const std::string& name : split(list)) {
    const auto kind = solver_kind_from_string(name);
    if (!kind) throw InputError("--solvers: unknown solver '" + name + "' (known: " + solver_names() + ", or all)");
    kinds.push_back(*kind);
  }
  return kinds;
}

std::vector<int> parse_positive_list(const std::string& list, const std::string& field) {
  std::vector<int> values;
  for (const std::string& item : split(list)) {
    int v = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc() || end != item.data() + item.size() || v < 1)
      throw InputError(field + ": '" + item + "' is not an integer >= 1");
    values.push_back(v);
  }
  return values;
}

void add_disturbed_flags(CLI::App& app, unsigned& seed, int& hold, double& disturbance) {
  app.add_option("--seed", seed, "disturbed: seed of the random targets and the plant noise (default 1)");
  app.add_option("--hold", hold, "disturbed: steps between target jumps (default 40)")->check(CLI::Range(1, 100000000));
  app.add_option("--disturbance", disturbance, "disturbed: noise bound as a fraction of the box W of quadrotor.md (default 0.5)")
      ->check(kFinite)->check(CLI::Range(0.0, 1.0));
}

}  // namespace lbmpc::cli
