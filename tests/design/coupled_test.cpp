// The coupled loop and the joint optimum: the thesis's loop reproduced on its own
// fixed-mass drone and battery line, the joint optimum never worse than the loop's design, and
// each way the period cannot be met reported as infeasible, not as a design.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "design/coupled_loop.hpp"
#include "design/joint.hpp"
#include "design/sizer.hpp"
#include "formulation/coupled_section.hpp"
#include "formulation/field_section.hpp"
#include "formulation/formulation.hpp"
#include "jobs/path_job.hpp"
#include "propulsion/flight_energy.hpp"
#include "sweep/sweep.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

// The thesis's field and path (formulations/thesis-field.toml values).
const char* kField = R"(
[field]
kind = "heliopod"
heliostats = 540
heliostats_per_pod = 6
pods_per_row = 10
mirror_area_m2 = 2.23
near_pod_side_m = 4.6
far_pod_side_m = 6.0
far_from_m = 75
pod_gap_m = 3.0
first_row_distance_m = 60

[path]
scenario = "central"
water_per_device_l = 1.0
cleaning_time_s = 216
speed_m_s = 3.0
takeoff_s = 10
landing_s = 10
buffer_s = 60
cleaning_period_days = 7
)";

// The thesis's drone: 5863 g without battery and payload, quadrotor, its 28 x 9.2 in propeller
// and its 12S mass line, capacities in 1000 mAh steps.
const char* kThesisDrone = R"(
[formulation]
name = "thesis-loop"
[drone]
rotors = 4
mass_without_battery_g = 5863
device_g = 2000
water_g = 1000
[battery]
family = "thesis-12s"
cells = 12
[sweep]
targets_min = [40]
propellers = [ { diameter_in = 28, pitch_in = 9.2 } ]
[sweep.capacities]
start_mAh = 2000
stop_mAh = 50000
step_mAh = 1000
)";

std::string write_formulation(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(::testing::TempDir()) / "coupled_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// Everything a coupled run needs, built from one formulation text.
struct Job {
  Formulation f;
  CoupledSpec spec;
  Field field;
  std::unique_ptr<DroneSizer> sizer;
  std::unique_ptr<CoupledEvaluator> ev;
};

std::unique_ptr<Job> make_job(const std::string& name, const std::string& text) {
  auto job = std::make_unique<Job>();
  const std::string path = write_formulation(name, text);
  auto f = load_formulation(path);
  if (!f) throw HeliodroneError(f.error());
  job->f = std::move(*f);
  job->spec = job->f.coupled.value_or(CoupledSpec{});
  job->spec.prices = job->f.prices;
  if (job->spec.sizing == CoupledSizing::kSweep) {
    auto sweep = build_sweep(job->f, nullptr);
    if (!sweep) throw HeliodroneError(sweep.error());
    job->sizer = std::make_unique<FixedMassSizer>(std::move(*sweep), job->f.drone.payload.total_g(),
                                                  job->f.drone.payload.device_g, job->spec.prices);
  } else {
    auto catalog = load_catalog(std::string(HELIODRONE_SOURCE_DIR) + "/catalog");
    if (!catalog) throw HeliodroneError(catalog.error());
    CatalogSizerOptions o;
    o.solver.nlp = "none";
    job->sizer = std::make_unique<CatalogSizer>(*job->f.design, job->f.physics, job->f.prices, std::move(*catalog),
                                                job->f.name, o);
  }
  job->field = build_field(*job->f.field);
  job->ev = std::make_unique<CoupledEvaluator>(job->field, job->f.field->path, job->spec, *job->sizer);
  return job;
}

ErrorCode code_of(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const HeliodroneError& e) {
    if (message) *message = e.error().message;
    return e.error().code;
  }
  return ErrorCode::kInternal;
}

TEST(CoupledRounding, RoundsWaterUpAndFlightTimeToTheNearestStep) {
  EXPECT_DOUBLE_EQ(round_up_to(0.795, 0.05), 0.8);
  EXPECT_DOUBLE_EQ(round_up_to(0.8, 0.05), 0.8);  // no creep from rounding noise
  EXPECT_DOUBLE_EQ(round_up_to(0.801, 0.05), 0.85);
  EXPECT_DOUBLE_EQ(round_to(40.4, 1), 40);
  EXPECT_DOUBLE_EQ(round_to(39.9, 1), 40);
  EXPECT_DOUBLE_EQ(round_up_to(0.7951, 0), 0.7951);
}

