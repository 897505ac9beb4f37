#include "batch/study.hpp"
#include "core/options.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "batch/doe.hpp"
#include "batch/study_keys.hpp"
#include "core/csv.hpp"
#include "core/toml_reader.hpp"
#include "formulation/reference.hpp"

namespace heliodrone::batch {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

SourcePos pos_of(const std::string& file, const toml::node& node, std::string field) {
  const auto& s = node.source();
  return SourcePos{file, static_cast<int>(s.begin.line), static_cast<int>(s.begin.column), std::move(field)};
}

// A TOML value as JSON (the record's form); tables and dates are refused.
json to_json(const toml::node& node, const std::string& file, const std::string& field) {
  if (auto i = node.as_integer()) return i->get();
  if (auto f = node.as_floating_point()) {
    if (!std::isfinite(f->get())) throw_input_error(pos_of(file, node, field), "a value must be finite");
    return f->get();
  }
  if (auto b = node.as_boolean()) return b->get();
  if (auto s = node.as_string()) return s->get();
  if (auto a = node.as_array()) {
    json out = json::array();
    for (const auto& item : *a) out.push_back(to_json(item, file, field));
    return out;
  }
  throw_input_error(pos_of(file, node, field),
                    "a value must be a number, boolean, string or array (vary a table's keys one by one)");
}

// JSON values of these kinds are also TOML values, written the same way.
std::string to_toml(const json& v) { return v.dump(); }

// 0.30000000000000004 -> 0.3: range steps in decimal, as people write them.
double decimal(double v) {
  const std::string s = fmt::format("{:.12g}", v);
  return std::stod(s);
}

// The formulation keys a job reads; anything else would change nothing, so it is refused.
std::string applicability(const std::string& path, JobKind job) {
  const std::string top = path.substr(0, path.find('.'));
  if (top == "formulation") return "[formulation] names the file; it is not varied (the catalogue: [study] catalog)";
  if (job == JobKind::kDesign) {
    if (top != "design" && top != "physics" && top != "limits" && top != "prices") {
      return fmt::format("[{}] does not enter the design job (it reads [design], [physics], [limits], [prices])", top);
    }
    return "";
  }
  for (const char* own : {"design.objective", "design.payload.water_g", "design.required_flight_time_min"}) {
    if (path == own) return "the coupled job sets it itself (its loop replaces the objective, water and flight time)";
  }
  return "";
}

struct Reader {
  std::string file;
  JobKind job = JobKind::kDesign;

  // The key of a study parameter, checked against the formulation reference.
  StudyKey key_of(const std::string& path, const SourcePos& where) const {
    StudyKey k;
    k.path = path;
    k.where = where;
    if (path.find('[') != std::string::npos) {
      throw_input_error(where, fmt::format("'{}': keys inside arrays of tables cannot be varied", path));
    }
    const KeyDoc* doc = find_key_doc(path);
    if (!doc) throw_input_error(where, fmt::format("'{}' is not a formulation key (see docs/reference.md)", path));
    if (std::string_view(doc->type) == "table" || std::string_view(doc->type) == "array of tables") {
      throw_input_error(where, fmt::format("'{}' is a table; vary one of its keys", path));
    }
    if (auto why = applicability(path, job); !why.empty()) throw_input_error(where, fmt::format("'{}': {}", path, why));
    k.type = doc->type;
    return k;
  }

