#include "field/field_io.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <fmt/format.h>

#include "core/csv.hpp"
#include "core/error.hpp"

namespace heliodrone {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

struct Line {
  int number = 0;
  std::string_view text;
};

// Lines of a text without the BOM, line ends and blank lines; comment lines ('#') are kept so
// the caller can read directives from them. A line ends at LF, CRLF or a lone CR (classic Mac
// OS files, and some spreadsheet exports).
std::vector<Line> split_lines(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<Line> lines;
  int number = 0;
  std::size_t i = 0;
  while (i <= text.size()) {
    std::size_t eol = text.find_first_of("\r\n", i);
    if (eol == std::string_view::npos) eol = text.size();
    ++number;
    auto t = trim(text.substr(i, eol - i));
    if (!t.empty()) lines.push_back({number, t});
    if (eol == text.size()) break;
    i = eol + (text[eol] == '\r' && eol + 1 < text.size() && text[eol + 1] == '\n' ? 2 : 1);
  }
  return lines;
}

struct Cell {
  std::string_view text;
  int column = 1;  // 1-based character column
};

std::vector<Cell> split_cells(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  for (;;) {
    std::size_t comma = line.find(',', start);
    std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    cells.push_back({trim(line.substr(start, end - start)), static_cast<int>(start) + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

bool is_null(std::string_view s) { return s == "NULL" || s == "null" || s.empty(); }

bool all_numeric(const std::vector<Cell>& cells) {
  for (const auto& c : cells) {
    if (!is_null(c.text) && !parse_finite_double(c.text)) {
      // "nan" and "inf" are numbers in the wrong place, not header words.
      std::string lower;
      for (char ch : c.text) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (lower != "nan" && lower != "inf" && lower != "-inf" && lower != "-nan") return false;
    }
  }
  return true;
}

double number_cell(const std::string& file, int line, const Cell& cell, const char* name) {
  if (is_null(cell.text)) throw_input_error(SourcePos{file, line, cell.column, name}, "empty cell: expected a number");
  auto v = parse_finite_double(cell.text);
  if (!v)
    throw_input_error(SourcePos{file, line, cell.column, name}, fmt::format("'{}' is not a finite number", cell.text));
  return *v;
}

// A number within [-limit, limit] (coordinates, elevations).
double bounded_cell(const std::string& file, int line, const Cell& cell, const char* name, double limit) {
  const double v = number_cell(file, line, cell, name);
  if (std::abs(v) > limit) {
    throw_input_error(SourcePos{file, line, cell.column, name},
                      fmt::format("{} is out of range [{}, {}]", cell.text, -limit, limit));
  }
  return v;
}

bool starts_with_ci(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  }
  return true;
}

// A cell of the duplicate check's hashed grid. Coordinates are within +-kMaxCoordinateM and the
// cell at least kMinDuplicateToleranceM, so a cell index is below 1e13 in magnitude: exact in a
// double, far inside long long; the pair is hashed, never multiplied into one number.
struct CellKey {
  long long x, y;
  bool operator==(const CellKey&) const = default;
};
struct CellKeyHash {
  std::size_t operator()(const CellKey& k) const {
    const std::size_t a = std::hash<long long>{}(k.x), b = std::hash<long long>{}(k.y);
    return a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2));
  }
};

// Refuses duplicate ids and positions, naming the later line and the earlier one. Cells as wide
// as the tolerance hold at most four points that are not duplicates, so the check is O(n)
// whatever the field's shape.
void check_duplicates(const Field& field, const std::vector<int>& lines, const std::string& file, double tol_m) {
  std::unordered_map<std::string, std::size_t> ids;
  std::unordered_map<CellKey, std::vector<std::size_t>, CellKeyHash> cells;
  const double cell = tol_m;
  auto key = [](long long a, long long b) { return CellKey{a, b}; };
  for (std::size_t i = 0; i < field.heliostats.size(); ++i) {
    const auto& h = field.heliostats[i];
    auto [it, fresh] = ids.emplace(h.id, i);
    if (!fresh) {
      throw_input_error(SourcePos{file, lines[i], 1, "id"},
                        fmt::format("duplicate id '{}' (first on line {})", h.id, lines[it->second]));
    }
    long long cx = static_cast<long long>(std::floor(h.x_m / cell));
    long long cy = static_cast<long long>(std::floor(h.y_m / cell));
    for (long long a = cx - 1; a <= cx + 1; ++a) {
      for (long long b = cy - 1; b <= cy + 1; ++b) {
        auto f = cells.find(key(a, b));
        if (f == cells.end()) continue;
        for (std::size_t j : f->second) {
          const auto& o = field.heliostats[j];
          if (std::hypot(o.x_m - h.x_m, o.y_m - h.y_m) < tol_m) {
            throw_input_error(
                SourcePos{file, lines[i], 1, "x"},
                fmt::format("duplicate position ({}, {}) of id '{}' (line {})", h.x_m, h.y_m, o.id, lines[j]));
          }
        }
      }
    }
    cells[key(cx, cy)].push_back(i);
  }
}

Field parse_csv(std::string_view text, const std::string& file, const LayoutImportOptions& options,
                std::vector<int>& lines) {
  Field field;
  for (const auto& line : split_lines(text)) {
    if (line.text.front() != '#') continue;
    auto body = trim(line.text.substr(1));
    if (!starts_with_ci(body, "tower")) continue;
    auto cells = split_cells(body);
    for (auto& c : cells) c.column += static_cast<int>(body.data() - line.text.data());  // columns of the line
    if (cells.size() != 3) {
      throw_input_error(SourcePos{file, line.number, 1, "tower"}, "expected '# tower,X,Y'");
    }
    field.tower = {bounded_cell(file, line.number, cells[1], "tower", kMaxCoordinateM),
                   bounded_cell(file, line.number, cells[2], "tower", kMaxCoordinateM)};
  }
  auto table = CsvTable::parse(text, file);
  table.require_columns({"id", "x", "y"});
  table.reject_unknown_columns({"id", "x", "y", "z", "area_m2", "type", "pod", "row"});
  std::unordered_set<int> pods;
  for (const auto& row : table) {
    if (field.heliostats.size() >= static_cast<std::size_t>(kMaxHeliostats)) {
      throw_input_error(SourcePos{file, row.line(), 1, ""}, fmt::format("more than {} heliostats", kMaxHeliostats));
    }
    Heliostat h;
    h.id = row.text("id");
    h.x_m = row.in_range("x", -kMaxCoordinateM, kMaxCoordinateM);
    h.y_m = row.in_range("y", -kMaxCoordinateM, kMaxCoordinateM);
    if (row.optional_number("z")) h.z_m = row.in_range("z", -kMaxElevationM, kMaxElevationM);
    h.area_m2 = options.mirror_area_m2;
    if (row.optional_number("area_m2")) h.area_m2 = row.in_range_left_open("area_m2", 0, kMaxMirrorAreaM2);
    // Pod and row ids are labels (kept sparse by the visiting orders), any whole number up to 10^8.
    if (row.optional_text("pod")) h.pod = row.integer("pod", 0, 100000000);
    if (row.optional_text("row")) h.row = row.integer("row", 0, 100000000);
    if (auto type = row.optional_text("type")) h.type = row.text("type");
    if (h.pod >= 0) pods.insert(h.pod);
    field.heliostats.push_back(h);
    lines.push_back(row.line());
  }
  field.pods = static_cast<int>(pods.size());
  return field;
}

// SolarPILOT exports and SAM matrices: rows of numbers with a fixed field count.
Field parse_numeric_rows(std::string_view text, const std::string& file, const LayoutImportOptions& options,
                         LayoutFormat format, std::vector<int>& lines) {
  Field field;
  auto all = split_lines(text);
  std::size_t first = 0;
  while (first < all.size() && all[first].text.front() == '#') ++first;
  if (format == LayoutFormat::kSolarPilot && first < all.size() && starts_with_ci(all[first].text, "template")) {
    ++first;  // names
    // Units line: not numeric, e.g. ",,,[m],[m],..."
    if (first < all.size() && !all_numeric(split_cells(all[first].text))) ++first;
  }
  if (format == LayoutFormat::kSam && first < all.size() && !all_numeric(split_cells(all[first].text))) {
    ++first;  // an optional "x,y" header
  }
  std::size_t expected = 0;
  int seq = 0;
  for (std::size_t i = first; i < all.size(); ++i) {
    const auto& line = all[i];
    if (line.text.front() == '#') continue;
    auto cells = split_cells(line.text);
    // A trailing comma leaves an empty last cell; exports put one on header lines only, but
    // tolerate it on data rows too.
    if (cells.size() > 1 && cells.back().text.empty()) cells.pop_back();
    if (expected == 0) {
      expected = cells.size();
      bool ok = format == LayoutFormat::kSam ? expected == 2 : (expected == 4 || expected == 12 || expected == 14);
      if (!ok) {
        throw_input_error(
            SourcePos{file, line.number, 1, ""},
            format == LayoutFormat::kSam
                ? fmt::format("expected 2 fields (x, y), found {}", cells.size())
                : fmt::format("expected 4, 12 or 14 fields of a SolarPILOT layout, found {}", cells.size()));
      }
    } else if (cells.size() != expected) {
      throw_input_error(SourcePos{file, line.number, 1, ""},
                        fmt::format("expected {} fields as on line {}, found {}", expected,
                                    lines.empty() ? line.number : lines.front(), cells.size()));
    }
    ++seq;
    int ix = 0, iy = 1, iz = -1;
    if (expected == 14) {
      ix = 3, iy = 4, iz = 5;
      // "In layout" = 0: a candidate position SolarPILOT did not keep.
      if (!is_null(cells[1].text) && number_cell(file, line.number, cells[1], "in_layout") == 0) continue;
    } else if (expected == 12 || expected == 4) {
      ix = 1, iy = 2, iz = 3;
    }
    if (field.heliostats.size() >= static_cast<std::size_t>(kMaxHeliostats)) {
      throw_input_error(SourcePos{file, line.number, 1, ""}, fmt::format("more than {} heliostats", kMaxHeliostats));
    }
    Heliostat h;
    h.id = std::to_string(seq);
    h.x_m = bounded_cell(file, line.number, cells[ix], "x", kMaxCoordinateM);
    h.y_m = bounded_cell(file, line.number, cells[iy], "y", kMaxCoordinateM);
    if (iz >= 0 && !is_null(cells[iz].text)) h.z_m = bounded_cell(file, line.number, cells[iz], "z", kMaxElevationM);
    // Other cells may be NULL; a value that is there must still be a number.
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!is_null(cells[c].text) && !parse_finite_double(cells[c].text)) {
        throw_input_error(SourcePos{file, line.number, cells[c].column, fmt::format("field {}", c + 1)},
                          fmt::format("'{}' is not a finite number", cells[c].text));
      }
    }
    h.area_m2 = options.mirror_area_m2;
    field.heliostats.push_back(h);
    lines.push_back(line.number);
  }
  if (field.heliostats.empty()) throw_input_error(SourcePos{file, 1, 1, ""}, "no heliostats in the layout");
  return field;
}

}  // namespace

