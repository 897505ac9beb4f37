#include "core/toml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace heliodrone {
namespace {

SourcePos pos_of(const std::string& file, const toml::node& node, std::string field) {
  const auto& src = node.source();
  return SourcePos{file, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column), std::move(field)};
}

const char* type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

std::string fmt_number(double v) { return fmt::format("{}", v); }

// "a.b[3].c" -> "a.b[].c": the registry documents arrays of tables once.
std::string normalise_path(std::string_view path) {
  std::string out;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '[') {
      out += "[]";
      while (i < path.size() && path[i] != ']') ++i;
    } else {
      out += path[i];
    }
  }
  return out;
}

}  // namespace

TomlDocument TomlDocument::load_file(const std::string& path, KeyRegistry registry) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw HeliodroneError(Error{ErrorCode::kIo, "cannot open file", SourcePos{path, 0, 0, ""}});
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path, std::move(registry));
}

TomlDocument TomlDocument::parse(std::string_view text, const std::string& file, KeyRegistry registry) {
  TomlDocument doc;
  doc.shared_ = std::make_shared<detail::TomlShared>();
  doc.shared_->file = file;
  doc.shared_->registry = std::move(registry);
  try {
    doc.shared_->root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw_input_error(SourcePos{file, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column), ""},
                      fmt::format("not valid TOML: {}", e.description()));
  }
  return doc;
}

std::shared_ptr<std::set<std::string>> detail::TomlShared::register_view(const toml::table* table,
                                                                         const std::string& path) {
  for (auto& view : views) {
    if (view.table == table) return view.used;
  }
  auto used = std::make_shared<std::set<std::string>>();
  views.push_back(View{table, path, used});
  return used;
}

TomlTable TomlDocument::root() const { return TomlTable(shared_, &shared_->root, ""); }

Status TomlDocument::apply_override(std::string_view path, std::string_view value_text) {
  const SourcePos where{"(override)", 0, 0, std::string(path)};
  toml::table parsed;
  try {
    parsed = toml::parse(std::string("v = ") + std::string(value_text));
  } catch (const toml::parse_error& e) {
    // A bare word (`--set physics.propulsion=data`) is the string a shell user means; TOML
    // would want it quoted, which the shell then needs quoted again.
    const bool bare_word = !value_text.empty() && std::isalpha(static_cast<unsigned char>(value_text[0])) &&
                           std::all_of(value_text.begin(), value_text.end(), [](char c) {
                             return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
                           });
    if (!bare_word) {
      return Error{ErrorCode::kInvalidInput, fmt::format("'{}' is not a TOML value: {}", value_text, e.description()),
                   where};
    }
    parsed.insert("v", std::string(value_text));
  }
  toml::table* table = &shared_->root;
  std::string_view rest = path;
  if (rest.empty()) return Error{ErrorCode::kInvalidInput, "empty key path", where};
  for (;;) {
    const auto dot = rest.find('.');
    const std::string key(rest.substr(0, dot));
    if (key.empty()) return Error{ErrorCode::kInvalidInput, "a key path has an empty part", where};
    if (dot == std::string_view::npos) {
      table->insert_or_assign(key, *parsed.get("v"));
      break;
    }
    toml::node* next = table->get(key);
    if (!next) {
      table->insert(key, toml::table{});
      next = table->get(key);
    }
    if (!next->is_table()) {
      return Error{ErrorCode::kInvalidInput, fmt::format("'{}' is not a table, so it has no keys", key), where};
    }
    table = next->as_table();
    rest = rest.substr(dot + 1);
  }
  shared_->overridden.insert(std::string(path));
  return {};
}

