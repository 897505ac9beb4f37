#pragma once
// Property boxes: the optimistic end of each hover-model property over a node's items.
// Each domain is summarised on its own (min mass, max disk area, max thrust per cell count,
// ...), so replacing one domain's summary by one item's (probing) costs O(1). combine() turns
// five summaries into HoverProperties at the optimistic corner: by the monotonicity stated in
// physics/hover_model.hpp, relaxed_solve() at that corner bounds every leaf below the node.
// Where one property enters the model twice with opposite effect (rotor count: more thrust
// sharing but more mass; propeller diameter: more disk area but a heavier frame), the two
// occurrences are bounded separately (fewest rotors for the mass, most for the sharing).
//
// Under the data and motor propulsion and the lipo battery the corner is still a thesis-form
// problem, solved with Problem::node_constants(), and still bounds every leaf below the node:
//  - power: each pair's battery-side power P(T) >= k T^1.5 on every hover thrust a leaf can have
//    (the refined power-law bound of propulsion/power_bounds.hpp, over the problem's thrust
//    range, 2:1 point included), expressed as the disk area 1 / (2 rho k^2) with M = share = 1
//    (PairItem::relax_disk_area_m2); the largest area of the node is its smallest k;
//  - avionics and payload electronics are left out (less power: a longer, lighter-loaded flight);
//  - voltage: the larger of the mean usable OCV and the end-of-flight voltage bound, so the
//    relaxation's currents (P / V) are below the leaves' end-of-flight currents and its energy
//    (capacity x DoD' x V, DoD' = DoD x mean OCV / V) is the usable-energy upper bound of
//    physics/battery_model.hpp;
//  - full-throttle thrust: each pair's model at the end-of-flight voltage bound of the cell
//    count and the site density (PairItem::max_thrust_n), above any leaf's at its own end voltage.
// tests/bnb/relaxed_solve_test.cpp checks it on random nodes under every model.

#include <array>
#include <tuple>
#include <type_traits>
#include <vector>

#include "../model/design_model.hpp"
#include "problem.hpp"
#include "relaxed_solve.hpp"

namespace heliodrone::bnb {

struct PairSummary {
  double mass_min_kg = kUnlimited, diameter_min_m = kUnlimited, area_max_m2 = 0;
  double motor_current_max_a = 0, price_min_usd = kUnlimited;
  unsigned cells_mask = 0;
  std::array<double, kMaxCellCounts> thrust_max_n{};  // per cell-count index
  void add(const PairItem& it);
};

struct EscSummary {
  double mass_min_kg = kUnlimited, current_max_a = 0, price_min_usd = kUnlimited;
  unsigned cells_mask = 0;
  void add(const EscItem& it);
};

struct FamilySummary {
  unsigned cells_mask = 0;
  // Per cell-count index.
  std::array<double, kMaxCellCounts> intercept_min_kg{}, slope_min_kg{}, c_max{}, usd_min{}, cap_lo{}, cap_hi{};
  FamilySummary();
  void add(const FamilyItem& it);
};

struct CountSummary {
  int min = 1 << 30, max = -1;
  void add(int v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
};

struct BoxSummaries {
  PairSummary pairs;
  EscSummary escs;
  FamilySummary families;
  CountSummary rotors, devices;
  // Domain D's summary, the members in Domain order (for loops over the domains: for_domain()).
  template <Domain D>
  auto& get() {
    return std::get<D>(std::tie(pairs, escs, families, rotors, devices));
  }
  template <Domain D>
  const auto& get() const {
    return std::get<D>(std::tie(pairs, escs, families, rotors, devices));
  }
};

// The problem's items of domain D (what BoxSummaries::get<D>() summarises).
template <Domain D>
const auto& domain_items(const Problem& problem) {
  if constexpr (D == kPairs) {
    return problem.pairs();
  } else if constexpr (D == kEscs) {
    return problem.escs();
  } else if constexpr (D == kFamilies) {
    return problem.families();
  } else if constexpr (D == kRotors) {
    return problem.rotors();
  } else {
    static_assert(D == kDevices);
    return problem.devices();
  }
}

// Calls f(std::integral_constant<Domain, d>{}): the run-time domain as a compile-time one, so a
// loop over the domains reaches each one's summary (get<D>()) and items (domain_items<D>()) in
// one body. The one switch over the domains.
template <class F>
void for_domain(int d, F&& f) {
  switch (d) {
    case kPairs:
      f(std::integral_constant<Domain, kPairs>{});
      break;
    case kEscs:
      f(std::integral_constant<Domain, kEscs>{});
      break;
    case kFamilies:
      f(std::integral_constant<Domain, kFamilies>{});
      break;
    case kRotors:
      f(std::integral_constant<Domain, kRotors>{});
      break;
    case kDevices:
      f(std::integral_constant<Domain, kDevices>{});
      break;
  }
}

// The five summaries of a node's item sets.
BoxSummaries summarise(const Problem& problem, const std::array<std::vector<int>, kNumDomains>& sets);

// A node's relaxation: its optimistic properties, the problem's setup (by pointer: a copy of its
// constraint limits per probe cost a fifth of a front's time) and the capacities of its packs.
struct Box {
  bool compatible = false;  // false: no cell count is shared by the pairs, ESCs and families
  DesignProperties<double> props;
  const SolveSetup* base = nullptr;  // the problem's setup(); set when compatible
  CapacityRange capacity;
  DesignObjective objective() const { return base->objective; }
  double capacity_step_mAh() const { return base->capacity_step_mAh; }
  // The setup with the node's capacity range (a copy, for the NLP relaxation).
  SolveSetup setup() const {
    SolveSetup s = *base;
    s.capacity_min_mAh = capacity.min_mAh;
    s.capacity_max_mAh = capacity.max_mAh;
    return s;
  }
};

inline RelaxedSolution relaxed_solve(const Box& box, const PhysicsConstants& c,
                                     double prune_below_score = -kUnlimited) {
  return relaxed_solve(box.props, *box.base, c, box.capacity, prune_below_score);
}

Box combine(const Problem& problem, const BoxSummaries& s);

}  // namespace heliodrone::bnb
