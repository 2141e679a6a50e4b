#include <gtest/gtest.h>

#include <cmath>

#include "lbmpc/settings.hpp"
#include "lbmpc/status.hpp"

namespace lbmpc {
namespace {

TEST(IpmSettings, DefaultsAreValid) { EXPECT_TRUE(IpmSettings{}.validate().ok()); }

TEST(IpmSettings, OutOfRangeFieldsAreNamed) {
  IpmSettings s;
  s.max_iterations = 0;
  EXPECT_NE(s.validate().message.find("max_iterations"), std::string::npos);
  s = {};
  s.step_fraction = 1.0;
  EXPECT_NE(s.validate().message.find("step_fraction"), std::string::npos);
  s = {};
  s.eps_mu = std::nan("");
  EXPECT_NE(s.validate().message.find("eps_mu"), std::string::npos);
  s = {};
  s.regularization = -1;
  EXPECT_EQ(s.validate().code, ErrorCode::InvalidSettings);
}

TEST(SolveStatus, NamesRoundTrip) {
  for (SolveStatus st : {SolveStatus::NotRun, SolveStatus::Solved, SolveStatus::MaxIterations,
                         SolveStatus::PrimalInfeasible, SolveStatus::TimeLimit, SolveStatus::NumericalFailure})
    EXPECT_EQ(solve_status_from_string(to_string(st)), st);
  EXPECT_FALSE(solve_status_from_string("nonsense").has_value());
  EXPECT_EQ(to_string(SolveStatus::PrimalInfeasible), "primal_infeasible");
}

TEST(AutoSettings, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_TRUE(AutoSettings{}.validate().ok());
  AutoSettings s;
  s.riccati_batch_rows = -1;
  EXPECT_EQ(s.validate().code, ErrorCode::InvalidSettings);
  EXPECT_NE(s.validate().message.find("riccati_batch_rows"), std::string::npos);
  s = AutoSettings{};
  s.riccati_batch_rows = 0;  // off is valid
  EXPECT_TRUE(s.validate().ok());
  s.max_riccati_working_set = 0;
  EXPECT_NE(s.validate().message.find("max_riccati_working_set"), std::string::npos);
}

}  // namespace
}  // namespace lbmpc
