// One test per outcome of the search: limits with an honest bound, failing node NLPs kept (not
// dropped), invalid options and backends explained, infeasibility explained, leaf NLP checks.
#include <cmath>

#include <gtest/gtest.h>

#include "bnb/random_instances.hpp"
#include "bnb/solver.hpp"

namespace heliodrone::bnb {
namespace {

// An NLP backend that never succeeds.
class FailingSolver final : public nlp::NlpSolver {
 public:
  nlp::NlpResult solve(const nlp::NlpProblem& problem, std::span<const double> x0, const nlp::NlpOptions&) override {
    ++calls;
    nlp::NlpResult r;
    r.outcome = nlp::NlpOutcome::kFailed;
    r.x.assign(x0.begin(), x0.end());
    r.x.resize(static_cast<std::size_t>(problem.num_variables()));
    r.message = "always fails";
    return r;
  }
  std::string name() const override { return "failing"; }
  bool thread_safe() const override { return true; }
  int calls = 0;
};

Problem build(std::uint64_t seed, int motors = 20, int escs = 5) {
  const auto inst = testing::random_instance(seed, motors, escs);
  auto p = testing::build_problem(inst);
  EXPECT_TRUE(p) << p.error().to_string();
  return *p;
}

Summary enumerate_all(const Problem& p) {
  SolverOptions o;
  o.solver = SolverKind::kEnumerate;
  o.nlp = "none";
  return solve(p, o);
}

TEST(SolverOutcomes, NodeLimitStopsWithAValidBoundAndGap) {
  int limited = 0;
  for (std::uint64_t seed = 2000; seed < 2040; ++seed) {
    const Problem p = build(seed, 30, 6);
    const Summary truth = enumerate_all(p);
    SolverOptions o;
    o.nlp = "none";
    o.max_nodes = 2;
    o.enumerate_below = 1;
    const Summary s = solve(p, o);
    if (s.status != SolveStatus::kLimit) continue;
    ++limited;
    EXPECT_NE(s.message.find("node limit"), std::string::npos);
    EXPECT_LE(s.nodes, 2);
    if (truth.status == SolveStatus::kOptimal) {
      // The bound is a true bound on the optimum; the gap is never negative.
      const double truth_score = to_score(p.setup().objective, truth.objective);
      EXPECT_GE(to_score(p.setup().objective, s.best_bound), truth_score - 1e-9 * std::abs(truth_score)) << seed;
      if (s.best) {
        EXPECT_LE(to_score(p.setup().objective, s.objective), truth_score + 1e-9 * std::abs(truth_score));
        EXPECT_GE(s.gap, 0.0);
      }
    }
  }
  EXPECT_GE(limited, 5);
}

TEST(SolverOutcomes, FailingNodeNlpsAreRetriedKeptWithTheParentBoundAndReported) {
  int with_failures = 0;
  for (std::uint64_t seed = 3000; seed < 3030; ++seed) {
    const Problem p = build(seed);
    const Summary truth = enumerate_all(p);
    SolverOptions o;
    o.enumerate_below = 4;
    o.nlp_factory = [] { return std::make_unique<FailingSolver>(); };
    const Summary s = solve(p, o);
    ASSERT_EQ(s.status, truth.status) << seed;
    if (truth.best) {
      EXPECT_NEAR(s.objective, truth.objective, 1e-6 * std::max(1.0, std::abs(truth.objective)));
    }
    if (s.relaxation_nlps.total() == 0) continue;
    ++with_failures;
    EXPECT_EQ(s.relaxation_nlps.failed, s.relaxation_nlps.total());
    EXPECT_EQ(s.nlp_retries, s.failed_nodes);  // each failed node had its second start
    EXPECT_EQ(s.relaxation_nlps.total(), 2 * s.failed_nodes);
    EXPECT_NE(s.message.find("failed twice"), std::string::npos) << s.message;
  }
  EXPECT_GE(with_failures, 10);
}

TEST(SolverOutcomes, InvalidOptionsAndBackendsAreExplained) {
  SolverOptions o;
  EXPECT_EQ(o.validate(), "");
  o.relative_gap = -1;
  EXPECT_NE(o.validate().find("relative_gap = -1"), std::string::npos);
  o = SolverOptions{};
  o.nlp = "simplex";
  EXPECT_NE(o.validate().find("simplex"), std::string::npos);
  const Problem p = build(1);
  const Summary s = solve(p, o);
  EXPECT_EQ(s.status, SolveStatus::kLimit);
  EXPECT_NE(s.message.find("invalid options"), std::string::npos);
  o = SolverOptions{};
  o.nlp = "nlopt-nonsense";
  const Summary t = solve(p, o);
  EXPECT_EQ(t.status, SolveStatus::kLimit);
  EXPECT_FALSE(t.best);
  EXPECT_NE(t.message.find("unknown NLP backend"), std::string::npos) << t.message;
}

TEST(SolverOutcomes, InfeasibleProblemsNameTheConstraintNoItemMeets) {
  auto inst = testing::random_instance(11, 10, 4);
  inst.spec.objective = DesignObjective::kMaxFlightTime;
  inst.spec.constraints.disable(Constraint::kMinFlightTime);
  inst.spec.constraints.disable(Constraint::kMaxCost);
  inst.spec.constraints.disable(Constraint::kMinPayload);
  ASSERT_EQ(inst.spec.constraints.enable(Constraint::kMaxAuw, 500), "");  // below any airframe
  auto p = testing::build_problem(inst);
  ASSERT_TRUE(p);
  for (auto kind : {SolverKind::kBranchAndBound, SolverKind::kEnumerate}) {
    SolverOptions o;
    o.solver = kind;
    const Summary s = solve(*p, o);
    ASSERT_EQ(s.status, SolveStatus::kInfeasible);
    ASSERT_FALSE(s.infeasible_constraints.empty());
    EXPECT_NE(s.infeasible_constraints.front().find("max_auw_g"), std::string::npos)
        << s.infeasible_constraints.front();
  }
}

TEST(SolverOutcomes, IpoptAgreesWithTheExactLeafSolveOnImprovingLeaves) {
  long checked = 0;
  for (std::uint64_t seed = 4000; seed < 4020; ++seed) {
    const Problem p = build(seed, 6, 3);
    SolverOptions o;
    o.solver = SolverKind::kEnumerate;
    o.nlp = "ipopt";
    o.verify_leaves_with_nlp = true;
    const Summary s = solve(p, o);
    checked += s.relaxation_nlps.total();
    EXPECT_EQ(s.nlp_disagreements, 0) << seed << "\n" << s.full_report();
  }
  EXPECT_GE(checked, 20);
}

}  // namespace
}  // namespace heliodrone::bnb
