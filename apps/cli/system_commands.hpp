#pragma once
// The commands' `--system FILE` runs (docs/systems.md): simulate, scenario, soak, bench and tune
// on the closed loop of a system file instead of the built-in quadrotor.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "lbmpc/sim/system.hpp"
#include "solver_flags.hpp"

namespace lbmpc::cli {

/// The --system option and the system-file overrides every command shares.
struct SystemOptions {
  std::string file;           ///< --system
  double mismatch_scale = 1;  ///< --mismatch-scale (set only when given)
  double noise_scale = 1;     ///< --noise-scale
  double schedule_scale = 1;  ///< --schedule-scale
  CLI::Option* system = nullptr;
  CLI::Option* schedule = nullptr;
  CLI::Option* mismatch = nullptr;
  CLI::Option* noise = nullptr;
  /// Options of the built-in quadrotor's loops that a system run does not take.
  std::vector<CLI::Option*> quadrotor_only;
  [[nodiscard]] bool given() const { return system != nullptr && system->count() > 0; }
};

/// Registers --system, --mismatch-scale, --noise-scale and --schedule-scale on `app`.
void add_system_options(CLI::App& app, SystemOptions& options);
/// Reads the file and applies the overrides; throws InputError naming an option that does not
/// apply to a system run ("--thrust-efficiency: an option of the built-in quadrotor; ...").
SystemSpec load_system(const SystemOptions& options);

/// simulate --system: the file's learning closed loop with `solver`; log_<solver>.csv,
/// summary.json and the plots in `out`.
struct SystemSimulateArgs {
  std::string out, record;
  SolverOptions solver;
  bool json = false, no_plot = false;
};
int simulate_system(const SystemSpec& system, const SystemSimulateArgs& args);

/// scenario --system: the file's references on the nominal model (no mismatch, schedule or
/// noise) with the oracle at its priors and no learning: the system's reference loop.
void make_reference_loop(SystemSpec& system);

}  // namespace lbmpc::cli
