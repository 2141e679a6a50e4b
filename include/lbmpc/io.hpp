#pragma once
/// \file io.hpp
/// Readers and writers of the JSON problem, step and solution files and of the JSONL step records
/// of `--record` (docs/file-formats.md), and a reader of the original LBmpcIPM `.bin` format. Readers throw `InputError` with a one-line
/// message naming the field (and file) on malformed input.
#include <string>
#include <vector>

#include "lbmpc/problem.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/status.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc {

/// Parses a problem from JSON text (`"format": "lbmpc-problem", "version": 1`). Validates it.
Problem problem_from_json(const std::string& text);
/// Serialises a problem (all N stages written out). `metadata_json`, when not empty, is a JSON
/// object stored under "metadata" (e.g. the design report of `lbmpc design`); readers ignore it.
/// Throws InputError when it is not a JSON object.
std::string problem_to_json(const Problem& problem, const std::string& metadata_json = "");
/// Parses a step for the given dimensions. Validates it.
StepData step_from_json(const std::string& text, const Dimensions& dims);
/// Serialises a step (xstar as N vectors; ustar only when `has_ustar`).
std::string step_to_json(const StepData& step);
/// The solution object printed by `lbmpc solve`.
std::string solution_to_json(const Solution& solution, const SolveInfo& info);

/// Reads a whole file; throws InputError naming the path if it cannot.
std::string read_text_file(const std::string& path);
/// Reads a problem file (adds the path to error messages).
Problem read_problem_file(const std::string& path);
/// Reads a step file for the given dimensions.
StepData read_step_file(const std::string& path, const Dimensions& dims);

/// One line of a step record file (JSONL, docs/file-formats.md): the step object of the step file
/// format (x_hat, L, M, t, xstar as N vectors, ustar only when `has_ustar`) plus "k", the step
/// index. No newline; numbers in shortest round-trip form, so reading it back is exact.
std::string step_record_to_json(const StepData& step, int k);
/// Reads a step record file, one step per line (blank lines ignored), for the given dimensions;
/// `k`, when given, receives each record's "k" (its position in the file when a record has none).
/// Throws InputError naming the file, the line and the field on a malformed line, a horizon that is
/// not dims.N (both named) or a file without records.
std::vector<StepData> read_step_records(const std::string& path, const Dimensions& dims,
                                        std::vector<int>* k = nullptr);
/// The horizon a step record file was recorded with: the number of xstar vectors of its first
/// record, so a replay can build the problem before reading the file. Throws InputError (no
/// records, bad first line, or an xstar given once for all stages, which does not tell N).
int recorded_horizon(const std::string& path);

/// Solver settings stored in an original `.bin` file beside the problem data.
struct BinSolverSettings {
  int n_iter = 0;          ///< iteration count of the original solver
  double reg = 0;          ///< regularisation of the original solver
  double reg_Y = 0;        ///< regularisation of the original's Y matrix
  double eps_primal = 0;   ///< original primal tolerance
  double eps_dual = 0;     ///< original dual tolerance
  double eps_mu = 0;       ///< original complementarity tolerance
};

/// Reads the original binary format; the dimensions are not stored in the file, so they are given
/// (uniform lx, lu over the stages). The byte count must match exactly.
Problem read_bin_problem(const std::string& path, const Dimensions& dims,
                         BinSolverSettings* settings = nullptr);
/// The same from the file's bytes already in memory (`source` names it in error messages).
Problem bin_problem_from_bytes(const std::string& bytes, const Dimensions& dims,
                               BinSolverSettings* settings = nullptr,
                               const std::string& source = "<memory>");

}  // namespace lbmpc
