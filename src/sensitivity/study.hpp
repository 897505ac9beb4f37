#pragma once
// A constraint sensitivity study of one design problem's optimum: what each
// constraint costs, how the optimum moves with each parameter, and over which interval of each
// parameter the catalogue choice holds.
//
//   auto report = sensitivity::run_study(problem, {});   // Expected<SensitivityReport>
//   std::cout << report->to_json().dump(2);
//
// What is computed, and on what:
//  - The optimum: bnb::solve on the problem as it stands (node NLP "none": exact bounds).
//  - Multipliers (shadow prices): the optimal leaf's continuous problem (capacity continuous:
//    sensitivity/leaf_nlp.hpp under the thesis models, whose leaf is a closed form;
//    sensitivity/flight_leaf_nlp.hpp under the data, motor and lipo models, the leaf
//    bnb/leaf_solve.hpp certifies, or when avionics or payload electronics watts are studied)
//    solved by Ipopt from its exact solution, or by NLopt with least-squares
//    multipliers on the active set (nlp::least_squares_multipliers). Reported per constraint as
//    d(optimal objective)/d(limit) in the objective's units per unit of the limit, for the
//    constraint's own row (the thrust-ratio limit also sets the 2:1 point of the current rows;
//    that effect is in the parameter's derivative, not in the multiplier). Sign convention: the
//    change of the optimal objective VALUE when the limit grows by one unit; 0 when the
//    constraint does not bind. So a binding ">=" limit (thrust ratio, flight time) has a
//    multiplier >= 0 for a minimised objective (mass rises) and <= 0 for a maximised one (flight
//    time falls); a binding "<=" limit the reverse.
//  - Derivatives of the optimum (objective, capacity, all-up mass, hover power; elasticity
//    d ln F / d ln p) in each parameter at the fixed catalogue choice: the KKT system of the
//    same continuous problem (sensitivity/kkt.hpp), parameter partials by central differences of
//    exact x-derivatives. Reported only where LICQ, strict complementarity and second-order
//    sufficiency hold and the parameter is not at a switch point of the choice; else null with
//    the reason. Under the data propulsion the continuous problem is only C1 (measured tables
//    are monotone cubic interpolants), so a parameter whose one-sided derivatives differ (a
//    table node at the point) is reported as not differentiable too (kkt.hpp).
//  - Ranging (sensitivity/ranging.hpp), the tornado (objective at -/+ the natural step, full
//    re-solves: the choice may change) and, for plots, the optimal objective across each range.
//  - For each enabled constraint: the optimum with it switched off (one re-solve each).
// With a capacity step the design's capacity is on the step grid while derivatives and
// multipliers are those of the continuous capacity at the same choice: the report says so and
// gives both optima.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../bnb/problem.hpp"
#include "../bnb/solver.hpp"
#include "../core/expected.hpp"
#include "kkt.hpp"
#include "ranging.hpp"

