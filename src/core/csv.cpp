#include "core/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace heliodrone {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

struct RawRecord {
  int line = 0;
  std::vector<std::string> cells;
  std::vector<int> columns;
};

// Splits text into records, honouring quotes (a quoted cell may hold newlines).
std::vector<RawRecord> split_records(std::string_view text, const std::string& file) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<RawRecord> records;
  std::size_t i = 0;
  int line = 1;
  // A line ends at LF, CRLF or a lone CR; returns where the next line starts.
  auto next_line = [&](std::size_t eol) {
    if (eol >= text.size()) return text.size();
    return eol + (text[eol] == '\r' && eol + 1 < text.size() && text[eol + 1] == '\n' ? 2 : 1);
  };
  while (i < text.size()) {
    // Skip blank and comment lines.
    std::size_t eol = text.find_first_of("\r\n", i);
    std::string_view whole = text.substr(i, eol == std::string_view::npos ? text.size() - i : eol - i);
    std::string_view stripped = trim(whole);
    if (stripped.empty() || stripped.front() == '#') {
      i = next_line(eol == std::string_view::npos ? text.size() : eol);
      ++line;
      continue;
    }
    RawRecord rec;
    rec.line = line;
    std::size_t line_start = i;
    std::string cell;
    int cell_column = 1;
    bool in_quotes = false, was_quoted = false;
    for (;;) {
      if (i >= text.size()) {
        if (in_quotes) {
          throw_input_error(SourcePos{file, rec.line, cell_column, ""}, "unterminated quoted field");
        }
        rec.cells.push_back(was_quoted ? cell : std::string(trim(cell)));
        rec.columns.push_back(cell_column);
        break;
      }
      char c = text[i];
      if (in_quotes) {
        if (c == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            cell += '"';
            i += 2;
            continue;
          }
          in_quotes = false;
          ++i;
          continue;
        }
        if (c == '\n' || (c == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'))) {
          ++line;
          line_start = i + 1;
        }
        cell += c;
        ++i;
        continue;
      }
      if (c == '"' && trim(cell).empty()) {
        in_quotes = true;
        was_quoted = true;
        cell.clear();
        ++i;
        continue;
      }
      if (c == ',' || c == '\n' || c == '\r') {
        rec.cells.push_back(was_quoted ? cell : std::string(trim(cell)));
        rec.columns.push_back(cell_column);
        cell.clear();
        was_quoted = false;
        if (c == ',') {
          ++i;
          cell_column = static_cast<int>(i - line_start) + 1;
          continue;
        }
        i = next_line(i);
        ++line;
        break;
      }
      cell += c;
      ++i;
    }
    records.push_back(std::move(rec));
  }
  return records;
}

}  // namespace

std::optional<double> parse_finite_double(std::string_view text) {
  text = trim(text);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);
  double value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

CsvTable::CsvTable(CsvTable&& other) noexcept { *this = std::move(other); }

CsvTable& CsvTable::operator=(CsvTable&& other) noexcept {
  file_ = std::move(other.file_);
  header_line_ = other.header_line_;
  header_ = std::move(other.header_);
  rows_ = std::move(other.rows_);
  relink();
  return *this;
}

void CsvTable::relink() {
  for (auto& row : rows_) row.table_ = this;
}

CsvTable CsvTable::read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw HeliodroneError(Error{ErrorCode::kIo, "cannot open file", SourcePos{path, 0, 0, ""}});
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path);
}

CsvTable CsvTable::parse(std::string_view text, const std::string& file) {
  CsvTable table;
  table.file_ = file;
  auto records = split_records(text, file);
  if (records.empty()) throw_input_error(SourcePos{file, 1, 1, ""}, "empty file: expected a header row");
  table.header_ = records.front().cells;
  table.header_line_ = records.front().line;
  for (std::size_t c = 0; c < table.header_.size(); ++c) {
    const auto& name = table.header_[c];
    SourcePos pos{file, table.header_line_, records.front().columns[c], name};
    if (name.empty()) throw_input_error(pos, fmt::format("column {} of the header has no name", c + 1));
    for (std::size_t d = 0; d < c; ++d) {
      if (table.header_[d] == name) throw_input_error(pos, "duplicated column name");
    }
  }
  for (std::size_t r = 1; r < records.size(); ++r) {
    auto& rec = records[r];
    if (rec.cells.size() != table.header_.size()) {
      throw_input_error(SourcePos{file, rec.line, 1, ""}, fmt::format("expected {} fields as in the header, found {}",
                                                                      table.header_.size(), rec.cells.size()));
    }
    CsvRow row;
    row.line_ = rec.line;
    row.cells_ = std::move(rec.cells);
    row.columns_ = std::move(rec.columns);
    table.rows_.push_back(std::move(row));
  }
  table.relink();
  return table;
}

