// Halfspace polytopes: Pontryagin difference against hand-computed boxes, redundancy removal,
// emptiness, containment, support functions.
#include <gtest/gtest.h>

#include <cmath>

#include "lbmpc/design/polytope.hpp"
#include "support/input_error.hpp"

namespace lbmpc::design {
namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double a : v) x[i++] = a;
  return x;
}

bool same_set(const Polytope& a, const Polytope& b, double tol) {
  PolytopeSettings s;
  s.tolerance = tol;
  return contains(a, b, s).contained && contains(b, a, s).contained;
}

TEST(Polytope, BoxMinusBoxIsTheHandComputedBox) {
  const Polytope P = Polytope::box(vec({-2, -1}), vec({2, 3}));
  const Polytope W = Polytope::box(vec({-0.5, -0.1}), vec({0.25, 0.2}));
  // x + w in P for all w: -2 + 0.5 <= x0 <= 2 - 0.25, -1 + 0.1 <= x1 <= 3 - 0.2
  const Polytope expected = Polytope::box(vec({-1.5, -0.9}), vec({1.75, 2.8}));
  const Polytope by_lp = pontryagin_difference(P, W);
  const Polytope closed_form = pontryagin_difference_box(P, vec({-0.5, -0.1}), vec({0.25, 0.2}));
  EXPECT_TRUE(same_set(by_lp, expected, 1e-12));
  EXPECT_TRUE(same_set(closed_form, expected, 1e-12));
  EXPECT_LT((by_lp.h - closed_form.h).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Polytope, DiamondMinusBoxByLp) {
  // |x0| + |x1| <= 2 minus the box |w| <= 0.5: |x0| + |x1| <= 1 (support of the box on (1, 1) is 1)
  Polytope D;
  D.H.resize(4, 2);
  D.H << 1, 1, 1, -1, -1, 1, -1, -1;
  D.h = Eigen::VectorXd::Constant(4, 2);
  const Polytope R = pontryagin_difference(D, Polytope::box(vec({-0.5, -0.5}), vec({0.5, 0.5})));
  EXPECT_LT((R.h - Eigen::VectorXd::Constant(4, 1)).cwiseAbs().maxCoeff(), 1e-12);
  // an unbounded W is an error, not a silent result
  Polytope halfplane{Eigen::MatrixXd(1, 2), Eigen::VectorXd(1)};
  halfplane.H << 1, 0;
  halfplane.h << 1;
  EXPECT_NE(test::error_of([&] { (void)pontryagin_difference(D, halfplane); }).find("unbounded"), std::string::npos);
}

TEST(Polytope, RedundancyRemovalKeepsTheSetAndDropsKnownRows) {
  const Polytope box = Polytope::box(vec({-1, -1, -1}), vec({1, 1, 1}));
  Polytope P = box;
  // redundant: x0 + x1 + x2 <= 5 (box gives 3), 2 x0 <= 4 (a scaled duplicate, looser), a
  // duplicate of x1 <= 1, and 0 <= 1; active: x0 + x1 <= 1.5 (cuts a corner)
  Eigen::MatrixXd extra(5, 3);
  extra << 1, 1, 1, 2, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 0;
  Eigen::VectorXd e(5);
  e << 5, 4, 1, 1.5, 1;
  P = intersect(P, Polytope{extra, e});
  const Polytope R = remove_redundant(P);
  EXPECT_EQ(R.rows(), 7);  // the 6 faces of the box and the cut
  EXPECT_TRUE(same_set(R, P, 1e-9));
  for (int i = 0; i < R.rows(); ++i) EXPECT_NEAR(R.H.row(i).norm(), 1.0, 1e-14);
  // removing again removes nothing
  EXPECT_EQ(remove_redundant(R).rows(), 7);
  // the cut is really active: the corner (1, 1, 0) is outside R, (0.75, 0.75, 0) on its boundary
  EXPECT_GT(violation(R, vec({1, 1, 0})), 0.1);
  EXPECT_NEAR(violation(R, vec({0.75, 0.75, 0})), 0, 1e-12);
}

TEST(Polytope, EmptinessAndChebyshevBall) {
  const Polytope box = Polytope::box(vec({0, 0}), vec({2, 1}));
  const ChebyshevBall ball = chebyshev_ball(box);
  ASSERT_EQ(ball.status, LpStatus::Optimal);
  EXPECT_NEAR(ball.radius, 0.5, 1e-12);
  EXPECT_FALSE(is_empty(box));
  Polytope contradictory = intersect(box, Polytope{(Eigen::MatrixXd(1, 2) << -1, 0).finished(), vec({-3})});  // x0 >= 3
  EXPECT_TRUE(is_empty(contradictory));
  // redundancy removal leaves an empty set empty
  EXPECT_TRUE(is_empty(remove_redundant(contradictory)));
  // containment of an empty set holds trivially, and says so
  const Containment c = contains(box, contradictory);
  EXPECT_TRUE(c.contained);
  EXPECT_TRUE(c.inner_empty);
}

TEST(Polytope, ContainmentReportsTheMargin) {
  const Polytope small = Polytope::box(vec({-1, -1}), vec({1, 1}));
  const Polytope big = Polytope::box(vec({-2, -2}), vec({2, 2}));
  Containment c = contains(big, small);
  EXPECT_TRUE(c.contained);
  EXPECT_NEAR(c.max_violation, -1, 1e-12);
  c = contains(small, big);
  EXPECT_FALSE(c.contained);
  EXPECT_NEAR(c.max_violation, 1, 1e-12);
  // an unbounded inner set is contained in no bounded one
  const Polytope half{(Eigen::MatrixXd(1, 2) << 1, 0).finished(), vec({0})};
  c = contains(big, half);
  EXPECT_FALSE(c.contained);
  EXPECT_TRUE(std::isinf(c.max_violation));
}

TEST(Polytope, SupportFunctionStatuses) {
  const Polytope box = Polytope::box(vec({-1, -2}), vec({3, 4}));
  LpResult r = support(box, vec({1, -1}));
  ASSERT_EQ(r.status, LpStatus::Optimal);
  EXPECT_NEAR(r.value, 3 + 2, 1e-12);
  const Polytope half{(Eigen::MatrixXd(1, 2) << 1, 0).finished(), vec({0})};
  EXPECT_EQ(support(half, vec({0, 1})).status, LpStatus::Unbounded);
  Polytope bad = intersect(box, Polytope{(Eigen::MatrixXd(1, 2) << 1, 0).finished(), vec({-5})});
  EXPECT_EQ(support(bad, vec({1, 0})).status, LpStatus::Infeasible);
}

TEST(Polytope, AffinePreimage) {
  // {x : 2 x + 1 in [-1, 3]} = [-1, 1]
  const Polytope P = Polytope::box(vec({-1}), vec({3}));
  const Polytope Q = preimage(P, (Eigen::MatrixXd(1, 1) << 2).finished(), vec({1}));
  EXPECT_TRUE(same_set(Q, Polytope::box(vec({-1}), vec({1})), 1e-12));
}

}  // namespace
}  // namespace lbmpc::design