TEST(CoupledLoop, ThesisDroneReproducesFourDevicesPointEightLitresFortyMinutesTwoCycles) {
  auto job =
      make_job("thesis.toml", std::string(kThesisDrone) + kField + "[coupled]\nsizing = \"sweep\"\njoint = false\n");
  LoopResult loop = run_coupled_loop(*job->ev);
  const auto& d = loop.design;
  ASSERT_TRUE(d.feasible) << d.why;
  EXPECT_EQ(loop.devices, 4);         // the buffer rule (5 would leave about 40 s)
  EXPECT_NEAR(d.water_l, 0.8, 1e-9);  // 1.29 L a day / 2 cycles + 0.15 L, in 0.05 L steps
  EXPECT_EQ(d.cycles, 2);
  EXPECT_NEAR(d.design_flight_time_min, 40, 1e-9);
  EXPECT_EQ(d.drones, 1);
  ASSERT_TRUE(d.drone);
  EXPECT_GE(d.drone->flight_time_min, 40);
  // Thesis Table 4.8: 29 000 mAh and 13 250 g without payload (its 28 x 9.0 row; our 9.2 in pitch
  // changes nothing in momentum theory, the thesis's table rounds to one step above its rule).
  EXPECT_NEAR(d.drone->capacity_mAh, 29000, 1000);
  EXPECT_NEAR(d.drone->mass_without_payload_g, 13250, 0.01 * 13250);
  EXPECT_NEAR(d.drone->payload_g, 2800, 1e-6);
  // The loop's first pass is the thesis's Table 4.1 run (1 L): 2 cycles and 0.8 L out.
  ASSERT_EQ(loop.iterations.size(), 2u);
  EXPECT_NEAR(loop.iterations[0].water_in_l, 1.0, 1e-12);
  EXPECT_EQ(loop.iterations[0].cycles, 2);
  EXPECT_NEAR(loop.iterations[0].water_out_l, 0.8, 1e-9);
  // The checking run is the thesis's Table 4.5 (0.8 L, charging): idle per set 1 min 23 s within
  // 5 s, airborne 7 h 52 min and total 17 h 58 min within 5 %.
  EXPECT_NEAR(d.run.idle_per_set_s, 83, 5);
  EXPECT_NEAR(d.run.airborne_s, 7 * 3600 + 52 * 60, 0.05 * (7 * 3600 + 52 * 60));
  EXPECT_NEAR(d.run.total_s, 17 * 3600 + 58 * 60, 0.05 * (17 * 3600 + 58 * 60));
  EXPECT_EQ(d.run.cycles, 2);
}

TEST(CoupledLoop, FixedPointIsConsistent) {
  auto job =
      make_job("fixed.toml", std::string(kThesisDrone) + kField + "[coupled]\nsizing = \"sweep\"\njoint = false\n");
  LoopResult loop = run_coupled_loop(*job->ev);
  const auto& d = loop.design;
  // The water the design carries is what its cycles need (within one 0.05 L step), and the
  // design flight time is the work airborne per day over the cycles plus 7 min (to 1 min).
  EXPECT_GE(d.water_l + 1e-9, d.water_per_device_day_l / d.cycles + 0.15);
  EXPECT_LT(d.water_l, d.water_per_device_day_l / d.cycles + 0.15 + 0.05);
  EXPECT_NEAR(d.design_flight_time_min, d.airborne_per_day_s / 60 / d.cycles + 7, 0.5 + 1e-9);
  // Evaluating the same point again gives the same design (the joint search relies on it).
  auto again = job->ev->evaluate(d.devices, d.cycles, d.water_l, d.drones, job->spec.design_objective);
  ASSERT_TRUE(again.feasible);
  EXPECT_DOUBLE_EQ(again.drone->capacity_mAh, d.drone->capacity_mAh);
  EXPECT_DOUBLE_EQ(again.field_time_s, d.field_time_s);
}

