#include "design/sizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/units.hpp"
#include "physics/sizing.hpp"

namespace heliodrone {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

long long key_of(double v) { return std::llround(v * 1e6); }

}  // namespace

double round_up_to(double value, double step) {
  if (!(step > 0)) return value;
  return std::ceil(value / step - 1e-9) * step;
}

double round_to(double value, double step) {
  if (!(step > 0)) return value;
  return std::round(value / step) * step;
}

// ---------------------------------------------------------------------------------------------
// CatalogSizer

CatalogSizer::CatalogSizer(DesignSpec design, PhysicsConstants physics, PriceRules prices, Catalog catalog,
                           std::string name, CatalogSizerOptions options)
    : spec_(std::move(design)), catalog_(std::move(catalog)), name_(std::move(name)), options_(std::move(options)) {
  spec_.payload.devices = {1};  // one device carried at a time
  spec_.screening_capacities_mAh.clear();
  base_ = design_parameters(spec_, physics, prices);
  base_.screening_capacities_mAh.clear();
  // Built once, now, so a bad [design] is reported before any search; every question re-solves it.
  auto built = bnb::Problem::build(spec_, base_, catalog_, name_);
  if (!built) throw HeliodroneError(built.error());
  problem_ = std::make_unique<bnb::Problem>(std::move(*built));
}

std::string CatalogSizer::describe() const {
  return fmt::format("catalogue design problem ([design]: rotors {}, payload one {:g} g device + water)",
                     fmt::join(spec_.rotors, "/"), spec_.payload.device_g);
}

bnb::Problem& CatalogSizer::problem(double water_l, DesignObjective objective, double flight_time_min) {
  DesignParameters p = base_;
  p.water_g = water_l * 1000.0;  // 1 L of water is 1 kg
  p.objective = objective;
  if (flight_time_min > 0) {
    (void)p.limits.enable(Constraint::kMinFlightTime, flight_time_min);
  } else {
    p.limits.disable(Constraint::kMinFlightTime);
  }
  if (auto s = problem_->set_parameters(p); !s) throw HeliodroneError(s.error());
  return *problem_;
}

DroneDesign CatalogSizer::to_design(const bnb::Problem& pb, const bnb::DesignPoint& point) const {
  const auto rec = bnb::describe_design(pb, point);
  const auto& check = rec.check;
  if (!check.ok) {
    throw HeliodroneError(
        Error{ErrorCode::kInternal, "the optimiser's design does not re-check: " + check.message, {}});
  }
  DroneDesign d;
  d.point = point;
  // Not rec.label: its device count is devices carried at once, always 1 here.
  d.label = fmt::format("{}, ESC {}, {} ({}S), {} rotors",
                        pb.pairs()[static_cast<std::size_t>(point.leaf[bnb::kPairs])].label, rec.esc, rec.battery,
                        rec.cells, rec.rotors);
  d.motor = rec.motor;
  d.propeller = rec.propeller;
  d.esc = rec.esc;
  d.battery = rec.battery;
  d.cells = rec.cells;
  d.diameter_in = rec.diameter_in;
  d.pitch_in = rec.pitch_in;
  d.rotors = rec.rotors;
  d.capacity_mAh = point.capacity_mAh;
  d.battery_g = check.battery_mass_kg * 1000;
  d.payload_g = check.payload_kg * 1000;
  d.auw_g = check.auw_kg * 1000;
  d.mass_without_payload_g = d.auw_g - d.payload_g;
  d.flight_time_min = check.flight_time_min;
  d.hover_power_w = check.hover_power_w;
  d.hover_current_a = check.hover_current_a;
  d.motor_current_a = check.motor_current_a;
  d.rpm = check.rpm;
  d.torque_nm = check.torque_nm;
  d.hover_thrust_g = d.auw_g;
  d.max_thrust_g = std::isfinite(check.max_thrust_n) ? check.max_thrust_n / pb.constants().gravity_m_s2 * 1000 : 0;
  d.price_usd = check.cost_usd;
  d.price_notes = rec.price_notes;
  d.models = check.models;
  if (check.cruise) {
    d.range_km = check.range_km;
    d.best_range_speed_m_s = check.cruise_speed_m_s;
    d.range_headwind_m_s = check.cruise_headwind_m_s;
  }
  return d;
}

std::optional<DroneDesign> CatalogSizer::longest_flight(double water_l) {
  return design_for(water_l, 0, DesignObjective::kMaxFlightTime);
}

