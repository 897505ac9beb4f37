#pragma once
// The drone half of the coupled model: given the payload (ONE cleaning device plus its water)
// and a required hover flight time, choose the drone. Two sizers share one interface:
//
//  - CatalogSizer: the [design] problem of src/bnb with payload = device + water and devices
//    = {1} (the drone carries one device at a time; the device count k of the coupled model is
//    how many devices one drone serves, handled by the flight-path model and the fleet cost).
//    One problem is built from the catalogue; each question (water, required flight time,
//    objective) re-solves it with other parameters through bnb::solve, min-cost included (the
//    price model of model/prices.hpp is the optimiser's).
//  - FixedMassSizer: the thesis's way: one fixed mass without battery and payload (5863 g),
//    a list of propellers and a capacity grid ([drone], [battery], [sweep]).
//
// Both are deterministic and cache their answers (the joint search asks the same questions
// many times). Pure library code: no I/O.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "../bnb/problem.hpp"
#include "../bnb/solver.hpp"
#include "../catalog/catalog.hpp"
#include "../formulation/coupled_section.hpp"
#include "../formulation/design_section.hpp"
#include "../sweep/sweep.hpp"

namespace heliodrone {

// One drone, as the thesis's Table 4.8 describes it.
struct DroneDesign {
  std::string label;  // "motor + propeller, ESC, battery, n rotors"
  std::string motor, propeller, esc, battery;
  double diameter_in = 0, pitch_in = 0;
  int rotors = 4, cells = 12;
  double capacity_mAh = 0;
  double battery_g = 0;
  double mass_without_payload_g = 0;  // everything but device and water
  double payload_g = 0;
  double auw_g = 0;
  double flight_time_min = 0;  // hover, carrying the payload
  double hover_power_w = 0;    // electrical, all motors
  double hover_current_a = 0;  // from the battery
  double motor_current_a = 0;  // one motor
  double rpm = 0, torque_nm = 0;
  double hover_thrust_g = 0;             // all rotors (= AUW)
  double max_thrust_g = 0;               // all rotors at full throttle; 0 when unknown
  double price_usd = 0;                  // the price model: catalogue prices where known, [prices] rules else
  std::vector<std::string> price_notes;  // which parts are priced by estimate
  std::string models;                    // the propulsion and battery models it was flown with
  // With [design.constraints] min_range_km on: its range at its best-range speed into the headwind.
  std::optional<double> range_km;
  double best_range_speed_m_s = 0, range_headwind_m_s = 0;
  // Where it came from (for curves): CatalogSizer leaf, or FixedMassSizer case index.
  std::optional<bnb::DesignPoint> point;
  int case_index = -1;
};

// One curve of hover time against all-up mass (thesis Figures 3.14 and 4.2).
struct HoverCurve {
  std::string label;  // propeller
  bool chosen = false;
  std::vector<std::pair<double, double>> auw_kg_time_min;
};

class DroneSizer {
 public:
  virtual ~DroneSizer() = default;
  // The longest hover flight time with one device and `water_l` on board; nullopt when no
  // drone of the sizer can carry it within the constraints.
  virtual std::optional<DroneDesign> longest_flight(double water_l) = 0;
  // The drone optimising `objective` (min-mass, min-cost, max-flight-time) that hovers at least
  // `flight_time_min` with the payload; nullopt when none does.
  virtual std::optional<DroneDesign> design_for(double water_l, double flight_time_min, DesignObjective objective) = 0;
  // A lower bound on any drone's price (for pruning the fleet-cost search).
  virtual double price_lower_bound() = 0;
  // Hover time against AUW for the design's motor with each propeller the sizer can give it.
  virtual std::vector<HoverCurve> curves(const DroneDesign& design, double water_l) = 0;
  virtual std::string describe() const = 0;
  long solves() const { return solves_; }

 protected:
  long solves_ = 0;
};

struct CatalogSizerOptions {
  bnb::SolverOptions solver;  // node limits, NLP backend
};

class CatalogSizer final : public DroneSizer {
 public:
  // `design` is the formulation's [design]; its payload, objective and flight-time constraint
  // are replaced per question. Throws HeliodroneError when the problem cannot be built.
  CatalogSizer(DesignSpec design, PhysicsConstants physics, PriceRules prices, Catalog catalog, std::string name,
               CatalogSizerOptions options = {});
  std::optional<DroneDesign> longest_flight(double water_l) override;
  std::optional<DroneDesign> design_for(double water_l, double flight_time_min, DesignObjective objective) override;
  double price_lower_bound() override;
  std::vector<HoverCurve> curves(const DroneDesign& design, double water_l) override;
  std::string describe() const override;

 private:
  // The built problem, re-parameterised for one question.
  bnb::Problem& problem(double water_l, DesignObjective objective, double flight_time_min);
  DroneDesign to_design(const bnb::Problem& pb, const bnb::DesignPoint& point) const;

  DesignSpec spec_;
  DesignParameters base_;
  Catalog catalog_;
  std::string name_;
  CatalogSizerOptions options_;
  std::unique_ptr<bnb::Problem> problem_;
  std::map<std::tuple<long long, int, long long>, std::optional<DroneDesign>> answers_;
  std::optional<double> price_lb_;
};

class FixedMassSizer final : public DroneSizer {
 public:
  // `sweep` from build_sweep; `formulation_payload_g` is the payload build_sweep added to each
  // case's mass (taken off again so the loop can change the water).
  FixedMassSizer(SweepProblem sweep, double formulation_payload_g, double device_g, PriceRules prices);
  std::optional<DroneDesign> longest_flight(double water_l) override;
  std::optional<DroneDesign> design_for(double water_l, double flight_time_min, DesignObjective objective) override;
  double price_lower_bound() override;
  std::vector<HoverCurve> curves(const DroneDesign& design, double water_l) override;
  std::string describe() const override;

 private:
  std::optional<DroneDesign> evaluate(std::size_t case_index, double capacity_mAh, double water_l) const;
  double price(const SweepCase& c, double capacity_mAh) const;

  SweepProblem sweep_;
  double formulation_payload_g_ = 0;
  double device_g_ = 0;
  PriceRules prices_;
};

// Rounds `value` up to a multiple of `step` (step <= 0: unchanged), tolerant of rounding noise.
double round_up_to(double value, double step);
// Rounds to the nearest multiple of `step` (step <= 0: unchanged).
double round_to(double value, double step);

}  // namespace heliodrone
