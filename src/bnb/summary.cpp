// Re-checking a design with the physics layer, self-contained design records, and the Summary's
// reports.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "bnb/solver.hpp"
#include "core/units.hpp"
#include "physics/propulsion.hpp"
#include "physics/sizing.hpp"
#include "propulsion/flight_energy.hpp"

namespace heliodrone::bnb {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

ConstraintCheck make_check(Constraint k, double value, double limit, double active_tolerance) {
  const auto& d = constraint_def(k);
  ConstraintCheck c;
  c.name = d.key;
  c.sense = d.sense;
  c.unit = d.unit;
  c.value = value;
  c.limit = limit;
  const double scale = std::max(std::abs(limit), 1e-12);
  c.slack = d.sense == Sense::kAtLeast ? value - limit : limit - value;
  c.violation = -c.slack / scale;
  c.active = std::abs(c.slack) <= active_tolerance * scale;
  return c;
}

// The table's rows at an independently computed state (`props`, `s`), cell_voltage from the items.
void append_rows(const Problem& pb, const DesignPoint& d, const DesignProperties<double>& props,
                 const DesignState<double>& s, double active_tolerance, DesignCheck& out) {
  const auto& pair = pb.pairs()[static_cast<std::size_t>(d.leaf[kPairs])];
  const auto& esc = pb.escs()[static_cast<std::size_t>(d.leaf[kEscs])];
  const auto& fam = pb.families()[static_cast<std::size_t>(d.leaf[kFamilies])];
  const auto& lim = pb.setup().limits;
  for (const auto& def : constraint_table()) {
    if (!lim.on(def.id)) continue;
    if (def.id == Constraint::kCellVoltage) {
      int lo = std::max(pair.cells_lo, esc.cells_lo);
      int hi = std::min(pair.cells_hi > 0 ? pair.cells_hi : 1000, esc.cells_hi > 0 ? esc.cells_hi : 1000);
      if (pair.fixed_cells > 0) lo = std::max(lo, pair.fixed_cells), hi = std::min(hi, pair.fixed_cells);
      const auto cv = cell_voltage_check(fam.family.cells, lo, hi >= 1000 ? 0 : hi);
      // Reported as the cells outside the allowed range; the limit is the range's top.
      ConstraintCheck row =
          make_check(Constraint::kCellVoltage, fam.family.cells, hi >= 1000 ? fam.family.cells : hi, 0);
      row.violation = cv.outside;
      row.slack = -cv.outside;
      row.active = cv.at_bound;
      out.constraints.push_back(row);
      continue;
    }
    if (!applies(def.id, props)) continue;
    out.constraints.push_back(
        make_check(def.id, constraint_value(def.id, props, s), lim.limit(def.id), active_tolerance));
  }
}

// Checks at one capacity; appends the constraint rows to `out`.
bool check_at(const Problem& pb, const DesignPoint& d, double capacity_mAh, double active_tolerance, DesignCheck& out) {
  const auto& pair = pb.pairs()[static_cast<std::size_t>(d.leaf[kPairs])];
  const auto& esc = pb.escs()[static_cast<std::size_t>(d.leaf[kEscs])];
  const auto& fam = pb.families()[static_cast<std::size_t>(d.leaf[kFamilies])];
  const int n = pb.rotors()[static_cast<std::size_t>(d.leaf[kRotors])];
  const int k = pb.devices()[static_cast<std::size_t>(d.leaf[kDevices])];
  const auto& c = pb.constants();
  const auto& lim = pb.setup().limits;
  // Mass built up again from the items (not from DesignProperties).
  const double payload_kg = k * pb.payload_per_device_kg() + d.extra_payload_kg;
  const double mass_without_battery =
      n * (pair.mass_kg + esc.mass_kg) + pb.frame_mass_kg(n, pair.diameter_m) + pb.fixed_mass_kg() + payload_kg;
  const double voltage = pack_voltage_v(fam.family.cells, c);
  const double tmax = pair.max_thrust_n[static_cast<std::size_t>(fam.cell_index)];
  MomentumPropulsion prop(pair.diameter_m, pair.pitch_m, voltage, c,
                          std::isfinite(tmax) ? std::optional<double>(tmax) : std::nullopt);
  HoverInput in;
  in.rotors = n;
  in.mass_without_battery_kg = mass_without_battery;
  in.battery = fam.family;
  in.battery.max_discharge_c = fam.max_discharge_c;
  in.capacity_mAh = capacity_mAh;
  auto r = evaluate_hover(in, prop, c);
  if (!r) {
    out.ok = false;
    out.message = r.error().message;
    return false;
  }
  out.ok = true;
  out.flight_time_min = r->flight_time_s / 60.0;
  out.auw_kg = r->auw_kg;
  out.battery_mass_kg = r->battery_mass_kg;
  out.hover_current_a = r->battery_current_a;
  out.hover_power_w = r->battery_current_a * r->battery_voltage_v;
  out.motor_current_a = r->rotor.current_a;
  out.thrust_to_weight = r->thrust_to_weight.value_or(kInf);
  out.battery_current_margin = r->battery_current_margin;
  out.rpm = r->rotor.rpm;
  out.torque_nm = r->rotor.torque_nm;
  out.cost_usd = n * (pair.price_usd + esc.price_usd) + pb.frame_cost_usd() + fam.price_per_mAh.usd * capacity_mAh;
  out.payload_kg = payload_kg;
  out.max_thrust_n = n * tmax;

  // The table's evaluators on this independently computed state; the 2:1 point's current from
  // the propulsion model at that thrust.
  DesignProperties<double> props;
  props.mass_fixed_kg = mass_without_battery - d.extra_payload_kg;
  props.rotors = n;
  props.voltage_v = voltage;
  props.max_thrust_per_rotor_n = tmax;
  props.motor_max_current_a = pair.motor_max_current_a;
  props.esc_max_current_a = esc.max_current_a;
  props.device_payload_kg = k * pb.payload_per_device_kg();
  DesignState<double> s;
  s.auw_kg = r->auw_kg;
  s.thrust_per_rotor_n = r->thrust_per_rotor_n;
  s.motor_current_a = r->rotor.current_a;
  s.battery_current_a = r->battery_current_a;
  s.battery_max_current_a = r->battery_max_current_a;
  s.flight_time_s = r->flight_time_s;
  auto at_2to1 = prop.at_thrust(lim.thrust_factor_2to1() * r->thrust_per_rotor_n);
  s.motor_current_2to1_a = at_2to1 ? at_2to1->current_a : kInf;
  s.payload_kg = payload_kg;
  s.cost_usd = out.cost_usd;
  append_rows(pb, d, props, s, active_tolerance, out);
  return true;
}

// The same under the data, motor and lipo models: the pair's propulsion model (power_at, which
// refuses thrust beyond full throttle at the end-of-flight voltage only through the thrust row),
// a discharge of the design's own pack, the mass built up again from the items.
bool check_at_model(const Problem& pb, const DesignPoint& d, double capacity_mAh, double active_tolerance,
                    DesignCheck& out) {
  const auto& pair = pb.pairs()[static_cast<std::size_t>(d.leaf[kPairs])];
  const auto& esc = pb.escs()[static_cast<std::size_t>(d.leaf[kEscs])];
  const auto& fam = pb.families()[static_cast<std::size_t>(d.leaf[kFamilies])];
  const int n = pb.rotors()[static_cast<std::size_t>(d.leaf[kRotors])];
  const int k = pb.devices()[static_cast<std::size_t>(d.leaf[kDevices])];
  const auto& c = pb.constants();
  const auto& fm = pb.flight_model();
  const auto& lim = pb.setup().limits;
  const double payload_kg = k * pb.payload_per_device_kg() + d.extra_payload_kg;
  const double mass_without_battery =
      n * (pair.mass_kg + esc.mass_kg) + pb.frame_mass_kg(n, pair.diameter_m) + pb.fixed_mass_kg() + payload_kg;
  const double battery_kg = fam.family.mass_g(capacity_mAh) / 1000.0;
  const double auw = mass_without_battery + battery_kg;
  const double thrust = c.gravity_m_s2 * auw / n;
  const PropulsionModel& prop = *pair.propulsion;
  const AirAndSupply air{c.air_density_kg_m3, 0.0};
  auto fail = [&](const std::string& why) {
    out.ok = false;
    out.message = why;
    return false;
  };
  auto hover = prop.power_curve_at(thrust, air);
  if (!hover) return fail(hover.error().message);
  const double power = n * hover->battery_power_w + fm.extra_power_w();
  const double capacity_ah = capacity_mAh / 1000.0;
  double time_s = 0, end_v = 0, end_i = 0, end_soc = 0;
  if (fm.battery == BatteryKind::kThesis) {
    end_v = pack_voltage_v(fam.family.cells, c);
    end_i = power / end_v;
    time_s = c.depth_of_discharge * capacity_ah * 3600.0 / end_i;
    end_soc = 1.0 - c.depth_of_discharge;
  } else {
    auto dis = constant_power_discharge(pb.lipo_pack(fam.family.cells, capacity_ah), power);
    if (!dis) return fail(dis.error().message);
    time_s = dis->time_s;
    end_v = dis->end_voltage_v;
    end_i = dis->peak_current_a;
    end_soc = dis->end_soc;
  }
  const double share = fm.propulsion == PropulsionKind::kMomentum ? c.motor_current_share : 1.0;
  double tmax = kInf;
  if (fm.propulsion == PropulsionKind::kMomentum) {
    tmax = pair.max_thrust_n[static_cast<std::size_t>(fam.cell_index)];
  } else if (auto mt = prop.max_thrust_at({c.air_density_kg_m3, end_v})) {
    tmax = mt->thrust_n;
  }
  auto at_2to1 = prop.power_curve_at(lim.thrust_factor_2to1() * thrust, air);
  if (!at_2to1) return fail(at_2to1.error().message);
  out.ok = true;
  out.flight_time_min = time_s / 60.0;
  out.auw_kg = auw;
  out.battery_mass_kg = battery_kg;
  out.hover_power_w = power;
  out.hover_current_a = end_i;
  out.motor_current_a = share * hover->battery_power_w / end_v;
  out.thrust_to_weight = tmax / thrust;
  out.battery_current_margin = fam.max_discharge_c * capacity_ah / end_i;
  out.rpm = hover->rpm;
  const double omega = hover->rpm * 2.0 * 3.141592653589793 / 60.0;
  out.torque_nm = omega > 0 && hover->shaft_power_w > 0 ? hover->shaft_power_w / omega : 0.0;
  out.cost_usd = n * (pair.price_usd + esc.price_usd) + pb.frame_cost_usd() + fam.price_per_mAh.usd * capacity_mAh;
  out.payload_kg = payload_kg;
  out.max_thrust_n = n * tmax;
  out.end_voltage_v = end_v;
  out.end_current_a = end_i;
  out.end_soc = end_soc;
  DesignProperties<double> props;
  props.mass_fixed_kg = mass_without_battery - d.extra_payload_kg;
  props.rotors = n;
  props.voltage_v = pack_voltage_v(fam.family.cells, c);
  props.max_thrust_per_rotor_n = tmax;
  props.motor_max_current_a = pair.motor_max_current_a;
  props.esc_max_current_a = esc.max_current_a;
  props.device_payload_kg = k * pb.payload_per_device_kg();
  DesignState<double> s;
  s.auw_kg = auw;
  s.thrust_per_rotor_n = thrust;
  s.shaft_power_w = share * hover->battery_power_w;
  s.motor_current_a = out.motor_current_a;
  s.battery_current_a = end_i;
  s.battery_max_current_a = fam.max_discharge_c * capacity_ah;
  s.flight_time_s = time_s;
  s.motor_current_2to1_a = share * at_2to1->battery_power_w / end_v;
  s.payload_kg = payload_kg;
  s.cost_usd = out.cost_usd;
  // Flight beyond hover (model/flight_model.hpp's formulas), from the items again.
  props.gust_drag_n = pb.gust_drag_n();
  props.esc_burst_current_a = esc.burst_current_a;
  props.battery_burst_discharge_c = fam.burst_discharge_c;
  const double weight = c.gravity_m_s2 * auw;
  s.gust_thrust_n = std::hypot(weight, props.gust_drag_n);
  s.battery_burst_current_a = fam.burst_discharge_c * capacity_ah;
  const auto& b = fm.beyond;
  const double phi = pb.profile_share(d.leaf);
  const double eta = fm.propulsion == PropulsionKind::kMomentum ? c.motor_current_share : kAssumedDriveEfficiency;
  const double rho = c.air_density_kg_m3;
  if (lim.on(Constraint::kTakeoffMotorCurrent) || lim.on(Constraint::kTakeoffEscCurrent) ||
      lim.on(Constraint::kTakeoffBatteryCurrent)) {
    // Momentum climb on the induced share (T V_c + (1 - phi) P x), the profile share as in hover,
    // the climb work at the drive efficiency.
    const double climb_w =
        climb_shaft_power_w(thrust, pair.disk_area_m2, rho, (1 - phi) * hover->battery_power_w, 0.0, b.climb_rate_m_s) +
        phi * hover->battery_power_w + thrust * b.climb_rate_m_s * (1.0 / eta - 1.0);
    s.takeoff_motor_current_a = share * climb_w / end_v;
    s.takeoff_battery_current_a = (n * climb_w + fm.extra_power_w()) / end_v;
  }
  // Level flight at airspeed v: battery power, and the time the design's own pack holds it.
  auto level_w = [&](double v) -> Expected<double> {
    const double dv = b.drag_n(rho, v);
    const double tv = std::hypot(weight, dv) / n;
    auto at_v = prop.power_curve_at(tv, air);
    if (!at_v) return at_v.error();
    const double y = level_flight_induced_ratio(v / hover_induced_velocity_m_s(tv, pair.disk_area_m2, rho));
    return n * at_v->battery_power_w * ((1 - phi) * y + phi) + dv * v / eta + fm.extra_power_w();
  };
  auto time_at = [&](double power_w) -> Expected<double> {
    if (fm.battery == BatteryKind::kThesis) return c.depth_of_discharge * capacity_ah * 3600.0 * end_v / power_w;
    auto dis = constant_power_discharge(pb.lipo_pack(fam.family.cells, capacity_ah), power_w);
    if (!dis) return dis.error();
    return dis->time_s;
  };
  if (lim.on(Constraint::kMinWindFlightTime)) {
    auto wind_w = level_w(b.wind_m_s);
    if (!wind_w) return fail(wind_w.error().message);
    auto t = time_at(*wind_w);
    if (!t) return fail(t.error().message);
    s.wind_flight_time_s = *t;
  }
  if (lim.on(Constraint::kMinRange)) {
    // The best-range speed by the optimiser's search (cruise_range); the range there
    // from the design's own pack (a pack that cannot hold the power flies no distance).
    DesignProperties<double> lp;
    if (!pb.leaf_properties(d.leaf, lp)) return fail("the design's items cannot fly together");
    const FlightLeaf leaf = pb.flight_leaf(d.leaf, lp, lim);
    const auto best = cruise_range(leaf, auw);
    if (!best.ok) return fail(best.why);
    auto cruise_w = level_w(best.speed_m_s);
    if (!cruise_w) return fail(cruise_w.error().message);
    auto t = time_at(*cruise_w);
    s.range_m = t ? std::max(0.0, best.speed_m_s - b.wind_m_s) * *t : 0.0;
    out.cruise = true;
    out.cruise_speed_m_s = best.speed_m_s;
    out.cruise_headwind_m_s = b.wind_m_s;
    out.range_km = s.range_m / 1000.0;
    const double lo = std::max(leaf.cruise_speed_min_m_s, leaf.headwind_m_s), hi = leaf.cruise_speed_max_m_s;
    out.cruise_at_max = best.speed_m_s >= hi - 1e-9 * hi;
    out.cruise_at_min = !out.cruise_at_max && best.speed_m_s <= lo + 1e-9 * hi;
  }
  append_rows(pb, d, props, s, active_tolerance, out);
  return true;
}

bool check_at_any(const Problem& pb, const DesignPoint& d, double capacity_mAh, double active_tolerance,
                  DesignCheck& out) {
  out.models = fmt::format("propulsion {}, battery {}", propulsion_model_name(pb.flight_model().propulsion),
                           to_string(pb.flight_model().battery));
  return pb.closed_form() ? check_at(pb, d, capacity_mAh, active_tolerance, out)
                          : check_at_model(pb, d, capacity_mAh, active_tolerance, out);
}

}  // namespace

