#include "sensitivity/study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/options.hpp"
#include "sensitivity/flight_leaf_nlp.hpp"
#include "sensitivity/leaf_nlp.hpp"

namespace heliodrone::sensitivity {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::string_view kConstraintPrefix = "design.constraints.";
constexpr std::string_view kRequiredTime = "design.required_flight_time_min";
constexpr std::string_view kAltitude = "physics.altitude_m";
constexpr std::string_view kTemperature = "physics.temperature_c";

using Clock = std::chrono::steady_clock;
using json = nlohmann::ordered_json;

// The constraint whose limit a key path sets (required_flight_time_min is min_flight_time_min's).
std::optional<Constraint> limit_of(std::string_view path) {
  if (path == kRequiredTime) return Constraint::kMinFlightTime;
  if (path.substr(0, kConstraintPrefix.size()) != kConstraintPrefix) return std::nullopt;
  return constraint_by_key(path.substr(kConstraintPrefix.size()));
}

std::string limit_path(Constraint c) { return std::string(kConstraintPrefix) + constraint_def(c).key; }

const ParameterDef* find_def(const std::vector<ParameterDef>& table, std::string_view path) {
  for (const auto& d : table) {
    if (d.path == path) return &d;
  }
  return nullptr;
}

// "" when `path` (a known parameter) can be studied on `problem`, else why not.
std::string unstudiable(const bnb::Problem& problem, const std::string& path) {
  const DesignParameters& p = problem.parameters();
  if (auto c = limit_of(path)) {
    if (!p.limits.on(*c)) {
      return fmt::format("{}: the constraint {} is off in this problem; give it a limit in the formulation to study it",
                         path, constraint_def(*c).key);
    }
  }
  const auto v = get_parameter(p, path);
  if (!v) {
    return fmt::format(
        "{} is not set in this problem (each battery family keeps its own value); set it in the "
        "formulation to study it",
        path);
  }
  if (!std::isfinite(*v)) return fmt::format("{} has no finite value in this problem", path);
  if (path == kAltitude || path == kTemperature) {
    // Setting altitude or temperature recomputes the density from both: study them only where
    // that reproduces the problem's density (it came from them, or is the ISA sea-level one: the
    // ISA formulas give 1.22499 for the customary 1.225, 7e-6 apart, hence the tolerance).
    DesignParameters q = p;
    if (!set_parameter(q, path, *v).empty() ||
        std::abs(q.physics.air_density_kg_m3 - p.physics.air_density_kg_m3) > 1e-5 * p.physics.air_density_kg_m3) {
      return fmt::format(
          "{}: the air density ({:.6g} kg/m^3) is set directly, not from the site's altitude and "
          "temperature; study physics.air_density_kg_m3 instead",
          path, p.physics.air_density_kg_m3);
    }
  }
  return "";
}

double scale_of(const std::string& path, const std::string& unit, double value) {
  return natural_step(path, unit, value) / 0.1;
}

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json brief(const bnb::DesignRecord& d) {
  return {{"label", d.label},
          {"motor", d.motor},
          {"propeller", d.propeller},
          {"combination", d.combination.empty() ? json(nullptr) : json(d.combination)},
          {"esc", d.esc},
          {"battery", d.battery},
          {"cells", d.cells},
          {"rotors", d.rotors},
          {"capacity_mAh", d.capacity_mAh},
          {"objective", d.objective}};
}

json end_json(const RangeEnd& e) {
  return {{"value", e.value},
          {"reason", to_string(e.reason)},
          {"beyond", number(e.beyond)},
          {"design", e.design ? brief(*e.design) : json(nullptr)},
          {"objective", number(e.objective)},
          {"chosen_objective", number(e.chosen_objective)},
          {"chosen_feasible", std::isfinite(e.chosen_objective)},
          {"returns_at", e.returns_at ? json(*e.returns_at) : json(nullptr)}};
}

std::string bound_name(const nlp::NlpProblem& nlp, const ActiveConstraint& a) {
  const char* side = a.kind == ActiveConstraint::kUpperBound ? "upper" : "lower";
  return fmt::format("{} {} bound", nlp.variable_name(a.index), side);
}

}  // namespace

