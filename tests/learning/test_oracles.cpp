// Oracles: recovery of known parameters of a simulated linear plant, bounds, validation.
#include <gtest/gtest.h>

#include <random>

#include "lbmpc/learning/ekf_oracle.hpp"
#include "lbmpc/learning/rls_oracle.hpp"
#include "lbmpc/quadrotor.hpp"

namespace lbmpc {
namespace {

// A 3-state, 2-input plant whose true model differs from the nominal one by known entries.
struct Fixture {
  Eigen::MatrixXd A{{0.9, 0.1, 0.0}, {0.0, 0.8, 0.2}, {0.1, 0.0, 0.7}};
  Eigen::MatrixXd B{{1.0, 0.0}, {0.0, 0.5}, {0.3, 0.2}};
  Eigen::VectorXd s{{0.0, 0.1, 0.0}};
  ParameterStructure structure() const {
    ParameterStructure ps;
    ps.n = 3;
    ps.m = 2;
    ps.parameters = {{ParameterKind::A, 0, 0, -0.2, 0.2, 0.0, "L_0_0"},
                     {ParameterKind::B, 1, 1, -0.2, 0.2, 0.0, "M_1_1"},
                     {ParameterKind::Offset, 1, 0, -0.5, 0.5, 0.0, "t_1"},
                     {ParameterKind::Offset, 2, 0, -0.5, 0.5, 0.0, "t_2"}};
    return ps;
  }
  Eigen::VectorXd truth{{0.05, -0.1, 0.2, -0.05}};

  // Feeds `steps` transitions of the true plant under random inputs (persistent excitation).
  void run(Oracle& oracle, int steps, double noise, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    StepData step = StepData::zeros(Dimensions::uniform(3, 2, 1, 0, 0, 0, 1));
    oracle.structure().write(truth, step);
    const Eigen::MatrixXd At = A + step.L, Bt = B + step.M;
    const Eigen::VectorXd tt = s + step.t;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3), u(2), next(3);
    for (int k = 0; k < steps; ++k) {
      u << normal(rng), normal(rng);
      next = At * x + Bt * u + tt;
      for (int i = 0; i < 3; ++i) next(i) += noise * normal(rng);
      oracle.observe(Transition{x, u, next});
      x = next;
    }
  }
};

TEST(Rls, RecoversConstantParametersOfASimulatedPlant) {
  Fixture f;
  RlsSettings settings;
  settings.forgetting_factor = 0.995;
  RlsOracle oracle(f.structure(), f.A, f.B, f.s, settings);
  f.run(oracle, 2000, 1e-3, 1);
  // Stated tolerance: 5e-3 absolute (noise 1e-3 per state, unit-variance inputs).
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(oracle.estimate()(i), f.truth(i), 5e-3) << oracle.structure().parameters[i].name;
}

TEST(Ekf, RecoversConstantParametersOfASimulatedPlant) {
  Fixture f;
  EkfSettings settings;
  settings.measurement_std_default = 1e-3;
  EkfOracle oracle(f.structure(), f.A, f.B, f.s, settings);
  f.run(oracle, 2000, 1e-3, 2);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(oracle.estimate()(i), f.truth(i), 5e-3) << oracle.structure().parameters[i].name;
}

TEST(Oracles, EstimatesStayInsideTheirBoundsWhenTheTruthIsOutside) {
  Fixture f;
  f.truth << 0.5, -0.6, 1.0, -2.0;  // every true value beyond its bound
  RlsOracle rls(f.structure(), f.A, f.B, f.s);
  EkfOracle ekf(f.structure(), f.A, f.B, f.s);
  for (Oracle* oracle : {static_cast<Oracle*>(&rls), static_cast<Oracle*>(&ekf)}) {
    std::mt19937 rng(3);
    std::normal_distribution<double> normal(0.0, 1.0);
    StepData step = StepData::zeros(Dimensions::uniform(3, 2, 1, 0, 0, 0, 1));
    oracle->structure().write(f.truth, step);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3), u(2), next(3);
    for (int k = 0; k < 500; ++k) {
      u << normal(rng), normal(rng);
      next = (f.A + step.L) * x + (f.B + step.M) * u + f.s + step.t;
      oracle->observe(Transition{x, u, next});
      x = next.cwiseMax(-5.0).cwiseMin(5.0);
      for (int i = 0; i < 4; ++i) {
        const LearnedParameter& p = oracle->structure().parameters[i];
        ASSERT_GE(oracle->estimate()(i), p.lower) << oracle->name() << " " << p.name << " step " << k;
        ASSERT_LE(oracle->estimate()(i), p.upper) << oracle->name() << " " << p.name << " step " << k;
      }
    }
    EXPECT_GT(oracle->clip_count(), 0) << oracle->name();
    // Pinned at the bound on the side of the truth.
    EXPECT_DOUBLE_EQ(oracle->estimate()(2), 0.5) << oracle->name();
    EXPECT_DOUBLE_EQ(oracle->estimate()(3), -0.5) << oracle->name();
  }
}

