#include "bnb/propagation.hpp"

#include <algorithm>

namespace heliodrone::bnb {

bool propagate(const Problem& problem, const Propagation& how, Sets& sets,
               std::array<std::vector<double>, kNumDomains>& probes, BoxSummaries& base, long& items_removed) {
  bool base_current = false;  // base summarises sets as they are now
  for (int round = 0; round < std::max(1, how.rounds); ++round) {
    bool changed = false;
    base = summarise(problem, sets);
    for (int d = 0; d < kNumDomains; ++d) {
      auto& set = sets[static_cast<std::size_t>(d)];
      auto& scores = probes[static_cast<std::size_t>(d)];
      scores.assign(set.size(), kNoScore);
      if (set.size() <= 1) continue;
      std::size_t kept = 0;  // the items kept move to the front of the set, their scores with them
      // One copy per domain (the summaries are about a kilobyte): each probe below replaces only
      // this domain's summary, so the others stay the base's.
      BoxSummaries s = base;
      for (std::size_t k = 0; k < set.size(); ++k) {
        const int i = set[k];
        for_domain(d, [&](auto D) {
          auto& sum = s.get<D>();
          sum = {};
          sum.add(domain_items<D>(problem)[static_cast<std::size_t>(i)]);
        });
        const double score = how.probe(s);
        if (how.drop(score, sets, d, i)) {
          ++items_removed;
          continue;
        }
        set[kept] = i;
        scores[kept] = score;
        ++kept;
      }
      if (kept != set.size()) changed = true;
      set.resize(kept);
      scores.resize(kept);
      if (set.empty()) return false;
    }
    if (!changed) {
      base_current = true;
      break;
    }
  }
  if (!base_current) base = summarise(problem, sets);
  return true;
}

}  // namespace heliodrone::bnb