double natural_step(const std::string& path, const std::string& unit, double value) {
  if (path == kAltitude) return 500;
  if (path == kTemperature) return 10;
  if (value != 0 && std::isfinite(value)) return 0.1 * std::abs(value);
  if (unit == "g") return 100;
  if (unit == "mAh") return 1000;
  if (unit == "min") return 5;
  if (unit == "USD") return 100;
  if (unit == "g/m") return 5;
  return 0.1;
}

std::vector<std::string> valid_parameters(const bnb::Problem& problem) {
  std::vector<std::string> out;
  for (const auto& d : parameter_table(problem.parameters())) out.push_back(d.path);
  return out;
}

std::vector<std::string> default_parameters(const bnb::Problem& problem) {
  const DesignParameters& p = problem.parameters();
  std::vector<std::string> out = {"design.payload.device_g", "design.payload.water_g"};
  if (p.masses.frame_from_diameter) {
    out.insert(out.end(), {"design.masses.hub_g", "design.masses.tube_g_per_m"});
  } else {
    out.push_back("design.masses.frame_g");
  }
  out.push_back("design.masses.fixed_g");
  out.push_back("physics.air_density_kg_m3");
  if (unstudiable(problem, std::string(kAltitude)).empty()) {
    out.insert(out.end(), {std::string(kAltitude), std::string(kTemperature)});
  }
  // The figure of merit is the momentum model's: the data and motor models have none.
  const FlightModel& fm = problem.flight_model();
  if (fm.propulsion == PropulsionKind::kMomentum) out.push_back("physics.figure_of_merit");
  out.push_back("physics.depth_of_discharge");
  // The data, motor and lipo models' settings, where the problem flies them.
  if (!problem.closed_form()) {
    out.push_back("design.avionics_w");
    if (fm.payload_electronics_w > 0) out.push_back("design.payload.electronics_w");
  }
  if (fm.battery == BatteryKind::kLipo) {
    out.insert(out.end(), {"design.batteries.cell_resistance_ohm", "design.batteries.cutoff_cell_voltage_v"});
  }
  for (const auto& line : p.lines) out.push_back("design.batteries.lines." + line.name + ".slope_g_per_mAh");
  // A rating the catalogue states for none of the problem's items never binds: its limit is left out.
  auto any_finite = [](const auto& items, auto rating) {
    return std::any_of(items.begin(), items.end(), [&](const auto& it) { return std::isfinite(rating(it)); });
  };
  const bool motor_rated = any_finite(problem.pairs(), [](const bnb::PairItem& it) { return it.motor_max_current_a; });
  const bool esc_rated = any_finite(problem.escs(), [](const bnb::EscItem& it) { return it.max_current_a; });
  for (const auto& d : constraint_table()) {
    if (!d.has_limit || !p.limits.on(d.id)) continue;
    if (!motor_rated && (d.id == Constraint::kMotorCurrentHover || d.id == Constraint::kMotorCurrent2to1)) continue;
    if (!esc_rated && (d.id == Constraint::kEscCurrentHover || d.id == Constraint::kEscCurrent2to1)) continue;
    const bool requirement = d.id == Constraint::kMinFlightTime && objective_def(p.objective).needs_flight_time;
    out.push_back(requirement ? std::string(kRequiredTime) : limit_path(d.id));
  }
  return out;
}

