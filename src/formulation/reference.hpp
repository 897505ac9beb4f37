#pragma once
// The formulation reference: every section and key a formulation may hold, with its type, unit,
// default, allowed range and meaning. This one table is what the readers are held to (the
// document's key registry: a reader that asks for an undocumented key, or checks a number
// against another range than the documented one, fails as a bug) and what the generated
// reference (docs/reference.md, `heliodrone reference`) prints.
//
// Paths are dotted from the root; "[]" marks an array of tables, "*" a table of user-named
// tables (design.batteries.lines.NAME).

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "../core/range.hpp"
#include "../core/toml_reader.hpp"

namespace heliodrone {

struct KeyDoc {
  const char* path;
  const char* type;            // "table", "number", "integer", "boolean", "string", "array of numbers", ...
  const char* unit;            // "" when none
  const char* default_value;   // as the reader states it; "required", or "" when absent means "not set"
  std::optional<Range> range;  // numbers: what the reader accepts
  const char* meaning;
};

std::span<const KeyDoc> formulation_keys();
// The entry documenting a (normalised) path, or nullptr.
const KeyDoc* find_key_doc(std::string_view path);
// The registry the formulation reader runs under.
KeyRegistry formulation_key_registry();
// The reference as Markdown (docs/reference.md is this text; a test holds them equal).
std::string formulation_reference_markdown();
// A key table as Markdown: one "## [section]" table per top-level section, in table order
// (the formulation's above; the batch study file's, src/batch/study_keys.cpp, the same way).
std::string key_table_markdown(std::span<const KeyDoc> keys);

}  // namespace heliodrone
