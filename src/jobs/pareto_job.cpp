#include "jobs/pareto_job.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "core/output_files.hpp"
#include "formulation/field_section.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/opening.hpp"
#include "jobs/reproduce.hpp"
#include "pareto/front_report.hpp"
#include "report/coupled_report.hpp"

namespace heliodrone::jobs {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;
using pareto::ParetoObjective;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string unit_of(ParetoObjective o) { return pareto::pareto_objective_def(o).unit; }

std::string value_text(ParetoObjective o, double v) {
  const std::string u = unit_of(o);
  return fmt::format("{:.6g}{}{}", v, u.empty() ? "" : " ", u);
}

}  // namespace

Outcome ParetoJobResult::outcome() const {
  if (!call) return outcome_of(call.error().code);
  switch (status()) {
    case pareto::FrontStatus::kFront:
      return partial() ? Outcome::kPartial : Outcome::kDone;
    case pareto::FrontStatus::kInfeasible:
      return Outcome::kInfeasible;
    case pareto::FrontStatus::kFailed:
      return Outcome::kFailed;
  }
  return Outcome::kFailed;
}

json ParetoJobResult::to_json() const {
  json out;
  out["call"] = {{"status", call.ok() ? "ok" : "error"}, {"message", call.message()}};
  if (!call) {
    out["status"] = nullptr;
    out["message"] = call.message();
    return out;
  }
  out["status"] = partial() ? "partial" : pareto::to_string(status());
  out["message"] = coupled ? coupled_front.message : design.message;
  if (partial()) out["partial"] = {{"stopped_by", design.partial.stopped_by}, {"missing", design.partial.missing}};
  json over = json::object();
  for (const auto& o : overrides) over[o.path] = o.value;
  out["formulation"] = {{"name", name}, {"file", file}, {"overrides", over}};
  out["catalog"] = {{"dir", catalog_dir}, {"source", catalog_source}};
  out["kind"] = coupled ? "coupled" : "design";
  out["objectives"] = pareto::objectives_json(objectives);
  json points = json::array();
  if (!coupled) {
    const auto& f = design;
    out["optimised"] = to_string(f.optimised);
    const std::string prefix = design_command(file, catalog_source, catalog_dir, overrides);
    for (const auto& p : f.points) {
      json set = json::array();
      std::string command = prefix;
      for (const auto& [k, v] : p.reproduce) {
        set.push_back(k + "=" + v);
        command += " --set " + shell_quoted(k + "=" + v);
      }
      points.push_back({{"objectives", pareto::values_json(objectives, p.values)},
                        {"design", design_json(p.design)},
                        {"status", bnb::to_string(p.status)},
                        {"gap", num(p.gap)},
                        {"reproduce", {{"set", set}, {"command", command}}}});
    }
    out["points"] = points;
    out["segments"] = pareto::segments_json(objectives, f.segments);
    out["switch_points"] = pareto::switches_json(objectives, f.switches);
    out["hypervolume"] = pareto::hypervolume_json(objectives, f.hypervolume);
    out["knee"] = f.knee >= 0 ? json(f.knee) : json(nullptr);
    out["combinations"] = f.combinations;
    out["continuous"] = f.continuous;
    out["finite"] = f.finite;
    out["listing"] = {{"found", f.listing.found},
                      {"listed", f.listing.listed},
                      {"complete", f.stats.complete},
                      {"largest_gap", pareto::values_json(objectives, f.listing.largest_gap)}};
    out["ends"] = pareto::ends_json(f.ends);
    out["infeasible_constraints"] = f.infeasible_constraints;
    out["notes"] = f.notes;
    const auto& s = f.stats;
    out["stats"] = {{"solves", s.solves},
                    {"nodes", s.nodes},
                    {"leaf_solves", s.leaf_solves},
                    {"node_solves", s.node_solves},
                    {"leaf_curve_solves", s.leaf_curve_solves},
                    {"evaluations", s.evaluations()},
                    {"seconds", s.seconds},
                    {"converged", s.converged},
                    {"complete", s.complete},
                    {"largest_gap_share", s.largest_gap_share},
                    {"stopped_by", s.stopped_by}};
  } else {
    const auto& f = coupled_front;
    for (const auto& p : f.points) {
      const auto& e = p.point;
      points.push_back({{"objectives", pareto::values_json(objectives, p.values)},
                        {"drones", e.drones},
                        {"stations", e.stations},
                        {"devices", e.devices},
                        {"devices_in_fleet", e.drones * e.devices},
                        {"cycles", e.cycles},
                        {"water_l", e.water_l},
                        {"design_flight_time_min", e.design_flight_time_min},
                        {"field_time_h", e.field_time_s / 3600.0},
                        {"fleet_cost_usd", e.fleet_cost_usd},
                        {"drone", e.drone ? drone_design_json(*e.drone) : json(nullptr)},
                        {"status", e.feasible ? "feasible" : "infeasible"}});
    }
    out["points"] = points;
    out["segments"] = pareto::segments_json(objectives, f.segments);
    out["switch_points"] = pareto::switches_json(objectives, f.switches);
    out["hypervolume"] = pareto::hypervolume_json(objectives, f.hypervolume);
    out["knee"] = f.knee >= 0 ? json(f.knee) : json(nullptr);
    out["combinations"] = f.combinations;
    out["notes"] = f.notes;
    out["stats"] = {{"evaluated", f.evaluated},
                    {"feasible", f.feasible},
                    {"path_runs", f.path_runs},
                    {"drone_solves", f.drone_solves},
                    {"seconds", f.seconds}};
  }
  json defs = json::object();
  for (const auto& d : defaults) defs[d.path] = d.value;
  out["defaults"] = defs;
  return out;
}

