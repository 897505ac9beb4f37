#include "batch/case_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <heliodrone/config.hpp>

#include "batch/provenance.hpp"
#include "formulation/sections.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/opening.hpp"
#include "model/parameters.hpp"
#include "nlp/nlp.hpp"

namespace heliodrone::batch {
namespace {

using json = nlohmann::ordered_json;

// Jobs with distinct structural overrides kept built at once (the least recently used goes).
constexpr std::size_t kJobCache = 32;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// The solver bnb asks for per solve, forwarding to the runner's one long-lived solver: Ipopt's
// application is then initialised once per process instead of once per case.
class SharedSolver final : public nlp::NlpSolver {
 public:
  explicit SharedSolver(std::shared_ptr<nlp::NlpSolver> s) : s_(std::move(s)) {}
  nlp::NlpResult solve(const nlp::NlpProblem& p, std::span<const double> x0, const nlp::NlpOptions& o) override {
    return s_->solve(p, x0, o);
  }
  std::string name() const override { return s_->name(); }
  bool thread_safe() const override { return s_->thread_safe(); }

 private:
  std::shared_ptr<nlp::NlpSolver> s_;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return std::round(s * 1e6) / 1e6;
}

// A formulation error about an overridden value, told at the study's position of that value.
Error at_level(const Error& e, const StudyKey& k, const Level& l) {
  Error out = e;
  out.where = l.where;
  std::string what = e.message;
  if (e.where.file != "(override)" && !e.where.file.empty()) what = e.to_string();
  out.message = fmt::format("{} = {}: {}", k.path, l.toml, what);
  if (out.where.field.empty()) out.where.field = k.path;
  return out;
}

}  // namespace

Expected<json> study_provenance(const Study& study, const Formulation& base, const std::string& catalog_dir,
                                const SolverSettings& solver) {
  auto study_hash = sha256_file(study.file);
  if (!study_hash) return study_hash.error();
  auto formulation_hash = sha256_file(base.file);
  if (!formulation_hash) return formulation_hash.error();
  json p;
  p["heliodrone"] = kVersion;
  p["study"] = {{"name", study.name}, {"sha256", *study_hash}};
  if (!study.cases_file.empty()) {
    auto h = sha256_file(study.cases_file);
    if (!h) return h.error();
    p["study"]["cases_file_sha256"] = *h;
  }
  p["formulation"] = {{"path", study.formulation}, {"sha256", *formulation_hash}};
  if (!catalog_dir.empty()) {
    auto h = sha256_csv_folder(catalog_dir);
    if (!h) return h.error();
    p["catalog"] = {{"sha256", *h}};
  } else {
    p["catalog"] = nullptr;
  }
  json s;
  s["job"] = to_string(study.job);
  if (study.job == JobKind::kDesign) {
    s["solver"] = solver.solver;
    s["nlp"] = solver.nlp;
    s["active_tolerance"] = solver.active_tolerance;
    s["max_nodes"] = solver.max_nodes;
    s["time_limit_per_case_s"] = solver.time_limit_per_case_s;
  } else {
    s["nlp"] = solver.nlp;
    s["joint"] = solver.joint;
  }
  p["solver"] = s;
  return p;
}

Expected<Formulation> CaseRunner::formulation_with(const std::vector<Override>& overrides) const {
  return jobs::open_formulation(study_.formulation_path, overrides, study_.catalog_dir, jobs::Needs::Requires::kNothing,
                                "[study] catalog");
}

Expected<std::unique_ptr<CaseRunner>> CaseRunner::create(const Study& study, std::optional<double> time_limit) {
  std::unique_ptr<CaseRunner> r(new CaseRunner(study));
  if (time_limit) r->study_.solver.time_limit_per_case_s = *time_limit;
  auto base = r->formulation_with({});
  if (!base) return base.error();
  r->base_ = std::move(*base);
  const Formulation& f = r->base_;
  const bool design = study.job == JobKind::kDesign;
  // The sections the job needs, refused at the study's [study] keys.
  if (design && !f.design) {
    Error e = missing_section(f, Section::kDesign);
    e.where = SourcePos{study.file, 0, 0, "study.formulation"};
    return e;
  }
  if (design && f.field) {
    return Error{ErrorCode::kInvalidInput,
                 "the formulation has [field]/[path]: it is the coupled job's; set [study] job = \"coupled\"",
                 SourcePos{study.file, 0, 0, "study.job"}};
  }
  if (!design && !f.field) {
    Error e = missing_section(f, Section::kField);
    e.where = SourcePos{study.file, 0, 0, "study.job"};
    return e;
  }
  auto catalog = jobs::open_catalog(f, design ? jobs::CatalogUse::kAlways : jobs::CatalogUse::kIfNeeded);
  if (!catalog) return catalog.error();
  r->catalog_ = std::move(*catalog);
  const bool needs_catalog = r->catalog_.has_value();
  const auto& so = r->study_.solver;
  r->design_options_.solver = so.solver;
  r->design_options_.nlp = so.nlp;
  r->design_options_.max_nodes = static_cast<long>(so.max_nodes);
  r->design_options_.time_limit_s = so.time_limit_per_case_s;
  r->design_options_.active_tolerance = so.active_tolerance;
  r->design_options_.explain = false;  // records keep no explanations: they cost re-solves
  if (so.nlp != "none") {
    std::shared_ptr<nlp::NlpSolver> shared = nlp::make_solver(so.nlp);
    if (shared) {
      r->nlp_ = shared;
      r->design_options_.nlp_factory = [shared] { return std::make_unique<SharedSolver>(shared); };
    }
  }
  if (auto why = r->design_options_.validate(); !why.empty()) {
    return Error{ErrorCode::kInvalidInput, why, SourcePos{study.file, 0, 0, "study.solver"}};
  }
  r->joint_ = so.joint;
  r->coupled_nlp_ = so.nlp;
  auto prov = study_provenance(r->study_, f, needs_catalog ? f.catalog_dir : "", so);
  if (!prov) return prov.error();
  r->provenance_ = std::move(*prov);
  if (design) {
    auto job = jobs::DesignJob::create(f, *r->catalog_);
    if (!job) return job.error();
    Cached c;
    c.structure.assign(study.keys.size(), -1);
    c.base = job->problem().parameters();
    c.job = std::make_unique<jobs::DesignJob>(std::move(*job));
    r->jobs_.push_back(std::move(c));
    r->jobs_built_ = 1;
    std::set<std::string> params;
    for (const auto& d : parameter_table(r->jobs_.front().base)) params.insert(d.path);
    for (const auto& k : study.keys) r->parameter_key_.push_back(params.count(k.path) > 0);
  } else {
    r->parameter_key_.assign(study.keys.size(), false);
  }
  if (auto s = r->check_values(); !s) return s.error();
  return r;
}

// Every value the study gives, tried alone on the formulation (numbers at the ends of their
// span, other values each): what the reader refuses is refused now, at the study's position.
Status CaseRunner::check_values() {
  for (std::size_t k = 0; k < study_.keys.size(); ++k) {
    const auto& key = study_.keys[k];
    std::vector<std::size_t> tried;
    std::optional<std::size_t> lo, hi;
    for (std::size_t i = 0; i < key.levels.size(); ++i) {
      const auto& l = key.levels[i];
      if (l.number) {
        if (!lo || *l.number < *key.levels[*lo].number) lo = i;
        if (!hi || *l.number > *key.levels[*hi].number) hi = i;
        if (parameter_key_[k]) {
          DesignParameters p = jobs_.front().base;
          if (auto why = set_parameter(p, key.path, *l.number); !why.empty()) {
            return at_level(Error{ErrorCode::kInvalidInput, why, {}}, key, l);
          }
        }
      } else {
        tried.push_back(i);
      }
    }
    if (lo) tried.push_back(*lo);
    if (hi && hi != lo) tried.push_back(*hi);
    for (std::size_t i : tried) {
      const auto& l = key.levels[i];
      auto f = formulation_with({Override{key.path, l.toml}});
      if (!f) return at_level(f.error(), key, l);
    }
  }
  return {};
}

std::vector<Override> CaseRunner::overrides(std::size_t case_id, bool structural_only) const {
  std::vector<Override> out;
  const auto& levels = study_.cases[case_id];
  for (std::size_t k = 0; k < study_.keys.size(); ++k) {
    if (levels[k] < 0) continue;
    const auto& l = study_.keys[k].levels[static_cast<std::size_t>(levels[k])];
    if (structural_only && parameter_key_[k] && l.number) continue;
    out.push_back(Override{study_.keys[k].path, l.toml});
  }
  return out;
}

Expected<jobs::DesignJob*> CaseRunner::job_for(std::size_t case_id) {
  std::vector<int> structure(study_.keys.size(), -1);
  const auto& levels = study_.cases[case_id];
  for (std::size_t k = 0; k < study_.keys.size(); ++k) {
    if (levels[k] < 0) continue;
    if (parameter_key_[k] && study_.keys[k].levels[static_cast<std::size_t>(levels[k])].number) continue;
    structure[k] = levels[k];
  }
  for (auto it = jobs_.begin(); it != jobs_.end(); ++it) {
    if (it->structure == structure) {
      jobs_.splice(jobs_.begin(), jobs_, it);  // most recently used first
      return jobs_.front().job.get();
    }
  }
  auto f = formulation_with(overrides(case_id, true));
  if (!f) return f.error();
  auto job = jobs::DesignJob::create(*f, *catalog_);
  if (!job) return job.error();
  Cached c;
  c.structure = std::move(structure);
  c.base = job->problem().parameters();
  c.job = std::make_unique<jobs::DesignJob>(std::move(*job));
  jobs_.push_front(std::move(c));
  ++jobs_built_;
  if (jobs_.size() > kJobCache) jobs_.pop_back();
  return jobs_.front().job.get();
}

void CaseRunner::keep(json& record, const std::string& group, json value) const {
  bool whole = false;
  std::vector<std::string> fields;
  for (const auto& k : study_.keep) {
    if (k == group) whole = true;
    if (k.size() > group.size() && k.compare(0, group.size(), group) == 0 && k[group.size()] == '.') {
      fields.push_back(k.substr(group.size() + 1));
    }
  }
  if (whole || value.is_null()) {
    if (whole || !fields.empty()) record[group] = std::move(value);
    return;
  }
  if (fields.empty()) return;
  json part = json::object();
  for (const auto& f : fields) part[f] = value.contains(f) ? value[f] : json(nullptr);
  record[group] = std::move(part);
}

json CaseRunner::run(std::size_t case_id) {
  const auto t0 = std::chrono::steady_clock::now();
  json record;
  try {
    record = study_.job == JobKind::kDesign ? run_design(case_id) : run_coupled(case_id);
  } catch (const HeliodroneError& e) {
    record = {{"status", "failed"}, {"message", e.error().to_string()}};
  } catch (const std::exception& e) {
    record = {{"status", "failed"}, {"message", std::string("internal error: ") + e.what()}};
  }
  json out;
  out["case"] = case_id;
  out["inputs"] = study_.inputs(case_id);
  for (auto& [k, v] : record.items()) out[k] = std::move(v);
  out["seconds"] = seconds_since(t0);
  out["provenance"] = provenance_;
  return out;
}

json CaseRunner::run_design(std::size_t case_id) {
  json rec;
  auto job = job_for(case_id);
  if (!job) return {{"status", "error"}, {"message", job.error().to_string()}};
  DesignParameters p = jobs_.front().base;
  const auto& levels = study_.cases[case_id];
  for (std::size_t k = 0; k < study_.keys.size(); ++k) {
    if (levels[k] < 0 || !parameter_key_[k]) continue;
    const auto& l = study_.keys[k].levels[static_cast<std::size_t>(levels[k])];
    if (!l.number) continue;
    if (auto why = set_parameter(p, study_.keys[k].path, *l.number); !why.empty()) {
      return {{"status", "error"}, {"message", why}};
    }
  }
  if (auto s = (*job)->set_parameters(p); !s) return {{"status", "error"}, {"message", s.error().to_string()}};
  const auto r = (*job)->run(design_options_);
  if (!r.call) return {{"status", "error"}, {"message", r.call.message()}};
  const auto& s = r.summary;
  rec["status"] = bnb::to_string(s.status);
  rec["message"] = s.message;
  const auto& def = objective_def(r.objective);
  keep(rec, "objective",
       {{"name", to_string(r.objective)},
        {"unit", def.unit},
        {"value", r.has_design() ? num(s.objective) : json(nullptr)}});
  json design = nullptr, performance = nullptr, constraints = nullptr;
  json notes = s.notes;
  if (s.design) {
    json d = jobs::design_json(*s.design);
    performance = d["performance"];
    constraints = json::object();
    for (const auto& c : d["constraints"]) {
      constraints[c["name"].get<std::string>()] = {
          {"value", c["value"]}, {"limit", c["limit"]}, {"slack", c["slack"]}, {"active", c["active"]}};
    }
    for (const auto& n : d["price_notes"]) notes.push_back(n);
    d.erase("performance");
    d.erase("constraints");
    d.erase("price_notes");
    design = std::move(d);
  }
  keep(rec, "design", std::move(design));
  keep(rec, "performance", std::move(performance));
  keep(rec, "constraints", std::move(constraints));
  keep(rec, "infeasible_constraints", s.infeasible_constraints);
  keep(rec, "notes", std::move(notes));
  return rec;
}

json CaseRunner::run_coupled(std::size_t case_id) {
  auto f = formulation_with(overrides(case_id, false));
  if (!f) return {{"status", "error"}, {"message", f.error().to_string()}};
  jobs::CoupledJobOptions o;
  o.nlp = coupled_nlp_;
  o.joint = joint_;
  const Catalog* catalog = catalog_ ? &*catalog_ : nullptr;
  if (!catalog && jobs::uses_catalog(*f, jobs::CatalogUse::kIfNeeded)) {
    return {{"status", "error"}, {"message", "this case needs the catalogue, which the base formulation does not"}};
  }
  const auto ran = jobs::run_coupled(*f, catalog, o);
  if (!ran) return {{"status", "failed"}, {"message", ran.error().to_string()}};
  const jobs::CoupledJobResult& r = *ran;
  json rec;
  rec["status"] = jobs::to_string(r.status);
  rec["message"] = r.message;
  if (r.status != jobs::CoupledStatus::kDesign) {
    keep(rec, "objective", nullptr);
    keep(rec, "design", nullptr);
    keep(rec, "loop", nullptr);
    keep(rec, "joint", nullptr);
    return rec;
  }
  const json j = r.to_json();
  auto point = [](json p) {
    if (p.is_null()) return p;
    p.erase("drone");
    p.erase("path");
    p.erase("iterations");
    p.erase("longest_flight");
    return p;
  };
  const json& loop = j["loop"];
  const json& joint = j["joint"];
  const bool has_joint = joint.is_object() && joint["best"].is_object();
  const json& chosen = has_joint ? joint["best"] : loop;
  const JointObjective jo = has_joint ? r.report.joint->objective : r.report.spec.joint_objective;
  keep(rec, "objective",
       {{"name", has_joint ? joint["objective"] : json(to_string(r.report.spec.joint_objective))},
        {"unit", unit_of(jo)},
        {"value", has_joint ? joint["value"] : loop["objective_value"]}});
  keep(rec, "design", chosen["drone"]);
  json lp = point(loop);
  lp["iterations"] = loop["iterations"].size();
  keep(rec, "loop", std::move(lp));
  keep(rec, "joint", has_joint ? point(joint["best"]) : json(nullptr));
  return rec;
}

}  // namespace heliodrone::batch