DesignCheck check_design(const Problem& problem, const DesignPoint& design, double active_tolerance) {
  DesignCheck out;
  if (problem.setup().objective == DesignObjective::kMaxScreeningScore) {
    // Every listed capacity must pass; keep the worst row of each constraint.
    DesignCheck worst;
    bool first = true;
    for (double cap : problem.setup().screening_capacities_mAh) {
      DesignCheck one;
      if (!check_at_any(problem, design, cap, active_tolerance, one)) return one;
      if (first) {
        worst = one;
        first = false;
      } else {
        for (std::size_t i = 0; i < one.constraints.size() && i < worst.constraints.size(); ++i) {
          if (one.constraints[i].violation > worst.constraints[i].violation) worst.constraints[i] = one.constraints[i];
        }
      }
    }
    DesignCheck at_design;
    check_at_any(problem, design, design.capacity_mAh, active_tolerance, at_design);
    at_design.constraints = worst.constraints;
    out = at_design;
  } else {
    check_at_any(problem, design, design.capacity_mAh, active_tolerance, out);
  }
  out.worst_violation = -kInf;
  for (const auto& c : out.constraints) out.worst_violation = std::max(out.worst_violation, c.violation);
  if (out.constraints.empty()) out.worst_violation = 0;
  return out;
}

