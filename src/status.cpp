#include "lbmpc/status.hpp"

#include <array>
#include <utility>

namespace lbmpc {
namespace {
constexpr std::array<std::pair<SolveStatus, std::string_view>, 6> kNames{{
    {SolveStatus::NotRun, "not_run"},
    {SolveStatus::Solved, "solved"},
    {SolveStatus::MaxIterations, "max_iterations"},
    {SolveStatus::PrimalInfeasible, "primal_infeasible"},
    {SolveStatus::TimeLimit, "time_limit"},
    {SolveStatus::NumericalFailure, "numerical_failure"},
}};
}  // namespace

std::string_view to_string(SolveStatus status) {
  for (const auto& [value, name] : kNames)
    if (value == status) return name;
  return "unknown";
}

std::optional<SolveStatus> solve_status_from_string(std::string_view name) {
  for (const auto& [value, text] : kNames)
    if (text == name) return value;
  return std::nullopt;
}

}  // namespace lbmpc
