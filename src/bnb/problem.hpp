#pragma once
// The design problem built from a formulation's [design] section and a catalogue: the five
// catalogue domains (motor+propeller pairs, ESCs, battery families, rotor counts, device
// counts) as item tables with the properties the hover model needs, and the parameters
// (model/parameters.hpp: payload, masses, physics, limits, prices, capacity bounds).
//
// Building reads the catalogue once (filters, pairing, prices). set_parameters() then changes
// any number and refreshes what depends on it (derated thrust, voltages, prices, capacity
// ranges) in O(items), without the catalogue: a batch, Pareto or sensitivity study re-solves one
// built problem. A leaf (one item of each domain) maps to exact DesignProperties; a node (a
// subset of each domain) to the optimistic end of each property over its items (bnb/box.hpp).

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../model/design_model.hpp"
#include "../model/design_spec.hpp"
#include "../model/parameters.hpp"
#include "../model/prices.hpp"
#include "../physics/battery.hpp"
#include "../physics/battery_model.hpp"
#include "../physics/constants.hpp"
#include "../physics/sizing.hpp"
#include "../propulsion/data_propulsion.hpp"
#include "../propulsion/motor_propulsion.hpp"
#include "leaf_solve.hpp"
#include "relaxed_solve.hpp"

namespace heliodrone {
struct Formulation;
}

namespace heliodrone::bnb {

// Distinct pack cell counts a problem can hold (bit masks of cell-count indices).
inline constexpr int kMaxCellCounts = 16;

// Catalogue thrust tables are taken as measured at sea-level standard air by default
// (physics.bench_air_density_kg_m3); full-throttle thrust at the problem's density scales with
// density (thrust at a given rpm is proportional to it).
inline constexpr double kBenchAirDensity_kg_m3 = 1.225;

// NLP backend of the certified leaf solve's local phase when the caller names none.
inline constexpr const char* kDefaultLeafNlp = "nlopt";

struct PairItem {
  std::string label;                                   // combination id, or "motor + propeller"
  std::string motor_id, propeller_id, combination_id;  // combination_id "" under the rule
  double mass_kg = 0;                                  // motor + propeller
  bool propeller_mass_estimated = false;
  double diameter_m = 0, pitch_m = 0, disk_area_m2 = 0;
  unsigned cells_mask_any = 0;       // cell-count indices it can fly at all (a combination: its test cells)
  unsigned cells_mask_in_range = 0;  // ... within the motor's stated cell range
  int cells_lo = 0, cells_hi = 0;    // motor's allowed cell range (0: not stated)
  int fixed_cells = 0;               // a combination's test cell count (0 under the rule)
  std::array<double, kMaxCellCounts> bench_max_thrust_g{};  // combinations: as tested, per cell index
  double motor_mass_g = 0;
  double kv_rpm_per_v = 0;
  double motor_max_current_a = kUnlimited;
  double motor_max_power_w = kUnlimited;
  Price motor_price, propeller_price;
  // The data and motor models' ingredients (built once from the catalogue and the fit):
  std::shared_ptr<const DataPropulsion> table;     // data: the pair's own thrust table (null: none)
  std::optional<MotorPropellerModel> motor_model;  // data, motor: the fitted motor model of the pair
  // Derived from the parameters (refreshed by set_parameters):
  unsigned cells_mask = 0;  // the mask in use (in range when cell_voltage is on)
  // Full throttle at the problem's air density: the catalogue's (thesis propulsion), or the
  // model's at the end-of-flight voltage bound of each cell count (data, motor; an upper bound
  // of any leaf's, which takes it at its own end-of-flight voltage).
  std::array<double, kMaxCellCounts> max_thrust_n{};
  double price_usd = 0;                               // motor + propeller
  std::shared_ptr<const PropulsionModel> propulsion;  // the model the leaves fly (power_curve_at)
  // Disk area of the momentum-form rotor whose power k T^1.5 (with the node constants' M and
  // share) is below this pair's battery-side power at every thrust a leaf can hover at: the
  // pair's own disk area under the thesis propulsion; 1 / (2 rho k^2) with k the refined
  // power-law bound of propulsion/power_bounds.hpp otherwise.
  double relax_disk_area_m2 = 0;
};

struct EscItem {
  std::string id;
  double mass_kg = 0;
  double max_current_a = kUnlimited;
  double burst_current_a = kUnlimited;  // the stated burst rating, else max_current_a
  bool burst_stated = false;
  Price price;
  unsigned cells_mask_any = 0, cells_mask_in_range = 0;
  int cells_lo = 0, cells_hi = 0;  // allowed cell range (0: not stated)
  unsigned cells_mask = 0;         // derived
  double price_usd = 0;            // derived
};

struct FamilyItem {
  BatteryFamily family;       // as fitted or stated (its C-rating before any override)
  bool fitted_range = false;  // capacity_min/max_mAh of `family` are the packs it was fitted to
  int cell_index = 0;
  // Derived:
  double voltage_v = 0;
  double max_discharge_c = 0;
  double burst_discharge_c = 0;  // the family's burst C-rating when stated, else max_discharge_c
  Price price_per_mAh;
  double capacity_min_mAh = 0, capacity_max_mAh = kUnlimited;  // bounds, narrowed to the packs' range
};

enum Domain : int { kPairs = 0, kEscs = 1, kFamilies = 2, kRotors = 3, kDevices = 4 };
inline constexpr int kNumDomains = 5;
const char* to_string(Domain d);

// One choice in each domain (indices into the Problem's tables).
struct Leaf {
  std::array<int, kNumDomains> index{};
  int& operator[](Domain d) { return index[d]; }
  int operator[](Domain d) const { return index[d]; }
  bool operator==(const Leaf&) const = default;
  auto operator<=>(const Leaf&) const = default;
};

class Problem {
 public:
  // Needs f.design. Refuses unknown catalogue ids with the formulation's position.
  static Expected<Problem> build(const Formulation& f, const Catalog& catalog);
  static Expected<Problem> build(const DesignSpec& spec, const DesignParameters& parameters, const Catalog& catalog,
                                 const std::string& name);

