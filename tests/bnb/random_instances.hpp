#pragma once
// Random design problems on synthetic catalogues, from an explicit seed: random objectives,
// payloads, limits, rotor and device counts, pairing modes, capacity steps; some infeasible.

#include <cstdint>
#include <random>
#include <string>

#include "bnb/problem.hpp"
#include "bnb/solver.hpp"
#include "formulation/design_section.hpp"
#include "synth/synth.hpp"

namespace heliodrone::bnb::testing {

struct RandomInstance {
  Catalog catalog;
  DesignSpec spec;
  PhysicsConstants constants;
  PriceRules prices;
  std::string label;

  DesignParameters parameters() const { return design_parameters(spec, constants, prices); }
};

// The instance's problem, built from its catalogue.
inline Expected<Problem> build_problem(const RandomInstance& inst) {
  return Problem::build(inst.spec, inst.parameters(), inst.catalog, inst.label);
}

inline RandomInstance random_instance(std::uint64_t seed, int motors = 8, int escs = 4) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto chance = [&](double p) { return uniform(0, 1) < p; };
  RandomInstance r;
  SynthOptions so;
  so.motors = motors;
  so.propellers = 8;
  so.propellers_per_motor = 3;
  so.escs = escs;
  so.seed = seed * 7919 + 13;
  so.cell_counts = chance(0.5) ? std::vector<int>{6, 12} : std::vector<int>{4, 6, 8, 12};
  r.catalog = synthesize_catalog(so);

  DesignSpec& d = r.spec;
  const int obj = static_cast<int>(rng() % 5);
  d.objective = static_cast<DesignObjective>(obj);
  d.rotors.clear();
  for (int n : {4, 6, 8})
    if (chance(0.6)) d.rotors.push_back(n);
  if (d.rotors.empty()) d.rotors.push_back(4);
  d.payload.devices.clear();
  for (int k : {1, 2, 3})
    if (chance(0.5)) d.payload.devices.push_back(k);
  if (d.payload.devices.empty()) d.payload.devices.push_back(1);
  d.payload.device_g = uniform(300, 3000);
  d.payload.water_g = uniform(0, 1500);
  d.payload.max_extra_g = uniform(1000, 30000);
  if (chance(0.3)) {
    d.masses.frame_from_diameter = true;
    d.masses.hub_g = uniform(300, 2000);
    d.masses.tube_g_per_m = uniform(30, 120);
  } else {
    d.masses.frame_g = uniform(300, 3000);
  }
  d.masses.fixed_g = uniform(0, 800);
  r.prices.frame_usd = uniform(0, 500);
  d.pairing.mode = chance(0.3) ? PairingMode::kRule : PairingMode::kCombinations;
  d.pairing.diameter_tolerance_in = uniform(0, 4);
  d.batteries.families = {"catalog"};
  if (chance(0.2)) d.batteries.families.push_back("thesis-12s");
  if (chance(0.2)) d.batteries.max_discharge_c = uniform(5, 40);
  d.batteries.capacity_min_mAh = uniform(500, 5000);
  d.batteries.capacity_max_mAh = d.batteries.capacity_min_mAh + uniform(2000, 60000);
  d.batteries.capacity_step_mAh = chance(0.3) ? 500.0 : 0.0;
  d.batteries.allow_extrapolation = !chance(0.15);

  auto& c = d.constraints;
  auto maybe = [&](Constraint k, double lo, double hi) {
    c.setting(k).limit = uniform(lo, hi);
    c.setting(k).enabled = !chance(0.2);
  };
  maybe(Constraint::kThrustToWeight, 1.3, 2.6);
  maybe(Constraint::kBatteryCurrent, 1.0, 2.5);
  maybe(Constraint::kMotorCurrentHover, 0.5, 1.0);
  maybe(Constraint::kMotorCurrent2to1, 0.7, 1.2);
  maybe(Constraint::kEscCurrentHover, 0.5, 1.0);
  maybe(Constraint::kEscCurrent2to1, 0.7, 1.2);
  c.setting(Constraint::kCellVoltage).enabled = !chance(0.15);
  c.setting(Constraint::kMaxAuw).enabled = chance(0.3);
  c.setting(Constraint::kMaxAuw).limit = uniform(3000, 30000);
  const bool needs_time = objective_def(d.objective).needs_flight_time;
  c.setting(Constraint::kMinFlightTime).enabled =
      needs_time || (d.objective == DesignObjective::kMaxFlightTime && chance(0.3));
  c.setting(Constraint::kMinFlightTime).limit = uniform(8, 55);
  // The new constraints, now and then.
  if (chance(0.15)) (void)c.enable(Constraint::kMaxCost, uniform(500, 6000));
  if (chance(0.15)) (void)c.enable(Constraint::kMinPayload, uniform(0, 4000));
  if (d.objective == DesignObjective::kMaxScreeningScore) {
    const double lo = uniform(1000, 8000);
    for (int i = 0; i < 5; ++i) d.screening_capacities_mAh.push_back(lo + i * uniform(500, 4000));
  }
  r.label = "seed " + std::to_string(seed) + " " + to_string(d.objective);
  return r;
}

// The propulsion and battery models an instance is flown with (the struct's default, and
// random_instance's, is the thesis's), with the settings a formulation that does not say takes.
struct ModelChoice {
  PropulsionKind propulsion;
  BatteryKind battery;
  const char* name;
};
inline constexpr ModelChoice kModelChoices[] = {
    {PropulsionKind::kMomentum, BatteryKind::kThesis, "thesis"},
    {PropulsionKind::kData, BatteryKind::kLipo, "data+lipo"},
    {PropulsionKind::kMotor, BatteryKind::kLipo, "motor+lipo"},
    {PropulsionKind::kData, BatteryKind::kThesis, "data+thesis-battery"},
    {PropulsionKind::kMomentum, BatteryKind::kLipo, "thesis+lipo"},
};

inline RandomInstance with_models(RandomInstance inst, const ModelChoice& m) {
  inst.spec.flight.propulsion = m.propulsion;
  inst.spec.flight.battery = m.battery;
  inst.spec.flight.avionics_w = m.propulsion == PropulsionKind::kMomentum ? 0.0 : 20.0;
  if (m.battery == BatteryKind::kLipo) inst.constants.depth_of_discharge = 0.8;
  inst.label += std::string(" ") + m.name;
  return inst;
}

// The truth (enumeration, exact leaf solves only) and the branch-and-bound (node NLPs through
// `nlp`, enumerating only below 8 leaves so the instances really branch) on one problem.
struct TruthAndFound {
  Summary truth, found;
};
inline TruthAndFound enumerate_and_branch(const Problem& problem, const std::string& nlp = "ipopt") {
  SolverOptions truth_opt;
  truth_opt.solver = SolverKind::kEnumerate;
  truth_opt.nlp = "none";
  SolverOptions bnb_opt;
  bnb_opt.nlp = nlp;
  bnb_opt.enumerate_below = 8;
  return {solve(problem, truth_opt), solve(problem, bnb_opt)};
}

}  // namespace heliodrone::bnb::testing