std::string ParetoJobResult::to_table() const {
  if (!call) return fmt::format("{}: not run: {}\n", name, call.message());
  std::string o;
  std::string names;
  for (auto x : objectives) {
    const auto& d = pareto::pareto_objective_def(x);
    names += fmt::format("{}{} ({}{}{})", names.empty() ? "" : ", ", d.name, d.maximised ? "max" : "min",
                         std::string(d.unit).empty() ? "" : ", ", d.unit);
  }
  const auto st = status();
  const std::size_t n = coupled ? coupled_front.points.size() : design.points.size();
  const int combos = coupled ? coupled_front.combinations : design.combinations;
  o += fmt::format("{}: Pareto front of {} -> {}", name, names, partial() ? "PARTIAL front" : pareto::to_string(st));
  if (st == pareto::FrontStatus::kFront) {
    o += fmt::format(", {} points", n);
    if (!coupled && design.listing.listed < design.listing.found)
      o += fmt::format(" listed of {}", design.listing.found);
    o += fmt::format(", {} {}", combos, coupled ? "drones" : "combinations");
  }
  o += "\n";
  if (partial()) {
    o += fmt::format(
        "  PARTIAL        stopped by the {}: missing {}; the points listed are optimal, but the front "
        "is not complete (exit status 4)\n",
        design.partial.stopped_by, design.partial.missing);
  }
  if (!catalog_dir.empty()) o += fmt::format("  catalogue      {} ({})\n", catalog_dir, catalog_source);
  if (st != pareto::FrontStatus::kFront) {
    o += "  " + (coupled ? coupled_front.message : design.message) + "\n";
    if (!coupled) {
      for (const auto& c : design.infeasible_constraints) o += "  no design: " + c + "\n";
    }
    for (const auto& n2 : coupled ? coupled_front.notes : design.notes) o += "  note: " + n2 + "\n";
    return o;
  }
  const auto& hv = coupled ? coupled_front.hypervolume : design.hypervolume;
  std::string ref;
  for (std::size_t i = 0; i < objectives.size(); ++i) {
    ref += fmt::format("{}{} {}", i ? ", " : "", to_string(objectives[i]), value_text(objectives[i], hv.reference[i]));
  }
  if (!coupled) {
    std::string held;
    for (auto x : objectives) {
      if (x != design.optimised) {
        held += (held.empty() ? "" : ", ") +
                fmt::format("{} by {}", to_string(x), constraint_def(pareto::pareto_objective_def(x).constraint).key);
      }
    }
    o +=
        fmt::format("  method         epsilon-constraint: {} optimised; held: {}\n", to_string(design.optimised), held);
  }
  o += fmt::format("  hypervolume    {:.6g} (reference {}; {})\n", hv.value, ref, hv.by);
  if (hv.counts_curves) {
    o += fmt::format(
        "                 counting the curves by their samples; the curves between them bring it to at most "
        "{:.6g}; the points alone {:.6g}\n",
        hv.upper, hv.points);
  }
  const int knee = coupled ? coupled_front.knee : design.knee;
  auto point_values = [&](std::size_t i) {
    const auto& v = coupled ? coupled_front.points[i].values : design.points[i].values;
    std::string t;
    for (std::size_t j = 0; j < objectives.size(); ++j) t += (j ? ", " : "") + value_text(objectives[j], v[j]);
    return t;
  };
  auto point_label = [&](std::size_t i) {
    if (coupled) {
      const auto& e = coupled_front.points[i].point;
      return fmt::format("{} drone(s) x {} devices, {} cycles, {:.2f} L: {}", e.drones, e.devices, e.cycles, e.water_l,
                         e.drone ? e.drone->label : "");
    }
    const auto& d = design.points[i].design;
    return fmt::format("{}, {:.0f} mAh", d.label, d.capacity_mAh);
  };
  if (knee >= 0)
    o += fmt::format("  knee           #{}: {}  ({})\n", knee + 1, point_values(static_cast<std::size_t>(knee)),
                     point_label(static_cast<std::size_t>(knee)));
  else
    o += "  knee           none (no point bulges toward the ideal beyond the line through the extremes)\n";
  if (!coupled) {
    for (const auto& e : design.ends) o += "  end            " + e.reason + "\n";
  }
  const auto& segs = coupled ? coupled_front.segments : design.segments;
  if (!segs.empty()) {
    o += fmt::format("  segments (along {}; the winning {})\n", to_string(objectives[0]),
                     coupled ? "drone" : "combination");
    for (const auto& s : segs) {
      std::string span;
      for (std::size_t j = 0; j < objectives.size(); ++j) {
        span += fmt::format("{}{:.5g}-{:.5g} {}", j ? ", " : "", s.from[j], s.to[j], unit_of(objectives[j]));
      }
      o += fmt::format("    {}, {:.0f}-{:.0f} mAh{}: {}\n", span, s.capacity_from_mAh, s.capacity_to_mAh,
                       s.points > 0 ? fmt::format(" ({} points)", s.points) : "", s.combination);
    }
  }
  const auto& sws = coupled ? coupled_front.switches : design.switches;
  if (!sws.empty()) {
    o += "  switch points\n";
    for (const auto& s : sws) {
      o += fmt::format("    {} = {}{}{}{}: {} -> {}\n", to_string(s.objective), value_text(s.objective, s.value),
                       s.tolerance > 0 ? fmt::format(" (+-{:.2g})", s.tolerance) : " (exact)", s.jump ? ", jump" : "",
                       s.resolved ? "" : ", UNRESOLVED (gap left open)", s.from, s.to);
    }
  }
  o += "  points\n";
  for (std::size_t i = 0; i < n; ++i) {
    std::string st2;
    if (!coupled && design.points[i].status != bnb::SolveStatus::kOptimal) {
      st2 = fmt::format("  [{} gap {:.2g}]", bnb::to_string(design.points[i].status), design.points[i].gap);
    }
    o += fmt::format("    {:>3}. {}  {}{}\n", i + 1, point_values(i), point_label(i), st2);
  }
  if (!coupled) {
    const auto& s = design.stats;
    o += fmt::format("  search         {} branch-and-bound solves ({} nodes, {} evaluations), {:.3f} s, {}\n", s.solves,
                     s.nodes, s.evaluations(), s.seconds,
                     s.complete ? std::string("complete (every point of the finite front found)")
                     : s.converged
                         ? fmt::format("converged (largest open gap {:.2g} of the hypervolume)", s.largest_gap_share)
                         : "stopped by " + s.stopped_by);
  } else {
    const auto& f = coupled_front;
    o += fmt::format("  search         {} grid points ({} feasible), {} path runs, {} drone solves, {:.2f} s\n",
                     f.evaluated, f.feasible, f.path_runs, f.drone_solves, f.seconds);
  }
  for (const auto& n2 : coupled ? coupled_front.notes : design.notes) o += "  note: " + n2 + "\n";
  if (!coupled && !design.points.empty()) {
    o += "  each point re-runs with `heliodrone design` and the --set overrides in the JSON's reproduce\n";
  }
  return o;
}

