#pragma once
// Propagation of a branch-and-bound node: each item of each domain probed with the rest of the
// node at its optimistic corner (its own summary in place of its domain's), the items whose
// probe is infeasible or cannot beat the incumbent dropped, for a number of rounds or until
// nothing changes. Kept apart from the search (solver.cpp): what a probe costs and what counts as
// beaten (incumbent, cutoff, tie tracking) stay the search's, passed in as callbacks.

#include <array>
#include <functional>
#include <vector>

#include "box.hpp"
#include "node_queue.hpp"

namespace heliodrone::bnb {

struct Propagation {
  // The score of a box's summaries (kNoScore when infeasible).
  std::function<double(const BoxSummaries&)> probe;
  // Whether an item whose probe scored `score` is dropped: `sets` is the node's, whose domain d
  // is being rewritten (only its other domains are to be read), `item` the one probed.
  std::function<bool(double score, const Sets& sets, int d, int item)> drop;
  int rounds = 1;  // at least one is run
};

// Propagates `sets` in place. probes[d] receives the probe scores of sets[d]'s items kept
// (kNoScore for a domain of one item); base the summaries of the sets as they end. items_removed
// counts the items dropped. False when a domain ran empty (base is then not set).
bool propagate(const Problem& problem, const Propagation& how, Sets& sets,
               std::array<std::vector<double>, kNumDomains>& probes, BoxSummaries& base, long& items_removed);

}  // namespace heliodrone::bnb
