#pragma once
// A batch study: a base formulation, the formulation keys varied (by key path) and the design of
// experiments that makes cases of them, how each case is solved and what its record keeps. The
// study file's keys are in study_keys.cpp (docs/reference.md, "Batch study reference").
//
// Reading checks everything that needs no formulation: the file's keys and types, every key path
// against the formulation reference, ranges, distributions, the case list's columns, numbers
// against their key's documented range. What needs the formulation (a value its reader would
// refuse) is checked by CaseRunner::create, also before any case runs.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../core/error.hpp"
#include "../core/expected.hpp"

namespace heliodrone::batch {

enum class JobKind { kDesign, kCoupled };
enum class DoeKind { kFullFactorial, kLatinHypercube, kCaseList };
const char* to_string(JobKind k);
const char* to_string(DoeKind k);

// One value a varied key takes.
struct Level {
  nlohmann::ordered_json value;  // as the records show it
  std::string toml;              // as a formulation override (TOML value text)
  std::optional<double> number;  // when the value is a number
  SourcePos where;               // where the study (or its case list) states it
};

struct StudyKey {
  std::string path;  // formulation key path
  std::string type;  // its type in the formulation reference
  SourcePos where;   // the `key` value, or the case list's header cell
  std::vector<Level> levels;
};

struct SolverSettings {
  std::string solver = "bnb";
  std::string nlp;  // "": the job's default (ipopt for design, none for coupled)
  double active_tolerance = 1e-3;
  long long max_nodes = 10'000'000;
  double time_limit_per_case_s = 3600;
  bool joint = true;
};

inline constexpr std::size_t kMaxCases = 10'000'000;

struct Study {
  std::string file;  // as given
  std::string name, description;
  std::string formulation;       // as written in the study
  std::string formulation_path;  // resolved against the study's folder
  std::string catalog_dir;       // resolved; "" when the formulation's
  JobKind job = JobKind::kDesign;
  DoeKind doe = DoeKind::kFullFactorial;
  long long samples = 0;
  std::uint64_t seed = 0;
  std::string cases_file;  // resolved; "" without a case list
  std::vector<StudyKey> keys;
  // Per case (the case id is the index), the level of each key; -1 leaves the key at the
  // formulation's value (an empty cell of a case list).
  std::vector<std::vector<int>> cases;
  SolverSettings solver;
  std::vector<std::string> keep;  // record groups (or group.field) kept

  std::size_t size() const { return cases.size(); }
  // {"key.path": value, ...} of one case, in key order.
  nlohmann::ordered_json inputs(std::size_t case_id) const;
};

// Reads and checks a study file. Errors are kInvalidInput with file:line:column (the study's or
// its case list's), kIo when a file cannot be read.
Expected<Study> load_study(const std::string& path);
// Same from text; `file` names it and its folder resolves relative paths.
Expected<Study> parse_study(const std::string& text, const std::string& file);

}  // namespace heliodrone::batch