TEST(CoupledLegs, EachDesignedDroneFliesItsLegsAtItsOwnPower) {
  // [path] energy = "legs" in the coupled loop: the charging runs charge the designed drone's
  // own climb and forward-flight power (its masses, rotors, propeller and hover power with the
  // [path.legs] airframe), not the [path.legs] drone's (here an 8-rotor 40 kg aircraft).
  const std::string legs =
      "energy = \"legs\"\nhover_power_w = 9000\nbattery_wh = 5000\n"
      "[path.legs]\nmass_kg = 40\nrotors = 8\npropeller_diameter_in = 18\n"
      "frontal_area_m2 = 0.4\ndrag_coefficient = 1.0\ncruise_height_m = 10\n";
  auto job = make_job("legs.toml",
                      std::string(kThesisDrone) + kField + legs + "[coupled]\nsizing = \"sweep\"\njoint = false\n");
  const LoopResult loop = run_coupled_loop(*job->ev);
  const auto& d = loop.design;
  ASSERT_TRUE(d.feasible) << d.why;
  ASSERT_TRUE(d.drone);
  const auto f = job->ev->leg_factors(&*d.drone);
  // By hand: leg_power_factors at the design's all-up mass and hover power, and at its mass
  // without the device with the hover power by m^1.5; climb 10 m in the 10 s take-off, 3 m/s.
  AirframeDrag drag;
  drag.frontal_area_m2 = 0.4;
  drag.drag_coefficient = 1.0;
  const double loaded_kg = d.drone->auw_g / 1000, empty_kg = d.drone->mass_without_payload_g / 1000;
  const double dia = units::inch_to_m(d.drone->diameter_in);
  const auto loaded =
      leg_power_factors(loaded_kg, d.drone->rotors, dia, 1.225, d.drone->hover_power_w, 0.8, drag, 3.0, 1.0);
  const auto empty =
      leg_power_factors(empty_kg, d.drone->rotors, dia, 1.225,
                        d.drone->hover_power_w * std::pow(empty_kg / loaded_kg, 1.5), 0.8, drag, 3.0, 1.0);
  ASSERT_TRUE(loaded && empty);
  EXPECT_EQ(f.climb_loaded, loaded->climb);
  EXPECT_EQ(f.cruise_loaded, loaded->cruise);
  EXPECT_EQ(f.climb_empty, empty->climb);
  EXPECT_EQ(f.cruise_empty, empty->cruise);
  EXPECT_GT(f.climb_loaded, 1.0);  // a climb costs more than hover
  // Not the [path.legs] aircraft's factors.
  const auto& e = job->f.field->path.energy;
  EXPECT_GT(std::abs(f.cruise_loaded - e.cruise_factor_loaded), 1e-3);
  // The point's run is the one its path parameters give (the report re-runs it with them).
  const PathParams pp = job->ev->path_params(d);
  EXPECT_EQ(pp.energy.charge, EnergyCharge::kLegs);
  EXPECT_EQ(pp.energy.cruise_factor_loaded, f.cruise_loaded);
  EXPECT_EQ(pp.energy.climb_factor_empty, f.climb_empty);
  const PathResult again = simulate_path(job->field, pp, pp.order);
  EXPECT_EQ(again.total_s, d.run.total_s);
  EXPECT_EQ(again.cycles, d.run.cycles);
  EXPECT_EQ(again.charging_s, d.run.charging_s);
  // And it differs from a run charged with the [path.legs] aircraft's factors.
  PathParams other = pp;
  other.energy.climb_factor_loaded = e.climb_factor_loaded;
  other.energy.climb_factor_empty = e.climb_factor_empty;
  other.energy.cruise_factor_loaded = e.cruise_factor_loaded;
  other.energy.cruise_factor_empty = e.cruise_factor_empty;
  EXPECT_NE(simulate_path(job->field, other, other.order).charging_s, d.run.charging_s);
  EXPECT_TRUE(std::any_of(loop.notes.begin(), loop.notes.end(),
                          [](const std::string& n) { return n.find("energy = \"legs\"") != std::string::npos; }));
}