  // Re-solving with other numbers: no catalogue access, O(items). Refused (with the reason) when
  // a value is out of range or the own battery lines are not the built ones.
  Status set_parameters(const DesignParameters& parameters);
  // set_parameters with only the objective and the constraint limits changed (a front's or a
  // ranging's re-solves): the same result, without rebuilding the items' models unless a limit
  // reaches them (the cell-voltage check's masks; the 2:1 factor in the model bounds).
  Status set_objective_and_limits(DesignObjective objective, const ConstraintLimits& limits);
  // One parameter by its formulation key path (model/parameters.hpp).
  Status set_parameter(std::string_view key_path, double value);
  const DesignParameters& parameters() const { return params_; }

  const std::string& name() const { return name_; }
  // The structure as built (domains, filters, pairing); its numbers are the build's, not the
  // current parameters'.
  const DesignSpec& spec() const { return spec_; }
  const PhysicsConstants& constants() const { return params_.physics; }
  const FlightModel& flight_model() const { return params_.flight; }
  // True when a leaf's continuous problem is the thesis's closed form (exact bracketing); else
  // leaves are solved by bnb/leaf_solve.hpp (certified, through the NLP layer).
  // Constraints of flight beyond hover on (model/constraints.hpp is_beyond_hover) also take the
  // leaves off the closed form.
  bool closed_form() const { return params_.flight.closed_form() && !params_.limits.any_beyond_hover(); }
  // Airframe drag at the wind + gust speed of [design.flight] (0 unless gust_thrust_margin is on).
  double gust_drag_n() const;
  // Profile share phi of the leaf's hover power in the take-off and wind constraints
  // (model/flight_model.hpp): the profile power at its rotor's rpm (the model's, at the hover
  // thrust of the middle of its capacity range) over its shaft power; the momentum rotor's
  // hover_profile_share at the figure of merit when the model gives no rpm. One figure per leaf.
  double profile_share(const Leaf& leaf) const;
  // Constants of the node relaxations (relaxed_solve and the node NLP at a Box): the problem's,
  // with figure of merit and motor current share 1 under the data and motor models (their
  // bound is stated as a disk area, relax_disk_area_m2) and the usable share scaled to the
  // relaxation voltage under the lipo battery (energy <= capacity x DoD x mean usable OCV).
  const PhysicsConstants& node_constants() const { return node_constants_; }
  // Pack voltage of cell-count index `cell_index` in node relaxations: nominal under the thesis
  // battery; under lipo the larger of the mean usable OCV and the end-of-flight voltage bound.
  double relaxation_voltage_v(int cell_index) const { return relax_voltage_v_[static_cast<std::size_t>(cell_index)]; }
  const SolveSetup& setup() const { return setup_; }  // limits, objective, capacity range
  const std::vector<int>& cell_counts() const { return cell_counts_; }

