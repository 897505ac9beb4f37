#include "bnb/problem.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/units.hpp"
#include "formulation/formulation.hpp"
#include "formulation/sections.hpp"
#include "physics/battery_model.hpp"
#include "physics/rotor.hpp"
#include "propulsion/flight_energy.hpp"
#include "propulsion/motor_fit.hpp"
#include "propulsion/power_bounds.hpp"

namespace heliodrone::bnb {

const char* to_string(Domain d) {
  switch (d) {
    case kPairs:
      return "pairs";
    case kEscs:
      return "escs";
    case kFamilies:
      return "families";
    case kRotors:
      return "rotors";
    case kDevices:
      return "devices";
  }
  return "?";
}

namespace {

// Lower case, every run of other characters one space, trimmed: "KDE-Direct " -> "kde direct".
std::string normalise(const std::string& s) {
  std::string out;
  bool gap = false;
  for (unsigned char ch : s) {
    if (std::isalnum(ch)) {
      if (gap && !out.empty()) out += ' ';
      gap = false;
      out += static_cast<char>(std::tolower(ch));
    } else {
      gap = true;
    }
  }
  return out;
}

bool id_matches(const std::string& filter, const std::string& id) { return normalise(filter) == normalise(id); }

// A maker filter matches the maker's name or its leading words ("KDE" matches "KDE Direct").
bool maker_matches(const std::string& filter, const std::string& maker) {
  const std::string f = normalise(filter), m = normalise(maker);
  return !f.empty() && (m == f || (m.size() > f.size() && m.compare(0, f.size(), f) == 0 && m[f.size()] == ' '));
}

bool in_list(const std::vector<std::string>& list, const std::string& value,
             bool (*match)(const std::string&, const std::string&)) {
  if (list.empty()) return true;
  return std::any_of(list.begin(), list.end(), [&](const std::string& f) { return match(f, value); });
}

std::string join_sorted(std::set<std::string> items, std::size_t at_most) {
  std::string out;
  std::size_t n = 0;
  for (const auto& s : items) {
    if (n == at_most) {
      out += fmt::format(", ... ({} more)", items.size() - at_most);
      break;
    }
    out += (n++ ? ", " : "") + s;
  }
  return out;
}

// Every id and maker of a filter must match something in the catalogue; else the error lists
// what exists (makers all; ids those sharing the first word, or the first few).
template <class Items>
void check_filter(const ItemFilter& f, const Items& items, const char* key) {
  for (const auto& id : f.ids) {
    if (std::any_of(items.begin(), items.end(), [&](const auto& x) { return id_matches(id, x.id); })) continue;
    std::set<std::string> near, all;
    const std::string head = normalise(id).substr(0, normalise(id).find(' '));
    for (const auto& x : items) {
      all.insert(x.id);
      if (!head.empty() && normalise(x.id).rfind(head, 0) == 0) near.insert(x.id);
    }
    SourcePos pos = f.ids_where;
    pos.field = std::string("design.") + key + ".ids";
    throw_input_error(
        pos, fmt::format("'{}' is not in the catalogue's {}; {}: {}", id, key,
                         near.empty() ? "some that are" : "similar ids", join_sorted(near.empty() ? all : near, 12)));
  }
  for (const auto& maker : f.makers) {
    if (std::any_of(items.begin(), items.end(), [&](const auto& x) { return maker_matches(maker, x.maker); })) continue;
    std::set<std::string> makers;
    for (const auto& x : items) makers.insert(x.maker);
    SourcePos pos = f.makers_where;
    pos.field = std::string("design.") + key + ".makers";
    throw_input_error(pos, fmt::format("maker '{}' matches none of the catalogue's {}; its makers are: {}", maker, key,
                                       join_sorted(makers, 50)));
  }
}

bool passes(const ItemFilter& f, const std::string& id, const std::string& maker, double mass_g,
            const std::optional<double>& price) {
  if (!in_list(f.ids, id, id_matches) || !in_list(f.makers, maker, maker_matches)) return false;
  if (f.mass_max_g && mass_g > *f.mass_max_g) return false;
  if (f.price_max_usd && (!price || *price > *f.price_max_usd)) return false;
  return true;
}

unsigned range_mask(const std::vector<int>& cell_counts, int lo, int hi) {
  unsigned mask = 0;
  for (std::size_t i = 0; i < cell_counts.size(); ++i) {
    const int c = cell_counts[i];
    if ((lo <= 0 || c >= lo) && (hi <= 0 || c <= hi)) mask |= 1u << i;
  }
  return mask;
}

// Full-throttle thrust of a rule-paired motor and propeller at `voltage_v`: the lesser of the
// thrust at the loaded rpm (Kv x V x share, blade-element C_T) and the thrust the motor's power
// or current limit allows (momentum theory with the figure of merit).
double rule_max_thrust_n(const PairItem& it, double voltage_v, double rpm_share, const PhysicsConstants& c) {
  double best = kUnlimited;
  if (it.kv_rpm_per_v > 0) {
    const double omega = units::rpm_to_rad_s(rpm_share * it.kv_rpm_per_v * voltage_v);
    const double lambda = inflow_ratio(tip_pitch_angle_rad(it.diameter_m, it.pitch_m), c);
    const double tip = omega * it.diameter_m / 2.0;
    best = std::min(best, 2.0 * lambda * lambda * c.air_density_kg_m3 * it.disk_area_m2 * tip * tip);
  }
  double power = it.motor_max_power_w;
  if (std::isfinite(it.motor_max_current_a)) power = std::min(power, voltage_v * it.motor_max_current_a);
  if (std::isfinite(power)) {
    best = std::min(
        best, std::pow(power * c.figure_of_merit * std::sqrt(2.0 * c.air_density_kg_m3 * it.disk_area_m2), 2.0 / 3.0));
  }
  return best;
}

// Propellers without a stated mass get one from a power law in diameter fitted (log-log least
// squares) to the catalogue's propellers that state it; 0 g when fewer than two do.
struct PropellerMassFit {
  double k = 0, p = 0;
  explicit PropellerMassFit(const Catalog& catalog) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& pr : catalog.propellers) {
      if (!pr.mass_g || !(*pr.mass_g > 0) || !(pr.diameter_in > 0)) continue;
      const double x = std::log(pr.diameter_in), y = std::log(*pr.mass_g);
      n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double den = n * sxx - sx * sx;
    if (n >= 2 && den > 1e-12) {
      p = (n * sxy - sx * sy) / den;
      k = std::exp((sy - p * sx) / n);
    }
  }
  double mass_g(const Propeller& pr) const { return pr.mass_g ? *pr.mass_g : k * std::pow(pr.diameter_in, p); }
};

BatteryFamily line_family(const BatteryLine& l) {
  BatteryFamily f;
  f.name = l.name;
  f.cells = l.cells;
  f.intercept_g = l.intercept_g;
  f.slope_g_per_mAh = l.slope_g_per_mAh;
  f.max_discharge_c = l.max_discharge_c;
  f.price_usd_per_mAh = l.price_usd_per_mAh.value_or(0);
  f.min_capacity_mAh = l.capacity_min_mAh;
  f.max_capacity_mAh = l.capacity_max_mAh;
  f.source = "the formulation's own line";
  return f;
}

}  // namespace

