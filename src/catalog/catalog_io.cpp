#include "catalog/catalog_io.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <variant>

#include <fmt/format.h>

#include "core/csv.hpp"
#include "core/output_files.hpp"

namespace heliodrone {
namespace {

// Per-cell voltage a test may state (3.0 V empty ... 4.4 V high-voltage full).
constexpr double kMinVoltsPerCell = 3.0;
constexpr double kMaxVoltsPerCell = 4.4;

// The columns of each file, in file order, with the member each one fills. Reading, writing, the
// required and the known columns all come from these tables: a column is required unless its
// member is optional.
template <class T>
using Member = std::variant<std::string T::*, double T::*, std::optional<double> T::*, int T::*>;

template <class T>
struct Column {
  std::string_view name;
  Member<T> member;
};

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

const std::vector<Column<Motor>> kMotorTable = {
    {"id", &Motor::id},
    {"maker", &Motor::maker},
    {"model", &Motor::model},
    {"kv_rpm_per_v", &Motor::kv_rpm_per_v},
    {"mass_g", &Motor::mass_g},
    {"min_cells", &Motor::min_cells},
    {"max_cells", &Motor::max_cells},
    {"max_current_a", &Motor::max_current_a},
    {"max_power_w", &Motor::max_power_w},
    {"resistance_ohm", &Motor::resistance_ohm},
    {"no_load_current_a", &Motor::no_load_current_a},
    {"price_usd", &Motor::price_usd},
    {"source", &Motor::source},
};
const std::vector<Column<Propeller>> kPropellerTable = {
    {"id", &Propeller::id},
    {"maker", &Propeller::maker},
    {"model", &Propeller::model},
    {"diameter_in", &Propeller::diameter_in},
    {"pitch_in", &Propeller::pitch_in},
    {"blades", &Propeller::blades},
    {"mass_g", &Propeller::mass_g},
    {"max_rpm", &Propeller::max_rpm},
    {"price_usd", &Propeller::price_usd},
    {"source", &Propeller::source},
};
const std::vector<Column<Combination>> kCombinationTable = {
    {"id", &Combination::id},
    {"motor_id", &Combination::motor_id},
    {"propeller_id", &Combination::propeller_id},
    {"voltage_v", &Combination::voltage_v},
    {"cells", &Combination::cells},
    {"max_thrust_g", &Combination::max_thrust_g},
    {"source", &Combination::source},
};
// combination_points.csv: these columns between combination_id (the point's combination) and
// source (read and checked; a combination's points are written with its source).
const std::vector<Column<ThrustPoint>> kPointTable = {
    {"throttle_pct", &ThrustPoint::throttle_pct},
    {"thrust_g", &ThrustPoint::thrust_g},
    {"power_w", &ThrustPoint::power_w},
    {"current_a", &ThrustPoint::current_a},
    {"rpm", &ThrustPoint::rpm},
    {"torque_nm", &ThrustPoint::torque_nm},
};
const std::vector<Column<BatteryPack>> kBatteryTable = {
    {"id", &BatteryPack::id},
    {"maker", &BatteryPack::maker},
    {"model", &BatteryPack::model},
    {"cells", &BatteryPack::cells},
    {"capacity_mAh", &BatteryPack::capacity_mAh},
    {"mass_g", &BatteryPack::mass_g},
    {"max_discharge_c", &BatteryPack::max_discharge_c},
    {"burst_discharge_c", &BatteryPack::burst_discharge_c},
    {"price_usd", &BatteryPack::price_usd},
    {"source", &BatteryPack::source},
};
const std::vector<Column<Esc>> kEscTable = {
    {"id", &Esc::id},
    {"maker", &Esc::maker},
    {"model", &Esc::model},
    {"max_current_a", &Esc::max_current_a},
    {"burst_current_a", &Esc::burst_current_a},
    {"min_cells", &Esc::min_cells},
    {"max_cells", &Esc::max_cells},
    {"mass_g", &Esc::mass_g},
    {"price_usd", &Esc::price_usd},
    {"source", &Esc::source},
};

template <class T>
bool is_required(const Column<T>& c) {
  return !std::holds_alternative<std::optional<double> T::*>(c.member);
}

// The table's column names: all of them, or the required ones; `before` and `after` around them.
template <class T>
std::vector<std::string_view> column_names(const std::vector<Column<T>>& table, bool required_only,
                                           std::vector<std::string_view> before = {},
                                           const std::vector<std::string_view>& after = {}) {
  std::vector<std::string_view> out = std::move(before);
  for (const auto& c : table) {
    if (!required_only || is_required(c)) out.push_back(c.name);
  }
  out.insert(out.end(), after.begin(), after.end());
  return out;
}

// Upper ends of each numeric column's range: a generous bound on any multirotor part (a 100 kg
// motor, a 5 m propeller, a 10 t thrust, a 10 000 Ah pack), far beyond the shipped catalogue's
// largest (2 kg, 40 in, 37 kg, 30 Ah) and the synthetic generator's, and far inside what the
// models' arithmetic holds. Lower ends are 0 (exclusive for sizes, inclusive for prices).
double column_max(std::string_view field) {
  static const std::pair<std::string_view, double> kMax[] = {
      {"kv_rpm_per_v", 1e5},     {"mass_g", 1e6},
      {"max_current_a", 1e5},    {"max_power_w", 1e7},
      {"resistance_ohm", 100},   {"no_load_current_a", 1e3},
      {"price_usd", 1e7},        {"diameter_in", 200},
      {"pitch_in", 200},         {"max_rpm", 1e6},
      {"voltage_v", 200},        {"max_thrust_g", 1e7},
      {"thrust_g", 1e7},         {"power_w", 1e7},
      {"current_a", 1e5},        {"rpm", 1e6},
      {"torque_nm", 1e5},        {"capacity_mAh", 1e7},
      {"max_discharge_c", 1000}, {"burst_discharge_c", 1000},
      {"burst_current_a", 1e5},
  };
  for (const auto& [name, max] : kMax) {
    if (name == field) return max;
  }
  return 1e300;  // a column without a listed range: finite is all that is asked
}

enum class Table { kMotors, kPropellers, kCombinations, kPoints, kBatteries, kEscs };

const char* table_file(Table t) {
  switch (t) {
    case Table::kMotors:
      return "motors.csv";
    case Table::kPropellers:
      return "propellers.csv";
    case Table::kCombinations:
      return "combinations.csv";
    case Table::kPoints:
      return "combination_points.csv";
    case Table::kBatteries:
      return "batteries.csv";
    case Table::kEscs:
      return "escs.csv";
  }
  return "";
}

// Where an item's field came from: a CSV cell when loaded, an item number when in memory.
// `item` indexes the table; for points, `item` is the combination and `point` the point.
using PosFn = std::function<SourcePos(Table table, std::size_t item, std::size_t point, std::string_view field)>;

// The rules shared by the CSV loader and the in-memory validator. Throws on the first breach.
class Checker {
 public:
  explicit Checker(PosFn pos) : pos_(std::move(pos)) {}

