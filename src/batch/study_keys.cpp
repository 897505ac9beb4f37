#include "batch/study_keys.hpp"
#include "core/options.hpp"

#include <vector>

namespace heliodrone::batch {
namespace {

const std::optional<Range> kNone;

const std::vector<KeyDoc>& table() {
  static const std::vector<KeyDoc> k = {
      {"study", "table", "", "required", kNone,
       "a batch study (`heliodrone batch STUDY`): one base formulation solved for many cases, each case a set of "
       "formulation key paths and values"},
      {"study.name", "string", "", "the file's stem", kNone, "name in the summary and the records' provenance"},
      {"study.description", "string", "", "\"\"", kNone, "one line for people"},
      {"study.formulation", "string", "", "required", kNone,
       "the base formulation, relative to the study file's folder; every case starts from it"},
      {"study.catalog", "string", "", "the formulation's", kNone,
       "catalogue folder, relative to the study file's folder, in place of the formulation's"},
      {"study.job", "string", "", "\"design\"", kNone,
       "\"design\" (the catalogue design optimiser, [design]) or \"coupled\" (the coupled job, "
       "[field]/[path]/[design])"},

      {"study.doe", "table", "", "", kNone, "the design of experiments: which cases the parameters make"},
      {"study.doe.kind", "string", "", "\"full-factorial\"", kNone,
       "\"full-factorial\" (every combination of every parameter's values; the first parameter varies slowest), "
       "\"latin-hypercube\" (`samples` cases, each parameter's range cut into `samples` equal-probability strata, "
       "each stratum used once) or \"case-list\" (the rows of `cases_file`)"},
      {"study.doe.samples", "integer", "", "required for latin-hypercube", kNone, "Latin hypercube: cases, 1..10^7"},
      {"study.doe.seed", "integer", "", "required for latin-hypercube", kNone,
       "Latin hypercube: the random seed, 0..2^63 (the same seed gives the same cases on every machine)"},
      {"study.doe.cases_file", "string", "", "required for case-list", kNone,
       "case list: a CSV file (relative to the study's folder) with one column per formulation key path and one "
       "row per case; a cell is a TOML value (`800`, `[4, 6]`, `true`, `\"rule\"`), else taken as a string; an "
       "empty cell leaves the key at the formulation's value"},

      {"study.parameters", "array of tables", "", "required for full-factorial and latin-hypercube", kNone,
       "the parameters varied, one [[study.parameters]] each"},
      {"study.parameters[].key", "string", "", "required", kNone,
       "the formulation key path varied (formulation reference above), e.g. \"design.payload.water_g\"; a number "
       "the built problem can be re-solved with (model/parameters.hpp) is set without rebuilding, any other key "
       "(design.rotors, filters, switches) rebuilds the problem once per distinct set of such values"},
      {"study.parameters[].values", "array", "", "", kNone,
       "the values, each of the key's TOML type (`[[4], [6], [4, 6, 8]]` for design.rotors); with latin-hypercube, "
       "equally likely discrete levels"},
      {"study.parameters[].from", "number", "", "", Range::any(), "full factorial: first value of a range"},
      {"study.parameters[].to", "number", "", "", Range::any(),
       "full factorial: last value (reached when a whole number of steps away)"},
      {"study.parameters[].step", "number", "", "", Range::positive(), "full factorial: step of the range"},
      {"study.parameters[].distribution", "string", "", "", kNone,
       "latin hypercube: \"uniform\" (min, max), \"log-uniform\" (0 < min < max), \"normal\" (mean, sd; min and max "
       "truncate it when given); an integer key's samples are rounded"},
      {"study.parameters[].min", "number", "", "", Range::any(), "distribution: lower end"},
      {"study.parameters[].max", "number", "", "", Range::any(), "distribution: upper end"},
      {"study.parameters[].mean", "number", "", "", Range::any(), "normal distribution: mean"},
      {"study.parameters[].sd", "number", "", "", Range::positive(), "normal distribution: standard deviation"},

      {"study.solver", "table", "", "", kNone, "how each case is solved"},
      {"study.solver.solver", "string", "", "\"bnb\"", kNone,
       "design job: \"bnb\", \"enumerate\" or \"bonmin\" (when built)"},
      {"study.solver.nlp", "string", "", "\"ipopt\" (design), \"none\" (coupled)", kNone,
       "node NLP: \"ipopt\", \"nlopt\" or \"none\" (exact bracketing only)"},
      {"study.solver.active_tolerance", "number", "", "0.001", option_record("batch.active_tolerance").range,
       "design job: a constraint within this share of its limit is reported active"},
      {"study.solver.max_nodes", "integer", "", "10000000", kNone, "design job: node limit per case, 1..10^12"},
      {"study.solver.time_limit_per_case_s", "number", "s", "3600", Range::positive(),
       "design job: wall-clock limit per case (`--time-limit-per-case` replaces it); with worker processes a case "
       "still running at twice the limit (and 5 s more) is stopped and recorded as `limit`"},
      {"study.solver.joint", "boolean", "", "true", kNone, "coupled job: also search the joint optimum"},

      {"study.outputs", "table", "", "", kNone,
       "what each record keeps besides case, inputs, status, message, seconds and provenance"},
      {"study.outputs.keep", "array of strings", "",
       "[\"objective\", \"design\", \"performance\", \"constraints\"] "
       "(design), [\"objective\", \"design\", \"loop\", \"joint\"] (coupled)",
       kNone,
       "groups kept: design job: objective, design, performance, constraints, infeasible_constraints, notes; coupled "
       "job: objective, design, loop, joint; or one field of a group (\"performance.auw_g\")"},
  };
  return k;
}

}  // namespace

std::span<const KeyDoc> study_keys() { return table(); }

const KeyDoc* find_study_key_doc(std::string_view path) {
  for (const auto& k : table()) {
    if (path == k.path) return &k;
  }
  return nullptr;
}

KeyRegistry study_key_registry() {
  return [](std::string_view path) -> std::optional<KeyRule> {
    const KeyDoc* k = find_study_key_doc(path);
    if (!k) return std::nullopt;
    return KeyRule{k->range};
  };
}

std::string study_reference_markdown() {
  return "\n# Batch study reference\n\n"
         "A batch study is its own TOML file (`heliodrone batch STUDY`, formulations/studies/): a base formulation,\n"
         "the formulation keys to vary (by the key paths above) and how to combine them, how to solve each case and\n"
         "what to keep. Unknown keys and bad values are refused before any case runs, with file, line and column;\n"
         "so is a key path the formulation reference does not document, a value the formulation reader would\n"
         "refuse, an empty range or list, and a case list column that names no key.\n" +
         key_table_markdown(table());
}

std::string reference_markdown() {
  return formulation_reference_markdown() + study_reference_markdown() + "\n" + options_reference_markdown();
}

}  // namespace heliodrone::batch
