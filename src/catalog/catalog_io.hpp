#pragma once
// Loading a catalogue folder (catalog/*.csv). All or nothing: any bad row refuses the whole
// catalogue with file, line, column and field; nothing partially loaded is returned.

#include <string>

#include <heliodrone/export.hpp>

#include "../core/expected.hpp"
#include "catalog.hpp"

namespace heliodrone {

class OutputFiles;

// Loads motors.csv, propellers.csv, combinations.csv, combination_points.csv, batteries.csv
// and escs.csv from `directory` (file layout in catalog/README.md). Points come back sorted by
// throttle. Refuses (kInvalidInput, or kIo for an unreadable file) any missing or unknown
// column, non-number, NaN or infinity, non-positive mass/capacity/voltage/diameter, duplicated
// id, reference to an unknown motor, propeller or combination, combination with fewer than two
// points or thrust/power not increasing with throttle, and cell counts out of range.
HELIODRONE_EXPORT Expected<Catalog> load_catalog(const std::string& directory);
// The same for a formulation's catalogue: `chosen_by` says where the folder came from (e.g.
// "default (the formulation's folder/../catalog)"), so a missing folder is refused naming it and
// the ways to give another.
HELIODRONE_EXPORT Expected<Catalog> load_catalog(const std::string& directory, const std::string& chosen_by);

// The same rules on a catalogue built in memory (e.g. a synthetic one). Errors name the table,
// the 1-based item number (as `line`, column 0) and the field; points are sorted first, so
// the argument is taken by value and returned on success.
HELIODRONE_EXPORT Expected<Catalog> validate_catalog(Catalog catalog);

// Writes the six CSV files of `catalog` into `directory` (created if missing) in the format
// load_catalog reads; numbers are written with enough digits to read back exactly. All six
// appear, or none (kIo; an interrupted run leaves nothing: core/output_files.hpp).
HELIODRONE_EXPORT Status write_catalog(const Catalog& catalog, const std::string& directory);
// The same into `out`, which the caller commits. stage_catalog reserves the six files first, so
// a folder that cannot be written is refused before the catalogue is made (throws kIo).
HELIODRONE_EXPORT void stage_catalog(const std::string& directory, OutputFiles& out);
HELIODRONE_EXPORT void write_catalog(const Catalog& catalog, const std::string& directory, OutputFiles& out);

// Cell counts accepted anywhere in a catalogue.
inline constexpr int kMinCatalogCells = 1;
inline constexpr int kMaxCatalogCells = 24;

}  // namespace heliodrone