  void check(Catalog& c) {
    std::map<std::string, std::size_t> motors, props, combos;
    for (std::size_t i = 0; i < c.motors.size(); ++i) {
      const Motor& m = c.motors[i];
      unique(motors, m.id, Table::kMotors, i);
      texts(Table::kMotors, i, m.maker, m.model, m.source);
      positive(m.kv_rpm_per_v, Table::kMotors, i, "kv_rpm_per_v");
      positive(m.mass_g, Table::kMotors, i, "mass_g");
      cells(m.min_cells, Table::kMotors, i, "min_cells");
      cells(m.max_cells, Table::kMotors, i, "max_cells");
      if (m.max_cells < m.min_cells) {
        fail(Table::kMotors, i, "max_cells", fmt::format("{} is below min_cells {}", m.max_cells, m.min_cells));
      }
      positive(m.max_current_a, Table::kMotors, i, "max_current_a");
      positive(m.max_power_w, Table::kMotors, i, "max_power_w");
      positive(m.resistance_ohm, Table::kMotors, i, "resistance_ohm");
      non_negative(m.no_load_current_a, Table::kMotors, i, "no_load_current_a");
      non_negative(m.price_usd, Table::kMotors, i, "price_usd");
    }
    for (std::size_t i = 0; i < c.propellers.size(); ++i) {
      const Propeller& p = c.propellers[i];
      unique(props, p.id, Table::kPropellers, i);
      texts(Table::kPropellers, i, p.maker, p.model, p.source);
      positive(p.diameter_in, Table::kPropellers, i, "diameter_in");
      positive(p.pitch_in, Table::kPropellers, i, "pitch_in");
      if (p.blades < 2 || p.blades > 8) {
        fail(Table::kPropellers, i, "blades", fmt::format("{} is out of range [2, 8]", p.blades));
      }
      positive(p.mass_g, Table::kPropellers, i, "mass_g");
      positive(p.max_rpm, Table::kPropellers, i, "max_rpm");
      non_negative(p.price_usd, Table::kPropellers, i, "price_usd");
    }
    for (std::size_t i = 0; i < c.combinations.size(); ++i) {
      Combination& k = c.combinations[i];
      unique(combos, k.id, Table::kCombinations, i);
      if (k.source.empty()) fail(Table::kCombinations, i, "source", "empty cell: expected a value");
      auto motor = motors.find(k.motor_id);
      if (motor == motors.end()) {
        fail(Table::kCombinations, i, "motor_id",
             fmt::format("unknown motor '{}': no such id in motors.csv", k.motor_id));
      }
      if (props.find(k.propeller_id) == props.end()) {
        fail(Table::kCombinations, i, "propeller_id",
             fmt::format("unknown propeller '{}': no such id in propellers.csv", k.propeller_id));
      }
      positive(k.voltage_v, Table::kCombinations, i, "voltage_v");
      cells(k.cells, Table::kCombinations, i, "cells");
      const Motor& m = c.motors[motor->second];
      if (k.cells < m.min_cells || k.cells > m.max_cells) {
        fail(Table::kCombinations, i, "cells",
             fmt::format("{} is outside the {}-{} cells of motor '{}'", k.cells, m.min_cells, m.max_cells, m.id));
      }
      double per_cell = k.voltage_v / k.cells;
      if (per_cell < kMinVoltsPerCell || per_cell > kMaxVoltsPerCell) {
        fail(Table::kCombinations, i, "voltage_v",
             fmt::format("{} V over {} cells is {:.3g} V per cell, expected {} to {}", k.voltage_v, k.cells, per_cell,
                         kMinVoltsPerCell, kMaxVoltsPerCell));
      }
      positive(k.max_thrust_g, Table::kCombinations, i, "max_thrust_g");
      check_points(k, i);
    }
    std::map<std::string, std::size_t> batteries, escs;
    for (std::size_t i = 0; i < c.batteries.size(); ++i) {
      const BatteryPack& b = c.batteries[i];
      unique(batteries, b.id, Table::kBatteries, i);
      texts(Table::kBatteries, i, b.maker, b.model, b.source);
      cells(b.cells, Table::kBatteries, i, "cells");
      positive(b.capacity_mAh, Table::kBatteries, i, "capacity_mAh");
      positive(b.mass_g, Table::kBatteries, i, "mass_g");
      positive(b.max_discharge_c, Table::kBatteries, i, "max_discharge_c");
      positive(b.burst_discharge_c, Table::kBatteries, i, "burst_discharge_c");
      if (b.burst_discharge_c && *b.burst_discharge_c < b.max_discharge_c) {
        fail(Table::kBatteries, i, "burst_discharge_c",
             fmt::format("{} is below max_discharge_c {}", *b.burst_discharge_c, b.max_discharge_c));
      }
      non_negative(b.price_usd, Table::kBatteries, i, "price_usd");
    }
    for (std::size_t i = 0; i < c.escs.size(); ++i) {
      const Esc& e = c.escs[i];
      unique(escs, e.id, Table::kEscs, i);
      texts(Table::kEscs, i, e.maker, e.model, e.source);
      positive(e.max_current_a, Table::kEscs, i, "max_current_a");
      positive(e.burst_current_a, Table::kEscs, i, "burst_current_a");
      if (e.burst_current_a && *e.burst_current_a < e.max_current_a) {
        fail(Table::kEscs, i, "burst_current_a",
             fmt::format("{} is below max_current_a {}", *e.burst_current_a, e.max_current_a));
      }
      cells(e.min_cells, Table::kEscs, i, "min_cells");
      cells(e.max_cells, Table::kEscs, i, "max_cells");
      if (e.max_cells < e.min_cells) {
        fail(Table::kEscs, i, "max_cells", fmt::format("{} is below min_cells {}", e.max_cells, e.min_cells));
      }
      positive(e.mass_g, Table::kEscs, i, "mass_g");
      non_negative(e.price_usd, Table::kEscs, i, "price_usd");
    }
  }

