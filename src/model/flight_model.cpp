#include "model/flight_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

namespace heliodrone {

const char* to_string(BatteryKind kind) { return kind == BatteryKind::kLipo ? "lipo" : "thesis"; }

const char* propulsion_model_name(PropulsionKind kind) {
  switch (kind) {
    case PropulsionKind::kMomentum:
      return "thesis";
    case PropulsionKind::kData:
      return "data";
    case PropulsionKind::kMotor:
      return "motor";
  }
  return "unknown";
}

namespace detail {

PackAt pack_at(const FlightLeaf& leaf, double power_w) {
  PackAt a;
  if (!(power_w > 0) || !std::isfinite(power_w)) {
    a.why = fmt::format("battery power {} W must be positive", power_w);
    return a;
  }
  if (leaf.battery == BatteryKind::kThesis) {
    // t = DoD C V / P: per Ah, DoD V 3600 / P.
    const double v = leaf.props.voltage_v;
    a.time_s_per_ah = leaf.depth_of_discharge * v * 3600.0 / power_w;
    a.dtime = -a.time_s_per_ah / power_w;
    a.end_voltage_v = v;
    a.dend_voltage = 0;
    a.ok = true;
    return a;
  }
  auto d = constant_power_discharge(leaf.pack_per_ah, power_w);
  if (!d) {
    a.why = d.error().message;
    return a;
  }
  // The pack is 1 Ah: its time is the time per Ah of any capacity (R does not scale with it).
  a.time_s_per_ah = d->time_s / leaf.pack_per_ah.capacity_ah;
  a.dtime = d->dtime_s_per_w / leaf.pack_per_ah.capacity_ah;
  a.end_voltage_v = d->end_voltage_v;
  a.dend_voltage = d->dend_voltage_v_per_w;
  a.ok = true;
  return a;
}

}  // namespace detail

CruiseRange cruise_range(const FlightLeaf& leaf, double mass_kg, double stop_at_per_ah_m) {
  CruiseRange out;
  const double w = leaf.headwind_m_s, weight = leaf.gravity_m_s2 * mass_kg;
  const double lo = std::max(leaf.cruise_speed_min_m_s, w), hi = leaf.cruise_speed_max_m_s;
  out.speed_m_s = hi;
  auto f = [&](double v, double& per_ah) {
    ++out.evaluations;
    return detail::cruise_per_ah(leaf, weight, v, per_ah, out.why);
  };
  auto offer = [&](double v, double per_ah) {
    if (per_ah > out.per_ah_m) {
      out.per_ah_m = per_ah;
      out.speed_m_s = v;
    }
  };
  if (!(hi > lo)) {
    // One speed, or a headwind the fastest cruise cannot beat (no distance).
    double at_hi = 0;
    if (hi > w && !f(hi, at_hi)) return out;
    offer(hi, at_hi);
    out.ok = true;
    return out;
  }
  std::array<double, kCruiseGrid + 1> v{}, g{};
  for (int i = 0; i <= kCruiseGrid; ++i) {
    const auto k = static_cast<std::size_t>(i);
    v[k] = i == kCruiseGrid ? hi : lo + (hi - lo) * i / kCruiseGrid;
    if (!f(v[k], g[k])) return out;
    offer(v[k], g[k]);
    if (out.per_ah_m >= stop_at_per_ah_m) {
      out.ok = true;
      return out;
    }
  }
  // Golden section in [v_{k-1}, v_{k+1}] around each local maximum of the grid.
  constexpr double kInvPhi = 0.6180339887498949;
  const double resolution = 1e-9 * (hi - lo);
  for (int i = 0; i <= kCruiseGrid; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool left_ok = i == 0 || g[k] >= g[k - 1];
    const bool right_ok = i == kCruiseGrid || g[k] > g[k + 1];
    if (!left_ok || !right_ok) continue;
    double a = v[i == 0 ? 0 : k - 1], b = v[i == kCruiseGrid ? k : k + 1];
    double x1 = b - kInvPhi * (b - a), x2 = a + kInvPhi * (b - a), f1 = 0, f2 = 0;
    if (!f(x1, f1) || !f(x2, f2)) return out;
    while (b - a > resolution) {
      if (f1 >= f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - kInvPhi * (b - a);
        if (!f(x1, f1)) return out;
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + kInvPhi * (b - a);
        if (!f(x2, f2)) return out;
      }
    }
    offer(x1, f1);
    offer(x2, f2);
  }
  out.ok = true;
  return out;
}

FlightPoint<double> optimistic_point(const FlightLeaf& leaf, double cap_lo_mAh, double cap_hi_mAh, double x_lo_kg,
                                     double x_hi_kg) {
  // The lightest point of the box sets every mass-driven field; the capacity's own effects
  // (C-rating, time per Ah, cost) and the payload are taken at their best ends.
  FlightPoint<double> out = flight_point<double>(leaf, cap_lo_mAh, x_lo_kg, nullptr, false);
  if (!out.ok) return out;
  const auto& p = leaf.props;
  auto& s = out.state;
  const double per_ah =
      cap_lo_mAh > 0 ? s.flight_time_s / (cap_lo_mAh * 1e-3) : detail::pack_at(leaf, out.power_w).time_s_per_ah;
  s.flight_time_s = per_ah * cap_hi_mAh * 1e-3;
  s.battery_max_current_a = p.battery_max_discharge_c * cap_hi_mAh * 1e-3;
  s.battery_burst_current_a = p.battery_burst_discharge_c * cap_hi_mAh * 1e-3;
  // The wind time per Ah is at its best at the lightest point, like the hover's.
  if (leaf.wind) s.wind_flight_time_s = out.wind_time_s_per_ah * cap_hi_mAh * 1e-3;
  // So is the range per Ah at every speed (the power rises with the mass): the bound over all
  // speeds at the lightest point, at the largest capacity.
  if (leaf.cruise) {
    const auto c = cruise_to_limit(leaf, s.auw_kg, cap_hi_mAh);
    if (!c.ok) {
      out.ok = false;
      out.why = c.why;
      return out;
    }
    out.cruise_speed_m_s = c.speed_m_s;
    s.range_m = c.per_ah_m * cap_hi_mAh * 1e-3;
  }
  s.payload_kg = p.device_payload_kg + x_hi_kg;
  return out;  // cost stays at cap_lo, mass and currents at (cap_lo, x_lo)
}

}  // namespace heliodrone