void Problem::build_models(Problem& p, const Catalog& catalog, const DesignParameters& params) {
  const PropulsionKind kind = params.flight.propulsion;
  PropulsionFitOptions fo;
  fo.bench_density_kg_m3 = params.physics.bench_air_density_kg_m3;
  fo.esc_efficiency = params.flight.esc_efficiency;
  auto fit = fit_propulsion(catalog, {}, fo);
  if (!fit) {
    if (kind == PropulsionKind::kMotor || p.spec_.pairing.mode == PairingMode::kRule) {
      throw_input_error(p.spec_.where,
                        fmt::format("propulsion = \"{}\" needs the motor model fitted on the catalogue's "
                                    "thrust tables, which failed: {}",
                                    propulsion_model_name(kind), fit.error().message));
    }
    p.notes_.push_back(
        fmt::format("the motor model could not be fitted on the catalogue ({}): beyond a table its last "
                    "segment's power law continues and full-throttle thrust does not move with the "
                    "pack voltage",
                    fit.error().message));
  } else {
    p.notes_.push_back(fmt::format(
        "{} propulsion: the motor model fitted on the catalogue's {} thrust tables ({} "
        "hover-band points; bench air {:g} kg/m^3, ESC efficiency {:g})",
        propulsion_model_name(kind), fit->combinations, fit->points, fo.bench_density_kg_m3, fo.esc_efficiency));
  }
  PhysicsConstants bench = params.physics;
  bench.air_density_kg_m3 = params.physics.bench_air_density_kg_m3;
  std::vector<PairItem> kept;
  int no_model = 0, from_table = 0;
  std::string first_reason;
  for (auto& it : p.pairs_) {
    const Motor* m = catalog.find_motor(it.motor_id);
    const Propeller* pr = catalog.find_propeller(it.propeller_id);
    if (fit && m && pr) {
      auto mm = fit->model_for(*m, *pr);
      if (mm) {
        it.motor_model = *mm;
      } else if (first_reason.empty()) {
        first_reason = mm.error().message;
      }
    }
    if (kind == PropulsionKind::kData) {
      const Combination* comb = it.combination_id.empty() ? nullptr : catalog.find_combination(it.combination_id);
      if (!comb) {
        for (const auto& c : catalog.combinations) {
          if (c.motor_id == it.motor_id && c.propeller_id == it.propeller_id) {
            comb = &c;
            break;
          }
        }
      }
      if (comb) {
        auto d = DataPropulsion::from_combination(*comb, comb->voltage_v, bench,
                                                  PropellerGeometry{it.diameter_m, it.pitch_m});
        if (d) {
          it.table = std::make_shared<const DataPropulsion>(std::move(*d));
          ++from_table;
        } else if (first_reason.empty()) {
          first_reason = d.error().message;
        }
      }
    }
    if (!it.table && !it.motor_model) {
      ++no_model;
      continue;
    }
    kept.push_back(std::move(it));
  }
  p.pairs_ = std::move(kept);
  if (no_model) {
    p.notes_.push_back(fmt::format("{} motor+propeller pairs left out: no {} model for them (first: {})", no_model,
                                   propulsion_model_name(kind), first_reason));
  }
  if (kind == PropulsionKind::kData) {
    const int by_model = static_cast<int>(p.pairs_.size()) - from_table;
    if (by_model > 0) {
      p.notes_.push_back(fmt::format("data propulsion: {} pairs fly their thrust tables, {} (no table) the motor model",
                                     from_table, by_model));
    }
  }
}

int Problem::domain_size(Domain d) const {
  switch (d) {
    case kPairs:
      return static_cast<int>(pairs_.size());
    case kEscs:
      return static_cast<int>(escs_.size());
    case kFamilies:
      return static_cast<int>(families_.size());
    case kRotors:
      return static_cast<int>(rotors_.size());
    case kDevices:
      return static_cast<int>(devices_.size());
  }
  return 0;
}

double Problem::combinations() const {
  double n = 1;
  for (int d = 0; d < kNumDomains; ++d) n *= domain_size(static_cast<Domain>(d));
  return n;
}

double Problem::frame_mass_kg(int rotors, double diameter_m) const {
  return heliodrone::frame_mass_kg(frame_, rotors, diameter_m);
}

Expected<Problem> Problem::build(const Formulation& f, const Catalog& catalog) {
  if (!f.design) return missing_section(f, Section::kDesign);
  return build(*f.design, design_parameters(*f.design, f.physics, f.prices), catalog, f.name);
}