// A coupled formulation may leave the [path.legs] drone and the [path] battery out: only the
// path job reads them. The loop's answer is the same as with them; the path job refuses it.
TEST(CoupledLegs, ACoupledFormulationNeedsOnlyTheLegsAirframe) {
  const std::string airframe = "frontal_area_m2 = 0.4\ndrag_coefficient = 1.0\ncruise_height_m = 10\n";
  const std::string full =
      "energy = \"legs\"\nhover_power_w = 9000\nbattery_wh = 5000\n[path.legs]\nmass_kg = 40\n"
      "rotors = 8\npropeller_diameter_in = 18\n" +
      airframe;
  const std::string lean = "energy = \"legs\"\n[path.legs]\n" + airframe;
  const std::string coupled = "[coupled]\nsizing = \"sweep\"\njoint = false\n";
  auto with = make_job("legs-full.toml", std::string(kThesisDrone) + kField + full + coupled);
  auto without = make_job("legs-lean.toml", std::string(kThesisDrone) + kField + lean + coupled);
  EXPECT_TRUE(with->f.field->path.legs_drone_given);
  EXPECT_FALSE(without->f.field->path.legs_drone_given);
  const LoopResult a = run_coupled_loop(*with->ev), b = run_coupled_loop(*without->ev);
  ASSERT_TRUE(a.design.feasible && b.design.feasible) << a.design.why << b.design.why;
  EXPECT_EQ(a.design.drone->capacity_mAh, b.design.drone->capacity_mAh);
  EXPECT_EQ(a.design.run.total_s, b.design.run.total_s);
  EXPECT_EQ(a.design.run.charging_s, b.design.run.charging_s);
  EXPECT_EQ(a.design.run.cycles, b.design.run.cycles);
  // The path job has no drone to fly.
  const auto refused = jobs::run_path_job(without->f, jobs::PathJobOptions{});
  ASSERT_FALSE(refused) << "the path job ran a formulation without its drone";
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidInput);
  EXPECT_NE(refused.error().message.find("[path.legs] mass_kg"), std::string::npos) << refused.error().message;
  // Half a drone, or a battery without one, is refused by name.
  auto half = load_formulation(write_formulation(
      "legs-half.toml",
      std::string(kThesisDrone) + kField + "energy = \"legs\"\n[path.legs]\nmass_kg = 40\n" + airframe + coupled));
  ASSERT_FALSE(half);
  EXPECT_NE(half.error().message.find("hover_power_w"), std::string::npos) << half.error().message;
  auto battery = load_formulation(
      write_formulation("legs-battery.toml", std::string(kThesisDrone) + kField +
                                                 "energy = \"legs\"\nhover_power_w = 9000\nbattery_wh = 5000\n"
                                                 "[path.legs]\n" +
                                                 airframe + coupled));
  ASSERT_FALSE(battery);
  EXPECT_NE(battery.error().to_string().find("mass_kg"), std::string::npos) << battery.error().to_string();
}