 private:
  [[noreturn]] void fail(Table t, std::size_t item, std::string_view field, const std::string& message,
                         std::size_t point = 0) const {
    throw_input_error(pos_(t, item, point, field), message);
  }

  void unique(std::map<std::string, std::size_t>& seen, const std::string& id, Table t, std::size_t i) {
    if (id.empty()) fail(t, i, "id", "empty cell: expected an id");
    auto [it, inserted] = seen.emplace(id, i);
    if (!inserted) {
      SourcePos first = pos_(t, it->second, 0, "id");
      fail(t, i, "id", fmt::format("duplicated id '{}' (first on line {})", id, first.line));
    }
  }

  void texts(Table t, std::size_t i, const std::string& maker, const std::string& model,
             const std::string& source) const {
    if (maker.empty()) fail(t, i, "maker", "empty cell: expected a value");
    if (model.empty()) fail(t, i, "model", "empty cell: expected a value");
    if (source.empty()) fail(t, i, "source", "empty cell: expected a value");
  }

  void finite(double v, Table t, std::size_t i, std::string_view field, std::size_t point = 0) const {
    if (!std::isfinite(v)) fail(t, i, field, fmt::format("{} is not a finite number", v), point);
  }

  void positive(double v, Table t, std::size_t i, std::string_view field, std::size_t point = 0) const {
    finite(v, t, i, field, point);
    if (!(v > 0)) fail(t, i, field, fmt::format("{} must be greater than 0", v), point);
    if (v > column_max(field))
      fail(t, i, field, fmt::format("{} is out of range (0, {}]", v, column_max(field)), point);
  }
  void positive(const std::optional<double>& v, Table t, std::size_t i, std::string_view field,
                std::size_t point = 0) const {
    if (v) positive(*v, t, i, field, point);
  }
  void non_negative(const std::optional<double>& v, Table t, std::size_t i, std::string_view field) const {
    if (!v) return;
    finite(*v, t, i, field);
    if (*v < 0) fail(t, i, field, fmt::format("{} must not be negative", *v));
    if (*v > column_max(field)) fail(t, i, field, fmt::format("{} is out of range [0, {}]", *v, column_max(field)));
  }