Expected<Problem> Problem::build(const DesignSpec& spec, const DesignParameters& params, const Catalog& catalog,
                                 const std::string& name) {
  if (auto why = validate(params); !why.empty()) return Error{ErrorCode::kInvalidInput, why, spec.where};
  return capture([&]() -> Problem {
    Problem p;
    p.name_ = name;
    p.spec_ = spec;
    p.params_ = params;
    check_filter(spec.motors, catalog.motors, "motors");
    check_filter(spec.propellers, catalog.propellers, "propellers");
    if (!spec.escs.virtual_esc) check_filter(spec.escs, catalog.escs, "escs");
    p.rotors_ = spec.rotors;
    p.devices_ = spec.payload.devices;

    // Battery families.
    std::vector<std::pair<BatteryFamily, bool>> fams;  // family, fitted to packs
    for (const auto& which : spec.batteries.families) {
      if (which == "thesis-12s") {
        fams.emplace_back(thesis_12s_family(), false);
      } else if (which == "catalog") {
        for (auto& fam : catalog.battery_families()) fams.emplace_back(fam, true);
      } else {
        const auto line = std::find_if(params.lines.begin(), params.lines.end(),
                                       [&](const BatteryLine& l) { return l.name == which; });
        if (line == params.lines.end()) {
          throw_input_error(spec.batteries.families_where, fmt::format("battery family '{}' is not defined", which));
        }
        fams.emplace_back(line_family(*line), line->capacity_max_mAh > 0);
      }
    }
    for (auto& [fam, fitted] : fams) {
      if (!spec.batteries.cells.empty() && std::find(spec.batteries.cells.begin(), spec.batteries.cells.end(),
                                                     fam.cells) == spec.batteries.cells.end()) {
        continue;
      }
      FamilyItem item;
      item.family = fam;
      item.fitted_range = fitted && fam.max_capacity_mAh > 0;
      p.families_.push_back(item);
    }
    std::set<int> cells;
    for (const auto& f : p.families_) cells.insert(f.family.cells);
    p.cell_counts_.assign(cells.begin(), cells.end());
    if (p.cell_counts_.size() > static_cast<std::size_t>(kMaxCellCounts)) {
      throw_input_error(spec.where, fmt::format("more than {} distinct cell counts", kMaxCellCounts));
    }
    for (auto& f : p.families_) {
      f.cell_index = static_cast<int>(std::find(p.cell_counts_.begin(), p.cell_counts_.end(), f.family.cells) -
                                      p.cell_counts_.begin());
    }
    const unsigned all_cells = p.cell_counts_.empty() ? 0u : (1u << p.cell_counts_.size()) - 1u;

    // Motors and propellers through their filters.
    std::vector<const Motor*> motors;
    for (const auto& m : catalog.motors) {
      if (!passes(spec.motors, m.id, m.maker, m.mass_g, m.price_usd)) continue;
      if (spec.motors.kv_min && m.kv_rpm_per_v < *spec.motors.kv_min) continue;
      if (spec.motors.kv_max && m.kv_rpm_per_v > *spec.motors.kv_max) continue;
      motors.push_back(&m);
    }
    std::vector<const Propeller*> props;
    for (const auto& pr : catalog.propellers) {
      if (!passes(spec.propellers, pr.id, pr.maker, pr.mass_g.value_or(0), pr.price_usd)) continue;
      if (spec.propellers.diameter_min_in && pr.diameter_in < *spec.propellers.diameter_min_in) continue;
      if (spec.propellers.diameter_max_in && pr.diameter_in > *spec.propellers.diameter_max_in) continue;
      props.push_back(&pr);
    }
    auto allowed_motor = [&](const std::string& id) -> const Motor* {
      for (auto* m : motors)
        if (m->id == id) return m;
      return nullptr;
    };
    auto allowed_prop = [&](const std::string& id) -> const Propeller* {
      for (auto* pr : props)
        if (pr->id == id) return pr;
      return nullptr;
    };
    const PropellerMassFit fit(catalog);
    int no_cells = 0, no_mass = 0;
    auto make_pair = [&](const Motor& m, const Propeller& pr) {
      PairItem it;
      it.motor_id = m.id;
      it.propeller_id = pr.id;
      it.mass_kg = (m.mass_g + fit.mass_g(pr)) / 1000.0;
      it.propeller_mass_estimated = !pr.mass_g;
      if (!pr.mass_g) ++no_mass;
      it.diameter_m = units::inch_to_m(pr.diameter_in);
      it.pitch_m = units::inch_to_m(pr.pitch_in);
      it.disk_area_m2 = disk_area_m2(it.diameter_m);
      it.motor_max_current_a = m.max_current_a.value_or(kUnlimited);
      it.motor_max_power_w = m.max_power_w.value_or(kUnlimited);
      it.kv_rpm_per_v = m.kv_rpm_per_v;
      it.cells_lo = m.min_cells;
      it.cells_hi = m.max_cells;
      it.motor_price = motor_price(m, params.prices);
      it.propeller_price = propeller_price(pr, params.prices);
      it.bench_max_thrust_g.fill(0);
      it.motor_mass_g = m.mass_g;
      return it;
    };
    auto keep = [&](PairItem it) {
      if (it.cells_mask_any == 0) {
        ++no_cells;
        return;
      }
      p.pairs_.push_back(std::move(it));
    };
    if (spec.pairing.mode == PairingMode::kCombinations) {
      for (const auto& comb : catalog.combinations) {
        const Motor* m = allowed_motor(comb.motor_id);
        const Propeller* pr = allowed_prop(comb.propeller_id);
        if (!m || !pr) continue;
        PairItem it = make_pair(*m, *pr);
        it.combination_id = comb.id;
        it.label = comb.id;
        const int c = comb.cells > 0
                          ? comb.cells
                          : static_cast<int>(std::lround(comb.voltage_v / params.physics.cell_voltage_nominal_v));
        it.fixed_cells = c;
        double thrust_g = comb.max_thrust_g;
        for (const auto& pt : comb.points) thrust_g = std::max(thrust_g, pt.thrust_g);
        const auto pos = std::find(p.cell_counts_.begin(), p.cell_counts_.end(), c);
        if (pos != p.cell_counts_.end()) {
          const auto idx = static_cast<std::size_t>(pos - p.cell_counts_.begin());
          it.cells_mask_any = 1u << idx;
          it.cells_mask_in_range = it.cells_mask_any & range_mask(p.cell_counts_, m->min_cells, m->max_cells);
          it.bench_max_thrust_g[idx] = thrust_g > 0 ? thrust_g : kUnlimited;
        }
        keep(std::move(it));
      }
    } else {
      // Recommended diameters of a motor: those of its catalogue combinations.
      for (const Motor* m : motors) {
        double dmin = kUnlimited, dmax = 0;
        for (const auto& comb : catalog.combinations) {
          if (comb.motor_id != m->id) continue;
          if (const Propeller* pr = catalog.find_propeller(comb.propeller_id)) {
            dmin = std::min(dmin, pr->diameter_in);
            dmax = std::max(dmax, pr->diameter_in);
          }
        }
        for (const Propeller* pr : props) {
          if (dmax > 0 && (pr->diameter_in < dmin - spec.pairing.diameter_tolerance_in ||
                           pr->diameter_in > dmax + spec.pairing.diameter_tolerance_in)) {
            continue;
          }
          PairItem it = make_pair(*m, *pr);
          it.label = m->id + " + " + pr->id;
          it.cells_mask_any = all_cells;
          it.cells_mask_in_range = range_mask(p.cell_counts_, m->min_cells, m->max_cells);
          keep(std::move(it));
        }
      }
    }
    if (no_cells)
      p.notes_.push_back(
          fmt::format("{} motor+propeller pairs left out: no battery family of a cell count they fly", no_cells));
    if (no_mass) {
      p.notes_.push_back(
          fmt::format("{} motor+propeller pairs use a propeller without a stated mass: estimated as "
                      "{:.3g} g x (D/in)^{:.3f}, fitted to the catalogue's propellers",
                      no_mass, fit.k, fit.p));
    }

    // The data and motor models: the motor model fitted on this catalogue's tables (no APC data
    // here: the optimiser reads only its catalogue), the pairs' tables.
    if (params.flight.propulsion != PropulsionKind::kMomentum) build_models(p, catalog, params);

    // ESCs.
    if (spec.escs.virtual_esc) {
      EscItem e;
      e.id = "virtual-esc";
      e.mass_kg = spec.escs.virtual_mass_g / 1000.0;
      e.price = Price{spec.escs.virtual_price_usd, false, "the formulation's virtual ESC"};
      e.cells_mask_any = e.cells_mask_in_range = all_cells;
      p.escs_.push_back(e);
    } else {
      for (const auto& esc : catalog.escs) {
        if (!passes(spec.escs, esc.id, esc.maker, esc.mass_g, esc.price_usd)) continue;
        if (spec.escs.current_min_a && esc.max_current_a < *spec.escs.current_min_a) continue;
        EscItem e;
        e.id = esc.id;
        e.mass_kg = esc.mass_g / 1000.0;
        e.max_current_a = esc.max_current_a > 0 ? esc.max_current_a : kUnlimited;
        e.burst_stated = esc.burst_current_a.has_value();
        e.burst_current_a = esc.burst_current_a.value_or(e.max_current_a);
        e.price = esc_price(esc, params.prices);
        e.cells_mask_any = all_cells;
        e.cells_mask_in_range = range_mask(p.cell_counts_, esc.min_cells, esc.max_cells);
        e.cells_lo = esc.min_cells;
        e.cells_hi = esc.max_cells;
        p.escs_.push_back(e);
      }
    }
    // Burst ratings the take-off checks fall back on: said, not assumed.
    if (params.limits.on(Constraint::kTakeoffEscCurrent)) {
      std::vector<std::string> ids;
      for (const auto& e : p.escs_) {
        if (!e.burst_stated && std::isfinite(e.max_current_a)) ids.push_back(e.id);
      }
      if (!ids.empty()) {
        p.notes_.push_back(
            fmt::format("takeoff_esc_current: {} ESC(s) state no burst_current_a; their continuous "
                        "max_current_a is used: {}",
                        ids.size(), fmt::join(ids, ", ")));
      }
    }
    if (params.limits.on(Constraint::kTakeoffBatteryCurrent)) {
      std::vector<std::string> names;
      for (const auto& f : p.families_) {
        if (!f.family.burst_discharge_c) names.push_back(f.family.name);
      }
      if (!names.empty()) {
        p.notes_.push_back(
            fmt::format("takeoff_battery_current: battery line(s) {} have packs without "
                        "burst_discharge_c; the continuous C-rating is used",
                        fmt::join(names, ", ")));
      }
    }
    p.refresh();
    if (auto why = p.objective_check(); !why.empty()) throw_input_error(spec.objective_where, why);
    return p;
  });
}