  // A level, checked against the key's documented type and range where that needs no formulation.
  Level level(const StudyKey& k, json value, const SourcePos& where) const {
    Level l;
    l.where = where;
    const KeyDoc* doc = find_key_doc(k.path);
    if (value.is_number()) {
      const double v = value.get<double>();
      if (k.type == "integer" || k.type == "integer or string") {
        if (v != std::floor(v))
          throw_input_error(where, fmt::format("{} = {}: the key takes a whole number", k.path, v));
        value = static_cast<long long>(v);
      }
      if (doc->range && !doc->range->contains(v)) {
        throw_input_error(where,
                          fmt::format("{} = {} is out of range, must be in {}", k.path, v, doc->range->to_string()));
      }
      l.number = v;
    }
    l.value = std::move(value);
    l.toml = to_toml(l.value);
    return l;
  }
};

void read_values(const Reader& r, const TomlTable& t, StudyKey& k) {
  const toml::node* node = t.raw("values");
  const auto* arr = node->as_array();
  if (!arr) t.fail("values", "expected an array of values");
  if (arr->empty()) t.fail("values", "no values: give at least one");
  std::map<std::string, int> seen;
  for (const auto& item : *arr) {
    const SourcePos where = pos_of(r.file, item, t.path() + ".values");
    Level l = r.level(k, to_json(item, r.file, t.path() + ".values"), where);
    if (seen.count(l.toml)) throw_input_error(where, fmt::format("{} = {} is listed twice", k.path, l.toml));
    seen[l.toml] = 1;
    k.levels.push_back(std::move(l));
  }
}

void read_range(const Reader& r, const TomlTable& t, StudyKey& k) {
  for (const char* need : {"from", "to", "step"}) {
    if (!t.contains(need)) t.fail(need, fmt::format("a range needs from, to and step ({} is missing)", need));
  }
  const double from = t.number("from", Range::any());
  const double to = t.number("to", Range::any());
  const double step = t.number("step", Range::positive());
  if (to < from) t.fail("to", fmt::format("empty range: to = {} is below from = {}", to, from));
  const double count = std::floor((to - from) / step * (1 + 1e-12) + 1e-9) + 1;
  if (count > static_cast<double>(kMaxCases))
    t.fail("step", fmt::format("the range has more than {} values", kMaxCases));
  for (long long i = 0; i < static_cast<long long>(count); ++i) {
    k.levels.push_back(r.level(k, decimal(from + static_cast<double>(i) * step), t.pos(i == 0 ? "from" : "step")));
  }
}

Distribution read_distribution(const TomlTable& t) {
  Distribution d;
  const std::string kind = t.choice_or("distribution", "uniform", {"uniform", "log-uniform", "normal"});
  const double inf = std::numeric_limits<double>::infinity();
  if (kind == "normal") {
    d.kind = Distribution::Kind::kNormal;
    if (!t.contains("mean") || !t.contains("sd")) t.fail("distribution", "normal needs mean and sd");
    d.mean = t.number("mean", Range::any());
    d.sd = t.number("sd", Range::positive());
    d.min = t.optional_number("min", Range::any()).value_or(-inf);
    d.max = t.optional_number("max", Range::any()).value_or(inf);
  } else {
    d.kind = kind == "log-uniform" ? Distribution::Kind::kLogUniform : Distribution::Kind::kUniform;
    if (!t.contains("min") || !t.contains("max")) t.fail("distribution", fmt::format("{} needs min and max", kind));
    d.min = t.number("min", Range::any());
    d.max = t.number("max", Range::any());
    for (const char* other : {"mean", "sd"}) {
      if (t.contains(other)) t.fail(other, fmt::format("{} is for the normal distribution, not {}", other, kind));
    }
  }
  if (auto why = d.validate(); !why.empty()) t.fail("distribution", why);
  return d;
}

// Start columns (1-based) of the cells of one CSV line, quotes honoured.
std::vector<int> cell_columns(const std::string& line) {
  std::vector<int> out{1};
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') quoted = !quoted;
    if (line[i] == ',' && !quoted) out.push_back(static_cast<int>(i) + 2);
  }
  return out;
}

std::string nth_line(const std::string& text, int n) {
  std::istringstream in(text);
  std::string line;
  for (int i = 1; std::getline(in, line); ++i) {
    if (i == n) return line;
  }
  return "";
}

