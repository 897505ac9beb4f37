#include "jobs/coupled_job.hpp"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "design/coupled_loop.hpp"
#include "design/sizer.hpp"
#include "formulation/sections.hpp"
#include "jobs/opening.hpp"
#include "report/svg_path.hpp"
#include "sweep/sweep.hpp"

namespace heliodrone::jobs {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<DroneSizer> make_sizer(const Formulation& f, const CoupledSpec& spec, const Catalog* catalog,
                                       const CoupledJobOptions& o) {
  if (spec.sizing == CoupledSizing::kDesign) {
    if (!f.design) {
      throw_input_error(spec.where.file.empty() ? SourcePos{f.file, 0, 0, "design"} : spec.where,
                        "sizing = \"design\" needs a [design] section (or set [coupled] sizing = \"sweep\")");
    }
    if (!catalog) throw_input_error(SourcePos{f.file, 0, 0, "design"}, "sizing = \"design\" needs a catalogue");
    CatalogSizerOptions so;
    so.solver.nlp = o.nlp;
    so.solver.time_limit_s = 60;
    return std::make_unique<CatalogSizer>(*f.design, f.physics, f.prices, *catalog, f.name, so);
  }
  if (!f.sweep) {
    throw_input_error(spec.where, "sizing = \"sweep\" needs a [sweep] section with the propellers and capacities");
  }
  auto sweep = build_sweep(f, catalog);
  if (!sweep) throw HeliodroneError(sweep.error());
  return std::make_unique<FixedMassSizer>(std::move(*sweep), f.drone.payload.total_g(), f.drone.payload.device_g,
                                          f.prices);
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw HeliodroneError(Error{ErrorCode::kIo, "cannot write file", SourcePos{path.string(), 0, 0, ""}});
  out << text;
  if (!out) throw HeliodroneError(Error{ErrorCode::kIo, "write failed", SourcePos{path.string(), 0, 0, ""}});
}

}  // namespace

std::unique_ptr<DroneSizer> make_coupled_sizer(const Formulation& formulation, const CoupledSpec& spec,
                                               const Catalog* catalog, const CoupledJobOptions& options) {
  return make_sizer(formulation, spec, catalog, options);
}

const char* to_string(CoupledStatus s) {
  switch (s) {
    case CoupledStatus::kDesign:
      return "design";
    case CoupledStatus::kInfeasible:
      return "infeasible";
    case CoupledStatus::kFailed:
      return "failed";
  }
  return "?";
}

Outcome CoupledJobResult::outcome() const {
  switch (status) {
    case CoupledStatus::kDesign:
      return Outcome::kDone;
    case CoupledStatus::kInfeasible:
      return Outcome::kInfeasible;
    case CoupledStatus::kFailed:
      return Outcome::kFailed;
  }
  return Outcome::kFailed;
}

nlohmann::ordered_json CoupledJobResult::to_json() const {
  if (status != CoupledStatus::kDesign) return coupled_failure_json(to_string(status), message);
  auto j = coupled_json(report);
  j["catalog"] = {{"dir", catalog_dir}, {"source", catalog_source}};
  nlohmann::ordered_json defs = nlohmann::ordered_json::object();
  for (const auto& d : defaults) defs[d.path] = d.value;
  j["defaults"] = defs;
  return j;
}

std::string CoupledJobResult::to_table() const {
  if (status != CoupledStatus::kDesign) return fmt::format("{}: {}\n", to_string(status), message);
  std::string s = coupled_summary(report);
  if (!catalog_dir.empty()) s += fmt::format("\nCatalogue: {} ({})\n", catalog_dir, catalog_source);
  if (!defaults.empty()) {
    std::string list;
    for (const auto& d : defaults) list += (list.empty() ? "" : ", ") + d.path + " = " + d.value;
    s += fmt::format("Defaults: {} values not given ({})\n", defaults.size(), list);
  }
  return s;
}