  void cells(int v, Table t, std::size_t i, std::string_view field) const {
    if (v < kMinCatalogCells || v > kMaxCatalogCells) {
      fail(t, i, field, fmt::format("{} is out of range [{}, {}]", v, kMinCatalogCells, kMaxCatalogCells));
    }
  }

  void check_points(const Combination& k, std::size_t i) const {
    if (k.points.size() < 2) {
      fail(Table::kCombinations, i, "id",
           fmt::format("combination '{}' has {} thrust point(s) in combination_points.csv, expected at least 2", k.id,
                       k.points.size()));
    }
    double max_thrust = 0;
    for (std::size_t j = 0; j < k.points.size(); ++j) {
      const ThrustPoint& p = k.points[j];
      if (!(p.throttle_pct > 0 && p.throttle_pct <= 100)) {
        fail(Table::kPoints, i, "throttle_pct", fmt::format("{} is out of range (0, 100]", p.throttle_pct), j);
      }
      positive(p.thrust_g, Table::kPoints, i, "thrust_g", j);
      positive(p.power_w, Table::kPoints, i, "power_w", j);
      positive(p.current_a, Table::kPoints, i, "current_a", j);
      positive(p.rpm, Table::kPoints, i, "rpm", j);
      positive(p.torque_nm, Table::kPoints, i, "torque_nm", j);
      max_thrust = std::max(max_thrust, p.thrust_g);
      if (j == 0) continue;
      const ThrustPoint& q = k.points[j - 1];
      SourcePos prev = pos_(Table::kPoints, i, j - 1, "throttle_pct");
      if (p.throttle_pct == q.throttle_pct) {
        fail(Table::kPoints, i, "throttle_pct",
             fmt::format("throttle {} % repeats line {} of combination '{}'", p.throttle_pct, prev.line, k.id), j);
      }
      if (!(p.thrust_g > q.thrust_g)) {
        fail(Table::kPoints, i, "thrust_g",
             fmt::format("{} g at {} % throttle is not above {} g at {} % (line {}): thrust must increase "
                         "with throttle",
                         p.thrust_g, p.throttle_pct, q.thrust_g, q.throttle_pct, prev.line),
             j);
      }
      if (!(p.power_w > q.power_w)) {
        fail(Table::kPoints, i, "power_w",
             fmt::format("{} W at {} % throttle is not above {} W at {} % (line {}): power must increase "
                         "with throttle",
                         p.power_w, p.throttle_pct, q.power_w, q.throttle_pct, prev.line),
             j);
      }
    }
    // Half a percent of slack for rounding in the source tables.
    if (k.max_thrust_g < max_thrust * (1 - 5e-3)) {
      fail(Table::kCombinations, i, "max_thrust_g",
           fmt::format("{} g is below the largest thrust of its points, {} g", k.max_thrust_g, max_thrust));
    }
  }