// A designed drone with no leg powers (here: a drive efficiency so low that its shaft power is
// below its rotors' profile power) fails the loop by that reason, at once: no station is added
// for it (it was once taken for a relocation a battery could not fly).
TEST(CoupledLegs, ADroneThatCannotFlyItsLegsIsInfeasibleByName) {
  const std::string legs =
      "energy = \"legs\"\n[path.legs]\nfrontal_area_m2 = 0.4\ndrag_coefficient = 1.0\n"
      "cruise_height_m = 10\ndrive_efficiency = 0.02\n";
  auto job = make_job("legs-bad.toml", std::string(kThesisDrone) + kField + legs +
                                           "[coupled]\nsizing = \"sweep\"\njoint = false\nmax_stations = 4\n");
  std::string msg;
  EXPECT_EQ(code_of([&] { run_coupled_loop(*job->ev); }, &msg), ErrorCode::kInfeasible);
  EXPECT_NE(msg.find("its legs at 3 m/s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("profile power"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("max_stations"), std::string::npos) << msg;
  EXPECT_STREQ(to_string(PointFailure::kLegs), "legs");
}

TEST(CoupledLoop, NotConvergingWithinTheIterationCapIsASolverFailure) {
  auto job = make_job("cap.toml", std::string(kThesisDrone) + kField +
                                      "[coupled]\nsizing = \"sweep\"\njoint = false\nmax_iterations = 1\n");
  std::string msg;
  EXPECT_EQ(code_of([&] { run_coupled_loop(*job->ev); }, &msg), ErrorCode::kSolverFailure);
  EXPECT_NE(msg.find("did not converge in 1 iterations"), std::string::npos) << msg;
}

TEST(CoupledLoop, PeriodThatOneDroneCannotMeetIsInfeasible) {
  // 1 h of work a day for 7 days: the field needs far more drones than the 1 available.
  std::string text = std::string(kThesisDrone) + kField + "working_hours_per_day = 1\n" +
                     "[coupled]\nsizing = \"sweep\"\njoint = false\nmax_drones = 1\n";
  auto job = make_job("period.toml", text);
  std::string msg;
  EXPECT_EQ(code_of([&] { run_coupled_loop(*job->ev); }, &msg), ErrorCode::kInfeasible);
  EXPECT_NE(msg.find("cleaning period cannot be met"), std::string::npos) << msg;
}

TEST(CoupledLoop, TooManyCyclesADayIsInfeasibleWithOneDrone) {
  std::string text = std::string(kThesisDrone) + kField +
                     "[coupled]\nsizing = \"sweep\"\njoint = false\nmax_cycles_per_day = 1\nmax_drones = 1\n";
  auto job = make_job("cycles.toml", text);
  std::string msg;
  EXPECT_EQ(code_of([&] { run_coupled_loop(*job->ev); }, &msg), ErrorCode::kInfeasible);
  // The message's arithmetic adds up: 1 h 04 min a day in flights of at most 40.9 min is 2 cycles.
  EXPECT_NE(msg.find("need 2 cycles a day"), std::string::npos) << msg;
  EXPECT_NE(msg.find("max_cycles_per_day = 1"), std::string::npos) << msg;
}

TEST(CoupledLoop, TooManyCyclesADayTakesMoreDrones) {
  // The same limit with drones to spare: two drones, each flying half the day's work in one cycle.
  std::string text = std::string(kThesisDrone) + kField +
                     "[coupled]\nsizing = \"sweep\"\njoint = false\nmax_cycles_per_day = 1\nmax_drones = 4\n";
  auto job = make_job("cycles-drones.toml", text);
  const LoopResult r = run_coupled_loop(*job->ev);
  ASSERT_TRUE(r.design.feasible) << r.design.why;
  EXPECT_EQ(r.design.cycles, 1);
  EXPECT_GE(r.design.drones, 2);
  EXPECT_LE(r.design.cycles_needed, 1);
  // cycles = ceil(daily flight / usable flight): one cycle holds the busiest drone's day.
  ASSERT_TRUE(r.longest);
  EXPECT_LE(r.design.airborne_per_day_s, (r.design.design_flight_time_min - job->spec.takeoff_margin_min) * 60 + 1e-6);
}

TEST(CoupledLoop, PayloadNoDroneCanLiftIsInfeasible) {
  std::string text = std::string(kThesisDrone) + kField + "[coupled]\nsizing = \"sweep\"\njoint = false\n";
  // A 40 kg device: the 28 in quadrotor hovers only minutes at any capacity.
  const std::string heavy = "device_g = 40000";
  text.replace(text.find("device_g = 2000"), std::string("device_g = 2000").size(), heavy);
  auto job = make_job("heavy.toml", text);
  std::string msg;
  EXPECT_EQ(code_of([&] { run_coupled_loop(*job->ev); }, &msg), ErrorCode::kInfeasible);
  EXPECT_FALSE(msg.empty());
}

TEST(CoupledJoint, NeverWorseThanTheLoopOnEachObjective) {
  for (const char* obj : {"min-fleet-cost", "min-field-time", "max-flight-time"}) {
    SCOPED_TRACE(obj);
    auto job =
        make_job(std::string("joint-") + obj + ".toml",
                 std::string(kThesisDrone) + kField +
                     "[coupled]\nsizing = \"sweep\"\nmax_drones = 2\nmax_cycles_per_day = 3\njoint_objective = \"" +
                     obj + "\"\n");
    LoopResult loop = run_coupled_loop(*job->ev);
    JointResult joint = run_joint_search(*job->ev, &loop);
    ASSERT_TRUE(joint.best);
    const double loop_value = joint_value(job->spec.joint_objective, loop.design);
    EXPECT_DOUBLE_EQ(joint.loop_value, loop_value);
    EXPECT_FALSE(joint_better(job->spec.joint_objective, loop_value, joint.value))
        << "joint " << joint.value << " vs loop " << loop_value;
    EXPECT_TRUE(joint.best->feasible);
    EXPECT_GT(joint.evaluated, 1);
  }
}

TEST(CoupledJoint, FieldTimeFallsWithMoreDrones) {
  // min-field-time with two drones available and a charger for each at the station: splitting the
  // field beats the loop's one drone.
  std::string field = kField;
  field += "chargers_per_station = 2\n";
  auto job = make_job("time.toml", std::string(kThesisDrone) + field +
                                       "[coupled]\nsizing = \"sweep\"\nmax_drones = 2\nmax_cycles_per_day = 3\n"
                                       "joint_objective = \"min-field-time\"\n");
  LoopResult loop = run_coupled_loop(*job->ev);
  JointResult joint = run_joint_search(*job->ev, &loop);
  ASSERT_TRUE(joint.best);
  EXPECT_EQ(joint.best->drones, 2);
  EXPECT_LT(joint.value, 0.75 * loop.design.field_time_s);
  EXPECT_DOUBLE_EQ(joint.best->run.queue_s, 0);
  // One charger for both: they queue for it, and the field takes longer.
  auto one = make_job("time1.toml", std::string(kThesisDrone) + kField +
                                        "[coupled]\nsizing = \"sweep\"\nmax_drones = 2\nmax_cycles_per_day = 3\n"
                                        "joint_objective = \"min-field-time\"\n");
  const auto& b = *joint.best;
  auto queued = one->ev->evaluate(b.devices, b.cycles, b.water_l, 2, DesignObjective::kMinMass);
  ASSERT_TRUE(queued.drone);
  EXPECT_GT(queued.run.queue_s, 0);
  EXPECT_GT(queued.field_time_s, b.field_time_s);
}

TEST(CoupledJoint, CatalogueDroneWithFourSixEightRotorsIsNeverWorseThanTheLoop) {
  const std::string design = R"(
[formulation]
name = "catalogue-joint"
[design]
objective = "max-flight-time"
rotors = [4, 6, 8]
[design.masses]
frame = "fixed"
frame_g = 1971
[design.payload]
device_g = 2000
water_g = 1000
[design.batteries]
families = ["thesis-12s"]
cells = [12]
capacity_min_mAh = 2000
capacity_max_mAh = 50000
capacity_step_mAh = 1000
)";
  auto job = make_job("catalogue.toml", design + kField + "[coupled]\nmax_drones = 2\nmax_cycles_per_day = 3\n");
  LoopResult loop = run_coupled_loop(*job->ev);
  ASSERT_TRUE(loop.design.feasible);
  EXPECT_EQ(loop.devices, 4);
  EXPECT_EQ(loop.design.cycles, 2);
  // One device + water: the bnb problem is built with devices = {1}.
  EXPECT_NEAR(loop.design.drone->payload_g, 2000 + 1000 * loop.design.water_l, 1e-6);
  JointResult joint = run_joint_search(*job->ev, &loop);
  ASSERT_TRUE(joint.best);
  EXPECT_LE(joint.value, joint_value(JointObjective::kMinFleetCost, loop.design) + 1e-6);
  // The min-cost drone at the loop's own point is no dearer than the loop's min-mass drone.
  auto at_loop = job->ev->evaluate(loop.design.devices, loop.design.cycles, loop.design.water_l, loop.design.drones,
                                   DesignObjective::kMinCost);
  ASSERT_TRUE(at_loop.feasible);
  EXPECT_LE(at_loop.drone->price_usd, loop.design.drone->price_usd + 1e-9);
}

TEST(CoupledReportCurves, ChosenCurvePassesThroughTheDesign) {
  for (const char* sizing : {"sweep", "design"}) {
    SCOPED_TRACE(sizing);
    const std::string head = std::string(sizing) == "sweep" ? kThesisDrone : R"(
[formulation]
name = "curves"
[design]
rotors = [4, 6]
[design.masses]
frame_g = 1971
[design.batteries]
families = ["thesis-12s"]
cells = [12]
capacity_min_mAh = 2000
capacity_max_mAh = 50000
capacity_step_mAh = 1000
)";
    auto job = make_job(std::string("curves-") + sizing + ".toml",
                        head + kField + "[coupled]\njoint = false\nsizing = \"" + sizing + "\"\n");
    LoopResult loop = run_coupled_loop(*job->ev);
    const auto& d = *loop.design.drone;
    auto curves = job->sizer->curves(d, loop.design.water_l);
    int chosen = 0;
    bool through = false;
    for (const auto& c : curves) {
      if (!c.chosen) continue;
      ++chosen;
      for (const auto& [m, t] : c.auw_kg_time_min) {
        if (std::abs(m - d.auw_g / 1000) < 1e-9 && std::abs(t - d.flight_time_min) < 1e-9) through = true;
      }
    }
    EXPECT_EQ(chosen, 1);
    EXPECT_TRUE(through);
    // Every curve rises with capacity at first (more battery, longer hover).
    for (const auto& c : curves) {
      ASSERT_GE(c.auw_kg_time_min.size(), 2u);
      EXPECT_GT(c.auw_kg_time_min[1].second, c.auw_kg_time_min[0].second) << c.label;
    }
  }
}

