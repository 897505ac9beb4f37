#pragma once
// Import and export of heliostat layouts (the I/O edge of src/field).
//
// Formats:
//  - csv: a header row naming columns id, x, y (required) and z, area_m2, type, pod, row
//    (optional); metres. A comment line "# tower,X,Y" moves the tower from the origin.
//  - solarpilot: SolarPILOT's layout export, two header lines (names, units) then rows of 14
//    fields (template, in layout, enabled, x, y, z, focus x, y, cant i, j, k, aim x, y, z) or of
//    12 (the older export, without the two flags), NULL for unset cells; also the API's 4-field
//    rows (template, x, y, z) without header. Rows with "in layout" = 0 are skipped.
//  - sam: SAM's helio_positions matrix, two fields x, y per row, no header.
// Lines end at LF, CRLF or a lone CR. A bad file (missing column, wrong field count, NaN or text
// where a number belongs, a coordinate beyond +-kMaxCoordinateM, an elevation beyond
// +-kMaxElevationM, an area outside (0, kMaxMirrorAreaM2], more than kMaxHeliostats rows,
// duplicate id, duplicate position) is refused with a HeliodroneError naming file, line and column.

#include <string>
#include <string_view>

#include "field.hpp"

namespace heliodrone {

enum class LayoutFormat { kAuto, kCsv, kSolarPilot, kSam };
const char* to_string(LayoutFormat f);
// "auto", "csv", "solarpilot", "sam"; throws kInvalidInput otherwise.
LayoutFormat layout_format_from_string(std::string_view text);

inline constexpr double kMinDuplicateToleranceM = 1e-6;

struct LayoutImportOptions {
  LayoutFormat format = LayoutFormat::kAuto;
  double mirror_area_m2 = 2.23;         // for rows without area_m2; (0, kMaxMirrorAreaM2]
  double duplicate_tolerance_m = 1e-3;  // two heliostats closer than this are one position twice;
                                        // [kMinDuplicateToleranceM, 10]
};

// Parses layout text; `file` names it in messages.
Field parse_layout(std::string_view text, const std::string& file, const LayoutImportOptions& options = {});
// Reads a layout file (kIo when it cannot be opened).
Field read_layout_file(const std::string& path, const LayoutImportOptions& options = {});
// The format auto-detection would pick for this text.
LayoutFormat detect_layout_format(std::string_view text);

// Writes a field as csv (id,x,y,z,area_m2,pod,row), with a "# tower" line when the tower is not
// at the origin. parse_layout reads it back to the same field.
std::string write_layout_csv(const Field& field);

}  // namespace heliodrone