std::string Problem::objective_check(DesignObjective objective) const {
  if (objective != DesignObjective::kMaxThrustMargin) return "";
  std::vector<std::string> unknown;
  for (const auto& it : pairs_) {
    for (std::size_t i = 0; i < cell_counts_.size(); ++i) {
      if ((it.cells_mask & (1u << i)) && !std::isfinite(it.max_thrust_n[i])) {
        unknown.push_back(it.label);
        break;
      }
    }
  }
  if (unknown.empty()) return "";
  std::set<std::string> names(unknown.begin(), unknown.end());
  return fmt::format(
      "max-thrust-margin needs the full-throttle thrust of every motor+propeller; {} state none ({}): "
      "leave them out with the [design.motors] or [design.propellers] filters",
      unknown.size(), join_sorted(names, 8));
}

Status Problem::set_parameters(const DesignParameters& parameters) {
  if (auto why = validate(parameters); !why.empty()) return Error{ErrorCode::kInvalidInput, why, {}};
  if (parameters.lines.size() != params_.lines.size()) {
    return Error{ErrorCode::kInvalidInput,
                 "the own battery lines are part of the problem's structure: rebuild to add or "
                 "remove one",
                 {}};
  }
  for (std::size_t i = 0; i < parameters.lines.size(); ++i) {
    if (parameters.lines[i].name != params_.lines[i].name || parameters.lines[i].cells != params_.lines[i].cells) {
      return Error{ErrorCode::kInvalidInput,
                   fmt::format("battery line '{}': its name and cell count are the problem's structure",
                               parameters.lines[i].name),
                   {}};
    }
  }
  {
    // The items' models are built and fitted with these (Problem::build_models).
    const FlightModel& a = parameters.flight;
    const FlightModel& b = params_.flight;
    if (a.propulsion != b.propulsion || a.esc_efficiency != b.esc_efficiency ||
        parameters.physics.bench_air_density_kg_m3 != params_.physics.bench_air_density_kg_m3) {
      return Error{ErrorCode::kInvalidInput,
                   "the propulsion model, its ESC efficiency and the bench air density are "
                   "the problem's structure: rebuild to change them",
                   {}};
    }
  }
  // Prices by rule are recomputed from the items' own figures (mass, diameter).
  const PriceRules old = params_.prices;
  const DesignParameters before = params_;
  params_ = parameters;
  if (!(old == params_.prices)) {
    for (auto& it : pairs_) {
      if (it.motor_price.estimated) it.motor_price = motor_price_by_mass(it.motor_mass_g, params_.prices);
      if (it.propeller_price.estimated) {
        it.propeller_price = propeller_price_by_diameter(units::m_to_inch(it.diameter_m), params_.prices);
      }
    }
  }
  refresh();
  if (auto why = objective_check(); !why.empty()) {
    (void)set_parameters(before);  // back to the parameters it had (they passed this check)
    return Error{ErrorCode::kInvalidInput, why, {}};
  }
  return {};
}

