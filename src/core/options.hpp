#pragma once
// The solver and study options, one record each, in the manner of HiGHS's option records
// (highs/lp_data/HighsOptions.h): a name, a type, the allowed range or choices, the default and
// what it does. Every place that takes an option reads it from here: the library's
// Options::validate(), the command line's flags and their help, a batch study's [solver] keys,
// the Python module's keywords and the generated reference (docs/reference.md). The formulation's
// own keys have their table in formulation/reference.cpp.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <heliodrone/export.hpp>

#include "range.hpp"

namespace heliodrone {

enum class OptionType { kInteger, kReal, kChoice };

struct HELIODRONE_EXPORT OptionRecord {
  std::string_view id;    // "design.nlp": the job it belongs to and its name
  std::string_view flag;  // "--nlp" on that job's command ("" when the command line has none)
  OptionType type = OptionType::kReal;
  Range range;  // kInteger, kReal
  // kChoice: the values accepted; one ending in '*' accepts any value with that prefix
  // ("nlopt-*": an NLopt algorithm by name).
  std::vector<std::string_view> choices;
  std::string_view default_text;  // as a user would write it
  std::string_view doc;

  std::string_view name() const;     // the part after the job: "nlp"
  std::string allowed_text() const;  // "[0, 1)", "ipopt, nlopt or none"
  // The help text of its flag: the doc (then `more`) and the default.
  std::string help(const std::string& more = "") const;
};

HELIODRONE_EXPORT std::span<const OptionRecord> option_records();
// The record of `id`; an unknown id is a bug (std::logic_error).
HELIODRONE_EXPORT const OptionRecord& option_record(std::string_view id);

// "" when the value is allowed, else "NAME = VALUE: must be ..." (the message every taker gives).
HELIODRONE_EXPORT std::string check_option(std::string_view id, double value);
HELIODRONE_EXPORT std::string check_option(std::string_view id, std::string_view value);

// The reference of every option, by job (the end of docs/reference.md, which a test holds equal).
HELIODRONE_EXPORT std::string options_reference_markdown();

// Names of an enumeration's values, in one table per enumeration (Ceres' StringTo.../...ToString):
// to_string and from_string both read it.
template <class E>
struct HELIODRONE_EXPORT EnumName {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
constexpr std::string_view enum_to_string(const EnumName<E> (&table)[N], E value) {
  for (const auto& e : table) {
    if (e.value == value) return e.name;
  }
  return "?";
}

template <class E, std::size_t N>
constexpr bool enum_from_string(const EnumName<E> (&table)[N], std::string_view name, E& out) {
  for (const auto& e : table) {
    if (e.name == name) {
      out = e.value;
      return true;
    }
  }
  return false;
}

}  // namespace heliodrone
