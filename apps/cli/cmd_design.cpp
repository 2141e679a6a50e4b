#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lbmpc/design/design.hpp"
#include "lbmpc/io.hpp"

namespace lbmpc::cli {

Action add_design(CLI::App& app) {
  struct Options {
    std::string spec, out, report;
    int N = 0;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("spec", o->spec, "design spec (JSON, docs/design.md)")->required();
  app.add_option("-o,--output", o->out, "output JSON problem file (default: stdout)");
  app.add_option("--N", o->N, "horizon (default: the spec's \"horizon\")")->check(CLI::Range(1, 100000));
  app.add_option("--report", o->report,
                 "also write the design report (JSON: invariant yes/no, worst violation, terminal law) to this file");
  app.add_flag("-q,--quiet", o->quiet, "no summary on stderr");
  return [o]() {
    const design::DesignSpec spec = design::read_design_spec_file(o->spec);
    design::DesignReport report;
    const Problem problem = design::design_problem(spec, o->N, &report);
    const std::string report_json = design::design_report_to_json(report);
    const std::string text = problem_to_json(problem, report_json);
    if (o->out.empty()) {
      std::cout << text;
    } else {
      std::ofstream f(o->out, std::ios::binary);
      if (!(f << text)) throw InputError(o->out + ": cannot write");
    }
    if (!o->report.empty()) {
      std::ofstream f(o->report, std::ios::binary);
      if (!(f << report_json << '\n')) throw InputError(o->report + ": cannot write");
    }
    // The warning of a set without guarantee is printed even with --quiet.
    if (!o->quiet)
      std::cerr << report.summary();
    else if (!report.guarantee.holds)
      std::cerr << "warning: the terminal set gives no guarantee (lbmpc design without --quiet says why)\n";
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
