#pragma once
// Subcommands of the `lbmpc` tool. Each registers its options on the app and returns the action
// to run when it was chosen; actions return the process exit code.
#include <CLI/CLI.hpp>
#include <functional>

namespace lbmpc::cli {

using Action = std::function<int()>;

Action add_solve(CLI::App& app);
Action add_convert(CLI::App& app);
Action add_scenario(CLI::App& app);
Action add_bench(CLI::App& app);
Action add_tune(CLI::App& app);
Action add_soak(CLI::App& app);
Action add_simulate(CLI::App& app);
Action add_plot(CLI::App& app);
Action add_design(CLI::App& app);
Action add_export(CLI::App& app);
/// `lbmpc campaign ARGS`: execs the Python runner (cmd_campaign.cpp); returns only if it cannot.
int run_campaign(int argc, char** argv);

/// Exit codes: 0 success (including a well-formed problem without a solution, whose status is
/// printed), 1 bad input or usage, 2 internal failure.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitInternal = 2;

}  // namespace lbmpc::cli
