#pragma once
/// \file embedded_header.hpp
/// A problem as a C++ header of constant arrays with `lbmpc::embedded` views over them (views.hpp),
/// for boards without a heap or a file system (docs/embedded.md, "Into a firmware"): what
/// `lbmpc export` writes. `scripts/export_header.py` writes the same bytes for the same problem
/// (tests/cli/test_cli_export.py compares them), so that builds without the host tool (cross
/// builds, tests/embedded) and firmware built with it read one format.
#include <string>

#include "lbmpc/problem.hpp"

namespace lbmpc {

/// The arrays' type in the header.
enum class HeaderScalar { Double, Float };

/// What the header is called and holds beside the problem.
struct HeaderOptions {
  /// C++ namespace of the generated names (identifiers joined by "::"); required.
  std::string name_space;
  HeaderScalar scalar = HeaderScalar::Double;  ///< double, or float (literals with an f suffix)
  /// The file the problem came from: its last path component is named in the header's first line.
  std::string source;
};

/// The sizes of a problem that the fixed-size solvers take as template arguments beside n, m, N
/// and lt (FixedAutoSolver<Scalar, n, m, N, max_lx, max_lu, lt, ...>).
struct FixedSizes {
  int max_lx = 0;     ///< the most Fx rows of a stage
  int max_lu = 0;     ///< the most Fu rows of a stage
  int soft_rows = 0;  ///< soft rows in all (MaxSoft)
};
FixedSizes fixed_sizes(const Problem& problem);

/// The header: in `options.name_space`, the sizes (n, m, N, j, lt; max_lx, max_lu, the largest
/// stage row counts, and soft_rows, the soft rows in all: the fixed-size solvers' template
/// arguments), the arrays (column-major), `stages` and `problem` (ProblemView). Identical stages
/// are written once; soft rows become index and weight arrays of the views' SoftView. Numbers are
/// written in Python's repr form (shortest round trip), so the header is exact in double.
/// Throws InputError naming "namespace" when it is not a C++ identifier path.
std::string problem_to_header(const Problem& problem, const HeaderOptions& options);

/// The default namespace for a file: its name up to the first '.', other characters than
/// letters, digits and '_' replaced by '_', prefixed with '_' when it starts with a digit
/// ("examples/systems/mass_chain.problem.json" -> "mass_chain").
std::string header_namespace_for(const std::string& path);

}  // namespace lbmpc