TEST(Oracles, ResetReturnsToThePriors) {
  Fixture f;
  ParameterStructure ps = f.structure();
  ps.parameters[2].prior = 0.3;
  RlsOracle oracle(ps, f.A, f.B, f.s);
  f.run(oracle, 50, 0.0, 4);
  EXPECT_NE(oracle.estimate()(2), 0.3);
  oracle.reset();
  EXPECT_EQ(oracle.estimate()(2), 0.3);
  EXPECT_EQ(oracle.estimate()(0), 0.0);
}

TEST(Oracles, ConstantOracleWritesTheReferenceScenariosOracle) {
  ParameterStructure ps = quadrotor::learning_structure();
  const Eigen::VectorXd values = quadrotor::constant_oracle_values();
  for (int i = 0; i < ps.size(); ++i) ps.parameters[i].prior = values(i);
  const Problem problem = quadrotor::problem(5);
  ConstantOracle oracle(ps, problem.A, problem.B, problem.s);
  StepData mine = StepData::zeros(problem.dims), reference = StepData::zeros(problem.dims);
  oracle.write(mine);
  quadrotor::set_constant_oracle(reference);
  EXPECT_EQ(mine.L, reference.L);
  EXPECT_EQ(mine.M, reference.M);
  EXPECT_EQ(mine.t, reference.t);
}

TEST(Oracles, QuadrotorStructureHasTheBoundsOfQuadrotorMd) {
  const ParameterStructure ps = quadrotor::learning_structure();
  ASSERT_TRUE(ps.validate().ok());
  EXPECT_EQ(ps.size(), 13);
  const Problem problem = quadrotor::problem(5);
  for (const LearnedParameter& p : ps.parameters) {
    if (p.kind == ParameterKind::A) EXPECT_NEAR(p.upper, 0.05 * std::abs(problem.A(p.row, p.col)), 1e-15) << p.name;
    if (p.kind == ParameterKind::Offset && p.row != 8) EXPECT_DOUBLE_EQ(p.upper, 0.025) << p.name;
    if (p.name == "M_9_2") {
      EXPECT_NEAR(p.lower, -0.15 * std::abs(problem.B(9, 2)), 1e-15);
      EXPECT_NEAR(p.upper, 0.015 * std::abs(problem.B(9, 2)), 1e-15);
    }
  }
}

TEST(Oracles, BadStructuresAndSettingsNameTheField) {
  Fixture f;
  ParameterStructure ps = f.structure();
  ps.parameters[1].row = 7;
  EXPECT_NE(ps.validate().message.find("parameters[1].row"), std::string::npos);
  ps = f.structure();
  ps.parameters[0].lower = 1.0;
  EXPECT_NE(ps.validate().message.find("parameters[0]"), std::string::npos);
  ps = f.structure();
  ps.parameters.push_back(ps.parameters[3]);
  EXPECT_NE(ps.validate().message.find("twice"), std::string::npos);
  RlsSettings rls;
  rls.forgetting_factor = 1.5;
  EXPECT_NE(rls.validate().message.find("forgetting_factor"), std::string::npos);
  EkfSettings ekf;
  ekf.measurement_std = Eigen::VectorXd::Ones(2);
  EXPECT_NE(ekf.validate(3).message.find("measurement_std"), std::string::npos);
  EXPECT_THROW(RlsOracle(f.structure(), f.A, Eigen::MatrixXd::Zero(3, 3), f.s), InputError);
}

}  // namespace
}  // namespace lbmpc
