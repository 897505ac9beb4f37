#include "jobs/design_job.hpp"
#include "jobs/reproduce.hpp"

#include <cmath>

#include <fmt/format.h>
#include <heliodrone/config.hpp>

#include "core/options.hpp"
#include "formulation/sections.hpp"
#include "jobs/opening.hpp"
#ifdef HELIODRONE_HAVE_BONMIN
#include "bonmin/bonmin_solver.hpp"
#endif

namespace heliodrone::jobs {
namespace {

using json = nlohmann::ordered_json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json constraint_json(const bnb::ConstraintCheck& c) {
  return {{"name", c.name},     {"sense", to_string(c.sense)},
          {"unit", c.unit},     {"value", number_or_null(c.value)},
          {"limit", c.limit},   {"slack", number_or_null(c.slack)},
          {"active", c.active}, {"violation", number_or_null(c.violation)}};
}

std::string sense_of(DesignObjective o) { return is_maximised(o) ? "maximise" : "minimise"; }

}  // namespace

std::string DesignJobOptions::validate() const {
  for (auto why : {check_option("design.solver", solver), check_option("design.nlp", nlp),
                   check_option("design.max_nodes", static_cast<double>(max_nodes)),
                   check_option("design.time_limit_s", time_limit_s), check_option("design.top", top),
                   check_option("design.active_tolerance", active_tolerance),
                   check_option("design.explain_count", explain_count)}) {
    if (!why.empty()) return why;
  }
  return "";
}

Outcome DesignJobResult::outcome() const {
  if (!call) return outcome_of(call.error().code);
  if (has_design()) return Outcome::kDone;
  if (summary.status == bnb::SolveStatus::kInfeasible) return Outcome::kInfeasible;
  return Outcome::kFailed;
}

json design_json(const bnb::DesignRecord& d) {
  const auto& c = d.check;
  json j;
  j["label"] = d.label;
  j["motor"] = d.motor;
  j["propeller"] = d.propeller;
  j["combination"] = d.combination.empty() ? json(nullptr) : json(d.combination);
  j["esc"] = d.esc;
  j["battery"] = d.battery;
  j["cells"] = d.cells;
  j["capacity_mAh"] = d.capacity_mAh;
  j["capacity_extrapolated"] = d.capacity_extrapolated;
  if (d.capacity_extrapolated) j["extrapolation_note"] = d.extrapolation_note;
  j["rotors"] = d.rotors;
  j["devices"] = d.devices;
  j["diameter_in"] = d.diameter_in;
  j["pitch_in"] = d.pitch_in;
  j["extra_payload_g"] = d.extra_payload_g;
  j["performance"] = {{"flight_time_min", c.flight_time_min},
                      {"auw_g", c.auw_kg * 1000.0},
                      {"battery_g", c.battery_mass_kg * 1000.0},
                      {"payload_g", c.payload_kg * 1000.0},
                      {"mass_without_payload_g", (c.auw_kg - c.payload_kg) * 1000.0},
                      {"hover_power_w", c.hover_power_w},
                      {"hover_current_a", c.hover_current_a},
                      {"motor_current_a", c.motor_current_a},
                      {"thrust_to_weight", number_or_null(c.thrust_to_weight)},
                      {"battery_current_margin", c.battery_current_margin},
                      {"rpm", c.rpm},
                      {"torque_nm", c.torque_nm},
                      {"cost_usd", c.cost_usd}};
  if (c.cruise) {
    j["performance"]["range_km"] = c.range_km;
    j["performance"]["best_range_speed_m_s"] = c.cruise_speed_m_s;
    j["performance"]["range_headwind_m_s"] = c.cruise_headwind_m_s;
    j["performance"]["best_range_speed_at_limit"] = c.cruise_at_max   ? json("max")
                                                    : c.cruise_at_min ? json("min")
                                                                      : json(nullptr);
  }
  json rows = json::array();
  for (const auto& row : c.constraints) rows.push_back(constraint_json(row));
  j["constraints"] = rows;
  j["price_notes"] = d.price_notes;
  return j;
}

json DesignJobResult::to_json() const {
  json out;
  out["call"] = {{"status", call.ok() ? "ok" : "error"}, {"message", call.message()}};
  out["status"] = call.ok() ? json(bnb::to_string(summary.status)) : json(nullptr);
  out["message"] = call.ok() ? summary.message : call.message();
  json over = json::object();
  for (const auto& o : overrides) over[o.path] = o.value;
  json params = json::object();
  for (const auto& [k, v] : parameters) params[k] = v;
  out["formulation"] = {{"name", name}, {"file", file}, {"overrides", over}, {"parameters", params}};
  out["catalog"] = {{"dir", catalog_dir}, {"source", catalog_source}};
  out["models"] = summary.models;
  out["objective"] = {{"name", to_string(objective)},
                      {"sense", sense_of(objective)},
                      {"unit", objective_def(objective).unit},
                      {"value", has_design() ? number_or_null(summary.objective) : json(nullptr)},
                      {"bound", number_or_null(summary.best_bound)}};
  out["design"] = has_design() ? design_json(*summary.design) : json(nullptr);
  out["active_tolerance"] = active_tolerance;
  json alts = json::array();
  for (const auto& a : summary.alternatives) {
    alts.push_back({{"design", design_json(a.design)}, {"objective", a.objective}, {"loses_by", a.loses_by}});
  }
  out["alternatives"] = alts;
  json ex = json::array();
  for (const auto& e : excluded) {
    ex.push_back({{"design", design_json(e.design)},
                  {"objective", e.objective},
                  {"excluded_by", e.excluded_by},
                  {"jointly", e.jointly}});
  }
  out["excluded"] = ex;
  out["infeasible_constraints"] = summary.infeasible_constraints;
  json rel = json::array();
  for (const auto& r : relaxations) {
    rel.push_back({{"constraint", r.constraint},
                   {"unit", r.unit},
                   {"limit", r.has_limit ? json(r.limit) : json(nullptr)},
                   {"alone_makes_feasible", r.alone_makes_feasible},
                   {"smallest_limit", r.smallest_limit ? json(*r.smallest_limit) : json(nullptr)},
                   {"only_off", r.only_off},
                   {"design", r.design ? design_json(*r.design) : json(nullptr)}});
  }
  out["relaxations"] = rel;
  json defs = json::object();
  for (const auto& d : defaults) defs[d.path] = d.value;
  out["defaults"] = defs;
  const auto& s = summary;
  out["stats"] = {{"solver", solver},
                  {"nlp", s.nlp_backend},
                  {"nodes", s.nodes},
                  {"nlp_solves", s.nlp_solves()},
                  {"leaf_solves", s.leaf_solves},
                  {"leaf_nlps", s.leaf_nlps},
                  {"leaf_intervals", s.leaf_intervals},
                  {"uncertified_leaves", s.uncertified_leaves},
                  {"node_nlps", s.relaxation_nlps.total()},
                  {"failed_nodes", s.failed_nodes},
                  {"seconds", s.seconds_total},
                  {"gap", number_or_null(s.gap)},
                  {"combinations", s.combinations}};
  out["notes"] = s.notes;
  return out;
}

std::string DesignJobResult::to_table() const {
  std::string o;
  if (!call) return fmt::format("{}: not run: {}\n", name, call.message());
  const auto& s = summary;
  o += fmt::format("{}: {} {} -> {}\n", name, sense_of(objective), to_string(objective), bnb::to_string(s.status));
  o += fmt::format("  catalogue      {} ({})\n", catalog_dir, catalog_source);
  if (!s.models.empty()) o += fmt::format("  models         {}\n", s.models);
  auto design_lines = [&](const bnb::DesignRecord& d, const char* indent) {
    const auto& c = d.check;
    std::string t;
    t += fmt::format("{}design         {}\n", indent, d.label);
    t += fmt::format("{}battery        {:.0f} mAh ({:.0f} g){}\n", indent, d.capacity_mAh, c.battery_mass_kg * 1000,
                     d.capacity_extrapolated ? "  EXTRAPOLATED: " + d.extrapolation_note : std::string());
    t += fmt::format("{}flight time    {:.2f} min   AUW {:.0f} g   payload {:.0f} g   cost {:.0f} USD\n", indent,
                     c.flight_time_min, c.auw_kg * 1000, c.payload_kg * 1000, c.cost_usd);
    t += fmt::format("{}hover          {:.0f} W, {:.1f} A from the battery, {:.1f} A per motor, {:.0f} rpm\n", indent,
                     c.hover_power_w, c.hover_current_a, c.motor_current_a, c.rpm);
    if (c.cruise) {
      const char* which = c.cruise_at_max   ? "the fastest allowed: its best-range speed is above"
                          : c.cruise_at_min ? "the slowest allowed: its best-range speed is below"
                                            : "its best-range speed";
      t += fmt::format("{}range          {:.2f} km at {:.2f} m/s airspeed ({}) into a {:g} m/s headwind\n", indent,
                       c.range_km, c.cruise_speed_m_s, which, c.cruise_headwind_m_s);
    }
    return t;
  };
  if (s.design) {
    const auto& d = *s.design;
    o += fmt::format("  objective      {:.4f} {} (bound {:.4f}, gap {:.2e})\n", s.objective,
                     objective_def(objective).unit, s.best_bound, s.gap);
    o += design_lines(d, "  ");
    o += fmt::format("  constraints (active within {:g} of the limit)\n", active_tolerance);
    for (const auto& c : d.check.constraints) {
      o += fmt::format("    {:<22} {:>10.4f} {} {:<10.4f} {:<16}{}\n", c.name, c.value, to_string(c.sense), c.limit,
                       c.unit, c.active ? "  active" : (c.violation > 0 ? "  VIOLATED" : ""));
    }
    for (const auto& n : d.price_notes) o += "  price: " + n + "\n";
    if (s.alternatives.size() > 1) {
      o += fmt::format("  the {} best designs\n", s.alternatives.size());
      int i = 0;
      for (const auto& a : s.alternatives) {
        o += fmt::format("    {:>2}. {:.4f} {} (loses {:.4g})  {}, {:.0f} mAh\n", ++i, a.objective,
                         objective_def(objective).unit, a.loses_by, a.design.label, a.design.capacity_mAh);
      }
    }
    if (!excluded.empty()) {
      o += "  better designs the constraints excluded\n";
      for (const auto& e : excluded) {
        o += fmt::format("    {:.4f} {}  {}, {:.0f} mAh: excluded by {}{}\n", e.objective,
                         objective_def(objective).unit, e.design.label, e.design.capacity_mAh,
                         fmt::join(e.excluded_by, ", "), e.jointly ? " (together; none alone)" : "");
      }
    } else if (call.ok()) {
      o += "  no better design was excluded by a constraint: the objective alone decided\n";
    }
  } else {
    o += "  " + s.message + "\n";
    for (const auto& c : s.infeasible_constraints) o += "  no design: " + c + "\n";
    for (const auto& r : relaxations) {
      if (!r.alone_makes_feasible) {
        o += fmt::format("  relaxing {} alone does not help\n", r.constraint);
      } else if (r.smallest_limit) {
        o += fmt::format("  relaxing {} alone from {:g} to {:.6g} {} gives a design{}\n", r.constraint, r.limit,
                         *r.smallest_limit, r.unit, r.design ? ": " + r.design->label : std::string());
      } else {
        o += fmt::format("  switching {} off gives a design{}\n", r.constraint,
                         r.design ? ": " + r.design->label : std::string());
      }
    }
  }
  o +=
      fmt::format("  search         {} nodes, {} NLP solves ({} leaves, {} node NLPs), {:.3f} s, {:.0f} combinations\n",
                  s.nodes, s.nlp_solves(), s.leaf_solves, s.relaxation_nlps.total(), s.seconds_total, s.combinations);
  for (const auto& n : s.notes) o += "  note: " + n + "\n";
  if (!defaults.empty()) {
    std::string list;
    for (const auto& d : defaults) list += (list.empty() ? "" : ", ") + d.path + " = " + d.value;
    o += fmt::format("  defaults       {} values not given ({})\n", defaults.size(), list);
  }
  return o;
}

Expected<DesignJob> DesignJob::create(const Formulation& formulation, const Catalog& catalog) {
  if (auto s = require_section(formulation, Section::kDesign); !s) return s.error();
  auto problem = bnb::Problem::build(formulation, catalog);
  if (!problem) return problem.error();
  return DesignJob(formulation, std::move(*problem));
}

Status DesignJob::set_parameter(std::string_view key_path, double value) {
  auto s = problem_.set_parameter(key_path, value);
  if (s) parameters_.emplace_back(std::string(key_path), value);
  return s;
}

Status DesignJob::set_parameters(const DesignParameters& parameters) { return problem_.set_parameters(parameters); }

DesignJobResult DesignJob::run(const DesignJobOptions& options) const {
  DesignJobResult r;
  const Formulation& f = formulation_;
  r.name = f.name;
  r.file = f.file;
  r.catalog_dir = f.catalog_dir;
  r.catalog_source = f.catalog_source;
  r.objective = problem_.parameters().objective;
  r.solver = options.solver;
  r.nlp = options.nlp;
  r.active_tolerance = options.active_tolerance;
  r.defaults = f.defaults;
  r.overrides = f.overrides;
  r.parameters = parameters_;
  if (auto why = options.validate(); !why.empty()) {
    r.call = make_error(ErrorCode::kInvalidInput, why);
    return r;
  }
  const Status ran = guarded([&]() -> Status {
    solve(options, r);
    return Status::success();
  });
  if (!ran) r.call = ran;
  return r;
}

void DesignJob::solve(const DesignJobOptions& options, DesignJobResult& r) const {
  bnb::SolverOptions so;
  so.solver = options.solver == "enumerate" ? bnb::SolverKind::kEnumerate : bnb::SolverKind::kBranchAndBound;
  so.nlp = options.nlp;
  so.max_nodes = options.max_nodes;
  so.time_limit_s = options.time_limit_s;
  so.top = options.top;
  so.active_tolerance = options.active_tolerance;
  so.incumbents = options.incumbents;
  so.cutoff = options.cutoff;
  so.progress = options.progress;
  so.nlp_factory = options.nlp_factory;
  if (options.solver == "bonmin") {
#if defined(HELIODRONE_HAVE_BONMIN) && defined(HELIODRONE_HAVE_BONMIN_SOLVER)
    if (options.top > 1) {
      r.call = make_error(ErrorCode::kInvalidInput,
                          "--top lists the N best designs by branch-and-bound or enumeration; Bonmin gives one");
      return;
    }
    if (!problem_.closed_form()) {
      // Bonmin's model is the thesis's closed form (bonmin/bonmin_solver.cpp): it would solve
      // another problem than the one the formulation states.
      r.call = make_error(
          ErrorCode::kInvalidInput,
          fmt::format(
              "solver bonmin flies only the thesis models ([physics] propulsion = \"thesis\", "
              "[design.batteries] model = \"thesis\", no avionics_w) and hover constraints "
              "(no take-off, wind or gust constraint); this problem flies {}: use bnb or enumerate",
              fmt::format("propulsion {}, battery {}{}{}", propulsion_model_name(problem_.flight_model().propulsion),
                          to_string(problem_.flight_model().battery),
                          problem_.flight_model().extra_power_w() > 0 ? ", avionics" : "",
                          problem_.parameters().limits.any_beyond_hover() ? ", constraints beyond hover" : "")));
      return;
    }
    r.summary = bnb::solve_with_bonmin(problem_, so);
#else
    r.call = make_error(ErrorCode::kUnavailable, "Bonmin support is not built into this program (solver bonmin)");
    return;
#endif
  } else {
    r.summary = bnb::solve(problem_, so);
  }
  if (options.explain) {
    if (r.summary.best) {
      r.excluded = bnb::excluded_better_designs(problem_, r.summary, so, options.explain_count);
    } else if (r.summary.status == bnb::SolveStatus::kInfeasible) {
      r.relaxations = bnb::infeasibility_relaxations(problem_, so);
    }
  }
}

Expected<DesignJobResult> run_design(const std::string& formulation_path, const std::vector<Override>& overrides,
                                     const DesignJobOptions& options, const std::string& catalog_dir) {
  return guarded([&]() -> Expected<DesignJobResult> {
    auto opened = open_job(formulation_path, overrides, catalog_dir, {Needs::Requires::kDesign, CatalogUse::kAlways});
    if (!opened) return opened.error();
    auto job = DesignJob::create(opened->formulation, *opened->catalog);
    if (!job) return job.error();
    return job->run(options);
  });
}

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string design_command(const std::string& file, const std::string& catalog_source, const std::string& catalog_dir,
                           const std::vector<Override>& overrides) {
  std::string command = "heliodrone design " + shell_quoted(file);
  if (catalog_source == "--catalog") command += " --catalog " + shell_quoted(catalog_dir);
  for (const auto& o : overrides) command += " --set " + shell_quoted(o.path + "=" + o.value);
  return command;
}

}  // namespace heliodrone::jobs