const char* to_string(LayoutFormat f) {
  switch (f) {
    case LayoutFormat::kAuto:
      return "auto";
    case LayoutFormat::kCsv:
      return "csv";
    case LayoutFormat::kSolarPilot:
      return "solarpilot";
    case LayoutFormat::kSam:
      return "sam";
  }
  return "auto";
}

LayoutFormat layout_format_from_string(std::string_view text) {
  for (auto f : {LayoutFormat::kAuto, LayoutFormat::kCsv, LayoutFormat::kSolarPilot, LayoutFormat::kSam}) {
    if (text == to_string(f)) return f;
  }
  throw_input_error(SourcePos{"", 0, 0, "format"},
                    fmt::format("'{}' is not a layout format; expected auto, csv, solarpilot or sam", text));
}

LayoutFormat detect_layout_format(std::string_view text) {
  for (const auto& line : split_lines(text)) {
    if (line.text.front() == '#') continue;
    if (starts_with_ci(line.text, "template")) return LayoutFormat::kSolarPilot;
    auto cells = split_cells(line.text);
    if (cells.size() > 1 && cells.back().text.empty()) cells.pop_back();
    if (!all_numeric(cells)) {
      // A header of just "x,y" is SAM's matrix with names; anything else is the id,x,y csv.
      if (cells.size() == 2 && starts_with_ci(cells[0].text, "x") && cells[0].text.size() == 1 &&
          starts_with_ci(cells[1].text, "y") && cells[1].text.size() == 1) {
        return LayoutFormat::kSam;
      }
      return LayoutFormat::kCsv;
    }
    if (cells.size() == 2) return LayoutFormat::kSam;
    return LayoutFormat::kSolarPilot;
  }
  return LayoutFormat::kCsv;
}