namespace {

// Levenshtein distance (insertions, deletions, substitutions), for "did you mean".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

void TomlDocument::finish() const {
  for (const auto& view : shared_->views) {
    for (const auto& [key, node] : *view.table) {
      std::string k(key.str());
      if (!view.used->count(k)) {
        const std::string path = view.path.empty() ? k : view.path + "." + k;
        // The nearest key this table's reader knows, when it is near enough to be a slip.
        std::string message = "unknown key";
        // Near enough: at most a third of its letters (at least one) changed, and not all of them.
        std::size_t best = std::min(std::max<std::size_t>(1, k.size() / 3), k.size() - 1) + 1;
        std::string nearest;
        auto consider = [&](const std::set<std::string>& keys) {
          for (const auto& known : keys) {
            const std::size_t d = edit_distance(k, known);
            if (d < best) {
              best = d;
              nearest = known;
            }
          }
        };
        consider(*view.used);
        if (auto it = shared_->asked.find(view.table); it != shared_->asked.end()) consider(it->second);
        if (!nearest.empty()) message += fmt::format(" (did you mean '{}'?)", nearest);
        throw_input_error(
            shared_->overridden.count(path) ? SourcePos{"(override)", 0, 0, path} : pos_of(shared_->file, node, path),
            message);
      }
    }
  }
}

TomlTable::TomlTable(std::shared_ptr<detail::TomlShared> shared, const toml::table* table, std::string path)
    : shared_(std::move(shared)), table_(table), path_(std::move(path)), used_(shared_->register_view(table, path_)) {}

std::string TomlTable::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::node* TomlTable::get(std::string_view key) const {
  used_->insert(std::string(key));
  check_documented(key, nullptr);
  return table_->get(key);
}

void TomlTable::check_documented(std::string_view key, const Range* range) const {
  if (!shared_->registry) return;
  const std::string path = normalise_path(key_path(key));
  const auto rule = shared_->registry(path);
  if (!rule) {
    throw HeliodroneError(Error{
        ErrorCode::kInternal, fmt::format("the reader asked for '{}', which the key reference does not document", path),
        SourcePos{shared_->file, 0, 0, path}});
  }
  if (range && rule->range && !(*rule->range == *range)) {
    throw HeliodroneError(Error{ErrorCode::kInternal,
                                fmt::format("'{}' is checked against {} but documented as {}", path, range->to_string(),
                                            rule->range->to_string()),
                                SourcePos{shared_->file, 0, 0, path}});
  }
}

void TomlTable::record_default(std::string_view key, std::string value) const {
  shared_->defaults.push_back(DefaultUsed{key_path(key), std::move(value)});
}

SourcePos TomlTable::node_pos(const toml::node& node, std::string_view key) const {
  const std::string path = key_path(key);
  if (shared_->overridden.count(path)) return SourcePos{"(override)", 0, 0, path};
  return pos_of(shared_->file, node, path);
}

bool TomlTable::contains(std::string_view key) const {
  shared_->asked[table_].insert(std::string(key));
  return table_->contains(key);
}

SourcePos TomlTable::pos(std::string_view key) const {
  if (const auto* node = table_->get(key)) return node_pos(*node, key);
  if (shared_->overridden.count(path_)) return SourcePos{"(override)", 0, 0, key_path(key)};
  return pos_of(shared_->file, *table_, key_path(key));
}

void TomlTable::fail(std::string_view key, const std::string& message) const { throw_input_error(pos(key), message); }

void TomlTable::mark_known(std::string_view key) const { used_->insert(std::string(key)); }

const toml::node* TomlTable::raw(std::string_view key) const { return get(key); }

double TomlTable::as_number(std::string_view key, const toml::node& node, Range range) const {
  check_documented(key, &range);
  double v = 0;
  if (auto i = node.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (auto f = node.as_floating_point()) {
    v = f->get();
  } else {
    throw_input_error(node_pos(node, key), fmt::format("expected a number, found {}", type_name(node)));
  }
  if (!std::isfinite(v)) {
    throw_input_error(node_pos(node, key), fmt::format("{} is not a finite number", v));
  }
  if (!range.contains(v)) {
    throw_input_error(node_pos(node, key),
                      fmt::format("{} is out of range, must be in {}", fmt_number(v), range.to_string()));
  }
  return v;
}

double TomlTable::number(std::string_view key, Range range) const {
  const auto* node = get(key);
  if (!node) fail(key, "missing required key");
  return as_number(key, *node, range);
}

std::optional<double> TomlTable::optional_number(std::string_view key, Range range) const {
  const auto* node = get(key);
  if (!node) return std::nullopt;
  return as_number(key, *node, range);
}

double TomlTable::number_or(std::string_view key, double fallback, Range range) const {
  auto v = optional_number(key, range);
  if (!v) {
    check_documented(key, &range);
    record_default(key, fmt_number(fallback));
  }
  return v ? *v : fallback;
}

long long TomlTable::integer(std::string_view key, long long lo, long long hi) const {
  const auto* node = get(key);
  if (!node) fail(key, "missing required key");
  auto i = node->as_integer();
  if (!i) fail(key, fmt::format("expected an integer, found {}", type_name(*node)));
  long long v = i->get();
  if (v < lo || v > hi) fail(key, fmt::format("{} is out of range, must be in [{}, {}]", v, lo, hi));
  return v;
}

long long TomlTable::integer_or(std::string_view key, long long fallback, long long lo, long long hi) const {
  if (!table_->contains(key)) {
    mark_known(key);
    check_documented(key, nullptr);
    record_default(key, fmt::format("{}", fallback));
    return fallback;
  }
  return integer(key, lo, hi);
}

bool TomlTable::boolean_or(std::string_view key, bool fallback) const {
  const auto* node = get(key);
  if (!node) {
    record_default(key, fallback ? "true" : "false");
    return fallback;
  }
  auto b = node->as_boolean();
  if (!b) fail(key, fmt::format("expected true or false, found {}", type_name(*node)));
  return b->get();
}

std::string TomlTable::string(std::string_view key) const {
  const auto* node = get(key);
  if (!node) fail(key, "missing required key");
  auto s = node->as_string();
  if (!s) fail(key, fmt::format("expected a string, found {}", type_name(*node)));
  return s->get();
}

std::string TomlTable::string_or(std::string_view key, std::string fallback) const {
  if (!table_->contains(key)) {
    mark_known(key);
    check_documented(key, nullptr);
    record_default(key, fmt::format("\"{}\"", fallback));
    return fallback;
  }
  return string(key);
}

std::string TomlTable::choice_or(std::string_view key, std::string fallback,
                                 const std::vector<std::string>& allowed) const {
  std::string v = string_or(key, std::move(fallback));
  for (const auto& a : allowed) {
    if (a == v) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, fmt::format("'{}' is not one of: {}", v, list));
}

std::vector<double> TomlTable::numbers(std::string_view key, Range range) const {
  const auto* node = get(key);
  if (!node) fail(key, "missing required key");
  const auto* arr = node->as_array();
  if (!arr) fail(key, fmt::format("expected an array of numbers, found {}", type_name(*node)));
  std::vector<double> out;
  for (const auto& item : *arr) out.push_back(as_number(key, item, range));
  return out;
}

std::vector<double> TomlTable::numbers_or(std::string_view key, std::vector<double> fallback, Range range) const {
  if (!table_->contains(key)) {
    mark_known(key);
    check_documented(key, &range);
    record_default(key, fmt::format("[{}]", fmt::join(fallback, ", ")));
    return fallback;
  }
  return numbers(key, range);
}

std::vector<long long> TomlTable::integers_or(std::string_view key, std::vector<long long> fallback, long long lo,
                                              long long hi) const {
  const auto* node = get(key);
  if (!node) {
    record_default(key, fmt::format("[{}]", fmt::join(fallback, ", ")));
    return fallback;
  }
  const auto* arr = node->as_array();
  if (!arr) fail(key, fmt::format("expected an array of integers, found {}", type_name(*node)));
  std::vector<long long> out;
  for (const auto& item : *arr) {
    auto i = item.as_integer();
    if (!i) {
      throw_input_error(node_pos(item, key), fmt::format("expected an integer, found {}", type_name(item)));
    }
    if (i->get() < lo || i->get() > hi) {
      throw_input_error(node_pos(item, key), fmt::format("{} is out of range, must be in [{}, {}]", i->get(), lo, hi));
    }
    out.push_back(i->get());
  }
  return out;
}

std::vector<std::string> TomlTable::strings_or(std::string_view key, std::vector<std::string> fallback) const {
  const auto* node = get(key);
  if (!node) {
    std::vector<std::string> quoted;
    for (const auto& f : fallback) quoted.push_back("\"" + f + "\"");
    record_default(key, fmt::format("[{}]", fmt::join(quoted, ", ")));
    return fallback;
  }
  const auto* arr = node->as_array();
  if (!arr) fail(key, fmt::format("expected an array of strings, found {}", type_name(*node)));
  std::vector<std::string> out;
  for (const auto& item : *arr) {
    auto s = item.as_string();
    if (!s) {
      throw_input_error(node_pos(item, key), fmt::format("expected a string, found {}", type_name(item)));
    }
    out.push_back(s->get());
  }
  return out;
}

TomlTable TomlTable::table(std::string_view key) const {
  auto t = optional_table(key);
  if (!t) fail(key, "missing required table");
  return *t;
}

TomlTable TomlTable::table_or_empty(std::string_view key) const {
  if (auto t = optional_table(key)) return *t;
  shared_->empty_tables.push_back(std::make_unique<toml::table>());
  return TomlTable(shared_, shared_->empty_tables.back().get(), key_path(key));
}

std::vector<std::string> TomlTable::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : *table_) {
    (void)v;
    out.emplace_back(k.str());
  }
  return out;
}

std::optional<TomlTable> TomlTable::optional_table(std::string_view key) const {
  const auto* node = get(key);
  if (!node) return std::nullopt;
  const auto* t = node->as_table();
  if (!t) fail(key, fmt::format("expected a table, found {}", type_name(*node)));
  return TomlTable(shared_, t, key_path(key));
}

std::vector<TomlTable> TomlTable::array_of_tables(std::string_view key) const {
  const auto* node = get(key);
  if (!node) return {};
  const auto* arr = node->as_array();
  if (!arr) fail(key, fmt::format("expected an array of tables, found {}", type_name(*node)));
  std::vector<TomlTable> out;
  std::size_t i = 0;
  for (const auto& item : *arr) {
    const auto* t = item.as_table();
    if (!t) {
      throw_input_error(node_pos(item, key), fmt::format("expected a table, found {}", type_name(item)));
    }
    out.push_back(TomlTable(shared_, t, fmt::format("{}[{}]", key_path(key), i++)));
  }
  return out;
}

}  // namespace heliodrone
