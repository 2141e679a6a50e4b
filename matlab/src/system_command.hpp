#pragma once
// lbmpc_mex('simulate', system, name, value, ...): a system file's closed loop (docs/systems.md).
#include <mex.h>

namespace lbmpc::matlab {

/// `count` arguments after the command: the system (a file's path or a struct of the file's
/// contents) and name-value options. Throws BadInput naming the option or the system's field.
mxArray* run_simulate_command(int count, const mxArray* const* args);

}  // namespace lbmpc::matlab
