#pragma once
/// \file error.hpp
/// Misuse of the API (bad dimensions, NaN data, non-SPD weights, calls out of order) is reported
/// through `Error`, separately from the outcome of a solve (`SolveStatus`).
#include <stdexcept>
#include <string>

namespace lbmpc {

/// What kind of misuse an `Error` reports.
enum class ErrorCode {
  Ok,                 ///< no error
  InvalidDimensions,  ///< a matrix or vector has the wrong shape, or a count is out of range
  InvalidValue,       ///< NaN/Inf, a non-symmetric or non-positive-definite weight, rank deficiency
  InvalidSettings,    ///< a settings field is out of its documented range
  NotSetUp,           ///< a solver was used before a successful `setup`
};

/// Result of setup/update calls. `ok()` is true when nothing is wrong; otherwise `message` names
/// the offending field (e.g. "stages[3].Fx: expected 20 x 10, got 20 x 9").
struct Error {
  ErrorCode code = ErrorCode::Ok;  ///< kind of error; Ok when none
  std::string message;             ///< one line naming the field; empty when ok

  [[nodiscard]] bool ok() const noexcept { return code == ErrorCode::Ok; }
  static Error none() { return {}; }
  static Error dimensions(std::string msg) { return {ErrorCode::InvalidDimensions, std::move(msg)}; }
  static Error value(std::string msg) { return {ErrorCode::InvalidValue, std::move(msg)}; }
  static Error settings(std::string msg) { return {ErrorCode::InvalidSettings, std::move(msg)}; }
};

/// Thrown by the file readers and by `throw_if_error`; `what()` is the one-line message.
/// Its message is always one line of printable ASCII: control and non-ASCII bytes that came from
/// the input (a key with a newline, binary garbage) are written as \xNN.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message);
};

/// Converts a failed `Error` into an `InputError` exception (for code that prefers exceptions).
void throw_if_error(const Error& error);

}  // namespace lbmpc