void read_case_list(const Reader& r, Study& s, const TomlTable& doe) {
  const std::string written = doe.string("cases_file");
  s.cases_file = (fs::path(s.file).parent_path() / written).lexically_normal().string();
  std::ifstream in(s.cases_file, std::ios::binary);
  if (!in) {
    throw HeliodroneError(Error{ErrorCode::kIo, "cannot open the case list", SourcePos{s.cases_file, 0, 0, ""}});
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  const CsvTable csv = CsvTable::parse(text, s.cases_file);
  if (csv.header().empty()) doe.fail("cases_file", "the case list has no header row");
  const auto columns = cell_columns(nth_line(text, csv.header_line()));
  for (std::size_t c = 0; c < csv.header().size(); ++c) {
    const SourcePos where{s.cases_file, csv.header_line(), c < columns.size() ? columns[c] : 0, csv.header()[c]};
    for (std::size_t e = 0; e < c; ++e) {
      if (csv.header()[e] == csv.header()[c]) throw_input_error(where, "the column is there twice");
    }
    s.keys.push_back(r.key_of(csv.header()[c], where));
  }
  if (csv.size() == 0) doe.fail("cases_file", "the case list has no cases (rows)");
  if (csv.size() > kMaxCases) doe.fail("cases_file", fmt::format("more than {} cases", kMaxCases));
  std::vector<std::map<std::string, int>> index(s.keys.size());
  for (const auto& row : csv) {
    std::vector<int> levels(s.keys.size(), -1);
    for (std::size_t c = 0; c < s.keys.size(); ++c) {
      auto& k = s.keys[c];
      const std::string& cell = row.raw(k.path);
      if (cell.empty()) continue;
      json value;
      try {
        const toml::table t = toml::parse("v = " + cell);
        value = to_json(*t.get("v"), s.cases_file, k.path);
      } catch (const toml::parse_error&) {
        value = cell;  // not a TOML value: a string
      }
      Level l = r.level(k, std::move(value), row.pos(k.path));
      auto [it, fresh] = index[c].try_emplace(l.toml, static_cast<int>(k.levels.size()));
      if (fresh) k.levels.push_back(std::move(l));
      levels[c] = it->second;
    }
    s.cases.push_back(std::move(levels));
  }
}

Study read(const std::string& text, const std::string& file) {
  auto doc = TomlDocument::parse(text, file, study_key_registry());
  const auto root = doc.root();
  if (!root.contains("study")) {
    throw_input_error(SourcePos{file, 1, 1, "study"},
                      "not a batch study: it has no [study] section (a formulation is run by `heliodrone design`)");
  }
  const auto st = root.table("study");
  Study s;
  s.file = file;
  s.name = st.string_or("name", fs::path(file).stem().string());
  s.description = st.string_or("description", "");
  if (!st.contains("formulation")) st.fail("formulation", "required: the base formulation, relative to this file");
  s.formulation = st.string("formulation");
  const fs::path folder = fs::path(file).parent_path();
  s.formulation_path = (folder / s.formulation).lexically_normal().string();
  if (st.contains("catalog")) s.catalog_dir = (folder / st.string("catalog")).lexically_normal().string();
  Reader r{file};
  r.job = st.choice_or("job", "design", {"design", "coupled"}) == "coupled" ? JobKind::kCoupled : JobKind::kDesign;
  s.job = r.job;

  const auto doe = st.table_or_empty("doe");
  const std::string kind = doe.choice_or("kind", "full-factorial", {"full-factorial", "latin-hypercube", "case-list"});
  s.doe = kind == "latin-hypercube" ? DoeKind::kLatinHypercube
          : kind == "case-list"     ? DoeKind::kCaseList
                                    : DoeKind::kFullFactorial;
  if (s.doe != DoeKind::kLatinHypercube) {
    for (const char* k : {"samples", "seed"}) {
      if (doe.contains(k)) doe.fail(k, fmt::format("{} is for the latin-hypercube design", k));
    }
  }
  if (s.doe != DoeKind::kCaseList && doe.contains("cases_file"))
    doe.fail("cases_file", "cases_file is for the case-list design");

  const auto params = st.array_of_tables("parameters");
  if (s.doe == DoeKind::kCaseList) {
    if (!params.empty()) {
      st.fail("parameters",
              "a case-list design takes its parameters from the case list's columns; remove [[study.parameters]]");
    }
    if (!doe.contains("cases_file")) doe.fail("kind", "the case-list design needs cases_file");
    read_case_list(r, s, doe);
  } else {
    if (params.empty())
      st.fail(st.contains("parameters") ? "parameters" : "doe", "no [[study.parameters]]: give what to vary");
    std::vector<Distribution> dists;
    std::vector<int> discrete;  // per key: 1 when its levels are given values (latin hypercube)
    for (const auto& p : params) {
      if (!p.contains("key")) p.fail("key", "required: the formulation key path to vary");
      StudyKey k = r.key_of(p.string("key"), p.pos("key"));
      for (const auto& other : s.keys) {
        if (other.path == k.path) p.fail("key", fmt::format("'{}' is varied twice", k.path));
      }
      const bool has_values = p.contains("values");
      const bool has_range = p.contains("from") || p.contains("to") || p.contains("step");
      const bool has_dist = p.contains("distribution") || p.contains("min") || p.contains("max") ||
                            p.contains("mean") || p.contains("sd");
      if (has_values + has_range + has_dist != 1) {
        p.fail("key", "give exactly one of: values, a range (from, to, step) or a distribution");
      }
      if (s.doe == DoeKind::kFullFactorial && has_dist) {
        p.fail(p.contains("distribution") ? "distribution" : "key",
               "a distribution is sampled by the latin-hypercube design; a full factorial takes values or a range");
      }
      if (s.doe == DoeKind::kLatinHypercube && has_range) {
        p.fail(p.contains("from") ? "from" : (p.contains("to") ? "to" : "step"),
               "the latin-hypercube design samples a distribution (distribution = \"uniform\", min, max) or values, "
               "not a stepped range");
      }
      if (has_values) read_values(r, p, k);
      if (has_range) read_range(r, p, k);
      dists.push_back(has_dist ? read_distribution(p) : Distribution{});
      discrete.push_back(has_dist ? 0 : 1);
      s.keys.push_back(std::move(k));
    }
    if (s.doe == DoeKind::kFullFactorial) {
      std::vector<int> counts;
      for (const auto& k : s.keys) counts.push_back(static_cast<int>(k.levels.size()));
      try {
        s.cases = full_factorial(counts, kMaxCases);
      } catch (const std::length_error&) {
        st.fail("parameters", fmt::format("the full factorial has more than {} cases", kMaxCases));
      }
    } else {
      if (!doe.contains("samples")) doe.fail("kind", "the latin-hypercube design needs samples (the number of cases)");
      if (!doe.contains("seed")) doe.fail("kind", "the latin-hypercube design needs seed (the cases depend on it)");
      s.samples = doe.integer("samples", 1, static_cast<long long>(kMaxCases));
      s.seed = static_cast<std::uint64_t>(doe.integer("seed", 0, std::numeric_limits<long long>::max()));
      const int n = static_cast<int>(s.samples);
      const auto u = latin_hypercube(n, static_cast<int>(s.keys.size()), s.seed);
      std::vector<std::vector<Level>> sampled(s.keys.size());
      s.cases.assign(static_cast<std::size_t>(n), std::vector<int>(s.keys.size(), 0));
      for (std::size_t k = 0; k < s.keys.size(); ++k) {
        auto& key = s.keys[k];
        const SourcePos where = params[k].pos(discrete[k] ? "values" : "distribution");
        for (int i = 0; i < n; ++i) {
          const double ui = u[static_cast<std::size_t>(i)][k];
          if (discrete[k]) {
            const auto levels = static_cast<int>(key.levels.size());
            s.cases[static_cast<std::size_t>(i)][k] = std::min(levels - 1, static_cast<int>(ui * levels));
          } else {
            double v = dists[k].quantile(ui);
            if (key.type == "integer") v = std::round(v);
            key.levels.push_back(r.level(key, v, where));
            s.cases[static_cast<std::size_t>(i)][k] = i;
          }
        }
      }
    }
  }

  const auto solver = st.table_or_empty("solver");
  auto& so = s.solver;
  const bool design = s.job == JobKind::kDesign;
  if (!design) {
    for (const char* k : {"solver", "active_tolerance", "max_nodes", "time_limit_per_case_s"}) {
      if (solver.contains(k))
        solver.fail(k, fmt::format("{} is for the design job; the coupled job does not take it", k));
    }
  } else if (solver.contains("joint")) {
    solver.fail("joint", "joint is for the coupled job");
  }
  // Each key's choices and range are its option record's (core/options.cpp).
  auto choices = [](std::string_view id) {
    std::vector<std::string> c;
    for (auto v : option_record(id).choices) c.emplace_back(v);
    return c;
  };
  const auto& nodes = option_record("batch.max_nodes").range;
  so.solver = solver.choice_or("solver", so.solver, choices("batch.solver"));
  so.nlp = solver.choice_or("nlp", design ? "ipopt" : "none", choices("batch.nlp"));
  so.active_tolerance =
      solver.number_or("active_tolerance", so.active_tolerance, option_record("batch.active_tolerance").range);
  so.max_nodes =
      solver.integer_or("max_nodes", so.max_nodes, static_cast<long long>(nodes.lo), static_cast<long long>(nodes.hi));
  so.time_limit_per_case_s = solver.number_or("time_limit_per_case_s", so.time_limit_per_case_s,
                                              option_record("batch.time_limit_per_case_s").range);
  so.joint = solver.boolean_or("joint", so.joint);

  const auto outputs = st.table_or_empty("outputs");
  const std::vector<std::string> groups =
      design ? std::vector<std::string>{"objective", "design", "performance", "constraints", "infeasible_constraints",
                                        "notes"}
             : std::vector<std::string>{"objective", "design", "loop", "joint"};
  const std::vector<std::string> defaults =
      design ? std::vector<std::string>{"objective", "design", "performance", "constraints"}
             : std::vector<std::string>{"objective", "design", "loop", "joint"};
  s.keep = outputs.strings_or("keep", defaults);
  for (const auto& k : s.keep) {
    const std::string group = k.substr(0, k.find('.'));
    bool known = false;
    for (const auto& g : groups) known = known || g == group;
    if (!known) {
      std::string list;
      for (const auto& g : groups) list += (list.empty() ? "" : ", ") + g;
      outputs.fail("keep",
                   fmt::format("'{}' is not an output of the {} job; its groups: {}", k, to_string(s.job), list));
    }
  }
  doc.finish();
  return s;
}

}  // namespace

const char* to_string(JobKind k) { return k == JobKind::kCoupled ? "coupled" : "design"; }
const char* to_string(DoeKind k) {
  switch (k) {
    case DoeKind::kFullFactorial:
      return "full-factorial";
    case DoeKind::kLatinHypercube:
      return "latin-hypercube";
    case DoeKind::kCaseList:
      return "case-list";
  }
  return "?";
}

json Study::inputs(std::size_t case_id) const {
  json out = json::object();
  const auto& levels = cases[case_id];
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (levels[k] >= 0) out[keys[k].path] = keys[k].levels[static_cast<std::size_t>(levels[k])].value;
  }
  return out;
}

Expected<Study> parse_study(const std::string& text, const std::string& file) {
  return capture([&] { return read(text, file); });
}

Expected<Study> load_study(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, "cannot open the study file", SourcePos{path, 0, 0, ""}};
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_study(buf.str(), path);
}

}  // namespace heliodrone::batch
