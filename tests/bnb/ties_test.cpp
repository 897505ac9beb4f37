// Summary::ties_known / tied_leaves (what the Pareto fronts' tie-break relies on to skip a
// solve): when the search says the ties are known, every leaf within 1e-9 of the optimum must be
// listed. Twin ESCs (a copy of each under another id) make exact ties on every instance.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "bnb/random_instances.hpp"
#include "bnb/solver.hpp"

namespace heliodrone::bnb {
namespace {

TEST(SolverTies, EveryLeafWithinTheBandOfTheOptimumIsListed) {
  int known = 0, with_ties = 0, unknown_with_small_enumeration = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    auto inst = testing::random_instance(seed, 6, 3);
    const auto originals = inst.catalog.escs;
    for (auto twin : originals) {
      twin.id += "-twin";
      inst.catalog.escs.push_back(twin);
    }
    auto pb = testing::build_problem(inst);
    ASSERT_TRUE(pb) << pb.error().to_string();
    SolverOptions o;
    o.nlp = "none";
    o.enumerate_below = 8;  // small, so the instances really branch and prune near the optimum
    o.tie_enumerate_below = 256;
    const Summary s = solve(*pb, o);
    if (!s.best) continue;
    // Without the enumeration of pruned boxes near the optimum the ties are rarely known.
    SolverOptions plain = o;
    plain.tie_enumerate_below = 0;
    if (!solve(*pb, plain).ties_known) ++unknown_with_small_enumeration;
    if (!s.ties_known) continue;
    ++known;
    const double band = 0.5e-9 * std::max(1.0, std::abs(s.objective));
    Leaf leaf{};
    int tied = 0;
    for (int a = 0; a < pb->domain_size(kPairs); ++a) {
      for (int b = 0; b < pb->domain_size(kEscs); ++b) {
        for (int c = 0; c < pb->domain_size(kFamilies); ++c) {
          for (int d = 0; d < pb->domain_size(kRotors); ++d) {
            for (int e = 0; e < pb->domain_size(kDevices); ++e) {
              leaf.index = {a, b, c, d, e};
              if (leaf == s.best->leaf) continue;
              const auto r = pb->solve_leaf(leaf);
              if (!r.feasible || std::abs(r.objective - s.objective) > band) continue;
              ++tied;
              EXPECT_NE(std::find(s.tied_leaves.begin(), s.tied_leaves.end(), leaf), s.tied_leaves.end())
                  << inst.label << ": " << pb->describe(leaf) << " ties with " << pb->describe(s.best->leaf) << " at "
                  << s.objective << " but is not listed";
            }
          }
        }
      }
    }
    if (tied > 0) ++with_ties;
  }
  EXPECT_GE(known, 20);
  EXPECT_GE(with_ties, 15);
  EXPECT_GE(unknown_with_small_enumeration, 5);
}

}  // namespace
}  // namespace heliodrone::bnb