DesignRecord describe_design(const Problem& pb, const DesignPoint& point, double active_tolerance) {
  DesignRecord r;
  const auto& leaf = point.leaf;
  const auto& pair = pb.pairs()[static_cast<std::size_t>(leaf[kPairs])];
  const auto& esc = pb.escs()[static_cast<std::size_t>(leaf[kEscs])];
  const auto& fam = pb.families()[static_cast<std::size_t>(leaf[kFamilies])];
  r.point = point;
  r.label = pb.describe(leaf);
  r.motor = pair.motor_id;
  r.propeller = pair.propeller_id;
  r.combination = pair.combination_id;
  r.esc = esc.id;
  r.battery = fam.family.name;
  r.cells = fam.family.cells;
  r.rotors = pb.rotors()[static_cast<std::size_t>(leaf[kRotors])];
  r.devices = pb.devices()[static_cast<std::size_t>(leaf[kDevices])];
  r.diameter_in = units::m_to_inch(pair.diameter_m);
  r.pitch_in = units::m_to_inch(pair.pitch_m);
  r.capacity_mAh = point.capacity_mAh;
  r.extra_payload_g = point.extra_payload_kg * 1000.0;
  r.objective = point.objective;
  if (fam.fitted_range && (point.capacity_mAh < fam.family.min_capacity_mAh * (1 - 1e-9) ||
                           point.capacity_mAh > fam.family.max_capacity_mAh * (1 + 1e-9))) {
    r.capacity_extrapolated = true;
    r.extrapolation_note =
        fmt::format("{:.0f} mAh is outside the {:.0f}-{:.0f} mAh packs the {} line was fitted to", point.capacity_mAh,
                    fam.family.min_capacity_mAh, fam.family.max_capacity_mAh, fam.family.name);
  }
  auto note = [&](const char* part, const Price& p) {
    if (p.estimated) r.price_notes.push_back(fmt::format("{} {:.0f} USD {}", part, p.usd, p.basis));
  };
  note("motor", pair.motor_price);
  note("propeller", pair.propeller_price);
  note("ESC", esc.price);
  if (fam.price_per_mAh.estimated) {
    r.price_notes.push_back(
        fmt::format("battery {:.0f} USD {}", fam.price_per_mAh.usd * point.capacity_mAh, fam.price_per_mAh.basis));
  }
  r.price_notes.push_back(fmt::format("frame {:.0f} USD ([prices] frame_usd)", pb.frame_cost_usd()));
  r.check = check_design(pb, point, active_tolerance);
  return r;
}