Status Problem::set_objective_and_limits(DesignObjective objective, const ConstraintLimits& limits) {
  const bool thesis = params_.flight.propulsion == PropulsionKind::kMomentum;
  const bool cells_same = limits.on(Constraint::kCellVoltage) == params_.limits.on(Constraint::kCellVoltage);
  // refresh_models' hover-thrust range (other models than the thesis's) reads the 2:1 factor and
  // the max-payload objective's extra payload.
  const bool models_same =
      thesis || (limits.thrust_factor_2to1() == params_.limits.thrust_factor_2to1() &&
                 (objective == DesignObjective::kMaxPayload) == (params_.objective == DesignObjective::kMaxPayload));
  if (!cells_same || !models_same) {
    DesignParameters p = params_;
    p.objective = objective;
    p.limits = limits;
    return set_parameters(p);
  }
  if (auto why = validate_limits(limits, params_.flight); !why.empty()) return Error{ErrorCode::kInvalidInput, why, {}};
  // The items' masks are as they were, so the check can run before anything changes.
  if (auto why = objective_check(objective); !why.empty()) return Error{ErrorCode::kInvalidInput, why, {}};
  params_.objective = objective;
  params_.limits = limits;
  refresh_objective_and_limits();
  return {};
}

void Problem::refresh_objective_and_limits() {
  setup_.objective = params_.objective;
  setup_.limits = params_.limits;
  setup_.extra_payload_max_kg = params_.objective == DesignObjective::kMaxPayload ? params_.max_extra_g / 1000.0 : 0;
}

Status Problem::set_parameter(std::string_view key_path, double value) {
  DesignParameters p = params_;
  if (auto why = heliodrone::set_parameter(p, key_path, value); !why.empty()) {
    return Error{ErrorCode::kInvalidInput, why, SourcePos{"", 0, 0, std::string(key_path)}};
  }
  return set_parameters(p);
}

