// The extension module lbmpc._lbmpc; `import lbmpc` re-exports it (python/lbmpc/__init__.py).
#include "bindings.hpp"

namespace lbmpc::python {

void raise_if_error(const Error& error) {
  if (error.ok()) return;
  if (error.code == ErrorCode::NotSetUp) throw std::runtime_error(error.message);
  throw py::value_error(error.message);
}

}  // namespace lbmpc::python

PYBIND11_MODULE(_lbmpc, m) {
  namespace py = pybind11;
  m.doc() = "lbmpc: learning-based model predictive control (QP-LBMPC) solvers, files and tools";
  // Readers throw InputError (bad files, bad data): a ValueError in Python.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lbmpc::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  lbmpc::python::bind_problem(m);
  lbmpc::python::bind_solvers(m);
  lbmpc::python::bind_tools(m);
  lbmpc::python::bind_system(m);
}
