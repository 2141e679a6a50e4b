#pragma once
// Field access shared by the JSON readers (io/json_io.cpp: problem and step files;
// design/spec.cpp: design specs). Every failure is an InputError whose message starts with the
// field's JSON path, e.g. "problem.stages[3].Fx: expected an array of rows, got string".
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "lbmpc/error.hpp"

namespace lbmpc::detail::json_fields {

using json = nlohmann::json;

// InputError keeps the message one line of printable ASCII whatever bytes the input quoted.
[[noreturn]] inline void fail(const std::string& message) { throw InputError(message); }

/// "path[i]".
inline std::string index_path(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

/// "path.key" ("key" at the root).
inline std::string child(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

inline const json& require(const json& obj, const char* key, const std::string& path) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(path + ": missing key \"" + key + "\"");
  return *it;
}

/// The member `key`, or nullptr when absent.
inline const json* optional(const json& obj, const char* key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

inline void require_object(const json& v, const std::string& path) {
  if (!v.is_object()) fail(path + ": expected an object, got " + v.type_name());
}

inline void require_array(const json& v, const std::string& path, const char* what) {
  if (!v.is_array()) fail(path + ": expected " + what + ", got " + v.type_name());
}

/// A finite number.
inline double read_number(const json& v, const std::string& path) {
  if (!v.is_number()) fail(path + ": expected a number, got " + v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(path + ": not a finite number");
  return x;
}

}  // namespace lbmpc::detail::json_fields