Expected<SensitivityReport> run_study(const bnb::Problem& problem, const StudyOptions& options) {
  return capture([&]() -> SensitivityReport {
    const auto t0 = Clock::now();
    SensitivityReport rep;
    const DesignParameters& params = problem.parameters();
    rep.name = problem.name();
    rep.objective = params.objective;
    rep.capacity_step_mAh = params.capacity_step_mAh;
    rep.range_relative_tolerance = options.ranging.relative_tolerance;
    if (params.objective == DesignObjective::kMaxScreeningScore) {
      throw_input_error(SourcePos{"", 0, 0, "design.objective"},
                        "max-screening-score flies a fixed list of capacities: it has no continuous optimum to "
                        "differentiate; study another objective");
    }
    if (auto why = check_option("sensitivity.nlp", options.nlp); !why.empty()) {
      throw_input_error(SourcePos{"(options)", 0, 0, "nlp"}, why + " (the multipliers come from an NLP solve)");
    }

    // The parameters: known, studiable, each once.
    std::vector<std::string> paths;
    const auto valid = valid_parameters(problem);
    for (const auto& path : options.parameters.empty() ? default_parameters(problem) : options.parameters) {
      if (std::find(paths.begin(), paths.end(), path) != paths.end()) continue;
      if (std::find(valid.begin(), valid.end(), path) == valid.end()) {
        std::string list;
        for (const auto& v : valid) list += "\n  " + v;
        throw_input_error(SourcePos{"", 0, 0, path},
                          fmt::format("'{}' is not a parameter of this problem; the parameters are:{}", path, list));
      }
      if (auto why = unstudiable(problem, path); !why.empty()) throw_input_error(SourcePos{"", 0, 0, path}, why);
      paths.push_back(path);
    }

    // The optimum.
    bnb::SolverOptions so;
    so.nlp = "none";
    so.active_tolerance = options.active_tolerance;
    const bnb::Summary opt = bnb::solve(problem, so);
    int resolves = 1;
    if (!opt.best || !opt.design) {
      if (opt.status == bnb::SolveStatus::kInfeasible) {
        throw HeliodroneError(Error{ErrorCode::kInfeasible, "no design meets the constraints: nothing to study", {}});
      }
      throw HeliodroneError(
          Error{ErrorCode::kSolverFailure, "the optimiser stopped without a design: " + opt.message, {}});
    }
    rep.design = *opt.design;
    rep.objective_value = opt.objective;
    const bnb::Leaf leaf = opt.best->leaf;

    // The leaf's continuous problem, with every enabled limit as a parameter too (for the
    // multipliers' conversion to the limit's units).
    std::vector<std::string> all_paths = paths;
    for (const auto& d : constraint_table()) {
      if (!d.has_limit || !params.limits.on(d.id)) continue;
      const bool covered =
          std::any_of(all_paths.begin(), all_paths.end(), [&](const std::string& p) { return limit_of(p) == d.id; });
      if (!covered) all_paths.push_back(limit_path(d.id));
    }
    const auto table = parameter_table(params);
    std::vector<double> steps;
    for (const auto& path : all_paths) {
      const ParameterDef* def = find_def(table, path);
      steps.push_back(1e-4 * scale_of(path, def ? def->unit : "", *get_parameter(params, path)));
    }
    // The thesis's closed-form leaf when the problem flies the thesis models and no studied
    // parameter can take it off them (avionics or payload electronics watts); else the leaf
    // that bnb/leaf_solve.hpp certifies (data, motor, lipo).
    const bool closed_form =
        problem.closed_form() && std::none_of(all_paths.begin(), all_paths.end(), [](const auto& p) {
          return p == "design.avionics_w" || p == "design.payload.electronics_w";
        });
    std::unique_ptr<StudyLeafNlp> leaf_nlp;
    if (closed_form) {
      leaf_nlp = std::make_unique<LeafNlp>(problem, leaf, all_paths, steps);
    } else {
      leaf_nlp = std::make_unique<FlightLeafParametricNlp>(problem, leaf, all_paths, steps);
    }
    const nlp::NlpProblem& nlp0 = leaf_nlp->problem();
    const auto exact = leaf_nlp->exact_solution();
    if (!exact) {
      throw HeliodroneError(
          Error{ErrorCode::kInternal, "the optimal design's continuous problem has no feasible capacity", {}});
    }
    const std::vector<double>& x = *exact;
    rep.continuous_capacity_mAh = x[0] * 1000.0;
    rep.continuous_method = leaf_nlp->solution_method();
    {
      std::vector<double> q(StudyLeafNlp::kNumOutputs), dq(StudyLeafNlp::kNumOutputs * x.size());
      const std::vector<double> p0 = leaf_nlp->parameter_values();
      if (!leaf_nlp->outputs(p0, x, q, dq)) {
        throw HeliodroneError(Error{
            ErrorCode::kInternal, "the optimal design's continuous problem cannot be evaluated at its optimum", {}});
      }
      rep.continuous_objective = q[StudyLeafNlp::kObjective];
    }
    if (!closed_form) {
      rep.notes.push_back(fmt::format(
          "the continuous problem flies {} propulsion and the {} battery: exact first derivatives in capacity{} (dual "
          "numbers through flight_point), its Hessian by central differences of them; {}",
          propulsion_model_name(problem.flight_model().propulsion), to_string(problem.flight_model().battery),
          problem.setup().limits.on(Constraint::kMinRange) ? " and the range's cruise speed" : "",
          problem.flight_model().propulsion == PropulsionKind::kData
              ? "measured tables are monotone cubic interpolants (C1 only): a parameter whose one-sided derivatives "
                "differ (a table node at the point) is reported as not differentiable"
              : "a parameter whose one-sided derivatives differ is reported as not differentiable"));
    }
    if (rep.capacity_step_mAh > 0) {
      rep.notes.push_back(fmt::format(
          "capacity in {:.0f} mAh steps: the design's {:.0f} mAh is on the grid; multipliers and derivatives are those "
          "of the continuous capacity at the same catalogue choice ({:.1f} mAh, objective {:.6g}), whose optimum the "
          "stepped one follows in steps",
          rep.capacity_step_mAh, rep.design.capacity_mAh, rep.continuous_capacity_mAh, rep.continuous_objective));
    }

    // Multipliers from the NLP backend, started at the exact solution.
    auto solver = nlp::make_solver(options.nlp);
    nlp::NlpOptions no;
    no.start_near_optimum = true;
    const nlp::NlpResult r = solver->solve(nlp0, x, no);
    rep.nlp_message = r.message;
    std::vector<double> lambda, zl, zu;
    bool agrees = r.outcome == nlp::NlpOutcome::kOptimal && r.x.size() == x.size();
    for (std::size_t j = 0; agrees && j < x.size(); ++j) {
      agrees = std::abs(r.x[j] - x[j]) <= 1e-6 * std::max(1.0, std::abs(x[j]));
    }
    if (agrees && r.constraint_multipliers.size() == static_cast<std::size_t>(nlp0.num_constraints())) {
      lambda = r.constraint_multipliers, zl = r.lower_bound_multipliers, zu = r.upper_bound_multipliers;
      rep.multipliers_from = options.nlp == "ipopt" ? "ipopt" : "nlopt (least squares on the active set)";
    } else {
      rep.multipliers_from = "least squares on the active set at the exact solution";
      rep.notes.push_back(
          fmt::format("the {} solve of the continuous problem did not return the exact optimum ({}): "
                      "multipliers by least squares at the exact solution",
                      options.nlp, r.message));
    }
    const KktSensitivity kkt = kkt_sensitivity(*leaf_nlp, x, lambda, zl, zu, options.kkt);
    rep.validity = kkt.validity;
    rep.linear_solver = to_string(kkt.solver_used);
    rep.kkt_size = kkt.kkt_size;
    for (const auto& a : kkt.active) {
      rep.active_set.push_back(a.kind == ActiveConstraint::kRow ? nlp0.constraint_name(a.index) : bound_name(nlp0, a));
    }
    const double sigma = is_maximised(params.objective) ? -1.0 : 1.0;
    const double s_f = leaf_nlp->objective_scale();
    const int np = kkt.parameters;
    auto index_of_limit = [&](Constraint c) -> int {
      for (std::size_t k = 0; k < all_paths.size(); ++k) {
        if (limit_of(all_paths[k]) == c) return static_cast<int>(k);
      }
      return -1;
    };
    const bool multipliers_unique = kkt.validity.evaluated && kkt.validity.stationary && kkt.validity.licq;

    // Constraints: shadow prices and the optimum with each switched off.
    bnb::Problem work = problem;
    for (const auto& row : rep.design.check.constraints) {
      ConstraintSensitivity cs;
      cs.name = row.name;
      cs.sense = to_string(row.sense);
      cs.unit = row.unit;
      cs.value = row.value;
      cs.limit = row.limit;
      cs.slack = row.slack;
      cs.active = row.active;
      const auto c = constraint_by_key(row.name);
      cs.has_limit = c && constraint_def(*c).has_limit;
      int nlp_row = -1;
      for (int i = 0; i < nlp0.num_constraints(); ++i) {
        if (nlp0.constraint_name(i) == row.name) nlp_row = i;
      }
      cs.in_continuous_problem = nlp_row >= 0;
      if (!cs.has_limit) {
        cs.multiplier_note = "a switch on the catalogue choice (cell counts): no limit to move";
      } else if (nlp_row < 0) {
        cs.multiplier_note = "not a row of the continuous problem";
      } else if (!multipliers_unique) {
        cs.multiplier_note = "degenerate point: " + kkt.validity.why;
      } else {
        int k_active = -1;
        for (std::size_t k = 0; k < kkt.active.size(); ++k) {
          if (kkt.active[k].kind == ActiveConstraint::kRow && kkt.active[k].index == nlp_row)
            k_active = static_cast<int>(k);
        }
        cs.active_continuous = k_active >= 0;
        const int k_limit = index_of_limit(*c);
        if (k_active < 0) {
          cs.multiplier = 0.0;
        } else if (k_limit >= 0 && kkt.parameter_ok[static_cast<std::size_t>(k_limit)]) {
          const double mu = kkt.active[static_cast<std::size_t>(k_active)].multiplier;
          cs.multiplier = sigma * s_f * mu * kkt.c_p[static_cast<std::size_t>(k_active) * np + k_limit];
        } else {
          cs.multiplier_note = "the limit cannot be moved on both sides";
        }
      }
      if (c) {
        DesignParameters off = params;
        off.limits.disable(*c);
        if (work.set_parameters(off)) {
          bnb::SolverOptions oo = so;
          oo.incumbents = {*opt.best};
          const bnb::Summary s = bnb::solve(work, oo);
          ++resolves;
          cs.if_off_status = bnb::to_string(s.status);
          if (s.best && s.design) {
            cs.objective_if_off = s.objective;
            cs.design_if_off = *s.design;
            // The flight time's limit has two keys: switch it off in the one the formulation used.
            const std::string& field = params.limits.setting(*c).where.field;
            cs.off_override =
                *c == Constraint::kMinFlightTime && field.find("required_flight_time_min") != std::string::npos
                    ? "design.required_flight_time_min=false"
                    : "design.constraints." + std::string(constraint_def(*c).key) + "=false";
          }
        }
      }
      rep.constraints.push_back(std::move(cs));
    }

    // Parameters: derivatives, ranges, tornado, curves.
    RangingOptions ro = options.ranging;
    ro.solver = so;
    Ranger ranger(problem, *opt.best, ro);
    for (std::size_t k = 0; k < paths.size(); ++k) {
      const std::string& path = paths[k];
      const ParameterDef* def = find_def(table, path);
      ParameterSensitivity ps;
      ps.name = path;
      ps.unit = def ? def->unit : "";
      ps.meaning = def ? def->meaning : "";
      ps.value = *get_parameter(params, path);
      ps.scale = scale_of(path, ps.unit, ps.value);
      const Range allowed = def ? def->range : Range::any();
      if (options.ranges) {
        ps.range = ranger.range(path, ps.value, ps.scale, allowed);
      } else {
        ps.range.low.value = ps.range.high.value = ps.value;
        ps.range.low.beyond = ps.range.high.beyond = kNaN;
        ps.range.low.objective = ps.range.high.objective = kNaN;
      }
      const auto& lo = ps.range.low;
      const auto& hi = ps.range.high;
      const bool at_switch =
          options.ranges && ((lo.value == ps.value &&
                              (lo.reason == RangeEnd::Reason::kSwitch || lo.reason == RangeEnd::Reason::kInfeasible)) ||
                             (hi.value == ps.value &&
                              (hi.reason == RangeEnd::Reason::kSwitch || hi.reason == RangeEnd::Reason::kInfeasible)));
      const std::string& kink = kkt.parameter_note.empty() ? std::string() : kkt.parameter_note[k];
      ps.valid = kkt.validity.valid() && kkt.parameter_ok[k] && !at_switch && kink.empty();
      if (!kkt.validity.valid()) {
        ps.why = "degenerate point: " + kkt.validity.why;
      } else if (!kkt.parameter_ok[k]) {
        ps.why = "the problem cannot be built on either side of this value";
      } else if (!kink.empty()) {
        ps.why = kink;
      } else if (at_switch) {
        ps.why = "the catalogue choice changes at this value (a switch point): no two-sided derivative";
      }
      const double nan = kNaN;
      ps.d_objective = ps.d_capacity_mAh = ps.d_auw_g = ps.d_hover_power_w = ps.elasticity = ps.d_objective_chain = nan;
      if (ps.valid) {
        auto dq = [&](int output) { return kkt.dq_dp[static_cast<std::size_t>(output) * np + k]; };
        ps.d_objective = sigma * s_f * kkt.df_dp[k];
        ps.d_objective_chain = dq(StudyLeafNlp::kObjective);
        ps.d_capacity_mAh = dq(StudyLeafNlp::kCapacity);
        ps.d_auw_g = dq(StudyLeafNlp::kAuw);
        ps.d_hover_power_w = dq(StudyLeafNlp::kHoverPower);
        // + 0.0: a parameter at 0 (sea level) gives -0.0, printed "-0".
        ps.elasticity =
            rep.continuous_objective != 0 ? ps.d_objective * ps.value / rep.continuous_objective + 0.0 : nan;
      }

      if (!options.ranges) {
        rep.parameters.push_back(std::move(ps));
        continue;
      }
      // Tornado: the optimum at -/+ the natural step, clipped into the allowed range.
      Tornado& t = ps.tornado;
      t.step = natural_step(path, ps.unit, ps.value);
      auto clip = [&](double v) {
        const double inset = 1e-9 * ps.scale;
        if (v < allowed.lo || (allowed.lo_open && v <= allowed.lo)) v = allowed.lo + (allowed.lo_open ? inset : 0.0);
        if (v > allowed.hi || (allowed.hi_open && v >= allowed.hi)) v = allowed.hi - (allowed.hi_open ? inset : 0.0);
        return v;
      };
      t.low_value = clip(ps.value - t.step);
      t.high_value = clip(ps.value + t.step);
      auto tornado_side = [&](double v, double& objective, std::string& label, bool& same) {
        objective = nan;
        if (v == ps.value) {
          objective = rep.objective_value;
          label = rep.design.label;
          same = true;
          return;
        }
        const Probe pr = ranger.probe(path, v);
        objective = pr.objective;
        same = pr.same;
        label = pr.same ? rep.design.label
                        : (pr.design ? pr.design->label : std::string(pr.valid ? "none" : "not allowed"));
      };
      tornado_side(t.low_value, t.objective_low, t.design_low, t.low_same);
      tornado_side(t.high_value, t.objective_high, t.design_high, t.high_same);

      if (options.curves) {
        double a = lo.value, b = hi.value;
        double width = b - a;
        if (!(width > 0)) width = 0.1 * ps.scale;
        const double window = ro.search_factor * ps.scale;
        a = clip(std::max(a - 0.5 * width, ps.value - window));
        b = clip(std::min(b + 0.5 * width, ps.value + window));
        std::vector<double> values;
        const int n = std::max(2, options.curve_points);
        for (int i = 0; i < n; ++i) values.push_back(a + (b - a) * i / (n - 1));
        for (const RangeEnd* e : {&lo, &hi}) {
          values.push_back(e->value);
          if (std::isfinite(e->beyond)) values.push_back(e->beyond);
        }
        std::sort(values.begin(), values.end());
        values.erase(std::unique(values.begin(), values.end()), values.end());
        for (double v : values) {
          if (v < a || v > b) continue;
          // Inside the range the chosen design wins (ranging found so): its own optimum suffices.
          const bool inside = v >= lo.value && v <= hi.value;
          const Probe pr = inside ? ranger.chosen_only(path, v) : ranger.probe(path, v);
          if (!pr.valid) continue;
          CurvePoint cp;
          cp.value = v;
          cp.objective = pr.objective;
          cp.chosen_objective = pr.chosen_objective;
          const std::string label = pr.same ? rep.design.label : (pr.design ? pr.design->label : "");
          if (!label.empty()) {
            auto it = std::find(ps.curve_designs.begin(), ps.curve_designs.end(), label);
            cp.winner = static_cast<int>(it - ps.curve_designs.begin());
            if (it == ps.curve_designs.end()) ps.curve_designs.push_back(label);
          }
          ps.curve.push_back(cp);
        }
      }
      rep.parameters.push_back(std::move(ps));
    }
    rep.resolves = resolves + ranger.solves();
    rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return rep;
  });
}