Field parse_layout(std::string_view text, const std::string& file, const LayoutImportOptions& options) {
  if (!(options.mirror_area_m2 > 0 && options.mirror_area_m2 <= kMaxMirrorAreaM2)) {
    throw_input_error(SourcePos{file, 0, 0, "mirror_area_m2"},
                      fmt::format("{} must be in (0, {:g}]", options.mirror_area_m2, kMaxMirrorAreaM2));
  }
  if (!(options.duplicate_tolerance_m >= kMinDuplicateToleranceM && options.duplicate_tolerance_m <= 10)) {
    throw_input_error(SourcePos{file, 0, 0, "duplicate_tolerance_m"},
                      fmt::format("{} must be in [{:g}, 10]", options.duplicate_tolerance_m, kMinDuplicateToleranceM));
  }
  LayoutFormat format = options.format == LayoutFormat::kAuto ? detect_layout_format(text) : options.format;
  std::vector<int> lines;
  Field field = format == LayoutFormat::kCsv ? parse_csv(text, file, options, lines)
                                             : parse_numeric_rows(text, file, options, format, lines);
  if (field.heliostats.empty()) throw_input_error(SourcePos{file, 1, 1, ""}, "no heliostats in the layout");
  check_duplicates(field, lines, file, options.duplicate_tolerance_m);
  // Every heliostat is in a pod, or none is.
  bool any_pod = false, all_pod = true;
  for (const auto& h : field.heliostats) {
    any_pod = any_pod || h.pod >= 0;
    all_pod = all_pod && h.pod >= 0;
  }
  if (any_pod && !all_pod) {
    for (std::size_t i = 0; i < field.heliostats.size(); ++i) {
      if (field.heliostats[i].pod < 0) {
        throw_input_error(SourcePos{file, lines[i], 1, "pod"}, "pod is given for some rows but not this one");
      }
    }
  }
  bool has_rows = true;
  for (const auto& h : field.heliostats) has_rows = has_rows && h.row >= 0;
  if (!has_rows) {
    assign_rows_by_bands(field);
  } else {
    for (auto& h : field.heliostats) h.along = h.x_m;
  }
  std::size_t slash = file.find_last_of('/');
  field.name = slash == std::string::npos ? file : file.substr(slash + 1);
  return field;
}

Field read_layout_file(const std::string& path, const LayoutImportOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw HeliodroneError(Error{ErrorCode::kIo, "cannot open layout file", SourcePos{path, 0, 0, ""}});
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_layout(buffer.str(), path, options);
}

std::string write_layout_csv(const Field& field) {
  std::string out;
  out.reserve(field.heliostats.size() * 48 + 64);
  if (field.tower.x_m != 0 || field.tower.y_m != 0) {
    out += fmt::format("# tower,{:.17g},{:.17g}\n", field.tower.x_m, field.tower.y_m);
  }
  const bool pods = field.pods > 0;
  out += pods ? "id,x,y,z,area_m2,pod,row\n" : "id,x,y,z,area_m2\n";
  for (const auto& h : field.heliostats) {
    out += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g}", h.id, h.x_m, h.y_m, h.z_m, h.area_m2);
    if (pods) out += fmt::format(",{},{}", h.pod, std::max(h.row, 0));
    out += '\n';
  }
  return out;
}

}  // namespace heliodrone