std::string Summary::brief_report() const {
  std::string s = fmt::format("{} ({}): {}", to_string(solver), nlp_backend, to_string(status));
  if (best) s += fmt::format(", objective {:.6g}", objective);
  if (std::isfinite(gap)) s += fmt::format(", gap {:.2e}", gap);
  s += fmt::format(", {} nodes, {} leaf solves, {} node NLPs, {:.3f} s", nodes, leaf_solves, relaxation_nlps.total(),
                   seconds_total);
  return s;
}

std::string Summary::full_report() const {
  std::string s;
  s += fmt::format("solver          {} (NLP: {})\n", to_string(solver), nlp_backend);
  s += fmt::format("status          {}: {}\n", to_string(status), message);
  if (best) {
    s += fmt::format("objective       {:.9g}\n", objective);
    s += fmt::format("best bound      {:.9g} (gap {:.3e})\n", best_bound, gap);
    s += fmt::format("worst violation {:.3e} (re-checked with evaluate_hover; <= 0 holds)\n", worst_violation);
  }
  s += fmt::format("combinations    {:.0f}\n", combinations);
  s += fmt::format("nodes           {} ({} pruned, {} infeasible, {} items removed by propagation)\n", nodes,
                   pruned_nodes, infeasible_nodes, items_removed);
  s += fmt::format("leaf solves     {}\n", leaf_solves);
  s += fmt::format(
      "node NLPs       {} (optimal {}, infeasible {}, limit {}, failed {}; {} retries, {} failed nodes, "
      "{} disagreements with the exact relaxed solve)\n",
      relaxation_nlps.total(), relaxation_nlps.optimal, relaxation_nlps.infeasible, relaxation_nlps.limit,
      relaxation_nlps.failed, nlp_retries, failed_nodes, nlp_disagreements);
  s += fmt::format("time            {:.4f} s (propagation {:.4f}, NLP {:.4f}, leaves {:.4f})\n", seconds_total,
                   seconds_propagation, seconds_nlp, seconds_leaves);
  for (const auto& c : infeasible_constraints) s += "infeasible      " + c + "\n";
  for (const auto& n : notes) s += "note            " + n + "\n";
  return s;
}

}  // namespace heliodrone::bnb
