// lbmpc: command-line front end (docs/cli.md).
#include <exception>
#include <new>
#include <iostream>
#include <map>
#include <string>

#include "commands.hpp"
#include "lbmpc/error.hpp"

int main(int argc, char** argv) {
  using namespace lbmpc::cli;
  CLI::App app{"lbmpc - learning-based MPC: solve QP-LBMPC problems, design them, simulate the closed loop with learning, benchmark and choose solvers"};
  app.require_subcommand(1);
  struct Command {
    const char* name;
    const char* description;
    Action (*add)(CLI::App&);
  };
  static constexpr Command kCommands[] = {
      {"solve", "Solve one problem + step and print the solution as JSON", add_solve},
      {"convert", "Convert an original LBmpcIPM .bin file to a JSON problem file", add_convert},
      {"design", "Design a problem (K, Qtf, terminal set) from a model and limits", add_design},
      {"export", "Write a problem (or a design spec, a system file) as a C++ header for a board", add_export},
      {"scenario", "Run a reference closed loop on the built-in quadrotor", add_scenario},
      {"simulate", "Fly the paper's experiments on a simulated quadrotor, with learning (CSV, plots)", add_simulate},
      {"plot", "Plot the output directory of lbmpc simulate", add_plot},
      {"bench", "Benchmark solvers over horizons on a reference closed loop (results, tables, plots)", add_bench},
      {"tune", "Benchmark every solver on your problem and say which is fastest", add_tune},
      {"soak", "Long randomised closed loop with noise and fallbacks (reliability)", add_soak},
  };
  // The campaign runner is Python (Dask): its own parser takes every argument.
  if (argc >= 2 && std::string(argv[1]) == "campaign") return run_campaign(argc, argv);
  std::map<const CLI::App*, Action> actions;
  std::string names;
  bool known = argc < 2 || argv[1][0] == '-';
  for (const Command& c : kCommands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    actions[sub] = c.add(*sub);
    names += std::string(names.empty() ? "" : ", ") + c.name;
    known = known || std::string(argv[1]) == c.name;
  }
  names += ", campaign";
  app.add_subcommand("campaign", "Fly many simulated closed loops on a Dask cluster: one table, a summary, plots "
                                 "(lbmpc campaign --help)")
      ->allow_extras()
      ->prefix_command();
  // CLI11 would answer an unknown command with "A subcommand is required"; name it instead.
  if (!known) {
    std::cerr << "lbmpc: unknown command '" << argv[1] << "' (commands: " << names << ")\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "lbmpc: " << e.what() << "\n";
    return kExitBadInput;
  }
  for (const auto& [sub, action] : actions) {
    if (!sub->parsed()) continue;
    try {
      return action();
    } catch (const std::bad_alloc&) {
      std::cerr << "lbmpc " << sub->get_name() << ": out of memory: the problem is too large for this machine\n";
      return kExitBadInput;
    } catch (const lbmpc::InputError& e) {
      std::cerr << "lbmpc " << sub->get_name() << ": " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "lbmpc " << sub->get_name() << ": internal error: " << e.what() << "\n";
      return kExitInternal;
    }
  }
  return kExitBadInput;
}