namespace heliodrone::sensitivity {

struct StudyOptions {
  std::vector<std::string> parameters;  // key paths; empty: default_parameters()
  std::string nlp = "ipopt";            // the leaf NLP's solver for the multipliers: "ipopt" or "nlopt"
  double active_tolerance = 1e-3;       // relative, for the reported `active` (as the design job's)
  RangingOptions ranging;
  KktOptions kkt;
  // false: derivatives and multipliers only (no ranging, tornado or curves; derivatives are then
  // not checked for a switch of the choice at the parameter's value).
  bool ranges = true;
  bool curves = false;  // the optimal objective across each range (for plots)
  int curve_points = 41;
};

struct ConstraintSensitivity {
  std::string name, sense, unit;
  double value = 0, limit = 0, slack = 0;
  bool active = false;    // at the design, within active_tolerance (as the design job)
  bool has_limit = true;  // false: a switch (cell_voltage)
  bool in_continuous_problem = false;
  bool active_continuous = false;  // binds the continuous optimum (the KKT active set)
  std::optional<double> multiplier;
  std::string multiplier_note;  // when null, why
  std::string if_off_status;    // of the re-solve with it off: optimal, infeasible
  std::optional<double> objective_if_off;
  std::optional<bnb::DesignRecord> design_if_off;
  // The `--set` that switches it off in a formulation (filled in by the study; the job adds the
  // whole `heliodrone design ...` command that reproduces objective_if_off).
  std::string off_override;
  std::string if_off_command;
};

struct Tornado {
  double step = 0;                               // the natural step (10 % of the value, or the unit's)
  double low_value = 0, high_value = 0;          // where the re-solves were (clipped into the allowed range)
  double objective_low = 0, objective_high = 0;  // NaN: infeasible or not allowed
  std::string design_low, design_high;           // winners' labels
  bool low_same = false, high_same = false;      // the chosen design still wins there
};

struct CurvePoint {
  double value = 0;
  double objective = 0;         // the optimum (NaN: infeasible)
  double chosen_objective = 0;  // the chosen design's own optimum (NaN: infeasible for it)
  int winner = -1;              // index into ParameterSensitivity::curve_designs
};

struct ParameterSensitivity {
  std::string name, unit, meaning;
  double value = 0;
  double scale = 0;    // sets steps and tolerances
  bool valid = false;  // derivatives are numbers
  std::string why;     // when not valid
  double d_objective = 0, d_capacity_mAh = 0, d_auw_g = 0, d_hover_power_w = 0, elasticity = 0;
  double d_objective_chain = 0;  // the objective's derivative by the chain rule (a check of the envelope's)
  ParameterRange range;
  Tornado tornado;
  std::vector<CurvePoint> curve;
  std::vector<std::string> curve_designs;
};

struct SensitivityReport {
  std::string subject = "design";  // or "the coupled job's final drone"
  std::string name, file;
  DesignObjective objective = DesignObjective::kMinMass;
  double objective_value = 0;
  bnb::DesignRecord design;
  double capacity_step_mAh = 0;
  double continuous_capacity_mAh = 0, continuous_objective = 0;  // the continuous optimum at the same choice
  std::string continuous_method;  // how it was found (closed form, or the certified leaf solve)
  std::string multipliers_from;   // "ipopt", "nlopt (least squares on the active set)", ...
  std::string nlp_message;
  Validity validity;
  std::vector<std::string> active_set;  // the continuous optimum's binding constraints and bounds
  std::string linear_solver;
  int kkt_size = 0;
  std::vector<ConstraintSensitivity> constraints;
  std::vector<ParameterSensitivity> parameters;
  std::vector<std::string> notes;
  double range_relative_tolerance = 0;
  int resolves = 0;
  double seconds = 0;

  nlohmann::ordered_json to_json() const;
  std::string to_table() const;
};

// The parameters studied when none are named: payload, frame and fixed masses, air density,
// altitude and temperature (when the density comes from them or is the ISA one), figure of
// merit (the momentum propulsion only), depth of discharge, avionics (and payload electronics,
// when given) watts off the thesis models, the lipo cells' resistance and cut-off under the lipo
// battery, the own battery lines' mass per mAh, every enabled constraint's
// limit (the required flight time by its own key) but the current limits of a rating no item of
// the problem states (they never bind). A built-in battery family (thesis-12s, the catalogue's
// fits) has no mass-per-mAh parameter: give the formulation an own battery line to study it.
std::vector<std::string> default_parameters(const bnb::Problem& problem);
// Every key path a study of `problem` accepts, in the parameter table's order.
std::vector<std::string> valid_parameters(const bnb::Problem& problem);
// The natural step of a parameter (tornado): 10 % of its value, or the unit's (500 m altitude,
// 10 deg C, 100 g, ...).
double natural_step(const std::string& path, const std::string& unit, double value);

// Runs the study. Errors: kInvalidInput for an unknown or unstudiable parameter (the message
// lists the valid ones) or an objective without a continuous optimum (max-screening-score);
// kInfeasible when the problem has no design; kSolverFailure when a solve stops on a limit.
Expected<SensitivityReport> run_study(const bnb::Problem& problem, const StudyOptions& options);

}  // namespace heliodrone::sensitivity
