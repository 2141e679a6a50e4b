#pragma once
// Shared declarations of the Python bindings: each bind_* file registers one group of names.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl_bind.h>

#include "lbmpc/error.hpp"
#include "lbmpc/problem.hpp"

PYBIND11_MAKE_OPAQUE(std::vector<lbmpc::StageConstraints>)

namespace lbmpc::python {

namespace py = pybind11;

/// Raises the Python exception for a failed Error: ValueError for bad data or settings,
/// RuntimeError for misuse (a solver used before setup).
void raise_if_error(const Error& error);

void bind_problem(py::module_& m);
void bind_solvers(py::module_& m);
void bind_tools(py::module_& m);
void bind_system(py::module_& m);

}  // namespace lbmpc::python
