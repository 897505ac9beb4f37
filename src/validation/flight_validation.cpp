#include "validation/flight_validation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "core/csv.hpp"
#include "core/units.hpp"
#include "model/flight_model.hpp"
#include "physics/rotor.hpp"
#include "propulsion/data_propulsion.hpp"
#include "propulsion/motor_propulsion.hpp"

namespace heliodrone {
namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

void finish(FlightModelResult& m) {
  std::vector<double> a, s;
  for (const auto& r : m.rows) {
    a.push_back(std::abs(r.error));
    s.push_back(r.error);
  }
  m.median_abs_error = quantile(a, 0.5);
  m.p90_abs_error = quantile(a, 0.9);
  m.median_error = quantile(s, 0.5);
}

}  // namespace

Expected<std::vector<FlightRow>> read_flight_rows(const std::string& path) {
  return capture([&]() {
    const CsvTable t = CsvTable::read_file(path);
    t.require_columns({"product", "rotors", "propeller_diameter_in", "propeller_pitch_in", "batteries", "cells",
                       "battery_capacity_mAh_each", "battery_voltage_v", "takeoff_mass_g", "flight_time_min"});
    std::vector<FlightRow> rows;
    for (const auto& r : t) {
      FlightRow f;
      f.product = r.text("product");
      f.rotors = r.integer("rotors", 3, 16);
      f.diameter_in = r.positive("propeller_diameter_in");
      f.pitch_in = r.positive("propeller_pitch_in");
      f.batteries = r.integer("batteries", 1, 32);
      f.cells = r.integer("cells", 1, 24);
      f.capacity_mAh_each = r.positive("battery_capacity_mAh_each");
      f.battery_voltage_v = r.positive("battery_voltage_v");
      f.takeoff_mass_g = r.positive("takeoff_mass_g");
      f.published_min = r.positive("flight_time_min");
      f.line = r.line();
      rows.push_back(f);
    }
    if (rows.empty()) throw_input_error(SourcePos{path, 0, 0, ""}, "has no rows");
    return rows;
  });
}

