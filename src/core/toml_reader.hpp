#pragma once
// Checked reading of TOML formulation files. Every accessor records the key as known; after
// reading, TomlDocument::finish() refuses any key that nobody asked for (a typo, or a setting
// this version does not have), naming file, line and column.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "error.hpp"
#include "expected.hpp"
#include "range.hpp"

namespace heliodrone {

// What the document's key registry says of a key path (array indices written "[]", names of
// user-named tables "*"): documented or not, and the range its reader must check.
struct KeyRule {
  std::optional<Range> range;  // numbers: the documented range
};
// nullopt when the path is not documented. A reader that asks for an undocumented key, or checks
// a number against another range than the documented one, is a bug (kInternal): so the
// generated reference can never drift from what the reader accepts.
using KeyRegistry = std::function<std::optional<KeyRule>(std::string_view path)>;

// A key the reader fell back to its default for (path and the default, as text).
struct DefaultUsed {
  std::string path;
  std::string value;
};

class TomlDocument;
namespace detail {
// State shared by a document and every view of it, so views stay valid when the document moves.
struct TomlShared {
  std::string file;
  toml::table root;
  struct View {
    const toml::table* table;
    std::string path;  // dotted path from the root, for messages
    std::shared_ptr<std::set<std::string>> used;
  };
  std::vector<View> views;
  // Keys a reader asked about with contains() (valid names that were absent), for suggestions.
  std::map<const toml::table*, std::set<std::string>> asked;
  std::shared_ptr<std::set<std::string>> register_view(const toml::table* table, const std::string& path);
  KeyRegistry registry;
  std::vector<DefaultUsed> defaults;
  std::set<std::string> overridden;                        // key paths set by overrides
  std::vector<std::unique_ptr<toml::table>> empty_tables;  // table_or_empty's stand-ins
};
}  // namespace detail

// A view of one TOML table inside a document.
class TomlTable {
 public:
  // Dotted path of this table from the root ("battery", "" for the root).
  const std::string& path() const { return path_; }
  bool contains(std::string_view key) const;
  // Position of a key's value (or of the table when the key is absent).
  SourcePos pos(std::string_view key) const;

  double number(std::string_view key, Range range = Range::any()) const;
  std::optional<double> optional_number(std::string_view key, Range range = Range::any()) const;
  double number_or(std::string_view key, double fallback, Range range = Range::any()) const;

  long long integer(std::string_view key, long long lo, long long hi) const;
  long long integer_or(std::string_view key, long long fallback, long long lo, long long hi) const;

  bool boolean_or(std::string_view key, bool fallback) const;

  std::string string(std::string_view key) const;
  std::string string_or(std::string_view key, std::string fallback) const;
  // A string that must be one of `allowed`.
  std::string choice_or(std::string_view key, std::string fallback, const std::vector<std::string>& allowed) const;

  std::vector<double> numbers(std::string_view key, Range range = Range::any()) const;
  std::vector<double> numbers_or(std::string_view key, std::vector<double> fallback, Range range = Range::any()) const;
  std::vector<long long> integers_or(std::string_view key, std::vector<long long> fallback, long long lo,
                                     long long hi) const;
  std::vector<std::string> strings_or(std::string_view key, std::vector<std::string> fallback) const;

  // Sub-tables. `table` throws when absent; `optional_table` returns nullopt; `table_or_empty`
  // gives an empty table when absent (so its keys' defaults are read, and recorded, as usual).
  TomlTable table(std::string_view key) const;
  std::optional<TomlTable> optional_table(std::string_view key) const;
  TomlTable table_or_empty(std::string_view key) const;
  // The keys present in this table, in document order (for tables of user-named entries).
  std::vector<std::string> keys() const;
  std::vector<TomlTable> array_of_tables(std::string_view key) const;

  // Marks a key as known without reading it (for keys read by other code paths).
  void mark_known(std::string_view key) const;
  // The raw toml++ node, for code that needs it (nullptr when absent). Marks the key known.
  const toml::node* raw(std::string_view key) const;

  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

 private:
  friend class TomlDocument;
  TomlTable(std::shared_ptr<detail::TomlShared> shared, const toml::table* table, std::string path);
  const toml::node* get(std::string_view key) const;
  std::string key_path(std::string_view key) const;
  double as_number(std::string_view key, const toml::node& node, Range range) const;
  void check_documented(std::string_view key, const Range* range) const;
  void record_default(std::string_view key, std::string value) const;
  SourcePos node_pos(const toml::node& node, std::string_view key) const;

  std::shared_ptr<detail::TomlShared> shared_;
  const toml::table* table_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
};

class TomlDocument {
 public:
  // Parses a file; throws HeliodroneError with the parser's line and column when it is not TOML.
  static TomlDocument load_file(const std::string& path, KeyRegistry registry = {});
  static TomlDocument parse(std::string_view text, const std::string& file, KeyRegistry registry = {});

  // Sets a value by dotted key path before reading, creating tables on the way: `value_text` is
  // a TOML value ("800", "[4, 6]", "\"rule\"", "true"). A message naming the path when the text
  // is not a value or a part of the path is not a table. Errors about an overridden key name it
  // as "(override)" rather than a line of the file.
  Status apply_override(std::string_view path, std::string_view value_text);

  const std::string& file() const { return shared_->file; }
  TomlTable root() const;
  // Throws naming the first key that no accessor read.
  void finish() const;
  // Keys the readers fell back to their defaults for, in reading order.
  const std::vector<DefaultUsed>& defaults() const { return shared_->defaults; }

 private:
  friend class TomlTable;
  TomlDocument() = default;
  std::shared_ptr<detail::TomlShared> shared_;
};

}  // namespace heliodrone
