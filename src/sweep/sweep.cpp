#include "sweep/sweep.hpp"

#include <fmt/format.h>

#include "core/units.hpp"
#include "formulation/sections.hpp"
#include "physics/sizing.hpp"
#include "propulsion/propulsion_factory.hpp"

namespace heliodrone {
namespace {

Error at(const SourcePos& where, Error e) {
  if (e.where.file.empty()) e.where = where;
  if (e.code != ErrorCode::kIo) e.code = ErrorCode::kInvalidInput;
  return e;
}

std::string size_label(double d_in, double p_in) { return fmt::format("{:g}x{:g}", d_in, p_in); }

Expected<SweepCase> resolve_case(const SweepPropeller& p, const Formulation& f, const Catalog* catalog,
                                 double voltage_v) {
  SweepCase c;
  PropulsionRequest req;
  req.kind = f.drone.propulsion;
  req.battery_voltage_v = voltage_v;
  PartOverrides overrides;
  overrides.propeller_g = p.mass_g;
  if (!p.combination.empty()) {
    if (!catalog) {
      return Error{ErrorCode::kInvalidInput,
                   fmt::format("combination '{}' needs the catalogue, but none was loaded", p.combination), p.where};
    }
    const Combination* comb = catalog->find_combination(p.combination);
    if (!comb) {
      return Error{ErrorCode::kInvalidInput, fmt::format("combination '{}' is not in the catalogue", p.combination),
                   p.where};
    }
    if (comb->cells != 0 && comb->cells != f.drone.battery.cells) {
      return Error{ErrorCode::kInvalidInput,
                   fmt::format("combination '{}' was tested on {}S, but the battery has {} cells", p.combination,
                               comb->cells, f.drone.battery.cells),
                   p.where};
    }
    const Propeller* prop = catalog->find_propeller(comb->propeller_id);
    if (!prop) {
      return Error{ErrorCode::kInvalidInput,
                   fmt::format("combination '{}' names propeller '{}', which is not in the catalogue", p.combination,
                               comb->propeller_id),
                   p.where};
    }
    c.label = comb->id;
    c.diameter_in = prop->diameter_in;
    c.pitch_in = prop->pitch_in;
    req.combination = comb;
    // The combination's own parts fill what the build-up leaves out.
    if (f.drone.build_up) {
      const auto& b = *f.drone.build_up;
      if (b.motor.catalog_id.empty() && !b.motor.mass_g) {
        if (const Motor* m = catalog->find_motor(comb->motor_id)) overrides.motor_g = m->mass_g;
      }
      if (!overrides.propeller_g && b.propeller.catalog_id.empty() && !b.propeller.mass_g) {
        overrides.propeller_g = prop->mass_g;
      }
    }
  } else {
    c.diameter_in = *p.diameter_in;
    c.pitch_in = *p.pitch_in;
    c.label = size_label(c.diameter_in, c.pitch_in);
    if (p.max_thrust_g) req.max_thrust_n = *p.max_thrust_g * f.physics.gravity_m_s2 / 1000.0;
  }
  req.diameter_m = units::inch_to_m(c.diameter_in);
  req.pitch_m = units::inch_to_m(c.pitch_in);
  auto model = make_propulsion(req, f.physics);
  if (!model) return at(p.where, model.error());
  c.propulsion = std::shared_ptr<const PropulsionModel>(std::move(*model));
  auto airframe = airframe_mass_kg(f.drone, catalog, req.diameter_m, overrides);
  if (!airframe) return at(p.where, airframe.error());
  c.mass_without_battery_kg = *airframe + units::g_to_kg(f.drone.payload.total_g());
  return c;
}

SweepRow make_row(const SweepCase& c, double capacity_mAh, const HoverResult& h, const ConstraintLimits& limits) {
  SweepRow r;
  r.label = c.label;
  r.diameter_in = c.diameter_in;
  r.pitch_in = c.pitch_in;
  r.battery_mAh = capacity_mAh;
  r.battery_g = units::kg_to_g(h.battery_mass_kg);
  r.auw_g = units::kg_to_g(h.auw_kg);
  r.rpm = h.rotor.rpm;
  r.power_w = h.rotor.electrical_power_w;
  r.current_a = h.battery_current_a;
  r.torque_nm = h.rotor.torque_nm;
  r.flight_time_min = h.flight_time_s / units::kSecondsPerMinute;
  r.thrust_to_weight = h.thrust_to_weight;
  r.battery_current_margin = h.battery_current_margin;
  r.thrust_ok = !h.thrust_to_weight || meets(Constraint::kThrustToWeight, *h.thrust_to_weight, limits);
  r.current_ok = meets(Constraint::kBatteryCurrent, h.battery_current_margin, limits);
  r.feasible = r.thrust_ok && r.current_ok;
  return r;
}

// The curve of one propeller: rows for the capacities it can fly, stopping at the first the
// model cannot evaluate (heavier batteries need still more thrust).
std::vector<SweepRow> curve_of(const SweepProblem& p, const SweepCase& c, std::vector<std::string>& notes) {
  std::vector<SweepRow> rows;
  HoverInput in;
  in.rotors = p.rotors;
  in.mass_without_battery_kg = c.mass_without_battery_kg;
  in.battery = p.battery;
  for (double cap : p.capacities_mAh) {
    in.capacity_mAh = cap;
    auto h = evaluate_hover(in, *c.propulsion, p.physics);
    if (!h) {
      notes.push_back(fmt::format("propeller {}: capacities from {:g} mAh up cannot be flown: {}", c.label, cap,
                                  h.error().message));
      break;
    }
    rows.push_back(make_row(c, cap, *h, p.limits));
  }
  return rows;
}

}  // namespace

Expected<SweepProblem> build_sweep(const Formulation& f, const Catalog* catalog) {
  if (!f.sweep) return missing_section(f, Section::kSweep);
  SweepProblem p;
  auto battery = resolve_battery_family(f.drone.battery, catalog);
  if (!battery) return battery.error();
  p.battery = *battery;
  p.rotors = f.drone.rotors;
  p.physics = f.physics;
  p.limits = f.limits;
  p.capacities_mAh = f.sweep->capacities_mAh();
  p.targets_min = f.sweep->targets_min;
  p.curve = f.sweep->curve;
  const double voltage_v = pack_voltage_v(p.battery.cells, p.physics);
  for (const auto& prop : f.sweep->propellers) {
    auto c = resolve_case(prop, f, catalog, voltage_v);
    if (!c) return c.error();
    p.cases.push_back(std::move(*c));
  }
  return p;
}

SweepResult run_sweep(const SweepProblem& p) {
  SweepResult result;
  std::vector<std::vector<SweepRow>> curves;
  for (const auto& c : p.cases) curves.push_back(curve_of(p, c, result.notes));
  if (p.curve) {
    for (auto& curve : curves) result.rows.insert(result.rows.end(), curve.begin(), curve.end());
    return result;
  }
  for (double target : p.targets_min) {
    for (std::size_t i = 0; i < p.cases.size(); ++i) {
      const auto& curve = curves[i];
      const SweepRow* hit = nullptr;
      for (const auto& row : curve) {
        if (row.flight_time_min >= target) {
          hit = &row;
          break;
        }
      }
      SweepRow r;
      if (hit) {
        r = *hit;
      } else {
        const auto& c = p.cases[i];
        r.label = c.label;
        r.diameter_in = c.diameter_in;
        r.pitch_in = c.pitch_in;
        r.reached = false;
        double best = 0, best_cap = 0;
        for (const auto& row : curve) {
          if (row.flight_time_min > best) best = row.flight_time_min, best_cap = row.battery_mAh;
        }
        if (curve.empty()) {
          result.notes.push_back(
              fmt::format("target {:g} min, propeller {}: unreachable, no capacity could be flown", target, c.label));
        } else {
          result.notes.push_back(fmt::format(
              "target {:g} min, propeller {}: unreachable with {:g} to {:g} mAh (longest {:.1f} min at {:g} mAh)",
              target, c.label, p.capacities_mAh.front(), curve.back().battery_mAh, best, best_cap));
        }
      }
      r.target_min = target;
      result.rows.push_back(std::move(r));
    }
  }
  return result;
}

}  // namespace heliodrone
