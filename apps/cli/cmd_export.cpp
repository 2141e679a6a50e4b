// `lbmpc export FILE -o HEADER`: a problem as the firmware's C++ header (docs/cli.md,
// docs/embedded.md "Any designed system on board"). FILE is a problem file, or a design spec or
// a system file, designed first as `lbmpc design` and `--system` runs do.
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "lbmpc/design/design.hpp"
#include "lbmpc/design/spec.hpp"
#include "lbmpc/embedded_header.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/sim/system.hpp"

namespace lbmpc::cli {
namespace {

// The file's "format" (empty when it is not a JSON object with one: the problem reader then says
// what is wrong with it).
std::string format_of(const std::string& text) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (!doc.is_object()) return "";
  const auto f = doc.find("format");
  return f != doc.end() && f->is_string() ? f->get<std::string>() : "";
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Action add_export(CLI::App& app) {
  struct Options {
    std::string input, out, name_space, scalar = "double";
    int N = 0;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("file", o->input,
                 "problem file (JSON, docs/file-formats.md), design spec (designed first, as lbmpc design) or "
                 "system file (its problem: docs/systems.md)")
      ->required();
  app.add_option("-o,--output", o->out, "header to write (default: stdout)");
  app.add_option("--namespace", o->name_space,
                 "C++ namespace of the generated names (default: the file's name up to its first '.')");
  app.add_option("--scalar", o->scalar, "type of the arrays: double (default) or float")
      ->check(CLI::IsMember({"double", "float"}));
  app.add_option("--N", o->N, "horizon of a design spec or system file (default: theirs)")
      ->check(CLI::Range(1, 100000));
  app.add_flag("-q,--quiet", o->quiet, "no summary on stderr");
  return [o]() {
    if (ends_with(o->input, ".bin"))
      throw InputError(o->input + ": a .bin file does not hold its sizes: convert it first (lbmpc convert --bin " +
                       o->input + " --n ... -o problem.json)");
    const std::string format = format_of(read_text_file(o->input));
    Problem problem;
    if (format == "lbmpc-design") {
      design::DesignReport report;
      problem = design::design_problem(design::read_design_spec_file(o->input), o->N, &report);
      if (!report.guarantee.holds)
        std::cerr << "warning: the terminal set gives no guarantee (lbmpc design " << o->input << " says why)\n";
    } else if (format == "lbmpc-system") {
      SystemSpec system = read_system_file(o->input);
      if (o->N > 0) system.N = o->N;
      problem = system_problem(system);
    } else {
      if (o->N > 0)
        throw InputError("--N: " + o->input + " is a problem file, whose horizon is fixed (design it again with --N)");
      problem = read_problem_file(o->input);
    }
    HeaderOptions options;
    options.name_space = o->name_space.empty() ? header_namespace_for(o->input) : o->name_space;
    options.scalar = o->scalar == "float" ? HeaderScalar::Float : HeaderScalar::Double;
    options.source = o->input;
    std::string header;
    try {
      header = problem_to_header(problem, options);
    } catch (const InputError& e) {
      throw InputError("--" + std::string(e.what()));  // "--namespace: not a C++ identifier: ..."
    }
    if (o->out.empty()) {
      std::cout << header;
    } else {
      std::ofstream f(o->out, std::ios::binary);
      if (!(f << header)) throw InputError(o->out + ": cannot write");
    }
    if (!o->quiet) {
      // The sizes a board's solver is instantiated with (docs/embedded.md, "Into a firmware").
      const Dimensions& d = problem.dims;
      const FixedSizes sizes = fixed_sizes(problem);
      std::cerr << "namespace " << options.name_space << ": n = " << d.n << ", m = " << d.m << ", N = " << d.N
                << ", j = " << d.j << ", lt = " << d.lt << ", soft rows " << sizes.soft_rows
                << "; solver: lbmpc::embedded::FixedAutoSolver<" << o->scalar << ", " << d.n << ", " << d.m << ", "
                << d.N << ", " << sizes.max_lx << ", " << sizes.max_lu << ", " << d.lt
                << (sizes.soft_rows > 0 ? ", " + std::to_string((d.N + 1) * d.m) + ", " + std::to_string(sizes.soft_rows)
                                        : std::string())
                << ">\n";
    }
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
