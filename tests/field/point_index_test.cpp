// The k-d tree behind the visiting orders and the row bands: every answer equals a brute-force
// scan (distance, then the smaller index on ties) on random, degenerate and clustered point sets,
// with points removed as the nearest-neighbour tour removes them.
#include "field/point_index.hpp"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

namespace heliodrone {
namespace {

double d2(const Point2& a, const Point2& b) {
  const double dx = a.x_m - b.x_m, dy = a.y_m - b.y_m;
  return dx * dx + dy * dy;
}

// The k alive points nearest to q by (distance, index), skipping `skip`.
std::vector<int> brute(const std::vector<Point2>& pts, const std::vector<char>& alive, const Point2& q, int skip,
                       int k) {
  std::vector<std::pair<double, int>> all;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    if (alive[i] && i != skip) all.emplace_back(d2(pts[i], q), i);
  }
  std::sort(all.begin(), all.end());
  std::vector<int> out;
  for (int i = 0; i < std::min<int>(k, static_cast<int>(all.size())); ++i) out.push_back(all[i].second);
  return out;
}

// Removes points in nearest-neighbour-tour order from `start`, checking each answer, then checks
// k_nearest on a fresh index for every point.
void check_against_brute_force(const std::vector<Point2>& pts, const std::string& what) {
  SCOPED_TRACE(what);
  {
    PointIndex index(pts);
    std::vector<char> alive(pts.size(), 1);
    Point2 at = pts.front();
    for (std::size_t step = 0; step < pts.size(); ++step) {
      const int got = index.nearest(at);
      const auto want = brute(pts, alive, at, -1, 1);
      ASSERT_EQ(got, want.front()) << "step " << step;
      index.remove(got);
      alive[got] = 0;
      at = pts[got];
    }
    EXPECT_EQ(index.nearest(at), -1);
    EXPECT_EQ(index.alive(), 0);
  }
  PointIndex index(pts);
  const std::vector<char> alive(pts.size(), 1);
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    ASSERT_EQ(index.k_nearest(i, 8), brute(pts, alive, pts[i], i, 8)) << "point " << i;
  }
}

TEST(PointIndex, MatchesBruteForceOnRandomPoints) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-500, 500);
  std::vector<Point2> pts(700);
  for (auto& p : pts) p = {u(rng), u(rng)};
  check_against_brute_force(pts, "random square");
}

TEST(PointIndex, MatchesBruteForceOnDegenerateShapes) {
  check_against_brute_force({{0, 0}}, "one point");
  check_against_brute_force({{0, 0}, {0, 50}}, "the tower and one heliostat due north");
  std::vector<Point2> line;
  for (int i = 0; i < 300; ++i) line.push_back({0, 50.0 + 3 * i});
  check_against_brute_force(line, "a north-south line");
  std::vector<Point2> through;
  for (int i = -150; i < 150; ++i) through.push_back({2.0 * i, 1.0 * i});
  check_against_brute_force(through, "a line through the tower");
  std::vector<Point2> same(40, Point2{7, 7});
  same.push_back({8, 7});
  check_against_brute_force(same, "coincident points (ties broken by index)");
  std::vector<Point2> lattice;  // many equal distances
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) lattice.push_back({3.0 * i, 3.0 * j});
  check_against_brute_force(lattice, "a square lattice");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 10);
  std::vector<Point2> clusters;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 150; ++i) clusters.push_back({c * 5e6 + u(rng), -c * 3e6 + u(rng)});
  }
  check_against_brute_force(clusters, "clusters thousands of kilometres apart");
}

TEST(PointIndex, SubsetIndexSeesOnlyItsPoints) {
  std::vector<Point2> pts{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  PointIndex index(pts, {2, 3});
  EXPECT_EQ(index.built(), 2);
  EXPECT_EQ(index.nearest({0, 0}), 2);
  EXPECT_EQ(index.k_nearest(3, 4), std::vector<int>{2});
  index.remove(2);
  EXPECT_EQ(index.nearest({0, 0}), 3);
  PointIndex empty(pts, {});
  EXPECT_EQ(empty.nearest({0, 0}), -1);
}

}  // namespace
}  // namespace heliodrone