std::optional<DroneDesign> CatalogSizer::design_for(double water_l, double flight_time_min, DesignObjective objective) {
  auto key = std::make_tuple(key_of(water_l), static_cast<int>(objective), key_of(flight_time_min));
  if (auto it = answers_.find(key); it != answers_.end()) return it->second;
  const bnb::Problem& pb = problem(water_l, objective, flight_time_min);
  ++solves_;
  std::optional<DroneDesign> out;
  bnb::SolverOptions o = options_.solver;
  o.progress = nullptr;
  auto s = bnb::solve(pb, o);
  if (s.best) {
    out = to_design(pb, *s.best);
  } else if (s.status != bnb::SolveStatus::kInfeasible) {
    throw HeliodroneError(Error{ErrorCode::kSolverFailure,
                                fmt::format("the design optimiser stopped without a design for {:.3f} L of water and "
                                            "{:.1f} min: {}",
                                            water_l, flight_time_min, s.message),
                                {}});
  }
  answers_[key] = out;
  return out;
}

double CatalogSizer::price_lower_bound() {
  if (price_lb_) return *price_lb_;
  // Each part at its cheapest, the fewest rotors, the cheapest battery at its smallest capacity.
  const bnb::Problem& pb = *problem_;
  double pair = kInf, esc = kInf, battery = kInf;
  for (const auto& p : pb.pairs()) pair = std::min(pair, p.price_usd);
  for (const auto& e : pb.escs()) esc = std::min(esc, e.price_usd);
  for (const auto& f : pb.families()) battery = std::min(battery, f.price_per_mAh.usd * f.capacity_min_mAh);
  const int rotors = pb.rotors().empty() ? 0 : *std::min_element(pb.rotors().begin(), pb.rotors().end());
  const double lb = rotors * (pair + esc) + battery + pb.frame_cost_usd();
  price_lb_ = std::isfinite(lb) ? lb : 0.0;
  return *price_lb_;
}

std::vector<HoverCurve> CatalogSizer::curves(const DroneDesign& design, double water_l) {
  std::vector<HoverCurve> out;
  if (!design.point) return out;
  const bnb::Problem& own = problem(water_l, DesignObjective::kMaxFlightTime, 0);
  const auto& leaf0 = design.point->leaf;
  const std::string esc_id = own.escs()[static_cast<std::size_t>(leaf0[bnb::kEscs])].id;
  const std::string family = own.families()[static_cast<std::size_t>(leaf0[bnb::kFamilies])].family.name;
  // The thesis's Figures 3.14 and 4.2 fly one motor with several propeller sizes. Hover time
  // depends on the motor only through its mass, so the chosen motor is paired by the rule with
  // the catalogue's propellers within 4 in of its tested sizes (one per diameter, the nearest
  // diameters to the design's); its own tested combination is the chosen curve.
  std::optional<bnb::Problem> rule;
  {
    DesignSpec s = spec_;
    s.pairing.mode = PairingMode::kRule;
    s.pairing.diameter_tolerance_in = 4;
    s.motors = MotorFilter{};
    s.motors.ids = {design.motor};
    s.propellers = PropellerFilter{};
    s.rotors = {design.rotors};
    DesignParameters p = base_;
    p.water_g = water_l * 1000.0;
    p.objective = DesignObjective::kMaxFlightTime;
    p.limits.disable(Constraint::kMinFlightTime);
    auto built = bnb::Problem::build(s, p, catalog_, name_);
    if (built) rule = std::move(*built);
  }
  const double cmin = std::max(1000.0, own.setup().capacity_min_mAh);
  const double cmax = std::isfinite(own.setup().capacity_max_mAh) ? own.setup().capacity_max_mAh : 60000;
  auto add_curve = [&](const bnb::Problem& pb, const bnb::Leaf& leaf, bool chosen) {
    DesignProperties<double> props;
    if (!pb.leaf_properties(leaf, props)) return;
    const auto& pair = pb.pairs()[static_cast<std::size_t>(leaf[bnb::kPairs])];
    HoverCurve c;
    c.label = fmt::format("{:g} x {:g} in", std::round(units::m_to_inch(pair.diameter_m) * 10) / 10,
                          std::round(units::m_to_inch(pair.pitch_m) * 10) / 10);
    c.chosen = chosen;
    // The problem's own models: the thesis's closed form, or the data, motor and lipo models'
    // state (model/flight_model.hpp), so the chosen curve passes through the design.
    const FlightLeaf flown = pb.flight_leaf(leaf, props, pb.setup().limits);
    for (double cap = cmin; cap <= cmax + 1e-9; cap += 1000) {
      if (pb.closed_form()) {
        auto st = hover_state<double>(props, cap, 0.0, pb.constants());
        c.auw_kg_time_min.emplace_back(st.auw_kg, st.flight_time_s / 60.0);
        continue;
      }
      const auto pt = flight_point<double>(flown, cap, 0.0);
      if (pt.ok) c.auw_kg_time_min.emplace_back(pt.state.auw_kg, pt.state.flight_time_s / 60.0);
    }
    out.push_back(std::move(c));
  };
  add_curve(own, leaf0, true);
  if (rule) {
    auto index_of = [](const auto& items, auto pred) {
      for (std::size_t i = 0; i < items.size(); ++i)
        if (pred(items[i])) return static_cast<int>(i);
      return -1;
    };
    bnb::Leaf leaf;
    leaf[bnb::kEscs] = index_of(rule->escs(), [&](const bnb::EscItem& e) { return e.id == esc_id; });
    leaf[bnb::kFamilies] =
        index_of(rule->families(), [&](const bnb::FamilyItem& f) { return f.family.name == family; });
    leaf[bnb::kRotors] = 0;
    leaf[bnb::kDevices] = 0;
    if (leaf[bnb::kEscs] >= 0 && leaf[bnb::kFamilies] >= 0) {
      // One propeller per diameter (other than the design's), nearest diameters first, at most 6.
      std::map<long long, int> by_diameter;
      for (std::size_t i = 0; i < rule->pairs().size(); ++i) {
        const auto& pr = rule->pairs()[i];
        const long long d = std::llround(units::m_to_inch(pr.diameter_m) * 10);
        if (std::abs(units::m_to_inch(pr.diameter_m) - design.diameter_in) < 0.05) continue;
        by_diameter.emplace(d, static_cast<int>(i));
      }
      std::vector<std::pair<double, int>> nearest;
      for (const auto& [d, i] : by_diameter) nearest.emplace_back(std::abs(d / 10.0 - design.diameter_in), i);
      std::sort(nearest.begin(), nearest.end());
      if (nearest.size() > 6) nearest.resize(6);
      for (const auto& [dist, i] : nearest) {
        (void)dist;
        leaf[bnb::kPairs] = i;
        add_curve(*rule, leaf, false);
      }
    }
  }
  auto diameter = [](const HoverCurve& c) { return std::stod(c.label); };
  std::sort(out.begin(), out.end(),
            [&](const HoverCurve& a, const HoverCurve& b) { return diameter(a) < diameter(b); });
  return out;
}

