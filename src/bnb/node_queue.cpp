#include "bnb/node_queue.hpp"

#include <algorithm>

namespace heliodrone::bnb {

double leaves_in(const Sets& sets) {
  double n = 1;
  for (const auto& s : sets) n *= static_cast<double>(s.size());
  return n;
}

Node NodeQueue::take() {
  std::pop_heap(c.begin(), c.end(), comp);
  Node n = std::move(c.back());
  c.pop_back();
  return n;
}

bool OpenNodes::next(Node& out) {
  if (dive_) {
    out = std::move(*dive_);
    dive_.reset();
    return true;
  }
  if (queue_.empty()) return false;
  out = queue_.take();
  return true;
}

double OpenNodes::best_bound() const {
  double bound = kNoScore;
  if (!queue_.empty()) bound = queue_.top().bound;
  if (dive_) bound = std::max(bound, dive_->bound);
  return bound;
}

}  // namespace heliodrone::bnb
