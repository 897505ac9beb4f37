#include "model/flight_model.hpp"

#include <cmath>

#include <fmt/format.h>

namespace heliodrone {

const char* to_string(BatteryKind kind) { return kind == BatteryKind::kLipo ? "lipo" : "thesis"; }

const char* propulsion_model_name(PropulsionKind kind) {
  switch (kind) {
    case PropulsionKind::kMomentum: return "thesis";
    case PropulsionKind::kData: return "data";
    case PropulsionKind::kMotor: return "motor";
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

FlightPoint<double> optimistic_point(const FlightLeaf& leaf, double cap_lo_mAh, double cap_hi_mAh, double x_lo_kg,
                                     double x_hi_kg) {
  // The lightest point of the box sets every mass-driven field; the capacity's own effects
  // (C-rating, time per Ah, cost) and the payload are taken at their best ends.
  FlightPoint<double> out = flight_point<double>(leaf, cap_lo_mAh, x_lo_kg);
  if (!out.ok) return out;
  const auto& p = leaf.props;
  auto& s = out.state;
  const double per_ah = cap_lo_mAh > 0 ? s.flight_time_s / (cap_lo_mAh * 1e-3)
                                       : detail::pack_at(leaf, out.power_w).time_s_per_ah;
  s.flight_time_s = per_ah * cap_hi_mAh * 1e-3;
  s.battery_max_current_a = p.battery_max_discharge_c * cap_hi_mAh * 1e-3;
  s.battery_burst_current_a = p.battery_burst_discharge_c * cap_hi_mAh * 1e-3;
  // The wind time per Ah is at its best at the lightest point, like the hover's.
  if (leaf.wind) s.wind_flight_time_s = out.wind_time_s_per_ah * cap_hi_mAh * 1e-3;
  s.payload_kg = p.device_payload_kg + x_hi_kg;
  return out;  // cost stays at cap_lo, mass and currents at (cap_lo, x_lo)
}

}  // namespace heliodrone
