#pragma once
// The branch-and-bound's open nodes: the node type (its item sets, bound and warm start), the
// best-bound-first queue and the dive slot in front of it, which together decide which node the
// search takes next. Kept apart from the search (solver.cpp) so the selection order, which the
// results depend on (ties by node age), is stated in one place.

#include <array>
#include <limits>
#include <optional>
#include <queue>
#include <vector>

#include "problem.hpp"

namespace heliodrone::bnb {

// A node's item sets: the catalogue indices still open in each domain, ascending.
using Sets = std::array<std::vector<int>, kNumDomains>;

// The score (maximised) of nothing: no bound, no incumbent, infeasible.
inline constexpr double kNoScore = -std::numeric_limits<double>::infinity();

// The number of leaves below a node: the product of its sets' sizes.
double leaves_in(const Sets& sets);

struct Node {
  Sets sets;
  double bound = std::numeric_limits<double>::infinity();  // score (maximised)
  int depth = 0;
  long id = 0;
  std::vector<double> warm_x;
};

struct NodeOrder {
  // Best bound first; the older node on ties (determinism).
  bool operator()(const Node& a, const Node& b) const {
    if (a.bound != b.bound) return a.bound < b.bound;
    return a.id > b.id;
  }
};

// std::priority_queue whose best node is moved out, not copied (same order as top() and pop()).
class NodeQueue : public std::priority_queue<Node, std::vector<Node>, NodeOrder> {
 public:
  Node take();
};

// The nodes waiting: the dive (the node taken next, while the search dives for a first
// incumbent) and the queue behind it.
class OpenNodes {
 public:
  void push(Node node) { queue_.push(std::move(node)); }
  bool diving() const { return dive_.has_value(); }
  void dive(Node node) { dive_ = std::move(node); }
  // The next node into `out`: the dive's, else the queue's best; false when none is left.
  bool next(Node& out);
  // Queued nodes plus the dive.
  long size() const { return static_cast<long>(queue_.size()) + (dive_ ? 1 : 0); }
  // The best bound of the waiting nodes; kNoScore when there are none.
  double best_bound() const;

 private:
  NodeQueue queue_;
  std::optional<Node> dive_;
};

}  // namespace heliodrone::bnb
