#include "jobs/opening.hpp"

#include "catalog/catalog_io.hpp"

namespace heliodrone::jobs {

Status check_section(const Formulation& f, Needs::Requires section) {
  switch (section) {
    case Needs::Requires::kNothing:
      return Status::success();
    case Needs::Requires::kDesign:
      return require_section(f, Section::kDesign);
    case Needs::Requires::kField:
      return require_section(f, Section::kField);
    case Needs::Requires::kSweep:
      return require_section(f, Section::kSweep);
    case Needs::Requires::kDesignOrField:
      return f.field ? Status::success() : require_section(f, Section::kDesign);
  }
  return Status::success();
}

Expected<Formulation> open_formulation(const std::string& formulation_path, const std::vector<Override>& overrides,
                                       const std::string& catalog_dir, Needs::Requires section,
                                       const std::string& given_by) {
  auto f = load_formulation(formulation_path, overrides);
  if (!f) return f.error();
  if (!catalog_dir.empty()) {
    f->catalog_dir = catalog_dir;
    f->catalog_source = given_by;
  }
  if (auto s = check_section(*f, section); !s) return s.error();
  return f;
}

bool uses_catalog(const Formulation& f, CatalogUse use, bool given) {
  switch (use) {
    case CatalogUse::kNever:
      return false;
    case CatalogUse::kAlways:
      return true;
    case CatalogUse::kIfNeeded:
      return !f.field || f.coupled.value_or(CoupledSpec{}).sizing == CoupledSizing::kDesign || f.needs_catalog();
    case CatalogUse::kIfNamed:
      return given || f.needs_catalog();
  }
  return true;
}

Expected<std::optional<Catalog>> open_catalog(const Formulation& f, CatalogUse use, bool given) {
  if (!uses_catalog(f, use, given)) return std::optional<Catalog>();
  auto c = load_catalog(f.catalog_dir, f.catalog_source);
  if (!c) return c.error();
  return std::optional<Catalog>(std::move(*c));
}

Expected<Opened> open_job(const std::string& formulation_path, const std::vector<Override>& overrides,
                          const std::string& catalog_dir, Needs needs, const std::string& given_by) {
  return guarded([&]() -> Expected<Opened> {
    auto f = open_formulation(formulation_path, overrides, catalog_dir, needs.section, given_by);
    if (!f) return f.error();
    Opened opened;
    opened.catalog_given = !catalog_dir.empty();
    auto c = open_catalog(*f, needs.catalog, opened.catalog_given);
    if (!c) return c.error();
    opened.formulation = std::move(*f);
    opened.catalog = std::move(*c);
    return opened;
  });
}

}  // namespace heliodrone::jobs
