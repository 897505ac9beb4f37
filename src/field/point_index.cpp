#include "field/point_index.hpp"

#include <algorithm>
#include <numeric>

namespace heliodrone {
namespace {

constexpr int kLeafSize = 8;

}  // namespace

PointIndex::PointIndex(const std::vector<Point2>& points)
    : PointIndex(points, [&] {
        std::vector<int> all(points.size());
        std::iota(all.begin(), all.end(), 0);
        return all;
      }()) {}

PointIndex::PointIndex(const std::vector<Point2>& points, std::vector<int> ids)
    : pts_(points), order_(std::move(ids)), leaf_of_(points.size(), -1), removed_(points.size(), 0) {
  if (order_.empty()) return;
  nodes_.reserve(2 * order_.size() / kLeafSize + 2);
  build(0, static_cast<int>(order_.size()), -1);
}

int PointIndex::build(int begin, int end, int parent) {
  Node node{
      pts_[order_[begin]].x_m, pts_[order_[begin]].x_m, pts_[order_[begin]].y_m, pts_[order_[begin]].y_m, begin, end};
  for (int i = begin; i < end; ++i) {
    const Point2& p = pts_[order_[i]];
    node.min_x = std::min(node.min_x, p.x_m), node.max_x = std::max(node.max_x, p.x_m);
    node.min_y = std::min(node.min_y, p.y_m), node.max_y = std::max(node.max_y, p.y_m);
  }
  node.parent = parent;
  node.alive = end - begin;
  const int self = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  const double wx = node.max_x - node.min_x, wy = node.max_y - node.min_y;
  // A small cell, or one whose points all coincide, is a leaf.
  if (end - begin <= kLeafSize || (wx == 0 && wy == 0)) {
    for (int i = begin; i < end; ++i) leaf_of_[order_[i]] = self;
    return self;
  }
  // Split at the median along the wider side: halves by count, whatever the spread, so the
  // depth is O(log n) for a line of points as for a square.
  const bool along_x = wx >= wy;
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
    const double ka = along_x ? pts_[a].x_m : pts_[a].y_m, kb = along_x ? pts_[b].x_m : pts_[b].y_m;
    return ka < kb || (ka == kb && a < b);
  });
  const int left = build(begin, mid, self);
  const int right = build(mid, end, self);
  nodes_[self].left = left;
  nodes_[self].right = right;
  return self;
}

void PointIndex::remove(int id) {
  if (id < 0 || id >= static_cast<int>(removed_.size()) || removed_[id] || leaf_of_[id] < 0) return;
  removed_[id] = 1;
  for (int n = leaf_of_[id]; n >= 0; n = nodes_[n].parent) --nodes_[n].alive;
}

double PointIndex::box_distance2(const Node& node, const Point2& q) const {
  const double dx = std::max({node.min_x - q.x_m, 0.0, q.x_m - node.max_x});
  const double dy = std::max({node.min_y - q.y_m, 0.0, q.y_m - node.max_y});
  return dx * dx + dy * dy;
}

// Keeps `best` the k smallest (distance^2, id) pairs seen, sorted.
void PointIndex::search(int n, const Point2& q, int skip, int k, std::vector<std::pair<double, int>>& best) const {
  const Node& node = nodes_[n];
  if (node.alive == 0) return;
  const bool full = static_cast<int>(best.size()) >= k;
  // Strictly farther only: a point at the same distance with a smaller id may still win the tie.
  if (full && box_distance2(node, q) > best.back().first) return;
  if (node.left < 0) {
    for (int i = node.begin; i < node.end; ++i) {
      const int id = order_[i];
      if (removed_[id] || id == skip) continue;
      const double dx = pts_[id].x_m - q.x_m, dy = pts_[id].y_m - q.y_m;
      const std::pair<double, int> cand{dx * dx + dy * dy, id};
      if (static_cast<int>(best.size()) >= k && !(cand < best.back())) continue;
      best.insert(std::upper_bound(best.begin(), best.end(), cand), cand);
      if (static_cast<int>(best.size()) > k) best.pop_back();
    }
    return;
  }
  int first = node.left, second = node.right;
  if (box_distance2(nodes_[second], q) < box_distance2(nodes_[first], q)) std::swap(first, second);
  search(first, q, skip, k, best);
  search(second, q, skip, k, best);
}

int PointIndex::nearest(const Point2& q) const {
  if (alive() == 0) return -1;
  std::vector<std::pair<double, int>> best;
  best.reserve(2);
  search(0, q, -1, 1, best);
  return best.empty() ? -1 : best.front().second;
}

std::vector<int> PointIndex::k_nearest(int id, int k) const {
  std::vector<int> out;
  if (k <= 0 || alive() == 0) return out;
  std::vector<std::pair<double, int>> best;
  best.reserve(static_cast<std::size_t>(k) + 1);
  search(0, pts_[id], id, k, best);
  out.reserve(best.size());
  for (const auto& b : best) out.push_back(b.second);
  return out;
}

}  // namespace heliodrone
