#pragma once
// Conversions between Octave/MATLAB arrays and the library's types, for the MEX gateway
// (docs/matlab.md). Readers throw BadInput with one line naming the field, MATLAB-style with
// 1-based indices ("problem.stages(2).Fx: expected 20x10, got 20x9"); they never call
// mexErrMsgIdAndTxt themselves, so no C++ object is skipped by its longjmp (gateway.cpp).
#include <mex.h>

#include <Eigen/Dense>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "lbmpc/problem.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/solver.hpp"
#include "lbmpc/status.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::matlab {

/// Bad input from the caller; the gateway raises it as the MATLAB error `lbmpc:badInput`.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A message of the C++ library with its 0-based indices made 1-based MATLAB ones:
/// "stages[2].Fx" -> "stages(3).Fx", "A[1][0]" -> "A(2,1)".
std::string with_matlab_indices(const std::string& message);

// ---- reading arrays (each names `where` in its error) ----
/// The field `name` of a scalar struct, or nullptr when it has none.
const mxArray* optional_field(const mxArray* s, const char* name);
/// The field `name` of a scalar struct; BadInput "where: missing field 'name'" when absent.
const mxArray* required_field(const mxArray* s, const char* name, const std::string& where);
/// `a` must be a 1x1 struct whose fields are all in `known` (a misspelt field is an error).
void check_struct(const mxArray* a, const std::string& where, std::initializer_list<const char*> known);
/// A real, full, finite double matrix of that shape (rows, cols < 0: any). A 0x0 [] is accepted
/// for a shape with no rows or no columns.
Eigen::MatrixXd read_matrix(const mxArray* a, const std::string& where, long rows, long cols);
/// A vector of `size` entries (< 0: any), given as a row or a column.
Eigen::VectorXd read_vector(const mxArray* a, const std::string& where, long size);
/// Copies a real finite double array of exactly out's shape into `out` (no allocation). A vector
/// target also takes a row.
void copy_into(const mxArray* a, const std::string& where, Eigen::Ref<Eigen::MatrixXd> out);
/// A finite real scalar.
double read_scalar(const mxArray* a, const std::string& where);
/// An integer-valued scalar in [lo, hi].
int read_int(const mxArray* a, const std::string& where, int lo, int hi);
/// A logical or numeric scalar (nonzero: true).
bool read_bool(const mxArray* a, const std::string& where);
/// A character row vector (or, in MATLAB, a string scalar).
std::string read_string(const mxArray* a, const std::string& where);
/// Whether `a` is text: a char array, or a MATLAB string scalar.
bool is_text(const mxArray* a);

// ---- writing arrays ----
mxArray* to_array(const Eigen::MatrixXd& x);
mxArray* to_array(double x);
mxArray* to_array(const std::string& text);
/// A 1x1 struct with these fields, all set to [] until filled.
mxArray* new_struct(std::initializer_list<const char*> fields);

// ---- the library's types ----
/// A problem struct (the JSON problem's fields, matrices as matrices; docs/matlab.md). Validated.
Problem problem_from_struct(const mxArray* s);
/// The struct `problem_from_struct` reads (every stage written out).
mxArray* problem_to_struct(const Problem& problem);
/// A dims struct (n, m, N, lx, lu, lt, j) for the `.bin` reader: uniform lx, lu.
Dimensions bin_dimensions_from_struct(const mxArray* s);
/// Writes the step struct into `step` (already sized for `dims`), allocating nothing: x_hat is
/// required; L, M, t are zero and ustar the default when absent; xstar/ustar are one column (the
/// same for every stage) or N columns.
void step_from_struct(const mxArray* s, const Dimensions& dims, StepData& step);
/// The struct `step_from_struct` reads (xstar with N columns; ustar only when given).
mxArray* step_to_struct(const StepData& step);
/// The result of `solve`: status, u0, c, u, theta, xt, xb, objective, iterations, solve_time_us,
/// residuals and (auto) the path that answered, or "" for the other solvers.
mxArray* solve_result(const Solution& solution, const SolveInfo& info, const std::string& path);
/// Solver options from name-value pairs or one struct (solver, precision, warm_start,
/// max_iterations, eps, time_limit_us, auto_constrained, unconstrained_first, hot_start, batch_start), as the
/// CLI's flags of the same names. `count` arguments starting at `args`.
SolverOptions solver_options(int count, const mxArray* const* args, const std::string& where);
/// Whether `name` is one of those options.
bool is_solver_option(const std::string& name);
/// Their names, comma-separated, for messages.
std::string solver_option_names();

// ---- generic JSON (the design spec in, the design report out) ----
/// A struct/cell/array as JSON: struct -> object, struct array and cell -> array, char -> string,
/// logical scalar -> bool, numeric scalar -> number, column -> flat array, row or matrix -> array
/// of rows, [] -> []. NaN is rejected, and Inf too except -Inf in a field `lower` and Inf in
/// `upper`, which become null (no bound). Messages name `where`.
nlohmann::json json_from_array(const mxArray* a, const std::string& where);
/// JSON as arrays: object -> struct, array of numbers -> column, array of equal-length rows of
/// numbers -> matrix, any other array -> cell, null -> [].
mxArray* array_from_json(const nlohmann::json& value);

}  // namespace lbmpc::matlab
