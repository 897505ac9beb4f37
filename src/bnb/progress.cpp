#include "bnb/progress.hpp"

namespace heliodrone::bnb {

bool ProgressReporter::due(bool force) {
  if (!callback_) return false;
  if (!force && std::chrono::duration<double>(Clock::now() - last_).count() < interval_s_) return false;
  last_ = Clock::now();
  return true;
}

bool ProgressReporter::report(long nodes, long open_nodes, double incumbent, double bound) const {
  Progress p;
  p.nodes = nodes;
  p.open_nodes = open_nodes;
  p.incumbent = incumbent;
  p.bound = bound;
  p.seconds = seconds_since(start_);
  return callback_(p);
}

}  // namespace heliodrone::bnb