TEST(CoupledSection, ReadsKeysAndRefusesUnknownOnesWithTheirLine) {
  const std::string ok = write_formulation("ok.toml", std::string(kThesisDrone) + kField +
                                                          "[coupled]\nsizing = \"sweep\"\ndevices = 3\n"
                                                          "joint_objective = \"min-field-time\"\n"
                                                          "[prices]\ndevice_usd = 900\n");
  auto f = load_formulation(ok);
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_TRUE(f->coupled);
  const CoupledSpec& s = *f->coupled;
  EXPECT_EQ(s.sizing, CoupledSizing::kSweep);
  EXPECT_EQ(s.devices, 3);
  EXPECT_EQ(s.joint_objective, JointObjective::kMinFieldTime);
  EXPECT_DOUBLE_EQ(s.prices.device_usd, 900);

  const std::string bad = write_formulation(
      "bad.toml", std::string(kThesisDrone) + kField + "[coupled]\nsizing = \"sweep\"\nwater_margn_l = 0.2\n");
  auto b = load_formulation(bad);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, ErrorCode::kInvalidInput);
  EXPECT_NE(b.error().where.field.find("water_margn_l"), std::string::npos) << b.error().where.field;
  EXPECT_GT(b.error().where.line, 0);
  const std::string word =
      write_formulation("word.toml", std::string(kThesisDrone) + kField + "[coupled]\ndevices = \"many\"\n");
  EXPECT_FALSE(load_formulation(word));
  // [coupled] is checked in a formulation without [field]/[path] too (a misspelt key is not ignored).
  const std::string alone = write_formulation("alone.toml", std::string(kThesisDrone) + "[coupled]\nmax_dronez = 3\n");
  auto a2 = load_formulation(alone);
  ASSERT_FALSE(a2);
  EXPECT_NE(a2.error().to_string().find("coupled.max_dronez: unknown key"), std::string::npos)
      << a2.error().to_string();
  // The old [coupled.prices] says where prices went.
  const std::string old =
      write_formulation("old.toml", std::string(kThesisDrone) + kField + "[coupled.prices]\nesc_usd = 1\n");
  auto o = load_formulation(old);
  ASSERT_FALSE(o);
  EXPECT_NE(o.error().message.find("[prices]"), std::string::npos) << o.error().to_string();
}

}  // namespace
}  // namespace heliodrone