std::string ParetoJobResult::to_csv() const {
  std::string o = "index";
  for (auto x : objectives) {
    const std::string u = unit_of(x);
    o += "," + pareto::csv_field(u.empty() ? std::string(to_string(x)) : fmt::format("{}_{}", to_string(x), u));
  }
  if (!call || status() != pareto::FrontStatus::kFront) return o + "\n";
  if (!coupled) {
    o += ",combination,motor,propeller,esc,battery,cells,rotors,devices,capacity_mAh,extra_payload_g,status,gap\n";
    for (std::size_t i = 0; i < design.points.size(); ++i) {
      const auto& p = design.points[i];
      const auto& d = p.design;
      o += fmt::format("{}", i);
      for (double v : p.values) o += fmt::format(",{:.10g}", v);
      o += fmt::format(",{},{},{},{},{},{},{},{},{:.10g},{:.10g},{},{:.3g}\n", pareto::csv_field(d.label),
                       pareto::csv_field(d.motor), pareto::csv_field(d.propeller), pareto::csv_field(d.esc),
                       pareto::csv_field(d.battery), d.cells, d.rotors, d.devices, d.capacity_mAh, d.extra_payload_g,
                       bnb::to_string(p.status), p.gap);
    }
  } else {
    o += ",drones,devices_per_drone,cycles,water_l,drone,capacity_mAh,drone_price_usd\n";
    for (std::size_t i = 0; i < coupled_front.points.size(); ++i) {
      const auto& p = coupled_front.points[i];
      const auto& e = p.point;
      o += fmt::format("{}", i);
      for (double v : p.values) o += fmt::format(",{:.10g}", v);
      o += fmt::format(",{},{},{},{:.6g},{},{:.10g},{:.10g}\n", e.drones, e.devices, e.cycles, e.water_l,
                       pareto::csv_field(e.drone ? e.drone->label : ""), e.drone ? e.drone->capacity_mAh : 0.0,
                       e.drone ? e.drone->price_usd : 0.0);
    }
  }
  return o;
}

