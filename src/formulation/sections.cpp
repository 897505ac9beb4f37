#include "formulation/sections.hpp"

#include "formulation/formulation.hpp"

namespace heliodrone {
namespace {

struct SectionRow {
  Section section;
  const char* field;    // SourcePos field of the refusal
  const char* message;  // the refusal
};

// Each message is written here only.
constexpr SectionRow kSections[] = {
    {Section::kDesign, "design", "the formulation has no [design] section (the design job needs one)"},
    {Section::kField, "", "the formulation has no [field] or [path] section (the coupled job needs them)"},
    {Section::kSweep, "", "the formulation has no [sweep] section (the sweep job needs one)"},
};

const SectionRow& row(Section s) {
  for (const auto& r : kSections) {
    if (r.section == s) return r;
  }
  return kSections[0];
}

}  // namespace

bool has_section(const Formulation& f, Section s) {
  switch (s) {
    case Section::kDesign:
      return f.design.has_value();
    case Section::kField:
      return f.field.has_value();
    case Section::kSweep:
      return f.sweep.has_value();
  }
  return false;
}

Error missing_section(const Formulation& f, Section s) {
  const SectionRow& r = row(s);
  return Error{ErrorCode::kInvalidInput, r.message, SourcePos{f.file, 0, 0, r.field}};
}

Status require_section(const Formulation& f, Section s) {
  if (has_section(f, s)) return Status::success();
  return missing_section(f, s);
}

}  // namespace heliodrone
