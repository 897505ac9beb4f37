#include "bnb/box.hpp"

#include <algorithm>
#include <bit>

namespace heliodrone::bnb {

void PairSummary::add(const PairItem& it) {
  mass_min_kg = std::min(mass_min_kg, it.mass_kg);
  diameter_min_m = std::min(diameter_min_m, it.diameter_m);
  area_max_m2 = std::max(area_max_m2, it.relax_disk_area_m2);
  motor_current_max_a = std::max(motor_current_max_a, it.motor_max_current_a);
  price_min_usd = std::min(price_min_usd, it.price_usd);
  cells_mask |= it.cells_mask;
  // Over the pair's cell counts only (usually one of the sixteen).
  for (unsigned bits = it.cells_mask; bits != 0; bits &= bits - 1) {
    const auto i = static_cast<std::size_t>(std::countr_zero(bits));
    thrust_max_n[i] = std::max(thrust_max_n[i], it.max_thrust_n[i]);
  }
}

void EscSummary::add(const EscItem& it) {
  mass_min_kg = std::min(mass_min_kg, it.mass_kg);
  current_max_a = std::max(current_max_a, it.max_current_a);
  price_min_usd = std::min(price_min_usd, it.price_usd);
  cells_mask |= it.cells_mask;
}

FamilySummary::FamilySummary() {
  intercept_min_kg.fill(kUnlimited);
  slope_min_kg.fill(kUnlimited);
  c_max.fill(0);
  usd_min.fill(kUnlimited);
  cap_lo.fill(kUnlimited);
  cap_hi.fill(0);
}

void FamilySummary::add(const FamilyItem& it) {
  const auto i = static_cast<std::size_t>(it.cell_index);
  cells_mask |= 1u << i;
  intercept_min_kg[i] = std::min(intercept_min_kg[i], it.family.intercept_g / 1000.0);
  slope_min_kg[i] = std::min(slope_min_kg[i], it.family.slope_g_per_mAh / 1000.0);
  c_max[i] = std::max(c_max[i], it.max_discharge_c);
  usd_min[i] = std::min(usd_min[i], it.price_per_mAh.usd);
  cap_lo[i] = std::min(cap_lo[i], it.capacity_min_mAh);
  cap_hi[i] = std::max(cap_hi[i], it.capacity_max_mAh);
}

BoxSummaries summarise(const Problem& problem, const std::array<std::vector<int>, kNumDomains>& sets) {
  BoxSummaries s;
  for (int d = 0; d < kNumDomains; ++d) {
    for_domain(d, [&](auto D) {
      auto& sum = s.get<D>();
      const auto& items = domain_items<D>(problem);
      for (int i : sets[D]) sum.add(items[static_cast<std::size_t>(i)]);
    });
  }
  return s;
}

Box combine(const Problem& problem, const BoxSummaries& s) {
  Box box;
  const unsigned mask = s.pairs.cells_mask & s.escs.cells_mask & s.families.cells_mask;
  if (mask == 0 || s.rotors.max < 0 || s.devices.max < 0) return box;
  box.compatible = true;
  auto& p = box.props;
  double thrust = 0, intercept = kUnlimited, slope = kUnlimited, c_max = 0, usd = kUnlimited;
  double cap_lo = kUnlimited, cap_hi = 0;
  int top_cell = 0;
  for (unsigned bits = mask; bits != 0; bits &= bits - 1) {  // the shared cell counts only
    const int i = std::countr_zero(bits);
    top_cell = i;
    thrust = std::max(thrust, s.pairs.thrust_max_n[i]);
    intercept = std::min(intercept, s.families.intercept_min_kg[i]);
    slope = std::min(slope, s.families.slope_min_kg[i]);
    c_max = std::max(c_max, s.families.c_max[i]);
    usd = std::min(usd, s.families.usd_min[i]);
    cap_lo = std::min(cap_lo, s.families.cap_lo[i]);
    cap_hi = std::max(cap_hi, s.families.cap_hi[i]);
  }
  const int n_lo = s.rotors.min, n_hi = s.rotors.max;
  const double payload = problem.payload_per_device_kg();
  p.mass_fixed_kg = n_lo * (s.pairs.mass_min_kg + s.escs.mass_min_kg) +
                    problem.frame_mass_kg(n_lo, s.pairs.diameter_min_m) + problem.fixed_mass_kg() +
                    s.devices.min * payload;
  p.rotors = n_hi;
  p.disk_area_m2 = s.pairs.area_max_m2;
  p.voltage_v = problem.relaxation_voltage_v(top_cell);
  p.max_thrust_per_rotor_n = thrust;
  p.motor_max_current_a = s.pairs.motor_current_max_a;
  p.esc_max_current_a = s.escs.current_max_a;
  p.battery_intercept_kg = intercept;
  p.battery_slope_kg_per_mAh = slope;
  p.battery_max_discharge_c = c_max;
  p.device_payload_kg = s.devices.max * payload;
  p.cost_fixed_usd = n_lo * (s.pairs.price_min_usd + s.escs.price_min_usd) + problem.frame_cost_usd();
  p.battery_usd_per_mAh = usd;
  p.gust_drag_n = problem.gust_drag_n();  // the same for every leaf
  box.base = &problem.setup();
  box.capacity = {cap_lo, cap_hi};
  return box;
}

}  // namespace heliodrone::bnb
