#include "jobs/sensitivity_job.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "core/output_files.hpp"
#include "formulation/sections.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/design_job.hpp"
#include "jobs/reproduce.hpp"
#include "report/sensitivity_plots.hpp"

namespace heliodrone::jobs {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

sensitivity::StudyOptions study_options(const SensitivityJobOptions& o) {
  sensitivity::StudyOptions s = o.study;
  s.parameters = o.parameters;
  s.nlp = o.nlp;
  s.curves = o.curves;
  return s;
}

// The coupled loop's final drone as a [design] problem: what CatalogSizer solves for it (one
// device carried, the loop's water, objective and design flight time).
Expected<bnb::Problem> final_drone_problem(const Formulation& f, const Catalog& catalog, const CoupledContext& c) {
  DesignSpec spec = *f.design;
  spec.payload.devices = {1};
  spec.screening_capacities_mAh.clear();
  DesignParameters p = design_parameters(spec, f.physics, f.prices);
  p.screening_capacities_mAh.clear();
  p.water_g = c.water_l * 1000.0;  // 1 L of water is 1 kg
  p.objective = c.design_objective;
  if (auto why = p.limits.enable(Constraint::kMinFlightTime, c.design_flight_time_min); !why.empty()) {
    return Error{ErrorCode::kInternal, why, {}};
  }
  return bnb::Problem::build(spec, p, catalog, f.name);
}

}  // namespace

Expected<SensitivityJobResult> run_sensitivity(const Formulation& f, const Catalog& catalog,
                                               const SensitivityJobOptions& options) {
  return capture([&]() -> SensitivityJobResult {
    SensitivityJobResult r;
    r.file = f.file;
    r.catalog_dir = f.catalog_dir;
    r.catalog_source = f.catalog_source;
    if (!f.design) throw HeliodroneError(missing_section(f, Section::kDesign));
    std::optional<bnb::Problem> problem;
    std::optional<bnb::Leaf> loop_leaf;
    if (f.field) {
      const CoupledSpec spec = f.coupled.value_or(CoupledSpec{});
      if (spec.sizing != CoupledSizing::kDesign) {
        throw_input_error(spec.where.file.empty() ? SourcePos{f.file, 0, 0, "coupled.sizing"} : spec.where,
                          "sensitivity studies the catalogue drone: [coupled] sizing = \"sweep\" has no design "
                          "problem to study");
      }
      CoupledJobOptions co;
      co.joint = false;
      auto ran = run_coupled(f, &catalog, co);
      if (!ran) throw HeliodroneError(ran.error());
      const CoupledJobResult& cj = *ran;
      if (cj.status != CoupledStatus::kDesign) {
        throw HeliodroneError(
            Error{cj.status == CoupledStatus::kInfeasible ? ErrorCode::kInfeasible : ErrorCode::kSolverFailure,
                  "the coupled job found no final drone: " + cj.message,
                  {}});
      }
      const auto& pe = cj.report.loop.design;
      CoupledContext c;
      c.devices = pe.devices;
      c.cycles = pe.cycles;
      c.iterations = static_cast<int>(cj.report.loop.iterations.size());
      c.water_l = pe.water_l;
      c.design_flight_time_min = pe.design_flight_time_min;
      c.design_objective = spec.design_objective;
      r.coupled = c;
      if (pe.drone && pe.drone->point) loop_leaf = pe.drone->point->leaf;
      auto built = final_drone_problem(f, catalog, c);
      if (!built) throw HeliodroneError(built.error());
      problem = std::move(*built);
    } else {
      auto built = bnb::Problem::build(f, catalog);
      if (!built) throw HeliodroneError(built.error());
      problem = std::move(*built);
    }
    auto study = sensitivity::run_study(*problem, study_options(options));
    if (!study) throw HeliodroneError(study.error());
    r.report = std::move(*study);
    r.report.file = f.file;
    if (!r.coupled) {
      // Each constraint's objective_if_off re-runs as a design with that constraint switched off.
      const std::string prefix = design_command(f.file, f.catalog_source, f.catalog_dir, f.overrides);
      bool any = false;
      for (auto& c : r.report.constraints) {
        if (c.off_override.empty()) continue;
        c.if_off_command = prefix + " --set " + shell_quoted(c.off_override);
        any = true;
      }
      if (any) {
        r.report.notes.push_back(
            "each constraint's 'off' re-runs with `heliodrone design` and --set KEY=false "
            "(the JSON's if_off_command)");
      }
    }
    if (r.coupled) {
      r.report.subject = "the coupled job's final drone";
      r.report.notes.insert(
          r.report.notes.begin(),
          fmt::format(
              "the coupled loop's final drone ({} iterations): {} devices, {} cycles a day, {:.2f} L per device, "
              "design flight time {:.0f} min; the study holds that outcome fixed",
              r.coupled->iterations, r.coupled->devices, r.coupled->cycles, r.coupled->water_l,
              r.coupled->design_flight_time_min));
      if (loop_leaf && !(*loop_leaf == r.report.design.point.leaf)) {
        r.report.notes.push_back(
            "the re-solved drone differs from the loop's (a tie in the catalogue): the study is "
            "of the re-solved one");
      }
    }
    return r;
  });
}

json SensitivityJobResult::to_json() const {
  json j = report.to_json();
  json out;
  out["status"] = "optimal";
  for (auto it = j.begin(); it != j.end(); ++it) {
    out[it.key()] = it.value();
    if (it.key() == "chosen") out["design"] = design_json(report.design);
  }
  out["catalog"] = {{"dir", catalog_dir}, {"source", catalog_source}};
  if (coupled) {
    out["coupled"] = {{"devices", coupled->devices},
                      {"cycles_per_day", coupled->cycles},
                      {"water_per_device_l", coupled->water_l},
                      {"design_flight_time_min", coupled->design_flight_time_min},
                      {"design_objective", heliodrone::to_string(coupled->design_objective)},
                      {"iterations", coupled->iterations}};
  }
  return out;
}

std::string SensitivityJobResult::to_table() const {
  std::string s = report.to_table();
  s += fmt::format("  catalogue      {} ({})\n", catalog_dir, catalog_source);
  return s;
}

std::vector<std::string> SensitivityJobResult::write_outputs(OutputFiles& out, const std::string& dir) const {
  const fs::path base = fs::absolute(dir);
  out.stage(base / "sensitivity.json");
  const auto plots = sensitivity_plots(report);
  std::vector<std::string> names = {"sensitivity.json"};
  for (const auto& p : plots) names.push_back(p.stem + ".svg");
  json j = to_json();
  j["files"] = names;
  out.write(base / "sensitivity.json", j.dump(2) + "\n");
  plot_with_gnuplot(out, dir, plots);
  std::vector<std::string> written;
  for (const auto& n : names) written.push_back((fs::path(dir) / n).string());
  return written;
}

Expected<std::vector<std::string>> SensitivityJobResult::write_outputs(const std::string& dir) const {
  return capture([&]() -> std::vector<std::string> {
    OutputFiles out;
    auto written = write_outputs(out, dir);
    out.commit();
    return written;
  });
}

}  // namespace heliodrone::jobs