// ---------------------------------------------------------------------------------------------
// FixedMassSizer

FixedMassSizer::FixedMassSizer(SweepProblem sweep, double formulation_payload_g, double device_g, PriceRules prices)
    : sweep_(std::move(sweep)), formulation_payload_g_(formulation_payload_g), device_g_(device_g), prices_(prices) {
  if (sweep_.cases.empty()) throw_input_error(SourcePos{}, "the [sweep] has no propellers");
}

std::string FixedMassSizer::describe() const {
  return fmt::format("fixed-mass drone ([drone], {} rotors, {} propellers, battery {})", sweep_.rotors,
                     sweep_.cases.size(), sweep_.battery.name);
}

double FixedMassSizer::price(const SweepCase& c, double capacity_mAh) const {
  // The fixed-mass build names no catalogue parts: motor, propeller and ESC by the price rules.
  const double per_rotor =
      prices_.motor_usd + propeller_price_by_diameter(c.diameter_in, prices_).usd + prices_.esc_usd;
  return sweep_.rotors * per_rotor + battery_price_per_mAh(sweep_.battery, prices_).usd * capacity_mAh +
         prices_.frame_usd;
}

std::optional<DroneDesign> FixedMassSizer::evaluate(std::size_t i, double capacity_mAh, double water_l) const {
  const auto& c = sweep_.cases[i];
  HoverInput in;
  in.rotors = sweep_.rotors;
  const double payload_g = device_g_ + water_l * 1000.0;
  in.mass_without_battery_kg = c.mass_without_battery_kg - formulation_payload_g_ / 1000.0 + payload_g / 1000.0;
  in.battery = sweep_.battery;
  in.capacity_mAh = capacity_mAh;
  auto r = evaluate_hover(in, *c.propulsion, sweep_.physics);
  if (!r) return std::nullopt;
  if (r->thrust_to_weight && !meets(Constraint::kThrustToWeight, *r->thrust_to_weight, sweep_.limits))
    return std::nullopt;
  if (!meets(Constraint::kBatteryCurrent, r->battery_current_margin, sweep_.limits)) return std::nullopt;
  DroneDesign d;
  d.case_index = static_cast<int>(i);
  d.label = fmt::format("{} propeller, {} {:.0f} mAh, {} rotors, fixed {:.0f} g airframe", c.label, sweep_.battery.name,
                        capacity_mAh, sweep_.rotors, (in.mass_without_battery_kg * 1000 - payload_g));
  d.motor = "fixed-mass build";
  d.models = fmt::format("propulsion {}, battery thesis (the sweep's fixed-mass build)", c.propulsion->name());
  d.propeller = c.label;
  d.esc = "fixed-mass build";
  d.battery = sweep_.battery.name;
  d.cells = sweep_.battery.cells;
  d.diameter_in = c.diameter_in;
  d.pitch_in = c.pitch_in;
  d.rotors = sweep_.rotors;
  d.capacity_mAh = capacity_mAh;
  d.battery_g = r->battery_mass_kg * 1000;
  d.payload_g = payload_g;
  d.auw_g = r->auw_kg * 1000;
  d.mass_without_payload_g = d.auw_g - payload_g;
  d.flight_time_min = r->flight_time_s / 60;
  d.hover_power_w = r->battery_current_a * r->battery_voltage_v;
  d.hover_current_a = r->battery_current_a;
  d.motor_current_a = r->rotor.current_a;
  d.rpm = r->rotor.rpm;
  d.torque_nm = r->rotor.torque_nm;
  d.hover_thrust_g = d.auw_g;
  d.max_thrust_g = r->thrust_to_weight ? *r->thrust_to_weight * d.auw_g : 0;
  d.price_usd = price(c, capacity_mAh);
  d.price_notes.push_back("fixed-mass build priced by the [prices] rules (motor_usd, propeller_usd_per_in, esc_usd)");
  return d;
}

