#pragma once
// Opening a job: the formulation read with its overrides, the catalogue folder chosen (one given
// by the caller, e.g. --catalog, else the formulation's catalog_dir), the section the job needs
// checked, and the catalogue loaded when the job uses one. Every entry point that starts from a
// formulation file (the CLI commands, run_design/run_pareto/run_coupled, batch, Python) opens
// through here, so the choice and its report (catalog_dir, catalog_source) are made once.
//
//   auto opened = jobs::open_job("f.toml", overrides, "", {jobs::Needs::Requires::kDesign, jobs::CatalogUse::kAlways});
//   if (!opened) return opened.error();
//   auto job = jobs::DesignJob::create(opened->formulation, *opened->catalog);
//
// A caller with checks of its own between the two steps calls open_formulation, then open_catalog.

#include <optional>
#include <string>
#include <vector>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../formulation/formulation.hpp"
#include "../formulation/sections.hpp"

namespace heliodrone::jobs {

// Whether the job loads the catalogue.
enum class CatalogUse {
  kNever,   // the path job
  kAlways,  // the design job and sensitivity
  // The one the formulation's job needs: with [field]/[path] (the coupled job) when [coupled]
  // sizing = "design" or the drone or sweep names catalogue parts; without, always (a design).
  kIfNeeded,
  // When the drone or sweep names catalogue parts, or the caller gave a folder (the sweep job).
  kIfNamed,
};

// What a job needs of what it opens.
struct Needs {
  // The section a formulation without is refused; kDesignOrField: [design] unless [field]/[path]
  // make it the coupled job.
  enum class Requires { kNothing, kDesign, kField, kSweep, kDesignOrField };
  Requires section = Requires::kNothing;
  CatalogUse catalog = CatalogUse::kAlways;
};

struct Opened {
  // catalog_dir and catalog_source say which catalogue folder was chosen and why.
  Formulation formulation;
  std::optional<Catalog> catalog;  // when the job uses one
  bool catalog_given = false;      // the caller gave the folder

  const Catalog* catalog_or_null() const { return catalog ? &*catalog : nullptr; }
  const std::string& catalog_dir() const { return formulation.catalog_dir; }
  const std::string& catalog_source() const { return formulation.catalog_source; }
};

// Checks `f` has what `section` requires.
Status check_section(const Formulation& f, Needs::Requires section);

// Reads the formulation with `overrides`, puts `catalog_dir` (when not empty) in place of the
// formulation's folder, its source `given_by`, and checks the section.
Expected<Formulation> open_formulation(const std::string& formulation_path, const std::vector<Override>& overrides,
                                       const std::string& catalog_dir, Needs::Requires section,
                                       const std::string& given_by = "--catalog");

// Whether a job opened with `use` loads the catalogue for `f` (`given`: the caller gave the folder).
bool uses_catalog(const Formulation& f, CatalogUse use, bool given = false);

// The catalogue of `f` (its catalog_dir, refused naming catalog_source when missing) when `use`
// says the job loads it, else nullopt.
Expected<std::optional<Catalog>> open_catalog(const Formulation& f, CatalogUse use, bool given = false);

// Both steps.
Expected<Opened> open_job(const std::string& formulation_path, const std::vector<Override>& overrides,
                          const std::string& catalog_dir, Needs needs, const std::string& given_by = "--catalog");

}  // namespace heliodrone::jobs