json SensitivityReport::to_json() const {
  json out;
  out["subject"] = subject;
  out["formulation"] = {{"name", name}, {"file", file}};
  out["objective"] = {{"name", heliodrone::to_string(objective)},
                      {"sense", is_maximised(objective) ? "maximise" : "minimise"},
                      {"unit", objective_def(objective).unit},
                      {"value", objective_value}};
  out["chosen"] = brief(design);
  out["continuous"] = {{"capacity_step_mAh", capacity_step_mAh},
                       {"capacity_mAh", continuous_capacity_mAh},
                       {"method", continuous_method},
                       {"objective", continuous_objective},
                       {"multipliers_from", multipliers_from},
                       {"nlp_message", nlp_message},
                       {"active_set", active_set},
                       {"linear_solver", linear_solver},
                       {"kkt_size", kkt_size}};
  out["validity"] = {{"valid", validity.valid()},
                     {"stationary", validity.stationary},
                     {"licq", validity.licq},
                     {"strict_complementarity", validity.strict_complementarity},
                     {"second_order", validity.second_order},
                     {"stationarity_residual", number(validity.stationarity_residual)},
                     {"smallest_singular_value", number(validity.smallest_singular_value)},
                     {"smallest_multiplier", number(validity.smallest_multiplier)},
                     {"smallest_curvature", number(validity.smallest_curvature)},
                     {"why", validity.why}};
  out["sign_convention"] =
      "multiplier = d(optimal objective value)/d(limit), objective units per unit of the limit, for the constraint's "
      "own row; 0 when it does not bind. d_* = d(quantity at the optimum)/d(parameter) at the fixed catalogue choice; "
      "elasticity = d ln(objective) / d ln(parameter).";
  json cons = json::array();
  for (const auto& c : constraints) {
    cons.push_back({{"name", c.name},
                    {"sense", c.sense},
                    {"unit", c.unit},
                    {"value", number(c.value)},
                    {"limit", number(c.limit)},
                    {"slack", number(c.slack)},
                    {"active", c.active},
                    {"active_continuous", c.active_continuous},
                    {"multiplier", c.multiplier ? number(*c.multiplier) : json(nullptr)},
                    {"multiplier_note", c.multiplier_note},
                    {"objective_if_off", c.objective_if_off ? json(*c.objective_if_off) : json(nullptr)},
                    {"design_if_off", c.design_if_off ? brief(*c.design_if_off) : json(nullptr)},
                    {"if_off_command", c.if_off_command.empty() ? json(nullptr) : json(c.if_off_command)},
                    {"status_if_off", c.if_off_status}});
  }
  out["constraints"] = cons;
  json pars = json::array();
  for (const auto& p : parameters) {
    json j;
    j["name"] = p.name;
    j["value"] = p.value;
    j["unit"] = p.unit;
    j["d_objective"] = number(p.d_objective);
    j["d_capacity_mAh"] = number(p.d_capacity_mAh);
    j["d_auw_g"] = number(p.d_auw_g);
    j["d_hover_power_w"] = number(p.d_hover_power_w);
    j["elasticity"] = number(p.elasticity);
    j["valid"] = p.valid;
    j["why"] = p.why;
    j["range"] = {{"low", p.range.low.value},
                  {"high", p.range.high.value},
                  {"design_below", p.range.low.design ? brief(*p.range.low.design) : json(nullptr)},
                  {"design_above", p.range.high.design ? brief(*p.range.high.design) : json(nullptr)},
                  {"low_end", end_json(p.range.low)},
                  {"high_end", end_json(p.range.high)},
                  {"tolerance", p.range.tolerance},
                  {"resolves", p.range.solves}};
    j["tornado"] = {{"step", p.tornado.step},
                    {"low_value", p.tornado.low_value},
                    {"high_value", p.tornado.high_value},
                    {"objective_low", number(p.tornado.objective_low)},
                    {"objective_high", number(p.tornado.objective_high)},
                    {"design_low", p.tornado.design_low},
                    {"design_high", p.tornado.design_high}};
    pars.push_back(j);
  }
  out["parameters"] = pars;
  out["ranging"] = {{"method", "bracketing and bisection over the branch-and-bound (warm start and cutoff)"},
                    {"relative_tolerance", range_relative_tolerance}};
  out["notes"] = notes;
  out["stats"] = {{"resolves", resolves}, {"seconds", seconds}};
  return out;
}