  PosFn pos_;
};

std::string join_path(const std::string& dir, const char* file) {
  if (dir.empty()) return file;
  return (std::filesystem::path(dir) / file).string();
}

CsvTable open_table(const std::string& dir, Table t, const std::vector<std::string_view>& required,
                    const std::vector<std::string_view>& known) {
  CsvTable table = CsvTable::read_file(join_path(dir, table_file(t)));
  table.require_columns(required);
  table.reject_unknown_columns(known);
  return table;
}

// Optional numbers: empty or absent cell = nullopt; otherwise a finite number.
std::optional<double> opt(const CsvRow& row, std::string_view column) { return row.optional_number(column); }

int whole(const CsvRow& row, std::string_view column) {
  return row.integer(column, -1000000, 1000000);  // range is checked by Checker with the rule's text
}

// One row into an item, column by column in file order (so the first bad cell is the one named).
template <class T>
void read_columns(const CsvRow& row, const std::vector<Column<T>>& table, T& item) {
  for (const auto& c : table) {
    std::visit(Overloaded{[&](std::string T::*m) { item.*m = row.text(c.name); },
                          [&](double T::*m) { item.*m = row.number(c.name); },
                          [&](std::optional<double> T::*m) { item.*m = opt(row, c.name); },
                          [&](int T::*m) { item.*m = whole(row, c.name); }},
               c.member);
  }
}

template <class T>
CsvTable open_items(const std::string& dir, Table t, const std::vector<Column<T>>& table) {
  return open_table(dir, t, column_names(table, true), column_names(table, false));
}

template <class T>
std::vector<T> read_items(const CsvTable& csv, const std::vector<Column<T>>& table) {
  std::vector<T> items;
  items.reserve(csv.size());
  for (const CsvRow& r : csv) read_columns(r, table, items.emplace_back());
  return items;
}

Catalog load(const std::string& dir) {
  CsvTable motors_t = open_items(dir, Table::kMotors, kMotorTable);
  CsvTable props_t = open_items(dir, Table::kPropellers, kPropellerTable);
  CsvTable combos_t = open_items(dir, Table::kCombinations, kCombinationTable);
  CsvTable points_t = open_table(dir, Table::kPoints, column_names(kPointTable, true, {"combination_id"}, {"source"}),
                                 column_names(kPointTable, false, {"combination_id"}, {"source"}));
  CsvTable bats_t = open_items(dir, Table::kBatteries, kBatteryTable);
  CsvTable escs_t = open_items(dir, Table::kEscs, kEscTable);

  Catalog c;
  c.directory = dir;
  c.motors = read_items(motors_t, kMotorTable);
  c.propellers = read_items(props_t, kPropellerTable);
  c.combinations = read_items(combos_t, kCombinationTable);
  std::map<std::string, std::size_t> combo_index;
  for (std::size_t i = 0; i < c.combinations.size(); ++i) {
    combo_index.emplace(c.combinations[i].id, i);  // duplicates are refused by Checker
  }
  // Points, grouped by combination with their rows, then sorted by throttle.
  std::vector<std::vector<const CsvRow*>> point_rows(c.combinations.size());
  for (const CsvRow& r : points_t) {
    std::string id = r.text("combination_id");
    auto it = combo_index.find(id);
    if (it == combo_index.end()) {
      throw_input_error(r.pos("combination_id"),
                        fmt::format("unknown combination '{}': no such id in combinations.csv", id));
    }
    ThrustPoint p;
    read_columns(r, kPointTable, p);
    r.text("source");
    c.combinations[it->second].points.push_back(p);
    point_rows[it->second].push_back(&r);
  }
  for (std::size_t i = 0; i < c.combinations.size(); ++i) {
    auto& pts = c.combinations[i].points;
    std::vector<std::size_t> order(pts.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return pts[a].throttle_pct < pts[b].throttle_pct; });
    std::vector<ThrustPoint> sorted;
    std::vector<const CsvRow*> rows;
    for (std::size_t j : order) {
      sorted.push_back(pts[j]);
      rows.push_back(point_rows[i][j]);
    }
    pts = std::move(sorted);
    point_rows[i] = std::move(rows);
  }
  c.batteries = read_items(bats_t, kBatteryTable);
  c.escs = read_items(escs_t, kEscTable);