void Problem::refresh() {
  const auto& prm = params_;
  const auto& c = prm.physics;
  setup_ = SolveSetup{};
  refresh_objective_and_limits();
  setup_.capacity_min_mAh = prm.capacity_min_mAh;
  setup_.capacity_max_mAh = prm.capacity_max_mAh;
  setup_.capacity_step_mAh = prm.capacity_step_mAh;
  setup_.screening_capacities_mAh = prm.screening_capacities_mAh;
  setup_.extra_payload_min_kg = 0;

  payload_per_device_kg_ = (prm.device_g + prm.water_g) / 1000.0;
  fixed_mass_kg_ = prm.masses.fixed_g / 1000.0;
  if (prm.masses.frame_from_diameter) {
    frame_ = FrameMassModel{};
    frame_.kind = FrameMassModel::Kind::kFromPropellerDiameter;
    frame_.hub_kg = prm.masses.hub_g / 1000.0;
    frame_.tube_kg_per_m = prm.masses.tube_g_per_m / 1000.0;
    frame_.tubes_per_arm = prm.masses.tubes_per_arm;
    frame_.tip_clearance = prm.masses.tip_clearance;
  } else {
    frame_ = FrameMassModel{};
    frame_.kind = FrameMassModel::Kind::kFixed;
    frame_.fixed_kg = prm.masses.frame_g / 1000.0;
  }

  const bool check_cells = prm.limits.on(Constraint::kCellVoltage);
  std::vector<double> voltages;
  for (int cells : cell_counts_) voltages.push_back(pack_voltage_v(cells, c));
  for (auto& f : families_) {
    for (const auto& line : prm.lines) {
      if (line.name != f.family.name) continue;
      const auto fitted = f.fitted_range;
      f.family = line_family(line);
      f.fitted_range = fitted;
    }
    f.voltage_v = voltages[static_cast<std::size_t>(f.cell_index)];
    f.max_discharge_c = prm.max_discharge_c.value_or(f.family.max_discharge_c);
    f.burst_discharge_c = std::max(f.max_discharge_c, f.family.burst_discharge_c.value_or(f.max_discharge_c));
    f.price_per_mAh = battery_price_per_mAh(f.family, prm.prices);
    f.capacity_min_mAh = prm.capacity_min_mAh;
    f.capacity_max_mAh = prm.capacity_max_mAh;
    if (f.fitted_range && !prm.allow_extrapolation) {
      f.capacity_min_mAh = std::max(f.capacity_min_mAh, f.family.min_capacity_mAh);
      f.capacity_max_mAh = std::min(f.capacity_max_mAh, f.family.max_capacity_mAh);
    }
  }
  const double density_share = c.air_density_kg_m3 / c.bench_air_density_kg_m3;
  for (auto& it : pairs_) {
    it.cells_mask = check_cells ? it.cells_mask_in_range : it.cells_mask_any;
    for (std::size_t i = 0; i < cell_counts_.size(); ++i) {
      if (it.combination_id.empty()) {
        it.max_thrust_n[i] = rule_max_thrust_n(it, voltages[i], prm.loaded_rpm_fraction, c);
      } else {
        it.max_thrust_n[i] = units::g_to_kg(it.bench_max_thrust_g[i]) * c.gravity_m_s2 * density_share;
      }
    }
    it.price_usd = it.motor_price.usd + it.propeller_price.usd;
  }
  for (auto& e : escs_) {
    e.cells_mask = check_cells ? e.cells_mask_in_range : e.cells_mask_any;
    if (e.price.estimated)
      e.price = Price{prm.prices.esc_usd, true, fmt::format("estimated: {:.4g} USD per ESC", prm.prices.esc_usd)};
    e.price_usd = e.price.usd;
  }
  refresh_models();
}

BatteryModel Problem::lipo_pack(int cells, double capacity_ah) const {
  BatteryModel b;
  b.cells_series = cells;
  b.cells_parallel = 1;
  b.capacity_ah = capacity_ah;
  b.ocv = OcvCurve::kLipoTable;
  b.usable_depth_of_discharge = params_.physics.depth_of_discharge;
  b.cell_resistance_ohm = params_.flight.cell_resistance_ohm;
  b.cutoff_cell_voltage_v = params_.flight.cutoff_cell_voltage_v;
  return b;
}

void Problem::refresh_models() {
  const auto& c = params_.physics;
  const auto& fm = params_.flight;
  // Voltages of the node relaxations, per cell count (model/flight_model.hpp: currents are taken
  // at the end of the flight, energy is at most capacity x DoD x mean usable OCV).
  relax_voltage_v_.assign(cell_counts_.size(), 0.0);
  end_voltage_bound_v_.assign(cell_counts_.size(), 0.0);
  double energy_share = 1.0;
  for (std::size_t i = 0; i < cell_counts_.size(); ++i) {
    if (fm.battery == BatteryKind::kThesis) {
      relax_voltage_v_[i] = end_voltage_bound_v_[i] = pack_voltage_v(cell_counts_[i], c);
    } else {
      const BatteryModel b = lipo_pack(cell_counts_[i], 1.0);
      const double mean = mean_usable_ocv_v(b);
      end_voltage_bound_v_[i] = end_voltage_upper_bound_v(b);
      relax_voltage_v_[i] = std::max(mean, end_voltage_bound_v_[i]);
      energy_share = std::min(energy_share, mean / relax_voltage_v_[i]);
    }
  }
  node_constants_ = c;
  node_constants_.depth_of_discharge = c.depth_of_discharge * energy_share;
  const bool thesis = fm.propulsion == PropulsionKind::kMomentum;
  if (!thesis) {
    node_constants_.figure_of_merit = 1.0;
    node_constants_.motor_current_share = 1.0;
  }
  PhysicsConstants bench = c;
  bench.air_density_kg_m3 = c.bench_air_density_kg_m3;
  const double nominal_v = cell_counts_.empty() ? 0.0 : pack_voltage_v(cell_counts_.front(), c);
  for (auto& it : pairs_) {
    if (thesis) {
      it.propulsion =
          std::make_shared<MomentumPropulsion>(it.diameter_m, it.pitch_m, nominal_v > 0 ? nominal_v : 1.0, bench);
      it.relax_disk_area_m2 = it.disk_area_m2;
      continue;
    }
    std::optional<MotorPropellerModel> mm = it.motor_model;
    if (mm) mm->max_duty = fm.max_duty;
    if (fm.propulsion == PropulsionKind::kData && it.table) {
      auto d = std::make_shared<DataPropulsion>(*it.table);
      if (mm) d->set_outside_model(*mm);
      it.propulsion = d;
    } else {
      it.propulsion = std::make_shared<MotorPropulsion>(*mm, nominal_v > 0 ? nominal_v : 1.0, c.air_density_kg_m3);
    }
    for (std::size_t i = 0; i < cell_counts_.size(); ++i) {
      const auto mt = it.propulsion->max_thrust_at({c.air_density_kg_m3, end_voltage_bound_v_[i]});
      it.max_thrust_n[i] = mt && mt->thrust_n > 0 ? mt->thrust_n : (mt ? 0.0 : kUnlimited);
    }
  }
  if (thesis || pairs_.empty() || families_.empty() || escs_.empty() || rotors_.empty() || devices_.empty()) return;
  // The hover thrusts any leaf can see (lightest drone on the most rotors to the heaviest on the
  // fewest, times the thrust factor of the 2:1 point): the range of the pairs' power-law bounds.
  double pair_lo = kUnlimited, pair_hi = 0, esc_lo = kUnlimited, esc_hi = 0, d_lo = kUnlimited, d_hi = 0;
  for (const auto& it : pairs_) {
    pair_lo = std::min(pair_lo, it.mass_kg), pair_hi = std::max(pair_hi, it.mass_kg);
    d_lo = std::min(d_lo, it.diameter_m), d_hi = std::max(d_hi, it.diameter_m);
  }
  for (const auto& e : escs_) esc_lo = std::min(esc_lo, e.mass_kg), esc_hi = std::max(esc_hi, e.mass_kg);
  double bat_lo = kUnlimited, bat_hi = 0;
  for (const auto& f : families_) {
    const double a = f.family.intercept_g / 1000.0, b = f.family.slope_g_per_mAh / 1000.0;
    bat_lo = std::min(bat_lo, a + b * std::max(0.0, f.capacity_min_mAh));
    bat_hi = std::max(bat_hi, a + b * std::min(f.capacity_max_mAh, params_.capacity_max_mAh));
  }
  const int n_lo = *std::min_element(rotors_.begin(), rotors_.end());
  const int n_hi = *std::max_element(rotors_.begin(), rotors_.end());
  const int k_lo = *std::min_element(devices_.begin(), devices_.end());
  const int k_hi = *std::max_element(devices_.begin(), devices_.end());
  const double extra = params_.objective == DesignObjective::kMaxPayload ? params_.max_extra_g / 1000.0 : 0.0;
  const double m_lo =
      n_lo * (pair_lo + esc_lo) + frame_mass_kg(n_lo, d_lo) + fixed_mass_kg_ + k_lo * payload_per_device_kg_ + bat_lo;
  const double m_hi = n_hi * (pair_hi + esc_hi) + frame_mass_kg(n_hi, d_hi) + fixed_mass_kg_ +
                      k_hi * payload_per_device_kg_ + bat_hi + extra;
  const double t_lo = c.gravity_m_s2 * m_lo / n_hi;
  const double t_hi = c.gravity_m_s2 * m_hi / n_lo * std::max(1.0, params_.limits.thrust_factor_2to1()) * (1 + 1e-9);
  for (auto& it : pairs_) {
    auto b =
        refined_power_law_lower_bound(*it.propulsion, {c.air_density_kg_m3, 0.0}, t_lo, std::max(t_hi, t_lo * 1.01));
    // A bound that cannot be had (it cannot: power_curve_at fails only for non-positive thrust)
    // would be no bound at all: a vanishing k keeps the relaxation valid.
    const double k = b && b->k > 0 ? b->k : 1e-12;
    it.relax_disk_area_m2 = 1.0 / (2.0 * c.air_density_kg_m3 * k * k);
  }
}

