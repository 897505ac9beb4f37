// Hypervolume (ours against pagmo2's), dominance, the non-dominated filter and the knee.
#include <gtest/gtest.h>

#include <random>

#include "pareto/front_math.hpp"

namespace heliodrone::pareto {
namespace {

TEST(Hypervolume, StaircaseAndCubeByHand) {
  // (1,3), (2,2), (3,1) against (4,4): 3 + 2 + 1.
  EXPECT_DOUBLE_EQ(hypervolume({{1, 3}, {2, 2}, {3, 1}}, {4, 4}), 6.0);
  EXPECT_DOUBLE_EQ(hypervolume({{0, 0, 0}}, {1, 1, 1}), 1.0);
  // Two boxes in 3-D overlapping in a unit cube: 2 + 2 - 1.
  EXPECT_DOUBLE_EQ(hypervolume({{0, 0, 1}, {0, 1, 0}}, {1, 2, 2}), 3.0);
}

TEST(Hypervolume, DominatedAndOutsidePointsAddNothing) {
  const double base = hypervolume({{1, 3}, {2, 2}, {3, 1}}, {4, 4});
  EXPECT_DOUBLE_EQ(hypervolume({{1, 3}, {2, 2}, {3, 1}, {2.5, 2.5}, {5, 0}, {0, 4}}, {4, 4}), base);
  EXPECT_DOUBLE_EQ(hypervolume({}, {4, 4}), 0.0);
  EXPECT_DOUBLE_EQ(pagmo_hypervolume({{5, 5}}, {4, 4}), 0.0);
}

TEST(Hypervolume, OursEqualsPagmoOnRandomFronts) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 60; ++trial) {
      const int n = 1 + static_cast<int>(rng() % 60);
      std::vector<Vec> pts;
      for (int i = 0; i < n; ++i) {
        Vec p(m);
        if (trial % 2 == 0) {
          // On a sphere's octant: every point non-dominated.
          double s = 0;
          for (auto& x : p) x = u(rng), s += x * x;
          for (auto& x : p) x /= std::sqrt(s);
        } else {
          for (auto& x : p) x = u(rng);  // dominated ones mixed in
        }
        pts.push_back(p);
      }
      const Vec ref(m, 1.2);
      std::string by;
      const double ours = hypervolume(pts, ref), theirs = pagmo_hypervolume(pts, ref, &by);
      EXPECT_NEAR(ours, theirs, 1e-12 * std::max(1.0, theirs)) << m << "-D trial " << trial;
      EXPECT_NE(by.find(m == 2 ? "hv2d" : "hv3d"), std::string::npos);
    }
  }
}

TEST(Front, NondominatedDropsDominatedAndDuplicates) {
  const Vec tol{1e-9, 1e-9};
  const std::vector<Vec> pts{{1, 3}, {2, 2}, {2, 2}, {3, 1}, {2.5, 2.5}, {1, 3.5}, {3, 1 + 1e-12}};
  const auto keep = nondominated(pts, tol);
  EXPECT_EQ(keep, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_TRUE(dominates({1, 2}, {1, 3}, tol));
  EXPECT_FALSE(dominates({1, 3}, {1, 3}, tol));
  EXPECT_TRUE(weakly_dominates({1, 3}, {1, 3}, tol));
}

TEST(Front, ExactFilterEqualsThePairwiseOne) {
  // Zero tolerance takes the sorted path; a tolerance of 1e-300 the pairwise one: same answer.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> u(0, 12);  // coarse values: ties and duplicates
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 40; ++trial) {
      std::vector<Vec> pts(1 + rng() % 80, Vec(m));
      for (auto& p : pts)
        for (auto& x : p) x = u(rng);
      EXPECT_EQ(nondominated(pts, Vec(m, 0.0)), nondominated(pts, Vec(m, 1e-300))) << m << "-D trial " << trial;
    }
  }
}

TEST(Front, TheTwoDimensionalPrefilterKeepsThePairwiseAnswer) {
  // nondominated() skips the pairwise scan for 2-D points no other can reach; the answer must be
  // the pairwise rule's (dominated within tol, or a later duplicate within tol), here written out.
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> u(0, 30);
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Vec> pts(17 + rng() % 120, Vec(2));
    for (auto& p : pts) {
      const double x = u(rng) * 0.1;
      p = {x, trial % 2 ? 3.0 - x + u(rng) * 0.02 : u(rng) * 0.1};  // near a front, or scattered
    }
    const Vec tol{trial % 3 == 0 ? 0.05 : 1e-9, trial % 3 == 1 ? 0.05 : 1e-9};
    std::vector<std::size_t> expected;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      bool keep = true;
      for (std::size_t j = 0; j < pts.size() && keep; ++j) {
        if (j == i) continue;
        if (dominates(pts[j], pts[i], tol)) keep = false;
        if (j < i && weakly_dominates(pts[j], pts[i], tol) && weakly_dominates(pts[i], pts[j], tol)) keep = false;
      }
      if (keep) expected.push_back(i);
    }
    EXPECT_EQ(nondominated(pts, tol), expected) << "trial " << trial;
  }
}

TEST(Front, KneeIsTheBulgeTowardTheIdeal) {
  // A convex front with an obvious elbow at (1, 1) between (0, 10) and (10, 0).
  const std::vector<Vec> pts{{0, 10}, {0.5, 3}, {1, 1}, {3, 0.5}, {10, 0}};
  EXPECT_EQ(knee_index(pts), 2);
  // On the line through the extremes (or beyond it, away from the ideal): the point nearest the
  // normalised ideal, not an extreme.
  EXPECT_EQ(knee_index({{0, 10}, {5, 5}, {10, 0}}), 1);
  EXPECT_EQ(knee_index({{0, 10}, {6, 6}, {10, 0}}), 1);
  EXPECT_EQ(knee_index({{0, 10}, {8, 5}, {6, 7}, {10, 0}}), 2);  // 0.36 + 0.49 < 0.64 + 0.25
  EXPECT_EQ(knee_index({{0, 1}, {1, 0}}), -1);
  // 3-D: extremes on the plane x + y + z = 2; the point farthest toward the ideal is the knee.
  EXPECT_EQ(knee_index({{0, 1, 1}, {1, 0, 1}, {1, 1, 0}, {0.6, 0.6, 0.6}, {0.4, 0.5, 0.4}}), 4);
}

TEST(Front, KneeWhenTwoExtremesCoincide) {
  // Objectives 0 and 1 are best at one design (0, 0, 1); objective 2 at (1, 1, 0). The plane
  // through that line facing the ideal is x + y + 2z = 2 (normal (1, 1, 2) less its share along
  // (1, 1, -1)); (0.3, 0.3, 0.3) lies (2 - 1.2) / sqrt(6) = 0.33 beyond it, (0.5, 0.6, 0.4) 0.04.
  const std::vector<Vec> pts{{0, 0, 1}, {1, 1, 0}, {0.5, 0.6, 0.4}, {0.3, 0.3, 0.3}};
  EXPECT_EQ(knee_index(pts), 3);
  // The same with the two coinciding extremes listed twice.
  EXPECT_EQ(knee_index({{0, 0, 1}, {0, 0, 1}, {1, 1, 0}, {0.3, 0.3, 0.3}, {0.5, 0.6, 0.4}}), 3);
}

TEST(Front, DefaultReferenceIsTenPercentBeyondTheWorst) {
  const auto r = default_reference({{1, 30}, {3, 10}});
  EXPECT_DOUBLE_EQ(r[0], 3.2);
  EXPECT_DOUBLE_EQ(r[1], 32.0);
}

}  // namespace
}  // namespace heliodrone::pareto
