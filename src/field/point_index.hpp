#pragma once
// Nearest-neighbour queries over a fixed set of 2-D points: a k-d tree (Bentley 1975) whose cells
// split at the points' median along the wider side of each cell, so its depth and its query cost
// follow the points, not the field's bounding box. A line of heliostats, a single one, a line
// through the tower or clusters kilometres apart cost the same as a square field of as many
// (a uniform grid sized from the bounding box does not: its cells are empty or crowded there).
//
// Complexity, n points: build O(n log n) time, O(n) memory; nearest() and k_nearest() visit
// O(log n + k) nodes on average whatever the points' layout (Friedman, Bentley & Finkel 1977),
// O(n) at worst when the query is equidistant from many points (a ring of heliostats seen from
// its centre: every tie is examined); remove() O(log n). Distances tie-break on the smaller
// index, so results do not depend on the order the tree visits its cells.

#include <utility>
#include <vector>

#include "field.hpp"

namespace heliodrone {

class PointIndex {
 public:
  // An index over all of `points`, or over the subset `ids` of them (indices into `points`).
  // Keeps a reference to `points`, which must outlive it and stay unchanged.
  explicit PointIndex(const std::vector<Point2>& points);
  PointIndex(const std::vector<Point2>& points, std::vector<int> ids);

  int built() const { return static_cast<int>(order_.size()); }  // points indexed
  int alive() const { return nodes_.empty() ? 0 : nodes_.front().alive; }

  // Takes point `id` out of later queries (it must be indexed and alive).
  void remove(int id);
  // The alive point nearest to q (smaller index on ties), or -1 when none is left.
  int nearest(const Point2& q) const;
  // Up to k alive points nearest to point `id` (not `id` itself), nearest first.
  std::vector<int> k_nearest(int id, int k) const;

 private:
  struct Node {
    double min_x, max_x, min_y, max_y;  // bounding box of the node's points
    int begin, end;                     // its points: order_[begin, end)
    int left = -1, right = -1;          // children (-1: a leaf)
    int parent = -1;
    int alive = 0;  // points not yet removed
  };
  int build(int begin, int end, int parent);
  double box_distance2(const Node& node, const Point2& q) const;
  void search(int node, const Point2& q, int skip, int k, std::vector<std::pair<double, int>>& best) const;

  const std::vector<Point2>& pts_;
  std::vector<int> order_;     // indexed point ids, grouped by leaf
  std::vector<Node> nodes_;    // nodes_[0] is the root
  std::vector<int> leaf_of_;   // point id -> its leaf (-1: not indexed)
  std::vector<char> removed_;  // point id -> removed
};

}  // namespace heliodrone
