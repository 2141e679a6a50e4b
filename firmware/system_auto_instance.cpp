// The float Riccati paths of the automatic solver of the designed system (system_solvers.hpp
// declares them extern), with the copy of a float step into them: all the paths run each period is
// in this object, compiled at the solvers' level (firmware/CMakeLists.txt). The interior point they
// hand over to is system_ipm_instance.cpp.
#include "system_solvers.hpp"

template class lbmpc::detail::LqActiveSet<float, system_problem::n, system_problem::m, firmware::SystemCapacity,
                                          firmware::kSystemWorkingSet>;
template void lbmpc::detail::LqActiveSet<float, system_problem::n, system_problem::m, firmware::SystemCapacity,
                                         firmware::kSystemWorkingSet>::update<float>(const lbmpc::embedded::StepView<float>&);
