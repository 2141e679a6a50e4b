#include "lbmpc/quadrotor.hpp"

#include <cmath>
#include <string>

#include "lbmpc/io.hpp"

namespace lbmpc::detail {
extern const unsigned char kQuadN5Bin[];
extern const std::size_t kQuadN5Bin_size;
}  // namespace lbmpc::detail

namespace lbmpc::quadrotor {

Problem problem(int N) {
  if (N < 1) throw InputError("N: must be >= 1, got " + std::to_string(N));
  // quad_N5.bin as written by the original design scripts: n=10, m=3, N=5, lx=20, lu=6, lt=36.
  static const Problem base = bin_problem_from_bytes(
      std::string(reinterpret_cast<const char*>(detail::kQuadN5Bin), detail::kQuadN5Bin_size),
      Dimensions::uniform(kStates, kInputs, 5, 20, 6, 36, 1), nullptr, "built-in quad_N5.bin");
  return base.with_horizon(N);
}

Problem soft_problem(int N) { return problem(N).softened(kSoftL1, kSoftL2); }

void set_constant_oracle(StepData& step, double factor) {
  step.L.setZero(kStates, kStates);
  step.M.setZero(kStates, kInputs);
  step.t.setZero(kStates);
  step.L(3, 2) = step.L(3, 3) = step.L(7, 6) = step.L(7, 7) = 0.01 * factor;
  step.M(3, 0) = step.M(7, 1) = 0.001 * factor;
  step.M(9, 2) = 1e-5 * factor;
  step.t(1) = step.t(3) = step.t(5) = step.t(7) = 1e-3 * factor;
  step.t(8) = 1e-5 * factor;
  step.t(9) = 80 * 1e-5 * factor;
}

Eigen::VectorXd hover_state(double z) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kStates);
  x(8) = z;
  return x;
}

Eigen::VectorXd random_target(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd target = hover_state(-1.5 + unit(rng));
  target(0) = 1.5 * unit(rng);
  target(4) = 2.0 * unit(rng);
  return target;
}

ParameterStructure learning_structure() {
  const Problem nominal = problem(5);
  const double dT = kPeriod;
  ParameterStructure s;
  s.n = kStates;
  s.m = kInputs;
  const auto entry = [&](ParameterKind kind, int row, int col, double lower, double upper, std::string name) {
    s.parameters.push_back(LearnedParameter{kind, row, col, lower, upper, 0.0, std::move(name)});
  };
  const auto relative = [&](ParameterKind kind, int row, int col, double fraction) {
    const double nominal_entry = kind == ParameterKind::A ? nominal.A(row, col) : nominal.B(row, col);
    const double bound = fraction * std::abs(nominal_entry);
    const std::string name = std::string(kind == ParameterKind::A ? "L_" : "M_") + std::to_string(row) + "_" +
                             std::to_string(col);
    entry(kind, row, col, -bound, bound, name);
  };
  const auto offset = [&](int row, double bound) {
    entry(ParameterKind::Offset, row, 0, -bound, bound, "t_" + std::to_string(row));
  };
  offset(1, dT * 1.0);  // vx
  relative(ParameterKind::A, 3, 2, 0.05);
  relative(ParameterKind::A, 3, 3, 0.05);
  relative(ParameterKind::B, 3, 0, 0.05);
  offset(3, dT * 1.0);  // pitch rate
  offset(5, dT * 1.0);  // vy
  relative(ParameterKind::A, 7, 6, 0.05);
  relative(ParameterKind::A, 7, 7, 0.05);
  relative(ParameterKind::B, 7, 1, 0.05);
  offset(7, dT * 1.0);  // roll rate
  offset(8, 0.5 * dT * dT * 1.0);  // z
  // B(9,2) < 0 (thrust pushes up, z down): a negative correction is more thrust (ground effect).
  const double b92 = std::abs(nominal.B(9, 2));
  entry(ParameterKind::B, 9, 2, -0.15 * b92, 0.015 * b92, "M_9_2");
  offset(9, dT * 1.0);  // vz
  return s;
}

Eigen::VectorXd constant_oracle_values(double factor) {
  const ParameterStructure s = learning_structure();
  StepData step = StepData::zeros(Dimensions::uniform(kStates, kInputs, 1, 0, 0, 0, 1));
  set_constant_oracle(step, factor);
  Eigen::VectorXd values(s.size());
  for (int i = 0; i < s.size(); ++i) {
    const LearnedParameter& p = s.parameters[static_cast<std::size_t>(i)];
    values(i) = p.kind == ParameterKind::A ? step.L(p.row, p.col)
                : p.kind == ParameterKind::B ? step.M(p.row, p.col)
                                             : step.t(p.row);
  }
  return values;
}

const char* state_name(int index) {
  static const char* const names[] = {"x", "vx", "pitch", "pitch_rate", "y", "vy", "roll", "roll_rate", "z", "vz"};
  return index >= 0 && index < kStates ? names[index] : "?";
}

const char* input_name(int index) {
  static const char* const names[] = {"pitch_cmd", "roll_cmd", "thrust"};
  return index >= 0 && index < kInputs ? names[index] : "?";
}

}  // namespace lbmpc::quadrotor
