// The design's LP paths (constraint generation over GLPK, and the dense warm-started dual simplex)
// against GLPK on the whole LP: random polytopes with many rows in few dimensions, bounded,
// unbounded and empty, and a drifting objective as in the maximal set's construction.
#include <gtest/gtest.h>

#include <random>

#include "detail/design_lp.hpp"
#include "detail/row_lp.hpp"

namespace lbmpc::detail {
namespace {

struct Lp {
  Eigen::MatrixXd H;
  Eigen::VectorXd h;
};

// m random unit rows around a point inside: a bounded polytope (with enough rows) containing
// the ball of radius `inner` around `centre`.
Lp random_polytope(int m, int d, std::mt19937& gen, double inner = 1.0) {
  std::normal_distribution<double> normal(0, 1);
  Lp lp{Eigen::MatrixXd(m, d), Eigen::VectorXd(m)};
  Eigen::VectorXd centre(d);
  for (int j = 0; j < d; ++j) centre[j] = 3 * normal(gen);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < d; ++j) lp.H(i, j) = normal(gen);
    lp.H.row(i).normalize();
    lp.h[i] = lp.H.row(i).dot(centre) + inner + std::abs(normal(gen));
  }
  return lp;
}

TEST(RowLp, AgreesWithGlpkOnRandomBoundedPolytopes) {
  std::mt19937 gen(5);
  std::normal_distribution<double> normal(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const int d = 2 + trial % 12, m = 50 + 40 * (trial % 7);
    const Lp lp = random_polytope(m, d, gen);
    DesignLp glpk(lp.H, lp.h);
    LpWarmStart warm;
    Eigen::VectorXd c(d);
    for (int j = 0; j < d; ++j) c[j] = normal(gen);
    for (int k = 0; k < 10; ++k) {
      for (int j = 0; j < d; ++j) c[j] += 0.05 * normal(gen);  // drifting, as the construction's rows
      const design::LpResult ref = glpk.maximise(c);
      ASSERT_EQ(ref.status, design::LpStatus::Optimal);
      const design::LpResult a = maximise_over_rows(lp.H, lp.h, c), b = maximise_warm(lp.H, lp.h, c, warm);
      ASSERT_EQ(a.status, design::LpStatus::Optimal);
      ASSERT_EQ(b.status, design::LpStatus::Optimal);
      EXPECT_NEAR(a.value, ref.value, 1e-7 * (1 + std::abs(ref.value)));
      EXPECT_NEAR(b.value, ref.value, 1e-7 * (1 + std::abs(ref.value)));
      EXPECT_LE((lp.H * b.x - lp.h).maxCoeff(), 1e-8);  // the maximiser is inside
    }
  }
}

TEST(RowLp, ExcludedAndDeadRowsDoNotCount) {
  std::mt19937 gen(9);
  const Lp lp = random_polytope(200, 5, gen);
  std::vector<bool> alive(200, true);
  for (int i = 0; i < 200; i += 3) alive[static_cast<std::size_t>(i)] = false;
  DesignLp glpk(lp.H, lp.h);
  for (int i = 0; i < 200; i += 3) glpk.set_active(i, false);
  glpk.set_active(1, false);
  const Eigen::VectorXd c = lp.H.row(1).transpose();
  const design::LpResult ref = glpk.maximise(c), got = maximise_over_rows(lp.H, lp.h, c, alive, 1);
  ASSERT_EQ(ref.status, got.status);
  if (ref.status == design::LpStatus::Optimal) EXPECT_NEAR(got.value, ref.value, 1e-7);
}

// Degenerate vertices, where the most-violated-row rule can cycle: the cube [-1, 1]^d and many
// rows that touch it at a vertex only (a'x <= ||a||_1, tight at sign(a)), several through each
// of a few vertices. Every redundancy test (maximise row i over the others) and every direction
// is checked against GLPK.
TEST(RowLp, DegenerateRedundancyTestsAgreeWithGlpk) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> mag(0.2, 1.0);
  std::bernoulli_distribution coin(0.5);
  int optimal = 0;
  for (int d : {3, 6, 11}) {
    const int vertices = 4, per_vertex = 40, m = 2 * d + vertices * per_vertex;
    Lp lp{Eigen::MatrixXd::Zero(m, d), Eigen::VectorXd(m)};
    for (int j = 0; j < d; ++j) {
      lp.H(2 * j, j) = 1;
      lp.H(2 * j + 1, j) = -1;
      lp.h[2 * j] = lp.h[2 * j + 1] = 1;
    }
    for (int v = 0; v < vertices; ++v) {
      Eigen::VectorXd sign(d);
      for (int j = 0; j < d; ++j) sign[j] = coin(gen) ? 1.0 : -1.0;
      for (int q = 0; q < per_vertex; ++q) {
        const int i = 2 * d + v * per_vertex + q;
        for (int j = 0; j < d; ++j) lp.H(i, j) = sign[j] * mag(gen);
        const double norm = lp.H.row(i).norm();
        lp.H.row(i) /= norm;
        lp.h[i] = lp.H.row(i).cwiseAbs().sum();
      }
    }
    for (int i = 0; i < m; ++i) {
      DesignLp glpk(lp.H, lp.h);
      glpk.set_active(i, false);
      const Eigen::VectorXd c = lp.H.row(i).transpose();
      const design::LpResult ref = glpk.maximise(c);  // a cube face left out may leave it unbounded
      ASSERT_NE(ref.status, design::LpStatus::Failed) << "d " << d << " row " << i;
      LpWarmStart from_box;
      const design::LpResult got = maximise_warm(lp.H, lp.h, c, from_box, {}, i);
      ASSERT_EQ(got.status, ref.status) << "d " << d << " row " << i;
      if (ref.status == design::LpStatus::Optimal) {
        ++optimal;
        EXPECT_NEAR(got.value, ref.value, 1e-7 * (1 + std::abs(ref.value))) << "d " << d << " row " << i;
      }
    }
  }
  EXPECT_GT(optimal, 400);  // most tests are bounded: the degenerate vertices are exercised
}

TEST(RowLp, UnboundedAndEmptySetsAreReported) {
  // A cone {x : x_0 <= 1, x_0 - x_1 <= 0}: unbounded along +x_1.
  Eigen::MatrixXd H(2, 2);
  H << 1, 0, 0.6, -0.8;
  Eigen::VectorXd h(2);
  h << 1, 0;
  LpWarmStart warm;
  EXPECT_EQ(maximise_over_rows(H, h, Eigen::Vector2d(0, 1)).status, design::LpStatus::Unbounded);
  EXPECT_EQ(maximise_warm(H, h, Eigen::Vector2d(0, 1), warm).status, design::LpStatus::Unbounded);
  EXPECT_EQ(maximise_over_rows(H, h, Eigen::Vector2d(1, 0)).status, design::LpStatus::Optimal);
  // x_0 <= -1 and -x_0 <= -1: empty.
  Eigen::MatrixXd E(2, 2);
  E << 1, 0, -1, 0;
  Eigen::VectorXd e(2);
  e << -1, -1;
  EXPECT_EQ(maximise_over_rows(E, e, Eigen::Vector2d(0, 1)).status, design::LpStatus::Infeasible);
  EXPECT_EQ(maximise_warm(E, e, Eigen::Vector2d(0, 1), warm).status, design::LpStatus::Infeasible);
}

}  // namespace
}  // namespace lbmpc::detail