  const std::vector<PairItem>& pairs() const { return pairs_; }
  const std::vector<EscItem>& escs() const { return escs_; }
  const std::vector<FamilyItem>& families() const { return families_; }
  const std::vector<int>& rotors() const { return rotors_; }
  const std::vector<int>& devices() const { return devices_; }
  int domain_size(Domain d) const;
  // Product of the domain sizes (the leaves enumeration visits), as a double.
  double combinations() const;

  double payload_per_device_kg() const { return payload_per_device_kg_; }
  double fixed_mass_kg() const { return fixed_mass_kg_; }
  double frame_cost_usd() const { return params_.prices.frame_usd; }
  double frame_mass_kg(int rotors, double diameter_m) const;
  bool cell_voltage_checked() const { return params_.limits.on(Constraint::kCellVoltage); }

  // The leaf's exact properties, or false when its items cannot fly together (cell count).
  bool leaf_properties(const Leaf& leaf, DesignProperties<double>& out) const;
  // Capacity range of a leaf (the bounds, narrowed to its family's packs unless extrapolating).
  SolveSetup leaf_setup(const Leaf& leaf) const;
  // The same in place: `setup` (a copy of setup()) gets the leaf's capacity range. Hot loops use
  // it to avoid copying the limits (their source positions hold strings) once per leaf.
  void set_leaf_capacities(const Leaf& leaf, SolveSetup& setup) const;
  // The leaf's continuous problem under the problem's models (model/flight_model.hpp), from its
  // exact properties `props` (leaf_properties) and `limits` (for the 2:1 point).
  FlightLeaf flight_leaf(const Leaf& leaf, const DesignProperties<double>& props, const ConstraintLimits& limits) const;
  // Exact solve of one leaf (infeasible when its items are incompatible): the closed form under
  // the thesis models, else certified_leaf_solve with `options` (the default: NLopt's SLSQP for
  // the local phase, made per call). The branch-and-bound and enumeration pass their own.
  RelaxedSolution solve_leaf(const Leaf& leaf) const;
  RelaxedSolution solve_leaf(const Leaf& leaf, const LeafSolveOptions& options, LeafSolveStats* stats = nullptr) const;
  // The same with other limits (which constraints are on), for explanations.
  RelaxedSolution solve_leaf(const Leaf& leaf, const ConstraintLimits& limits) const;
  RelaxedSolution solve_leaf(const Leaf& leaf, const ConstraintLimits& limits, const LeafSolveOptions& options,
                             LeafSolveStats* stats = nullptr) const;
  // The lipo pack of `cells` cells and `capacity_ah` under the problem's battery settings (one
  // string: the catalogue's families are single packs).
  BatteryModel lipo_pack(int cells, double capacity_ah) const;
  // "motor + propeller, ESC, family, 4 rotors, 1 device".
  std::string describe(const Leaf& leaf) const;

  // What the builder left out and why (filters, missing data, estimated prices), for reports.
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  void refresh();  // every derived value from params_
  // The part of refresh() the objective and the limits alone reach (the solve setup's).
  void refresh_objective_and_limits();
  // "" when the objective is defined for every item, else why not (max-thrust-margin needs every
  // motor+propeller's full-throttle thrust: an unstated one would be an infinite margin).
  std::string objective_check() const { return objective_check(params_.objective); }
  std::string objective_check(DesignObjective objective) const;
  void refresh_models();  // the pairs' propulsion models, thrusts and relaxation areas
  static void build_models(Problem& p, const Catalog& catalog, const DesignParameters& params);

  std::string name_;
  DesignSpec spec_;
  DesignParameters params_;
  SolveSetup setup_;
  std::vector<int> cell_counts_;
  std::vector<PairItem> pairs_;
  std::vector<EscItem> escs_;
  std::vector<FamilyItem> families_;
  std::vector<int> rotors_, devices_;
  double payload_per_device_kg_ = 0;
  double fixed_mass_kg_ = 0;
  FrameMassModel frame_;
  std::vector<std::string> notes_;
  PhysicsConstants node_constants_;
  std::vector<double> relax_voltage_v_;      // per cell-count index
  std::vector<double> end_voltage_bound_v_;  // per cell-count index: where relaxations take full throttle
};

}  // namespace heliodrone::bnb