bool Problem::leaf_properties(const Leaf& leaf, DesignProperties<double>& out) const {
  const PairItem& pr = pairs_[static_cast<std::size_t>(leaf[kPairs])];
  const EscItem& esc = escs_[static_cast<std::size_t>(leaf[kEscs])];
  const FamilyItem& fam = families_[static_cast<std::size_t>(leaf[kFamilies])];
  const unsigned bit = 1u << fam.cell_index;
  if (!(pr.cells_mask & bit) || !(esc.cells_mask & bit)) return false;
  const int n = rotors_[static_cast<std::size_t>(leaf[kRotors])];
  const int k = devices_[static_cast<std::size_t>(leaf[kDevices])];
  out.mass_fixed_kg =
      n * (pr.mass_kg + esc.mass_kg) + frame_mass_kg(n, pr.diameter_m) + fixed_mass_kg_ + k * payload_per_device_kg_;
  out.rotors = n;
  out.disk_area_m2 = pr.disk_area_m2;
  out.voltage_v = fam.voltage_v;
  out.max_thrust_per_rotor_n = pr.max_thrust_n[static_cast<std::size_t>(fam.cell_index)];
  out.motor_max_current_a = pr.motor_max_current_a;
  out.esc_max_current_a = esc.max_current_a;
  out.battery_intercept_kg = fam.family.intercept_g / 1000.0;
  out.battery_slope_kg_per_mAh = fam.family.slope_g_per_mAh / 1000.0;
  out.battery_max_discharge_c = fam.max_discharge_c;
  out.device_payload_kg = k * payload_per_device_kg_;
  out.cost_fixed_usd = n * (pr.price_usd + esc.price_usd) + frame_cost_usd();
  out.battery_usd_per_mAh = fam.price_per_mAh.usd;
  out.gust_drag_n = gust_drag_n();
  out.esc_burst_current_a = esc.burst_current_a;
  out.battery_burst_discharge_c = fam.burst_discharge_c;
  return true;
}

SolveSetup Problem::leaf_setup(const Leaf& leaf) const {
  SolveSetup s = setup_;
  set_leaf_capacities(leaf, s);
  return s;
}

void Problem::set_leaf_capacities(const Leaf& leaf, SolveSetup& s) const {
  const FamilyItem& fam = families_[static_cast<std::size_t>(leaf[kFamilies])];
  s.capacity_min_mAh = fam.capacity_min_mAh;
  s.capacity_max_mAh = fam.capacity_max_mAh;
}