  const CsvTable* tables[] = {&motors_t, &props_t, &combos_t, &points_t, &bats_t, &escs_t};
  Checker checker([&](Table t, std::size_t item, std::size_t point, std::string_view field) {
    if (t == Table::kPoints) return point_rows[item][point]->pos(field);
    return (*tables[static_cast<int>(t)])[item].pos(field);
  });
  checker.check(c);
  return c;
}

// Numbers written so that they read back to the same double.
std::string num(double v) { return fmt::format("{}", v); }
std::string num(const std::optional<double>& v) { return v ? num(*v) : std::string(); }

// RFC 4180 quoting when needed.
std::string cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos && (s.empty() || (s.front() != ' ' && s.back() != ' ')) &&
      (s.empty() || s.front() != '#')) {
    return s;
  }
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

void write_row(std::string& out, const std::vector<std::string>& cells) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) out += ',';
    out += cells[i];
  }
  out += '\n';
}

void write_header(std::string& out, const std::vector<std::string_view>& columns) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) out += ',';
    out += columns[i];
  }
  out += '\n';
}

template <class T>
void append_cells(std::vector<std::string>& cells, const T& item, const std::vector<Column<T>>& table) {
  for (const auto& c : table) {
    cells.push_back(std::visit(
        Overloaded{[&](std::string T::*m) { return cell(item.*m); }, [&](double T::*m) { return num(item.*m); },
                   [&](std::optional<double> T::*m) { return num(item.*m); },
                   [&](int T::*m) { return std::to_string(item.*m); }},
        c.member));
  }
}