Expected<std::vector<std::string>> ParetoJobResult::write_outputs(const std::string& dir) const {
  if (!call || status() != pareto::FrontStatus::kFront) {
    return Error{ErrorCode::kInvalidInput, "no front to write", SourcePos{dir, 0, 0, ""}};
  }
  return capture([&]() -> std::vector<std::string> {
    const fs::path base = fs::absolute(dir);
    OutputFiles out;
    for (const char* f : {"front.json", "front.csv", "front.svg", "front.dat", "front.gp"}) out.stage(base / f);
    out.write(base / "front.json", to_json().dump(2) + "\n");
    out.write(base / "front.csv", to_csv());
    pareto::FrontPlot plot;
    plot.objectives = objectives;
    std::string names;
    for (auto x : objectives) names += (names.empty() ? "" : " / ") + std::string(to_string(x));
    plot.title = fmt::format("{}: Pareto front, {}", name, names);
    if (coupled) {
      for (const auto& p : coupled_front.points) {
        plot.points.push_back(p.values);
        plot.point_labels.push_back(p.point.drone ? p.point.drone->label : "");
      }
      plot.segments = coupled_front.segments;
      plot.switches = coupled_front.switches;
      plot.knee = coupled_front.knee;
      plot.subtitle =
          fmt::format("{} points over the coupled model's grid, {} drones; hypervolume {:.4g}",
                      coupled_front.points.size(), coupled_front.combinations, coupled_front.hypervolume.value);
    } else {
      for (const auto& p : design.points) {
        plot.points.push_back(p.values);
        plot.point_labels.push_back(p.design.label);
      }
      plot.segments = design.segments;
      plot.switches = design.switches;
      plot.knee = design.knee;
      plot.subtitle =
          fmt::format("{} points, {} combinations, {} switch points; hypervolume {:.4g} ({})", design.points.size(),
                      design.combinations, design.switches.size(), design.hypervolume.value,
                      design.continuous ? "continuous capacity" : "stepped capacity");
    }
    pareto::write_front_plot(out, base.string(), "front", plot);
    std::vector<std::string> written;
    for (const auto& p : out.commit()) written.push_back(p.string());
    return written;
  });
}

