#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lbmpc/io.hpp"

namespace lbmpc::cli {

Action add_convert(CLI::App& app) {
  struct Options {
    std::string bin, out;
    int n = 0, m = 0, N = 0, lx = 0, lu = 0, lt = 0, j = 1;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--bin", o->bin, "original .bin file")->required();
  app.add_option("--n", o->n, "state dimension")->required();
  app.add_option("--m", o->m, "input dimension")->required();
  app.add_option("--N", o->N, "horizon")->required();
  app.add_option("--lx", o->lx, "state constraint rows per stage")->required();
  app.add_option("--lu", o->lu, "input constraint rows per stage")->required();
  app.add_option("--lt", o->lt, "terminal set rows")->required();
  app.add_option("--j", o->j, "stage of the terminal set (1 <= j <= N)");
  app.add_option("-o,--output", o->out, "output JSON problem file (default: stdout)");
  return [o]() {
    const Dimensions dims = Dimensions::uniform(o->n, o->m, o->N, o->lx, o->lu, o->lt, o->j);
    const Problem problem = read_bin_problem(o->bin, dims);
    const std::string text = problem_to_json(problem);
    if (o->out.empty()) {
      std::cout << text;
      return kExitOk;
    }
    std::ofstream f(o->out, std::ios::binary);
    if (!(f << text)) throw InputError(o->out + ": cannot write");
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
