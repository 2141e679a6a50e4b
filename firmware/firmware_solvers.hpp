#pragma once
// The solvers of the bare-metal test, in the firmware's scalar (firmware_config.hpp: float, or
// double on a double-precision FPU). Each core is compiled once, in a file generated from
// solver_instance.cpp.in or auto_instance.cpp.in (a compile-time-sized core takes a while to
// compile); the programs only call them.
#include <type_traits>

#include "firmware_config.hpp"
#include "lbmpc/embedded/fixed_auto_solver.hpp"
#include "lbmpc/embedded/fixed_ipm_solver.hpp"

namespace firmware {

// The quadrotor's sizes: n = 10, m = 3, 20 state and 6 input rows per stage, 36 terminal rows.
template <int N>
using Ipm = lbmpc::embedded::FixedIpmSolver<Scalar, 10, 3, N, 20, 6, 36>;
using IpmN5 = Ipm<5>;
using IpmN15 = Ipm<15>;
using IpmN30 = Ipm<30>;
// The automatic solver of the same sizes: the Riccati paths, the interior point as hand-over.
template <int N>
using Auto = lbmpc::embedded::FixedAutoSolver<Scalar, 10, 3, N, 20, 6, 36>;
using AutoN5 = Auto<5>;
using AutoN15 = Auto<15>;
using AutoN30 = Auto<30>;
// Without the interior point (HandOver::None): the example controller's solver, the smallest in
// RAM and flash; a step its Riccati paths do not solve ends unsolved with the last plan shifted.
using AutoLeanN5 = lbmpc::embedded::FixedAutoSolver<Scalar, 10, 3, 5, 20, 6, 36, 18, 0, lbmpc::embedded::HandOver::None>;
// With soft rows (docs/problem.md) at N = 5: room for the 30 terminal rows on the state (the
// firmware's soft variant, reference.cpp), the working set of the hard solver's (N + 1) 3 rows.
inline constexpr int kSoftRowsN5 = 30;
using IpmSoftN5 = lbmpc::embedded::FixedIpmSolver<Scalar, 10, 3, 5, 20, 6, 36, kSoftRowsN5>;
using AutoSoftN5 = lbmpc::embedded::FixedAutoSolver<Scalar, 10, 3, 5, 20, 6, 36, 18, kSoftRowsN5>;

// The settings for the scalar: float needs the single-precision tolerances (7 significant digits
// cannot meet the defaults' 1e-9); double takes the defaults, the host's.
inline lbmpc::embedded::FixedAutoSettings auto_settings() {
  if constexpr (std::is_same_v<Scalar, float>)
    return lbmpc::embedded::FixedAutoSettings::single_precision();
  else
    return lbmpc::embedded::FixedAutoSettings{};
}
inline lbmpc::IpmSettings ipm_settings() {
  if constexpr (std::is_same_v<Scalar, float>)
    return lbmpc::IpmSettings::single_precision();
  else
    return lbmpc::IpmSettings{};
}

}  // namespace firmware

// Compiled in generated/solver_N*.cpp and auto_N*.cpp, with the member template that copies a
// step in (what runs every period; firmware/CMakeLists.txt sets those objects' level).
extern template class lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36>>;
extern template void lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36>>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36>, 18>;
extern template void lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36>, 18>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36>, 18, true>;
extern template void lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36>, 18, true>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<15, 20, 6, 36>>;
extern template void lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<15, 20, 6, 36>>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<15, 20, 6, 36>, 48>;
extern template void lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<15, 20, 6, 36>, 48>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<30, 20, 6, 36>>;
extern template void lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<30, 20, 6, 36>>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<30, 20, 6, 36>, 93>;
extern template void lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<30, 20, 6, 36>, 93>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36, 30>>;
extern template void lbmpc::detail::IpmCore<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36, 30>>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
extern template class lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36, 30>, 18>;
extern template void lbmpc::detail::LqActiveSet<firmware::Scalar, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36, 30>, 18>::update<firmware::Scalar>(
    const lbmpc::embedded::StepView<firmware::Scalar>&);
