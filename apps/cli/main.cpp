// lbmpc: command-line front end (docs/cli.md).
#include <algorithm>
#include <exception>
#include <new>
#include <iostream>
#include <map>

#include "commands.hpp"
#include "lbmpc/error.hpp"

int main(int argc, char** argv) {
  using namespace lbmpc::cli;
  CLI::App app{"lbmpc - learning-based MPC: solve QP-LBMPC problems, convert files, run the paper's scenarios, benchmark and choose solvers"};
  app.require_subcommand(1);
  std::map<const CLI::App*, Action> actions;
  CLI::App* solve = app.add_subcommand("solve", "Solve one problem + step and print the solution as JSON");
  actions[solve] = add_solve(*solve);
  CLI::App* convert = app.add_subcommand("convert", "Convert an original LBmpcIPM .bin file to a JSON problem file");
  actions[convert] = add_convert(*convert);
  CLI::App* scenario = app.add_subcommand("scenario", "Run a reference closed loop on the built-in quadrotor");
  actions[scenario] = add_scenario(*scenario);
  CLI::App* bench = app.add_subcommand("bench", "Benchmark solvers over horizons on a reference closed loop (results, tables, plots)");
  actions[bench] = add_bench(*bench);
  CLI::App* tune = app.add_subcommand("tune", "Benchmark every solver on your problem and say which is fastest");
  actions[tune] = add_tune(*tune);
  CLI::App* soak = app.add_subcommand("soak", "Long randomised closed loop with noise and fallbacks (reliability)");
  actions[soak] = add_soak(*soak);
  CLI::App* simulate = app.add_subcommand("simulate", "Fly the paper's experiments on a simulated quadrotor, with learning (CSV, plots)");
  actions[simulate] = add_simulate(*simulate);
  CLI::App* plot = app.add_subcommand("plot", "Plot the output directory of lbmpc simulate");
  actions[plot] = add_plot(*plot);
  CLI::App* design = app.add_subcommand("design", "Design a problem (K, Qtf, terminal set) from a model and limits");
  actions[design] = add_design(*design);
  // CLI11 would answer an unknown command with "A subcommand is required"; name it instead.
  if (argc > 1 && argv[1][0] != '-' && actions.end() == std::find_if(actions.begin(), actions.end(), [&](const auto& a) {
        return a.first->get_name() == argv[1];
      })) {
    std::cerr << "lbmpc: unknown command '" << argv[1] << "' (commands: solve, convert, scenario, bench, tune, soak, simulate, plot, design)\n";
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
