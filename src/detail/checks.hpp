#pragma once
// Shape and value checks shared by Problem and StepData validation. Each returns an Error whose
// message starts with the field name, so a user sees exactly what to fix.
#include <Eigen/Dense>
#include <string>

#include "lbmpc/detail/value_checks.hpp"
#include "lbmpc/error.hpp"

namespace lbmpc::detail {

inline std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

template <class Derived>
Error check_finite(const std::string& field, const Eigen::DenseBase<Derived>& x) {
  for (Eigen::Index c = 0; c < x.cols(); ++c)
    for (Eigen::Index r = 0; r < x.rows(); ++r)
      if (!std::isfinite(x(r, c))) {
        const std::string where = x.cols() == 1 ? "[" + std::to_string(r) + "]"
                                                : "[" + std::to_string(r) + "][" + std::to_string(c) + "]";
        return Error::value(field + where + ": not a finite number");
      }
  return Error::none();
}

inline Error check_matrix(const std::string& field, const Eigen::MatrixXd& x, Eigen::Index rows,
                          Eigen::Index cols) {
  if (x.rows() != rows || x.cols() != cols)
    return Error::dimensions(field + ": expected " + shape(rows, cols) + ", got " + shape(x.rows(), x.cols()));
  return check_finite(field, x);
}

inline Error check_vector(const std::string& field, const Eigen::VectorXd& x, Eigen::Index size) {
  if (x.size() != size)
    return Error::dimensions(field + ": expected " + std::to_string(size) + " entries, got " +
                             std::to_string(x.size()));
  return check_finite(field, x);
}

// Symmetric (to a relative tolerance) and positive definite (value_checks.hpp).
inline Error check_spd(const std::string& field, const Eigen::MatrixXd& x, double tolerance) {
  switch (spd_defect(x, tolerance)) {
    case SpdDefect::None: return Error::none();
    case SpdDefect::NotSymmetric: return Error::value(field + ": not symmetric");
    case SpdDefect::NotPositiveDefinite: return Error::value(field + ": not positive definite");
    case SpdDefect::IllConditioned:
      return Error::value(field + ": not positive definite (condition number above 1e16)");
  }
  return Error::none();
}

#define LBMPC_RETURN_IF_ERROR(expr)            \
  do {                                         \
    ::lbmpc::Error lbmpc_error_ = (expr);      \
    if (!lbmpc_error_.ok()) return lbmpc_error_; \
  } while (false)

}  // namespace lbmpc::detail
