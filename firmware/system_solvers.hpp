#pragma once
// The solvers of the designed system on board (system_main.cpp, system_example.cpp), sized by
// the exported header (generated/system_problem.hpp: `lbmpc export` or scripts/export_header.py
// of the problem that lbmpc_firmware_reference system designed from LBMPC_FIRMWARE_SYSTEM). Each
// core is compiled once, at the solvers' level, in system_ipm_instance.cpp and
// system_auto_instance.cpp; the programs only call them.
#include "lbmpc/embedded/fixed_auto_solver.hpp"
#include "lbmpc/embedded/fixed_ipm_solver.hpp"
#include "system_problem.hpp"

namespace firmware {

namespace sys = system_problem;
using SystemCapacity = lbmpc::detail::Capacity<sys::N, sys::max_lx, sys::max_lu, sys::lt, sys::soft_rows>;
// the most independent rows there can be (FixedAutoSolver's default)
inline constexpr int kSystemWorkingSet = (sys::N + 1) * sys::m;
using SystemIpm =
    lbmpc::embedded::FixedIpmSolver<float, sys::n, sys::m, sys::N, sys::max_lx, sys::max_lu, sys::lt, sys::soft_rows>;
using SystemAuto = lbmpc::embedded::FixedAutoSolver<float, sys::n, sys::m, sys::N, sys::max_lx, sys::max_lu, sys::lt,
                                                    kSystemWorkingSet, sys::soft_rows>;

}  // namespace firmware

extern template class lbmpc::detail::IpmCore<float, system_problem::n, system_problem::m, firmware::SystemCapacity>;
extern template void lbmpc::detail::IpmCore<float, system_problem::n, system_problem::m,
                                            firmware::SystemCapacity>::update<float>(const lbmpc::embedded::StepView<float>&);
extern template class lbmpc::detail::LqActiveSet<float, system_problem::n, system_problem::m, firmware::SystemCapacity,
                                                 firmware::kSystemWorkingSet>;
extern template void lbmpc::detail::LqActiveSet<float, system_problem::n, system_problem::m, firmware::SystemCapacity,
                                                firmware::kSystemWorkingSet>::update<float>(
    const lbmpc::embedded::StepView<float>&);
