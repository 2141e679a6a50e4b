// The float interior-point core of the designed system (system_solvers.hpp declares it extern),
// with the copy of a float step into it (a member template, which the class's instantiation leaves
// out; setup is compiled with the program). Compiled at the solvers' level (firmware/CMakeLists.txt).
#include "system_solvers.hpp"

template class lbmpc::detail::IpmCore<float, system_problem::n, system_problem::m, firmware::SystemCapacity>;
template void lbmpc::detail::IpmCore<float, system_problem::n, system_problem::m, firmware::SystemCapacity>::update<float>(
    const lbmpc::embedded::StepView<float>&);
