#pragma once
// Typed values of the design-side JSON readers (design/spec.cpp: design specs; sim/system_json.cpp:
// system files): integers in a range, strings, vectors and matrices with the lenient shapes the
// Octave interface writes (a number for a 1 x 1, a flat array for a column). Every failure is an
// InputError whose message starts with the field's JSON path.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "detail/json_fields.hpp"

namespace lbmpc::detail::json_values {

using json_fields::fail;
using json_fields::index_path;
using json_fields::json;
using json_fields::read_number;

inline constexpr std::size_t kMaxSize = 10000;  // states, inputs or rows: a design is small

inline int read_int(const json& v, const std::string& path, int lo, int hi) {
  const double x = read_number(v, path);
  if (std::floor(x) != x) fail(path + ": expected an integer, got " + v.dump());
  if (x < lo || x > hi) fail(path + ": must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + v.dump());
  return static_cast<int>(x);
}

inline std::string read_string(const json& v, const std::string& path) {
  if (!v.is_string()) fail(path + ": expected a string, got " + v.type_name());
  return v.get<std::string>();
}

// size < 0: any size. `null_as` != NaN turns null entries into that value (unbounded bounds).
inline Eigen::VectorXd read_vector(const json& v, const std::string& path, long size,
                            double null_as = std::numeric_limits<double>::quiet_NaN()) {
  if (size <= 1 && (v.is_number() || (v.is_null() && !std::isnan(null_as))))  // n = 1: a number (or null bound)
    return Eigen::VectorXd::Constant(1, v.is_null() ? null_as : read_number(v, path));
  if (v.is_array() && v.size() == 1 && v[0].is_array() && size != 1) return read_vector(v[0], path, size, null_as);  // [[...]]: one row
  if (!v.is_array()) fail(path + ": expected an array of numbers, got " + v.type_name());
  if (v.size() > kMaxSize) fail(path + ": more than " + std::to_string(kMaxSize) + " entries");
  if (size >= 0 && v.size() != static_cast<std::size_t>(size))
    fail(path + ": expected " + std::to_string(size) + " entries, got " + std::to_string(v.size()));
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    x[static_cast<Eigen::Index>(i)] = v[i].is_null() && !std::isnan(null_as) ? null_as : read_number(v[i], index_path(path, i));
  return x;
}

// Row-major list of rows; rows < 0 or cols < 0: any (but all rows equally long).
inline Eigen::MatrixXd read_matrix(const json& v, const std::string& path, long rows, long cols) {
  // A 1 x 1 matrix may be a number, and a matrix with one column a flat array (a column vector),
  // when the known sizes allow it: the Octave interface writes them so (docs/design.md).
  if (v.is_number() && rows <= 1 && cols <= 1) return Eigen::MatrixXd::Constant(1, 1, read_number(v, path));
  if (v.is_array() && !v.empty() && v[0].is_number() && (cols == 1 || (cols < 0 && rows == static_cast<long>(v.size()))))
    return read_vector(v, path, rows);
  if (!v.is_array()) fail(path + ": expected an array of rows, got " + v.type_name());
  if (v.size() > kMaxSize) fail(path + ": more than " + std::to_string(kMaxSize) + " rows");
  if (rows >= 0 && v.size() != static_cast<std::size_t>(rows))
    fail(path + ": expected " + std::to_string(rows) + " rows, got " + std::to_string(v.size()));
  if (v.empty()) return Eigen::MatrixXd(0, std::max(0L, cols));
  std::size_t c = cols >= 0 ? static_cast<std::size_t>(cols) : (v[0].is_array() ? v[0].size() : 0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_array()) fail(index_path(path, i) + ": expected a row (array of numbers), got " + v[i].type_name());
    if (v[i].size() != c)
      fail(path + ": row " + std::to_string(i) + " has " + std::to_string(v[i].size()) + " entries, expected " +
           std::to_string(c));
  }
  if (c > kMaxSize) fail(path + ": more than " + std::to_string(kMaxSize) + " columns");
  Eigen::MatrixXd x(static_cast<Eigen::Index>(v.size()), static_cast<Eigen::Index>(c));
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = 0; j < c; ++j)
      x(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = read_number(v[i][j], index_path(index_path(path, i), j));
  return x;
}

}  // namespace lbmpc::detail::json_values