std::optional<DroneDesign> FixedMassSizer::longest_flight(double water_l) {
  ++solves_;
  std::optional<DroneDesign> best;
  for (std::size_t i = 0; i < sweep_.cases.size(); ++i) {
    for (double cap : sweep_.capacities_mAh) {
      auto d = evaluate(i, cap, water_l);
      if (d && (!best || d->flight_time_min > best->flight_time_min)) best = d;
    }
  }
  return best;
}

std::optional<DroneDesign> FixedMassSizer::design_for(double water_l, double flight_time_min,
                                                      DesignObjective objective) {
  ++solves_;
  std::optional<DroneDesign> best;
  auto better = [&](const DroneDesign& a, const DroneDesign& b) {
    switch (objective) {
      case DesignObjective::kMinCost:
        return a.price_usd < b.price_usd - 1e-9;
      case DesignObjective::kMaxFlightTime:
        return a.flight_time_min > b.flight_time_min + 1e-12;
      default:
        return a.auw_g < b.auw_g - 1e-9;
    }
  };
  for (std::size_t i = 0; i < sweep_.cases.size(); ++i) {
    for (double cap : sweep_.capacities_mAh) {
      auto d = evaluate(i, cap, water_l);
      if (!d || d->flight_time_min < flight_time_min - 1e-9) continue;
      if (!best || better(*d, *best)) best = d;
      // Mass and price grow with capacity: the smallest capacity reaching the time wins.
      if (objective != DesignObjective::kMaxFlightTime) break;
    }
  }
  return best;
}

double FixedMassSizer::price_lower_bound() {
  double lb = kInf;
  for (const auto& c : sweep_.cases)
    lb = std::min(lb, price(c, sweep_.capacities_mAh.empty() ? 0 : sweep_.capacities_mAh.front()));
  return std::isfinite(lb) ? lb : 0;
}

std::vector<HoverCurve> FixedMassSizer::curves(const DroneDesign& design, double water_l) {
  std::vector<HoverCurve> out;
  for (std::size_t i = 0; i < sweep_.cases.size(); ++i) {
    HoverCurve c;
    c.label = sweep_.cases[i].label + " in";
    c.chosen = static_cast<int>(i) == design.case_index;
    for (double cap : sweep_.capacities_mAh) {
      const auto& sc = sweep_.cases[i];
      HoverInput in;
      in.rotors = sweep_.rotors;
      in.mass_without_battery_kg =
          sc.mass_without_battery_kg - formulation_payload_g_ / 1000.0 + device_g_ / 1000.0 + water_l;
      in.battery = sweep_.battery;
      in.capacity_mAh = cap;
      auto r = evaluate_hover(in, *sc.propulsion, sweep_.physics);
      if (r) c.auw_kg_time_min.emplace_back(r->auw_kg, r->flight_time_s / 60);
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace heliodrone
