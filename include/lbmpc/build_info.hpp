#pragma once
/// \file build_info.hpp
/// How this copy of the library was compiled, for benchmark reports.
#include <string_view>

namespace lbmpc {

/// Compiler and flags of the library build.
struct BuildInfo {
  std::string_view compiler;    ///< compiler id and version, e.g. "GNU 12.2.0"
  std::string_view flags;       ///< CMAKE_CXX_FLAGS and the build type's flags (and -march=native)
  std::string_view build_type;  ///< CMAKE_BUILD_TYPE, e.g. "Release"
  std::string_view version;     ///< project version
};

/// The values recorded when the library was configured.
BuildInfo build_info();

}  // namespace lbmpc
