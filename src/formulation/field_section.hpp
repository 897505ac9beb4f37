#pragma once
// [field] and [path]: the heliostat field and the flight-path scenario.
//
// [field] kind = "heliopod" (default), "radial-stagger" or "file"; each kind reads its own keys
// (docs/guide.md "Heliostat fields" lists them) and refuses the others as unknown. [path] holds
// the simulation's PathParams: scenario, devices, water, times, station, order, charging.

#include <map>
#include <optional>
#include <string>

#include "../core/toml_reader.hpp"
#include "../field/field.hpp"
#include "../field/field_io.hpp"
#include "../fieldsim/path_model.hpp"

namespace heliodrone {

enum class FieldSource { kHeliopod, kRadialStagger, kFile };
const char* to_string(FieldSource s);  // "heliopod", "radial-stagger", "file"

struct FieldSpec {
  FieldSource source = FieldSource::kHeliopod;
  std::string name;  // the plant's name for reports and drawings ([field] name; "":
                     // the reports use the formulation's name)
  HeliopodParams heliopod;
  RadialStaggerParams radial;
  std::string layout_file;      // kFile: resolved against the formulation's folder
  LayoutImportOptions import;   // kFile: format and the mirror area of each position
  std::optional<Point2> tower;  // kFile: tower in the file's coordinates (else the file's, or the origin)
  std::map<std::string, double> type_areas_m2;  // kFile: mirror area per value of the type column
  PathParams path;                              // [path]
};

// Reads [field] and [path] from the root table.
FieldSpec read_field_sections(const TomlTable& root, const std::string& base_dir);

// The field a spec describes: generated, or imported from its layout file (may throw kIo or
// kInvalidInput naming the layout file and line).
Field build_field(const FieldSpec& spec);

}  // namespace heliodrone
