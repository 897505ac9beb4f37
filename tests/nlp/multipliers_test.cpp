// Least-squares multipliers on the active set (nlp::least_squares_multipliers) against Ipopt's
// own and against known values, and the NLopt backend returning them.
#include <cmath>

#include <gtest/gtest.h>

#include "nlp/nlp.hpp"
#include "test_problems.hpp"

namespace heliodrone::nlp {
namespace {

using testing::BoundedRosenbrock;
using testing::HoverLike;
using testing::Hs71;

TEST(LeastSquaresMultipliers, EqualIpoptsOnHs71WithAnInequalityAndAnEquality) {
  const Hs71 problem;
  auto ipopt = make_ipopt_solver();
  const std::vector<double> x0 = {1, 5, 5, 1};
  const NlpResult r = ipopt->solve(problem, x0, NlpOptions{});
  ASSERT_EQ(r.outcome, NlpOutcome::kOptimal) << r.message;
  const Multipliers mu = least_squares_multipliers(problem, r.x, 1e-6);
  ASSERT_TRUE(mu.ok);
  // Both rows and x1's lower bound are active: 3 columns.
  EXPECT_EQ(mu.active, 3);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(mu.constraints[i], r.constraint_multipliers[i], 1e-6) << i;
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(mu.lower_bounds[j], r.lower_bound_multipliers[j], 1e-6) << j;
    EXPECT_NEAR(mu.upper_bounds[j], r.upper_bound_multipliers[j], 1e-6) << j;
  }
  EXPECT_LT(mu.stationarity_residual, 1e-6);
  // Ipopt's signs: the >= 25 row is a lower bound (lambda <= 0), x1 >= 1 gives z_L >= 0.
  EXPECT_LT(mu.constraints[0], 0);
  EXPECT_GT(mu.lower_bounds[0], 0);
}

TEST(LeastSquaresMultipliers, KnownValuesForAnActiveRowAndAnActiveUpperBound) {
  // Mass limit active: lambda = t'(C) / (100 b) (as tests/nlp/nlp_test.cpp derives).
  const HoverLike hover(1.0, 0.001, 500, 5000, 2.5);
  const std::vector<double> at = {1500};
  const Multipliers a = least_squares_multipliers(hover, at, 1e-9);
  ASSERT_TRUE(a.ok);
  EXPECT_NEAR(a.constraints[0], (1.0 - 0.75) / std::pow(2.5, 2.5) / (100 * 0.001), 1e-12);
  // Rosenbrock at (0.5, 0.25): x's upper bound active, z_U = 1.
  const BoundedRosenbrock rosenbrock;
  const std::vector<double> corner = {0.5, 0.25};
  const Multipliers b = least_squares_multipliers(rosenbrock, corner, 1e-9);
  ASSERT_TRUE(b.ok);
  EXPECT_NEAR(b.upper_bounds[0], 1.0, 1e-12);
  EXPECT_EQ(b.lower_bounds[0], 0.0);
  EXPECT_EQ(b.upper_bounds[1], 0.0);
}

TEST(LeastSquaresMultipliers, InactiveEverythingGivesZerosAndTheGradientAsResidual) {
  // The interior maximum of the hover-shaped problem: nothing active, gradient zero there.
  const HoverLike hover(1.0, 0.001, 500, 5000, 4.0);
  const std::vector<double> at = {2000};
  const Multipliers m = least_squares_multipliers(hover, at, 1e-9);
  ASSERT_TRUE(m.ok);
  EXPECT_EQ(m.active, 0);
  EXPECT_EQ(m.constraints[0], 0.0);
  EXPECT_LT(m.stationarity_residual, 1e-15);
  // Away from the optimum the residual is the gradient: no multiplier can absorb it.
  const std::vector<double> off = {1000};
  EXPECT_GT(least_squares_multipliers(hover, off, 1e-9).stationarity_residual, 1e-5);
}

TEST(NloptSolver, ReturnsLeastSquaresMultipliersThatMatchIpopts) {
  const HoverLike hover(1.0, 0.001, 500, 5000, 2.5);
  const std::vector<double> x0 = {800};
  auto ipopt = make_ipopt_solver();
  auto nlopt = make_nlopt_solver();
  const NlpResult a = ipopt->solve(hover, x0, NlpOptions{});
  const NlpResult b = nlopt->solve(hover, x0, NlpOptions{});
  ASSERT_EQ(a.outcome, NlpOutcome::kOptimal) << a.message;
  ASSERT_EQ(b.outcome, NlpOutcome::kOptimal) << b.message;
  ASSERT_EQ(b.constraint_multipliers.size(), 1u);
  EXPECT_NEAR(b.constraint_multipliers[0], a.constraint_multipliers[0], 1e-6 * std::abs(a.constraint_multipliers[0]));
  ASSERT_EQ(b.upper_bound_multipliers.size(), 1u);
  EXPECT_EQ(b.upper_bound_multipliers[0], 0.0);
}

TEST(NloptSolver, LeavesMultipliersEmptyWhenNotOptimal) {
  const testing::InfeasibleBox problem;
  const std::vector<double> x0 = {0.5, 0.5};
  const NlpResult r = make_nlopt_solver()->solve(problem, x0, NlpOptions{});
  ASSERT_NE(r.outcome, NlpOutcome::kOptimal);
  EXPECT_TRUE(r.constraint_multipliers.empty());
}

}  // namespace
}  // namespace heliodrone::nlp
