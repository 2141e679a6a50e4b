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
    std::string spec, out;
    int N = 0;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("spec", o->spec, "design spec (JSON, docs/design.md)")->required();
  app.add_option("-o,--output", o->out, "output JSON problem file (default: stdout)");
  app.add_option("--N", o->N, "horizon (default: the spec's \"horizon\")")->check(CLI::Range(1, 100000));
  app.add_flag("-q,--quiet", o->quiet, "no summary on stderr");
  return [o]() {
    const design::DesignSpec spec = design::read_design_spec_file(o->spec);
    design::DesignReport report;
    const Problem problem = design::design_problem(spec, o->N, &report);
    const std::string text = problem_to_json(problem);
    if (o->out.empty()) {
      std::cout << text;
    } else {
      std::ofstream f(o->out, std::ios::binary);
      if (!(f << text)) throw InputError(o->out + ": cannot write");
    }
    if (!o->quiet) std::cerr << report.summary();
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