namespace {

void run_front(const Formulation& f, const Catalog* catalog, const ParetoJobOptions& o, ParetoJobResult& r) {
  r.name = f.name;
  r.file = f.file;
  r.defaults = f.defaults;
  r.overrides = f.overrides;
  auto parsed = pareto::parse_objectives(o.objectives);
  if (!parsed.error.empty()) {
    r.call = make_error(ErrorCode::kInvalidInput, parsed.error);
    return;
  }
  if (auto why = o.front.validate(); !why.empty()) {
    r.call = make_error(ErrorCode::kInvalidInput, why);
    return;
  }
  r.objectives = parsed.objectives;
  r.coupled = pareto::pareto_objective_def(r.objectives.front()).coupled;
  if (r.coupled) {
    if (!f.field) {
      r.call =
          make_error(ErrorCode::kInvalidInput,
                     "fleet-cost, field-time, drones and devices are objectives of the coupled job: the formulation "
                     "needs [field] and [path]");
      return;
    }
    CoupledSpec spec = f.coupled.value_or(CoupledSpec{});
    spec.prices = f.prices;
    spec.joint = true;
    spec.joint_objective = JointObjective::kMinFleetCost;
    if (o.max_drones) spec.max_drones = *o.max_drones;
    CoupledJobOptions co;
    co.nlp = o.front.nlp;
    auto sizer = make_coupled_sizer(f, spec, catalog, co);
    if (catalog) {
      r.catalog_dir = f.catalog_dir;
      r.catalog_source = f.catalog_source;
    }
    const Field field = build_field(*f.field);
    std::function<void(const JointProgress&)> progress;
    if (o.progress_text) {
      // One joint search per fleet size: say which of how many (a plant with hundreds of drones
      // takes minutes), and the time since the front began.
      const auto start = std::chrono::steady_clock::now();
      const int most = spec.max_drones;
      progress = [&o, start, most](const JointProgress& p) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        // What is left, at the mean time of the fleet sizes done so far.
        std::string left;
        if (p.drones > 1 && most > p.drones)
          left = fmt::format(", about {:.0f} s left", s / (p.drones - 1) * (most - p.drones + 1));
        o.progress_text(
            fmt::format("coupled front: fleets of {} of {} drones, {} points of this fleet ({} devices), {:.1f} s{}",
                        p.drones, most, p.evaluated, p.devices, s, left));
      };
    }
    r.coupled_front =
        pareto::coupled_front(field, f.field->path, spec, *sizer, r.objectives, o.front.reference, progress);
    r.coupled_front.notes.push_back(
        "a coupled front evaluates every fleet size to the end (--time-limit bounds design fronts only); on a terminal "
        "the progress line estimates what is left");
    return;
  }
  if (!f.design) {
    r.call = make_error(ErrorCode::kInvalidInput, "design objectives need a formulation with a [design] section");
    return;
  }
  if (!catalog) {
    r.call = make_error(ErrorCode::kInvalidInput, "a design front needs the catalogue");
    return;
  }
  r.catalog_dir = f.catalog_dir;
  r.catalog_source = f.catalog_source;
  auto problem = bnb::Problem::build(f, *catalog);
  if (!problem) {
    r.call = problem.error();
    return;
  }
  auto front = pareto::design_front(*problem, r.objectives, o.front);
  if (!front) {
    r.call = front.error();
    return;
  }
  r.design = std::move(*front);
}

}  // namespace

ParetoJobResult run_pareto(const Formulation& f, const Catalog* catalog, const ParetoJobOptions& o) {
  ParetoJobResult r;
  const Status ran = guarded([&]() -> Status {
    run_front(f, catalog, o, r);
    return Status::success();
  });
  if (!ran) r.call = ran;
  return r;
}

Expected<ParetoJobResult> run_pareto(const std::string& formulation_path, const std::vector<Override>& overrides,
                                     const ParetoJobOptions& options, const std::string& catalog_dir) {
  return guarded([&]() -> Expected<ParetoJobResult> {
    auto opened =
        open_job(formulation_path, overrides, catalog_dir, {Needs::Requires::kNothing, CatalogUse::kIfNeeded});
    if (!opened) return opened.error();
    return run_pareto(opened->formulation, opened->catalog_or_null(), options);
  });
}

}  // namespace heliodrone::jobs