template <class T>
std::string items_text(const std::vector<T>& items, const std::vector<Column<T>>& table) {
  std::string out;
  write_header(out, column_names(table, false));
  std::vector<std::string> cells;
  for (const T& item : items) {
    cells.clear();
    append_cells(cells, item, table);
    write_row(out, cells);
  }
  return out;
}

// The six files' text, in the order load() reads them.
std::vector<std::pair<Table, std::string>> catalog_texts(const Catalog& catalog) {
  std::vector<std::pair<Table, std::string>> files;
  files.emplace_back(Table::kMotors, items_text(catalog.motors, kMotorTable));
  files.emplace_back(Table::kPropellers, items_text(catalog.propellers, kPropellerTable));
  files.emplace_back(Table::kCombinations, items_text(catalog.combinations, kCombinationTable));
  std::string points;
  write_header(points, column_names(kPointTable, false, {"combination_id"}, {"source"}));
  std::vector<std::string> cells;
  for (const Combination& k : catalog.combinations) {
    for (const ThrustPoint& p : k.points) {
      cells = {cell(k.id)};
      append_cells(cells, p, kPointTable);
      cells.push_back(cell(k.source));
      write_row(points, cells);
    }
  }
  files.emplace_back(Table::kPoints, std::move(points));
  files.emplace_back(Table::kBatteries, items_text(catalog.batteries, kBatteryTable));
  files.emplace_back(Table::kEscs, items_text(catalog.escs, kEscTable));
  return files;
}

}  // namespace

Expected<Catalog> load_catalog(const std::string& directory) {
  return capture([&] { return load(directory); });
}

Expected<Catalog> load_catalog(const std::string& directory, const std::string& chosen_by) {
  std::error_code ec;
  if (!std::filesystem::is_directory(directory, ec)) {
    return Error{ErrorCode::kIo,
                 fmt::format("the catalogue folder does not exist (chosen by: {}); give --catalog DIR or [formulation] "
                             "catalog = \"DIR\"",
                             chosen_by),
                 SourcePos{directory, 0, 0, ""}};
  }
  return load_catalog(directory);
}

Expected<Catalog> validate_catalog(Catalog catalog) {
  return capture([&]() -> Catalog {
    for (auto& k : catalog.combinations) {
      std::stable_sort(k.points.begin(), k.points.end(),
                       [](const ThrustPoint& a, const ThrustPoint& b) { return a.throttle_pct < b.throttle_pct; });
    }
    Checker checker([&](Table t, std::size_t item, std::size_t point, std::string_view field) {
      std::string file = std::string("in-memory ") + table_file(t);
      if (t == Table::kPoints) {
        return SourcePos{file, static_cast<int>(point + 1), 0,
                         fmt::format("combination '{}' {}", catalog.combinations[item].id, field)};
      }
      return SourcePos{file, static_cast<int>(item + 1), 0, std::string(field)};
    });
    checker.check(catalog);
    return std::move(catalog);
  });
}

void stage_catalog(const std::string& directory, OutputFiles& out) {
  for (Table t :
       {Table::kMotors, Table::kPropellers, Table::kCombinations, Table::kPoints, Table::kBatteries, Table::kEscs}) {
    out.stage(std::filesystem::path(join_path(directory, table_file(t))));
  }
}

void write_catalog(const Catalog& catalog, const std::string& directory, OutputFiles& out) {
  for (auto& [table, text] : catalog_texts(catalog)) out.write(join_path(directory, table_file(table)), text);
}

Status write_catalog(const Catalog& catalog, const std::string& directory) {
  try {
    OutputFiles out;
    write_catalog(catalog, directory, out);
    out.commit();
  } catch (const HeliodroneError& e) {
    return e.error();
  }
  return Status::success();
}

}  // namespace heliodrone