Expected<std::vector<std::string>> CoupledJobResult::write_outputs(const std::string& out_dir) const {
  if (status != CoupledStatus::kDesign) {
    return Error{ErrorCode::kInvalidInput, "no design to write", SourcePos{out_dir, 0, 0, ""}};
  }
  const fs::path dir = out_dir;
  const char* all[] = {"design.json",   "path.svg",       "timeline.csv",   "hover-time.svg", "hover-time.dat",
                       "hover-time.gp", "field-path.svg", "field-path.dat", "field-path.gp"};
  try {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      throw HeliodroneError(Error{ErrorCode::kIo, "cannot create the output folder", SourcePos{out_dir, 0, 0, ""}});
    }
    write_file(dir / "design.json", to_json().dump(2) + "\n");
    PathSvgOptions svg;
    svg.detail = report.drawing;
    write_file(dir / "path.svg", path_svg(*field, report.final_run, svg));
    write_file(dir / "timeline.csv", timeline_csv(*field, report.final_run));
    write_hover_plot(report, out_dir, "hover-time");
    write_field_plot(report, out_dir, "field-path");
  } catch (const HeliodroneError& e) {
    // No partial report: take back what this run wrote.
    for (const char* name : all) {
      std::error_code ec;
      fs::remove(dir / name, ec);
    }
    return e.error();
  }
  std::vector<std::string> written;
  for (const char* name : {"design.json", "path.svg", "timeline.csv", "hover-time.svg", "field-path.svg"}) {
    written.push_back((dir / name).string());
  }
  return written;
}

namespace {

CoupledJobResult run_unguarded(const Formulation& f, const Catalog* catalog, const CoupledJobOptions& o) {
  if (!f.field) throw HeliodroneError(missing_section(f, Section::kField));
  CoupledSpec spec = f.coupled.value_or(CoupledSpec{});
  spec.prices = f.prices;
  if (!o.joint) spec.joint = false;
  if (o.joint_objective) spec.joint_objective = *o.joint_objective;
  if (o.max_drones) spec.max_drones = *o.max_drones;

  CoupledJobResult result;
  result.catalog_dir = catalog ? f.catalog_dir : "";
  result.catalog_source = catalog ? f.catalog_source : "";
  result.defaults = f.defaults;
  auto sizer = make_sizer(f, spec, catalog, o);
  auto field = std::make_shared<Field>(build_field(*f.field));
  result.field = field;
  CoupledEvaluator ev(*field, f.field->path, spec, *sizer);

  CoupledReport& report = result.report;
  report.name = f.name;
  report.file = f.file;
  report.sizer = sizer->describe();
  report.field = field.get();
  report.spec = spec;
  report.drawing = o.drawing;
  try {
    if (o.progress) o.progress("coupled loop...");
    report.loop = run_coupled_loop(ev);
    if (o.progress) o.progress(fmt::format("coupled loop: {} iteration(s)", report.loop.iterations.size()));
    if (spec.joint) {
      std::function<void(const JointProgress&)> progress;
      if (o.progress) {
        progress = [&](const JointProgress& p) {
          o.progress(fmt::format("joint search: {} points, {} pruned, {} drone(s) x {} devices, best {:.6g}, {:.1f} s",
                                 p.evaluated, p.pruned, p.drones, p.devices, p.best, p.seconds));
        };
      }
      report.joint = run_joint_search(ev, &report.loop, progress);
    }
  } catch (const HeliodroneError& e) {
    if (e.error().code == ErrorCode::kInfeasible || e.error().code == ErrorCode::kSolverFailure) {
      result.status = e.error().code == ErrorCode::kInfeasible ? CoupledStatus::kInfeasible : CoupledStatus::kFailed;
      result.message = e.error().message;
      return result;
    }
    throw;
  }
  const auto& pe = report.loop.design;
  report.path =
      ev.path_params(pe.devices, pe.water_l, pe.drones, pe.design_flight_time_min, pe.drone ? &*pe.drone : nullptr);
  PathParams with_timeline = report.path;
  with_timeline.record_timeline = true;
  report.final_run = simulate_best_path(*field, with_timeline);
  report.curves = sizer->curves(*pe.drone, pe.water_l);
  result.status = CoupledStatus::kDesign;
  return result;
}

}  // namespace

Expected<CoupledJobResult> run_coupled(const Formulation& f, const Catalog* catalog, const CoupledJobOptions& o) {
  return guarded([&]() -> Expected<CoupledJobResult> { return run_unguarded(f, catalog, o); });
}

Expected<CoupledJobResult> run_coupled(const std::string& formulation_path, const std::vector<Override>& overrides,
                                       const CoupledJobOptions& options, const std::string& catalog_dir) {
  return guarded([&]() -> Expected<CoupledJobResult> {
    auto opened = open_job(formulation_path, overrides, catalog_dir, {Needs::Requires::kField, CatalogUse::kIfNeeded});
    if (!opened) return opened.error();
    return run_coupled(opened->formulation, opened->catalog_or_null(), options);
  });
}

}  // namespace heliodrone::jobs