std::string SensitivityReport::to_table() const {
  const char* unit = objective_def(objective).unit;
  std::string o;
  o += fmt::format("{}: sensitivity of {} ({} {}, {:.6g} {})\n", name, subject, is_maximised(objective) ? "max" : "min",
                   heliodrone::to_string(objective), objective_value, unit);
  o += fmt::format("  design         {}, {:.0f} mAh\n", design.label, design.capacity_mAh);
  o += fmt::format("  continuous     {:.1f} mAh, objective {:.6g} {}; binding: {}\n", continuous_capacity_mAh,
                   continuous_objective, unit,
                   active_set.empty() ? "none" : fmt::format("{}", fmt::join(active_set, ", ")));
  o += fmt::format(
      "  validity       {} (LICQ {}, strict complementarity {}, second order {}); multipliers: {}; KKT {} "
      "x {} by {}\n",
      validity.valid() ? "regular point" : "DEGENERATE: " + validity.why, validity.licq ? "yes" : "no",
      validity.strict_complementarity ? "yes" : "no", validity.second_order ? "yes" : "no", multipliers_from, kkt_size,
      kkt_size, linear_solver);
  o += fmt::format("  constraints    (multiplier: d objective / d limit, {} per unit of the limit)\n", unit);
  for (const auto& c : constraints) {
    std::string mult = c.multiplier ? fmt::format("{:>11.4g}", *c.multiplier) : fmt::format("{:>11}", "-");
    std::string off = c.objective_if_off ? fmt::format("{:.6g}", *c.objective_if_off) : c.if_off_status;
    std::string off_design = c.design_if_off && c.design_if_off->label != design.label
                                 ? " (" + c.design_if_off->label + ")"
                             : c.design_if_off ? " (same design)"
                                               : "";
    o += fmt::format("    {:<22} {:>10.4g} {} {:<9.4g} {:<6} mult {}   off: {}{}\n", c.name, c.value, c.sense, c.limit,
                     c.active ? "active" : "", mult, off, off_design);
  }
  o += "  parameters     (d at the fixed choice; range where the choice holds)\n";
  for (const auto& p : parameters) {
    if (p.valid) {
      o += fmt::format(
          "    {:<40} {:>10.5g} {:<7} d_obj {:>10.4g}  d_cap {:>9.4g} mAh  d_auw {:>9.4g} g  elast {:>7.3f}\n", p.name,
          p.value, p.unit, p.d_objective, p.d_capacity_mAh, p.d_auw_g,
          std::round(p.elasticity * 1e3) / 1e3 + 0.0);  // no "-0.000"
    } else {
      o += fmt::format("    {:<40} {:>10.5g} {:<7} not differentiable here: {}\n", p.name, p.value, p.unit, p.why);
    }
    auto side = [&](const RangeEnd& e) {
      if (e.reason == RangeEnd::Reason::kSwitch && e.design) {
        return fmt::format("{:.6g} (then {}, {:.6g} {}{}{})", e.value, e.design->label, e.objective, unit,
                           std::isfinite(e.chosen_objective) ? "" : "; the chosen design fails a constraint there",
                           e.returns_at ? fmt::format("; the choice wins again at {:.6g}", *e.returns_at) : "");
      }
      return fmt::format("{:.6g} ({})", e.value, to_string(e.reason));
    };
    o += fmt::format("      range {} .. {}\n", side(p.range.low), side(p.range.high));
  }
  for (const auto& n : notes) o += "  note: " + n + "\n";
  o += fmt::format("  {} re-solves, {:.3f} s\n", resolves, seconds);
  return o;
}

}  // namespace heliodrone::sensitivity