std::optional<std::size_t> CsvTable::column(std::string_view name) const {
  for (std::size_t c = 0; c < header_.size(); ++c) {
    if (header_[c] == name) return c;
  }
  return std::nullopt;
}

void CsvTable::require_columns(const std::vector<std::string_view>& names) const {
  for (auto name : names) {
    if (!column(name)) {
      throw_input_error(SourcePos{file_, header_line_, 0, std::string(name)}, "missing column in the header");
    }
  }
}

void CsvTable::reject_unknown_columns(const std::vector<std::string_view>& known) const {
  for (const auto& name : header_) {
    bool found = false;
    for (auto k : known) found = found || k == name;
    if (!found) {
      std::string list;
      for (auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      throw_input_error(SourcePos{file_, header_line_, 0, name}, "unknown column; expected one of: " + list);
    }
  }
}

std::size_t CsvRow::index(std::string_view column) const {
  auto c = table_->column(column);
  if (!c) {
    throw_input_error(SourcePos{table_->file(), table_->header_line(), 0, std::string(column)},
                      "missing column in the header");
  }
  return *c;
}

SourcePos CsvRow::pos(std::string_view column) const {
  auto c = table_->column(column);
  return SourcePos{table_->file(), line_, c ? columns_[*c] : 0, std::string(column)};
}

const std::string& CsvRow::raw(std::string_view column) const { return cells_[index(column)]; }

std::string CsvRow::text(std::string_view column) const {
  const auto& cell = raw(column);
  if (cell.empty()) throw_input_error(pos(column), "empty cell: expected a value");
  return cell;
}

std::optional<std::string> CsvRow::optional_text(std::string_view column) const {
  auto c = table_->column(column);
  if (!c || cells_[*c].empty()) return std::nullopt;
  return cells_[*c];
}

double CsvRow::number(std::string_view column) const {
  const auto& cell = raw(column);
  if (cell.empty()) throw_input_error(pos(column), "empty cell: expected a number");
  auto value = parse_finite_double(cell);
  if (!value) {
    throw_input_error(pos(column), fmt::format("'{}' is not a finite number", cell));
  }
  return *value;
}

std::optional<double> CsvRow::optional_number(std::string_view column) const {
  auto c = table_->column(column);
  if (!c || cells_[*c].empty()) return std::nullopt;
  return number(column);
}

double CsvRow::positive(std::string_view column) const {
  double v = number(column);
  if (!(v > 0)) throw_input_error(pos(column), fmt::format("{} must be greater than 0", raw(column)));
  return v;
}

double CsvRow::non_negative(std::string_view column) const {
  double v = number(column);
  if (v < 0) throw_input_error(pos(column), fmt::format("{} must not be negative", raw(column)));
  return v;
}

double CsvRow::in_range(std::string_view column, double lo, double hi) const {
  double v = number(column);
  if (v < lo || v > hi) {
    throw_input_error(pos(column), fmt::format("{} is out of range [{}, {}]", raw(column), lo, hi));
  }
  return v;
}

double CsvRow::in_range_left_open(std::string_view column, double lo, double hi) const {
  double v = number(column);
  if (!(v > lo && v <= hi)) {
    throw_input_error(pos(column), fmt::format("{} is out of range ({}, {}]", raw(column), lo, hi));
  }
  return v;
}

int CsvRow::integer(std::string_view column, int lo, int hi) const {
  double v = in_range(column, lo, hi);
  if (v != std::floor(v)) throw_input_error(pos(column), fmt::format("{} must be a whole number", raw(column)));
  return static_cast<int>(v);
}

}  // namespace heliodrone
