#pragma once
// The sections a job requires of a formulation, and the one table of the messages that refuse a
// formulation without the one its job needs (jobs/opening.hpp checks them when a job opens; the
// library's entry points that take a Formulation check them again).

#include "../core/error.hpp"
#include "../core/expected.hpp"

namespace heliodrone {

struct Formulation;

enum class Section {
  kDesign,  // [design]: the design optimiser, its Pareto fronts and sensitivity
  kField,   // [field] or [path]: the coupled job (and the path job, unless given --field)
  kSweep,   // [sweep]: the thesis's battery sweep
};

// Whether `f` has section `s`.
bool has_section(const Formulation& f, Section s);
// The refusal of `f` for lacking `s` (kInvalidInput, at the formulation file).
Error missing_section(const Formulation& f, Section s);
// Success when `f` has `s`, else missing_section.
Status require_section(const Formulation& f, Section s);

}  // namespace heliodrone