Expected<FlightValidationReport> validate_flights(const std::vector<FlightRow>& rows, const Catalog& catalog,
                                                  const std::vector<PropellerSample>& shaft_samples,
                                                  const FlightValidationOptions& o) {
  FlightValidationReport rep;
  auto fit = fit_propulsion(catalog, shaft_samples, o.fit);
  if (!fit) return fit.error();
  const double g = o.thesis.gravity_m_s2;
  const double rho = o.fit.bench_density_kg_m3;
  FlightModelResult thesis{
      "thesis", "momentum theory M = 0.6, 0.9 share, 100 % of the capacity at nominal voltage", {}, 0, 0, 0};
  FlightModelResult data{"data",
                         fmt::format("median of the catalogue's measured tables with a propeller within {:g} in, "
                                     "LiPo battery model, {:g} W avionics",
                                     o.diameter_window_in, o.avionics_w),
                         {},
                         0,
                         0,
                         0};
  FlightModelResult motor{"motor",
                          fmt::format("motor model of those tables' motors with the aircraft's propeller (pooled "
                                      "2-blade class), LiPo battery model, {:g} W avionics",
                                      o.avionics_w),
                          {},
                          0,
                          0,
                          0};
  FlightModelResult data_fixed{
      "data-dod-default",
      fmt::format("the data model with the design default usable share {:g}", o.depth_of_discharge),
      {},
      0,
      0,
      0};
  FlightModelResult motor_fixed{
      "motor-dod-default",
      fmt::format("the motor model with the design default usable share {:g}", o.depth_of_discharge),
      {},
      0,
      0,
      0};
  // The optimiser's own prediction (model/flight_model.hpp flight_point, what a design leaf
  // flies): the row's mass, one stand-in table (the median-power one) or motor model, the
  // optimiser's battery defaults with the row's packs as strings in parallel (the pack's
  // resistance Ns R_cell / Np is fixed for the row, so the leaf's time per Ah holds), nothing
  // fitted on these rows.
  FlightModelResult opt_thesis{"optimiser-thesis",
                               "the optimiser's leaf state under propulsion = \"thesis\", battery "
                               "model = \"thesis\"",
                               {},
                               0,
                               0,
                               0};
  FlightModelResult opt_data{
      "optimiser-data",
      fmt::format("the optimiser's leaf state under propulsion = \"data\" (the median-power "
                  "stand-in table), battery model = \"lipo\" (usable share {:g}), {:g} W avionics",
                  o.depth_of_discharge, o.avionics_w),
      {},
      0,
      0,
      0};
  FlightModelResult opt_motor{"optimiser-motor",
                              fmt::format("the optimiser's leaf state under propulsion = \"motor\" (the median-power "
                                          "stand-in motor), battery model = \"lipo\" (usable share {:g}), {:g} W "
                                          "avionics",
                                          o.depth_of_discharge, o.avionics_w),
                              {},
                              0,
                              0,
                              0};
  auto fly = [&](FlightModelResult& m, const FlightRow& row, const PropulsionModel& prop, bool thesis_models) {
    FlightLeaf leaf;
    leaf.props.mass_fixed_kg = units::g_to_kg(row.takeoff_mass_g);
    leaf.props.rotors = row.rotors;
    leaf.props.disk_area_m2 = disk_area_m2(units::inch_to_m(row.diameter_in));
    leaf.props.voltage_v = row.battery_voltage_v;
    leaf.propulsion = &prop;
    leaf.air_density_kg_m3 = rho;
    leaf.gravity_m_s2 = g;
    leaf.battery = thesis_models ? BatteryKind::kThesis : BatteryKind::kLipo;
    leaf.depth_of_discharge = o.thesis.depth_of_discharge;
    leaf.pack_per_ah.cells_series = row.cells;
    leaf.pack_per_ah.cells_parallel = row.batteries;
    leaf.pack_per_ah.capacity_ah = 1.0;
    leaf.pack_per_ah.ocv = OcvCurve::kLipoTable;
    leaf.pack_per_ah.usable_depth_of_discharge = o.depth_of_discharge;
    leaf.pack_per_ah.cell_resistance_ohm = o.cell_resistance_ohm;
    leaf.pack_per_ah.cutoff_cell_voltage_v = o.cutoff_cell_voltage_v;
    leaf.extra_power_w = thesis_models ? 0.0 : o.avionics_w;
    leaf.motor_current_share = thesis_models ? o.thesis.motor_current_share : 1.0;
    leaf.fixed_max_thrust_n = kUnlimited;
    const auto pt = flight_point<double>(leaf, row.capacity_mAh_each * row.batteries, 0.0);
    if (!pt.ok) {
      rep.notes.push_back(fmt::format("{}: {} line {}: {}", m.name, row.product, row.line, pt.why));
      return;
    }
    const double mins = pt.state.flight_time_s / 60.0;
    m.rows.push_back(
        {row.product, row.takeoff_mass_g, row.published_min, mins, mins / row.published_min - 1, pt.power_w});
  };
  struct RowPower {
    const FlightRow* row;
    double data_w, motor_w;  // all rotors + avionics; 0 when no stand-in
  };
  std::vector<RowPower> powers;
  for (const auto& row : rows) {
    const double mass_kg = units::g_to_kg(row.takeoff_mass_g);
    const double t_rotor = mass_kg * g / row.rotors;
    const double d_m = units::inch_to_m(row.diameter_in);
    const double capacity_ah = units::mah_to_ah(row.capacity_mAh_each) * row.batteries;
    auto add = [&](FlightModelResult& m, double mins, double power_w) {
      m.rows.push_back(
          {row.product, row.takeoff_mass_g, row.published_min, mins, mins / row.published_min - 1, power_w});
    };
    // thesis
    {
      const double p =
          row.rotors * hover_shaft_power_w(t_rotor, disk_area_m2(d_m), o.thesis) / o.thesis.motor_current_share;
      const double minutes = 60.0 * capacity_ah * row.battery_voltage_v / p * o.thesis.depth_of_discharge;
      add(thesis, minutes, p);
      const MomentumPropulsion momentum(d_m, units::inch_to_m(row.pitch_in), row.battery_voltage_v, o.thesis);
      fly(opt_thesis, row, momentum, true);
    }
    std::vector<std::pair<double, DataPropulsion>> stand_in_tables;
    std::vector<std::pair<double, MotorPropellerModel>> stand_in_motors;
    // the catalogue tables of this propeller size whose thrust range covers the hover thrust
    std::vector<double> table_power, motor_power;
    std::set<std::string> motors_seen;
    Propeller prop;
    prop.id = fmt::format("{}-{:g}x{:g}", row.product, row.diameter_in, row.pitch_in);
    prop.maker = row.product;  // no fitted class: the pooled 2-blade class is used
    prop.diameter_in = row.diameter_in;
    prop.pitch_in = row.pitch_in;
    prop.blades = 2;
    for (const auto& c : catalog.combinations) {
      const Propeller* p = catalog.find_propeller(c.propeller_id);
      const Motor* m = catalog.find_motor(c.motor_id);
      if (!p || !m || p->blades != 2 || std::abs(p->diameter_in - row.diameter_in) > o.diameter_window_in) continue;
      auto d = DataPropulsion::from_combination(c, c.voltage_v, o.thesis);
      if (!d) continue;
      const double t_bench = t_rotor;  // sea-level hover; the bench is taken at the same density
      if (t_bench < d->min_data_thrust_n() || t_bench > d->max_data_thrust_n()) continue;
      // A motor sized for this aircraft hovers in its hover band (30-80 % of full thrust).
      const double tmax = c.max_thrust_g * g / 1000.0;
      if (t_bench < o.fit.hover_band_min * tmax || t_bench > o.fit.hover_band_max * tmax) continue;
      auto pw = d->power_at(t_bench, {rho, c.voltage_v});
      if (!pw) continue;
      table_power.push_back(pw->battery_power_w);
      stand_in_tables.emplace_back(pw->battery_power_w, *d);
      if (motors_seen.insert(m->id).second) {
        auto mm = fit->model_for(*m, prop);
        if (mm) {
          motor_power.push_back(motor_rotor_power(*mm, t_rotor, {rho, row.battery_voltage_v}).battery_power_w);
          stand_in_motors.emplace_back(motor_power.back(), *mm);
        }
      }
    }
    auto by_power = [](const auto& a, const auto& b) { return a.first < b.first; };
    if (!stand_in_tables.empty()) {
      std::sort(stand_in_tables.begin(), stand_in_tables.end(), by_power);
      fly(opt_data, row, stand_in_tables[stand_in_tables.size() / 2].second, false);
    }
    if (!stand_in_motors.empty()) {
      std::sort(stand_in_motors.begin(), stand_in_motors.end(), by_power);
      const MotorPropulsion mp(stand_in_motors[stand_in_motors.size() / 2].second, row.battery_voltage_v, rho);
      fly(opt_motor, row, mp, false);
    }
    const double p_data = table_power.empty() ? 0.0 : row.rotors * quantile(table_power, 0.5) + o.avionics_w;
    const double p_motor = motor_power.empty() ? 0.0 : row.rotors * quantile(motor_power, 0.5) + o.avionics_w;
    for (const auto& [name, p] : {std::pair<std::string, double>{"data", p_data}, {"motor", p_motor}}) {
      if (p == 0.0) {
        rep.notes.push_back(
            fmt::format("{}: {} line {}: no catalogue table of {:g} +- {:g} in hovers {:.0f} g per "
                        "rotor in its hover band",
                        name, row.product, row.line, row.diameter_in, o.diameter_window_in, t_rotor * 1000 / g));
      }
    }
    powers.push_back({&row, p_data, p_motor});
    if (&row == &rows.front()) {
      rep.notes.push_back(
          fmt::format("{} line {}: {} tables and {} motors of the catalogue stand in for the aircraft's "
                      "propulsion",
                      row.product, row.line, table_power.size(), motor_power.size()));
    }
  }
  // Hover time of a row at a power with a usable share of the capacity.
  auto minutes = [&](const FlightRow& row, double power_w, double usable) -> Expected<double> {
    BatteryModel b;
    b.cells_series = row.cells;
    b.cells_parallel = row.batteries;
    b.capacity_ah = units::mah_to_ah(row.capacity_mAh_each) * row.batteries;
    b.usable_depth_of_discharge = usable;
    b.cell_resistance_ohm = o.cell_resistance_ohm;
    b.cutoff_cell_voltage_v = o.cutoff_cell_voltage_v;
    auto d = constant_power_discharge(b, power_w);
    if (!d) return d.error();
    return d->time_s / 60.0;
  };
  auto score = [&](FlightModelResult& m, bool use_data, auto usable_for) -> Status {
    for (const auto& p : powers) {
      const double w = use_data ? p.data_w : p.motor_w;
      if (w == 0.0) continue;
      auto t = minutes(*p.row, w, usable_for(*p.row));
      if (!t) return t.error();
      m.rows.push_back(
          {p.row->product, p.row->takeoff_mass_g, p.row->published_min, *t, *t / p.row->published_min - 1, w});
    }
    return Status::success();
  };
  // The usable share that makes the median error of `product`'s complement zero (the
  // end condition of the published figure is not stated: fitted on the other aircraft only).
  std::set<std::string> products;
  for (const auto& r : rows) products.insert(r.product);
  auto cross_share = [&](bool use_data, const std::string& product) -> std::optional<double> {
    auto median_error = [&](double usable) {
      std::vector<double> e;
      for (const auto& p : powers) {
        const double w = use_data ? p.data_w : p.motor_w;
        if (p.row->product == product || w == 0.0) continue;
        auto t = minutes(*p.row, w, usable);
        if (t) e.push_back(*t / p.row->published_min - 1);
      }
      return e.empty() ? std::nan("") : quantile(e, 0.5);
    };
    double lo = 0.5, hi = 1.0;
    if (!std::isfinite(median_error(hi))) return std::nullopt;
    if (median_error(hi) < 0) return hi;
    if (median_error(lo) > 0) return lo;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (median_error(mid) < 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  for (bool use_data : {true, false}) {
    FlightModelResult& m = use_data ? data : motor;
    if (products.size() < 2) {
      rep.notes.push_back(
          fmt::format("{}: one aircraft only, so the usable share cannot be fitted on another: the "
                      "default {:g} is used",
                      m.name, o.depth_of_discharge));
      if (auto s = score(m, use_data, [&](const FlightRow&) { return o.depth_of_discharge; }); !s) return s.error();
      continue;
    }
    std::map<std::string, double> share;
    for (const auto& p : products) {
      auto s = cross_share(use_data, p);
      share[p] = s ? *s : o.depth_of_discharge;
      rep.assumptions.push_back(
          fmt::format("{}: usable share of the capacity for {} rows = {:.3f}, fitted on the other "
                      "aircraft's rows",
                      m.name, p, share[p]));
    }
    if (auto s = score(m, use_data, [&](const FlightRow& r) { return share.at(r.product); }); !s) return s.error();
    FlightModelResult& fixed = use_data ? data_fixed : motor_fixed;
    if (auto s = score(fixed, use_data, [&](const FlightRow&) { return o.depth_of_discharge; }); !s) return s.error();
  }
  for (auto* m : {&thesis, &data, &motor, &data_fixed, &motor_fixed, &opt_thesis, &opt_data, &opt_motor}) finish(*m);
  rep.models = {thesis, data, motor, data_fixed, motor_fixed, opt_thesis, opt_data, opt_motor};
  for (std::size_t i = 0; i < rep.models.size(); ++i)
    if (rep.models[i].name == o.default_model) rep.default_model = i;
  rep.assumptions.insert(
      rep.assumptions.begin(),
      {fmt::format("packs in parallel, capacity = mAh each x batteries; LiPo OCV(SoC) table, {:g} mOhm per cell, "
                   "usable depth of discharge {:g}, cut-off {:g} V per cell (physics/battery_model.hpp)",
                   1000 * o.cell_resistance_ohm, o.depth_of_discharge, o.cutoff_cell_voltage_v),
       fmt::format("avionics {:g} W at the battery (research-physics.md section 2: 10-25 W, unverified)", o.avionics_w),
       "sea-level ISA (1.225 kg/m^3) for the aircraft and for the catalogue's benches; hover in calm air",
       "the aircraft's motors are not in the file: the catalogue's motors tested with propellers of the same size "
       "stand in for them"});
  return rep;
}

}  // namespace heliodrone
