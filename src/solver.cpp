#include "lbmpc/solver.hpp"

#include "lbmpc/auto_solver.hpp"
#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc {

std::string_view to_string(SolverKind kind) {
  switch (kind) {
    case SolverKind::SparseIpm: return "sparse-ipm";
    case SolverKind::DenseActiveSet: return "dense-active-set";
    case SolverKind::Auto: return "auto";
  }
  return "unknown";
}

std::optional<SolverKind> solver_kind_from_string(std::string_view name) {
  for (SolverKind kind : kAllSolverKinds)
    if (to_string(kind) == name) return kind;
  return std::nullopt;
}

Error make_solver(const Problem& problem, const SolverOptions& options, std::unique_ptr<QpSolver>& solver) {
  solver.reset();
  switch (options.kind) {
    case SolverKind::SparseIpm: {
      auto s = std::make_unique<SparseIpmSolver>();
      if (Error e = s->setup(problem, options.ipm, options.ipm_precision); !e.ok()) return e;
      solver = std::move(s);
      return Error::none();
    }
    case SolverKind::DenseActiveSet: {
      auto s = std::make_unique<DenseActiveSetSolver>();
      if (Error e = s->setup(problem, options.active_set); !e.ok()) return e;
      solver = std::move(s);
      return Error::none();
    }
    case SolverKind::Auto: {
      auto s = std::make_unique<AutoSolver>();
      if (Error e = s->setup(problem, options); !e.ok()) return e;
      solver = std::move(s);
      return Error::none();
    }
  }
  return Error::settings("solver: unknown solver kind");
}

}  // namespace lbmpc