FlightLeaf Problem::flight_leaf(const Leaf& leaf, const DesignProperties<double>& props,
                                const ConstraintLimits& limits) const {
  const PairItem& pr = pairs_[static_cast<std::size_t>(leaf[kPairs])];
  const FamilyItem& fam = families_[static_cast<std::size_t>(leaf[kFamilies])];
  const auto& c = params_.physics;
  const auto& fm = params_.flight;
  FlightLeaf f;
  f.props = props;
  f.propulsion = pr.propulsion.get();
  f.air_density_kg_m3 = c.air_density_kg_m3;
  f.gravity_m_s2 = c.gravity_m_s2;
  f.battery = fm.battery;
  f.pack_per_ah = lipo_pack(fam.family.cells, 1.0);
  f.depth_of_discharge = c.depth_of_discharge;
  f.extra_power_w = fm.extra_power_w();
  f.thrust_factor_2to1 = limits.thrust_factor_2to1();
  if (fm.propulsion == PropulsionKind::kMomentum) {
    f.motor_current_share = c.motor_current_share;
    f.fixed_max_thrust_n = props.max_thrust_per_rotor_n;  // the catalogue's (or the pairing rule's)
  }
  // Flight beyond hover (model/flight_model.hpp): the climb and drag work at the thesis's shaft
  // share under its propulsion, else at the stated drive efficiency of propulsion/flight_energy.
  f.takeoff = limits.on(Constraint::kTakeoffMotorCurrent) || limits.on(Constraint::kTakeoffEscCurrent) ||
              limits.on(Constraint::kTakeoffBatteryCurrent);
  f.climb_rate_m_s = fm.beyond.climb_rate_m_s;
  f.wind = limits.on(Constraint::kMinWindFlightTime);
  f.wind_m_s = fm.beyond.wind_m_s;
  f.wind_drag_n = fm.beyond.drag_n(c.air_density_kg_m3, fm.beyond.wind_m_s);
  f.cruise = limits.on(Constraint::kMinRange);
  f.cruise_speed_min_m_s = fm.beyond.cruise_speed_min_m_s;
  f.cruise_speed_max_m_s = fm.beyond.cruise_speed_max_m_s;
  f.headwind_m_s = fm.beyond.wind_m_s;
  f.flat_plate_area_m2 = fm.beyond.frontal_area_m2 * fm.beyond.drag_coefficient;
  f.range_needed_m = f.cruise ? 1000.0 * limits.limit(Constraint::kMinRange) : 0.0;
  f.profile_share = profile_share(leaf);
  f.drive_efficiency = fm.propulsion == PropulsionKind::kMomentum ? c.motor_current_share : kAssumedDriveEfficiency;
  return f;
}

double Problem::profile_share(const Leaf& leaf) const {
  const auto& c = params_.physics;
  const double fallback = hover_profile_share(c.figure_of_merit);
  const PairItem& pr = pairs_[static_cast<std::size_t>(leaf[kPairs])];
  DesignProperties<double> props;
  if (!leaf_properties(leaf, props) || !pr.propulsion) return fallback;
  const SolveSetup s = leaf_setup(leaf);
  const double cap =
      std::isfinite(s.capacity_max_mAh) ? 0.5 * (s.capacity_min_mAh + s.capacity_max_mAh) : s.capacity_min_mAh;
  const double m = props.mass_fixed_kg + props.battery_intercept_kg + props.battery_slope_kg_per_mAh * cap;
  auto p = pr.propulsion->power_curve_at(c.gravity_m_s2 * m / props.rotors, {c.air_density_kg_m3, 0.0});
  if (!p || !(p->rpm > 0) || !(p->battery_power_w > 0)) return fallback;
  const double tip_m_s = p->rpm * std::numbers::pi / 30.0 * pr.diameter_m / 2.0;
  const double shaft_w = p->shaft_power_w > 0 ? p->shaft_power_w : kAssumedDriveEfficiency * p->battery_power_w;
  return std::clamp(hover_profile_power_w(tip_m_s, pr.disk_area_m2, c.air_density_kg_m3, RotorProfile{}) / shaft_w, 0.0,
                    0.6);
}

double Problem::gust_drag_n() const {
  if (!params_.limits.on(Constraint::kGustThrustMargin)) return 0.0;
  const auto& b = params_.flight.beyond;
  return b.drag_n(params_.physics.air_density_kg_m3, b.wind_m_s + b.gust_m_s);
}

RelaxedSolution Problem::solve_leaf(const Leaf& leaf) const { return solve_leaf(leaf, setup_.limits); }

RelaxedSolution Problem::solve_leaf(const Leaf& leaf, const LeafSolveOptions& options, LeafSolveStats* stats) const {
  return solve_leaf(leaf, setup_.limits, options, stats);
}

RelaxedSolution Problem::solve_leaf(const Leaf& leaf, const ConstraintLimits& limits) const {
  if (closed_form()) return solve_leaf(leaf, limits, LeafSolveOptions{}, nullptr);
  // The default local phase: NLopt's SLSQP, one solver per call (thread-safe, cheap to make).
  auto local = nlp::make_solver(kDefaultLeafNlp);
  LeafSolveOptions options;
  options.local = local.get();
  return solve_leaf(leaf, limits, options, nullptr);
}

RelaxedSolution Problem::solve_leaf(const Leaf& leaf, const ConstraintLimits& limits, const LeafSolveOptions& options,
                                    LeafSolveStats* stats) const {
  const bool cells_on = limits.on(Constraint::kCellVoltage);
  DesignProperties<double> props;
  if (cells_on == cell_voltage_checked()) {
    if (!leaf_properties(leaf, props)) return {};
  } else {
    // The other cell-voltage setting: check compatibility with the other masks.
    Problem copy = *this;
    DesignParameters p = params_;
    p.limits = limits;
    copy.params_ = p;
    copy.refresh();
    return copy.solve_leaf(leaf, limits, options, stats);
  }
  SolveSetup s = leaf_setup(leaf);
  s.limits = limits;
  if (closed_form()) return relaxed_solve(props, s, constants());
  return certified_leaf_solve(flight_leaf(leaf, props, limits), s, options, stats);
}

std::string Problem::describe(const Leaf& leaf) const {
  const auto& pr = pairs_[static_cast<std::size_t>(leaf[kPairs])];
  const auto& fam = families_[static_cast<std::size_t>(leaf[kFamilies])];
  return fmt::format("{}, ESC {}, {} ({}S), {} rotors, {} devices", pr.label,
                     escs_[static_cast<std::size_t>(leaf[kEscs])].id, fam.family.name, fam.family.cells,
                     rotors_[static_cast<std::size_t>(leaf[kRotors])],
                     devices_[static_cast<std::size_t>(leaf[kDevices])]);
}

}  // namespace heliodrone::bnb
