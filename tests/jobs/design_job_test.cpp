// The design job as a library call: a stand-alone min-cost formulation returns a design (the one
// price model), capacities stay within the packs a battery line was fitted to unless allowed and
// then are flagged, an own battery line is used, maker filters match case-insensitively by
// leading words and list the makers when nothing matches, re-solving a built job equals loading
// the formulation with the value overridden, and the other jobs run without the command line.
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/design_job.hpp"
#include "jobs/path_job.hpp"
#include "jobs/sweep_job.hpp"

namespace heliodrone::jobs {
namespace {

namespace fs = std::filesystem;

const std::string kSource = HELIODRONE_SOURCE_DIR;

const Catalog& shipped() {
  static const Catalog c = *load_catalog(kSource + "/catalog");
  return c;
}

// A [design] with the shipped catalogue and the thesis's frame and payload.
Formulation design(const std::string& body, const std::vector<Override>& overrides = {}) {
  const std::string text =
      "[formulation]\nname = \"t\"\n[design.masses]\nframe_g = 1971\n[design.payload]\nwater_g = 800\n" + body;
  auto f = parse_formulation(text, kSource + "/formulations/inline.toml", overrides);
  if (!f) throw HeliodroneError(f.error());
  return *f;
}

DesignJobResult run(const Formulation& f, DesignJobOptions o = {}) {
  auto job = DesignJob::create(f, shipped());
  if (!job) throw HeliodroneError(job.error());
  o.nlp = "none";
  return job->run(o);
}

TEST(DesignJob, AStandAloneMinCostFormulationReturnsADesign) {
  const auto r = run(design("[design]\nobjective = \"min-cost\"\nrequired_flight_time_min = 30\nrotors = [4, 6]\n"));
  ASSERT_TRUE(r.call.ok()) << r.call.message();
  ASSERT_TRUE(r.has_design()) << r.summary.message;
  EXPECT_EQ(r.outcome(), heliodrone::Outcome::kDone);
  const auto& d = *r.summary.design;
  EXPECT_GE(d.check.flight_time_min, 30 - 1e-9);
  EXPECT_NEAR(d.check.cost_usd, r.summary.objective, 1e-9);
  EXPECT_FALSE(d.price_notes.empty());  // the estimated parts are named
  // Enumeration agrees.
  DesignJobOptions e;
  e.solver = "enumerate";
  const auto t = run(design("[design]\nobjective = \"min-cost\"\nrequired_flight_time_min = 30\nrotors = [4, 6]\n"), e);
  EXPECT_NEAR(t.summary.objective, r.summary.objective, 1e-9);
}

TEST(DesignJob, CapacitiesStayWithinTheFittedPacksUnlessAllowedAndThenAreFlagged) {
  const std::string body =
      "[design]\nobjective = \"max-flight-time\"\nrotors = [6]\n"
      "[design.batteries]\nfamilies = [\"catalog\"]\ncells = [6]\ncapacity_max_mAh = 80000\n";
  const auto held = run(design(body));
  ASSERT_TRUE(held.has_design());
  double largest_6s = 0;
  for (const auto& b : shipped().batteries) {
    if (b.cells == 6) largest_6s = std::max(largest_6s, b.capacity_mAh);
  }
  EXPECT_LE(held.summary.design->capacity_mAh, largest_6s + 1e-6);
  EXPECT_FALSE(held.summary.design->capacity_extrapolated);
  const auto free = run(design(body + "allow_extrapolation = true\n"));
  ASSERT_TRUE(free.has_design());
  EXPECT_GT(free.summary.design->capacity_mAh, largest_6s);
  EXPECT_TRUE(free.summary.design->capacity_extrapolated);
  EXPECT_NE(free.summary.design->extrapolation_note.find("outside"), std::string::npos);
  EXPECT_TRUE(free.to_json()["design"]["capacity_extrapolated"].get<bool>());
}

TEST(DesignJob, AnOwnBatteryLineIsUsed) {
  const auto r =
      run(design("[design]\nobjective = \"min-mass\"\nrequired_flight_time_min = 35\n"
                 "[design.batteries]\nfamilies = [\"light12\"]\n"
                 "[design.batteries.lines.light12]\ncells = 12\nintercept_g = 900\n"
                 "slope_g_per_mAh = 0.17\nmax_discharge_c = 20\n"));
  ASSERT_TRUE(r.has_design()) << r.summary.message;
  const auto& d = *r.summary.design;
  EXPECT_EQ(d.battery, "light12");
  EXPECT_EQ(d.cells, 12);
  EXPECT_NEAR(d.check.battery_mass_kg * 1000, 900 + 0.17 * d.capacity_mAh, 1e-6);
}

TEST(DesignJob, MakerFiltersMatchLeadingWordsAndListTheMakersWhenNothingMatches) {
  const auto kde =
      run(design("[design]\nrotors = [4, 6, 8]\n[design.motors]\nmakers = [\"kde\"]\n"
                 "[design.batteries]\nfamilies = [\"thesis-12s\"]\n"));
  ASSERT_TRUE(kde.has_design()) << kde.summary.message;
  EXPECT_EQ(kde.summary.design->motor.rfind("kde", 0), 0u) << kde.summary.design->motor;
  auto job = DesignJob::create(design("[design]\n[design.motors]\nmakers = [\"Nope\"]\n"), shipped());
  ASSERT_FALSE(job);
  EXPECT_NE(job.error().message.find("KDE Direct"), std::string::npos) << job.error().message;
  EXPECT_NE(job.error().message.find("T-Motor"), std::string::npos);
  EXPECT_GT(job.error().where.line, 0);
  auto ids = DesignJob::create(design("[design]\n[design.motors]\nids = [\"TMOTOR-P80-KV100\"]\n"), shipped());
  EXPECT_TRUE(ids) << ids.error().to_string();  // ids are case-insensitive too
}

TEST(DesignJob, ReSolvingEqualsLoadingWithTheValueOverridden) {
  const std::string body =
      "[design]\nobjective = \"min-mass\"\nrequired_flight_time_min = 40\nrotors = [4, 6]\n"
      "[design.batteries]\nfamilies = [\"thesis-12s\"]\ncapacity_step_mAh = 1000\n";
  auto job = DesignJob::create(design(body), shipped());
  ASSERT_TRUE(job);
  for (double water : {400.0, 900.0, 1500.0}) {
    ASSERT_TRUE(job->set_parameter("design.payload.water_g", water));
    DesignJobOptions o;
    o.nlp = "none";
    const auto a = job->run(o);
    const auto b = run(design(body, {{"design.payload.water_g", fmt::format("{}", water)}}));
    ASSERT_EQ(a.has_design(), b.has_design());
    EXPECT_EQ(a.summary.design->label, b.summary.design->label);
    EXPECT_EQ(a.summary.objective, b.summary.objective);
    EXPECT_EQ(a.to_json()["formulation"]["parameters"]["design.payload.water_g"], water);
    EXPECT_EQ(b.to_json()["formulation"]["overrides"]["design.payload.water_g"], fmt::format("{}", water));
  }
}

TEST(DesignJob, ACallThatCannotRunIsReportedApartFromTheModelsOutcome) {
  DesignJobOptions o;
  o.solver = "simplex";
  const auto r = run(design("[design]\n"), o);
  EXPECT_FALSE(r.call.ok());
  EXPECT_EQ(r.outcome(), heliodrone::Outcome::kInvalidInput);
  const auto j = r.to_json();
  EXPECT_EQ(j["call"]["status"], "error");
  EXPECT_TRUE(j["status"].is_null());
}

// A formulation that does not say flies the data propulsion and the lipo battery, and says so
// (text, JSON, defaults); one that states the thesis models flies them; Bonmin, whose model is
// the thesis's closed form, refuses the others.
TEST(DesignJob, TheChosenModelsAreFlownAndShown) {
  const std::string body = "[design]\nobjective = \"min-mass\"\nrequired_flight_time_min = 30\nrotors = [4]\n";
  const auto d = run(design(body));
  ASSERT_TRUE(d.has_design()) << d.summary.message;
  EXPECT_EQ(d.summary.models.rfind("propulsion data, battery lipo", 0), 0u) << d.summary.models;
  EXPECT_NE(d.to_table().find("  models         propulsion data, battery lipo"), std::string::npos);
  EXPECT_EQ(d.to_json()["models"], d.summary.models);
  bool avionics_default = false;
  for (const auto& x : d.defaults)
    avionics_default = avionics_default || (x.path == "design.avionics_w" && x.value == "20");
  EXPECT_TRUE(avionics_default);
  EXPECT_GT(d.summary.design->check.end_voltage_v, 0.0);
  const auto t =
      run(design("[physics]\npropulsion = \"thesis\"\n" + body + "[design.batteries]\nmodel = \"thesis\"\n"));
  ASSERT_TRUE(t.has_design()) << t.summary.message;
  EXPECT_EQ(t.summary.models.rfind("propulsion thesis, battery thesis", 0), 0u) << t.summary.models;
  // The data model with its 20 W avionics and 80 % usable share needs a heavier drone.
  EXPECT_GT(d.summary.objective, t.summary.objective);
  DesignJobOptions b;
  b.solver = "bonmin";
  const auto refused = run(design(body), b);
  EXPECT_FALSE(refused.call.ok());
}

// The constraints beyond hover reach the design output (table and JSON rows) like any other,
// and keep Bonmin, whose model is the thesis's closed form without them, out.
TEST(DesignJob, ConstraintsBeyondHoverAreShownAndRefusedByBonmin) {
  const std::string body =
      "[physics]\npropulsion = \"thesis\"\n[design]\nobjective = \"min-mass\"\n"
      "required_flight_time_min = 30\nrotors = [4]\n[design.batteries]\nmodel = \"thesis\"\n"
      "[design.constraints]\ngust_thrust_margin = 2.5\ntakeoff_battery_current = 1.5\n"
      "[design.flight]\ngust_m_s = 12\nfrontal_area_m2 = 0.3\ndrag_coefficient = 0.9\n"
      "climb_rate_m_s = 3\n";
  const auto d = run(design(body));
  ASSERT_TRUE(d.has_design()) << d.summary.message;
  const std::string table = d.to_table();
  EXPECT_NE(table.find("gust_thrust_margin"), std::string::npos) << table;
  EXPECT_NE(table.find("takeoff_battery_current"), std::string::npos) << table;
  EXPECT_NE(d.to_json().dump().find("gust_thrust_margin"), std::string::npos);
  DesignJobOptions b;
  b.solver = "bonmin";
  const auto refused = run(design(body), b);
  EXPECT_FALSE(refused.call.ok());
  if (refused.call.message().find("not built") == std::string::npos) {
    EXPECT_NE(refused.call.message().find("beyond hover"), std::string::npos) << refused.call.message();
  }
}

// The shipped range formulation: the range, its speed and headwind in the table and the JSON,
// the speed said to be the fastest allowed when the best lies above it (a 5 m/s headwind).
TEST(DesignJob, TheRangeAndItsCruiseSpeedAreShown) {
  auto f = load_formulation(kSource + "/formulations/range-20km.toml");
  ASSERT_TRUE(f) << f.error().to_string();
  const auto r = run(*f);
  ASSERT_TRUE(r.has_design()) << r.summary.message;
  const auto& c = r.summary.design->check;
  ASSERT_TRUE(c.cruise);
  EXPECT_GE(c.range_km, 20 * (1 - 1e-9));
  EXPECT_LE(c.range_km, 20 * (1 + 1e-3));  // it binds
  EXPECT_EQ(c.cruise_headwind_m_s, 5.0);
  const std::string table = r.to_table();
  EXPECT_NE(table.find(fmt::format("range          {:.2f} km at {:.2f} m/s airspeed", c.range_km, c.cruise_speed_m_s)),
            std::string::npos)
      << table;
  const auto j = r.to_json()["design"]["performance"];
  EXPECT_DOUBLE_EQ(j["range_km"].get<double>(), c.range_km);
  EXPECT_DOUBLE_EQ(j["best_range_speed_m_s"].get<double>(), c.cruise_speed_m_s);
  EXPECT_DOUBLE_EQ(j["range_headwind_m_s"].get<double>(), 5.0);
  if (c.cruise_at_max) {
    EXPECT_EQ(j["best_range_speed_at_limit"], "max");
    EXPECT_NE(table.find("the fastest allowed"), std::string::npos) << table;
  }
  // Without the headwind the same limit costs less battery.
  auto calm = load_formulation(kSource + "/formulations/range-20km.toml", {{"design.flight.wind_m_s", "0"}});
  ASSERT_TRUE(calm);
  const auto rc = run(*calm);
  ASSERT_TRUE(rc.has_design());
  EXPECT_LT(rc.summary.objective, r.summary.objective);
}

// In the coupled job the range constraint reaches each designed drone, and the report shows
// the range it flies (the shipped main job with a 15 km range at up to 12 m/s; the plants'
// layouts are read from ../shared, which a clean clone does not have).
TEST(DesignJob, TheCoupledJobsDronesShowTheirRange) {
  auto r = run_coupled(kSource + "/formulations/thesis-heliostat-cleaning.toml",
                       {{"design.constraints.min_range_km", "15"},
                        {"design.flight.cruise_speed_max_m_s", "12"},
                        {"design.flight.frontal_area_m2", "0.3"},
                        {"design.flight.drag_coefficient", "0.9"}},
                       CoupledJobOptions{});
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->status, CoupledStatus::kDesign) << r->message;
  const auto j = r->to_json();
  for (const auto* drone : {&j["loop"]["drone"], &j["joint"]["best"]["drone"]}) {
    ASSERT_TRUE(drone->contains("range_km")) << drone->dump();
    EXPECT_GE((*drone)["range_km"].get<double>(), 15 * (1 - 1e-9));
    EXPECT_GT((*drone)["best_range_speed_m_s"].get<double>(), 0);
    EXPECT_LE((*drone)["best_range_speed_m_s"].get<double>(), 12);
  }
  const std::string table = r->to_table();
  EXPECT_NE(
      table.find(fmt::format("  range                   {:.2f} km at", j["loop"]["drone"]["range_km"].get<double>())),
      std::string::npos)
      << table;
  // Without the constraint no drone carries a range.
  auto plain = run_coupled(kSource + "/formulations/thesis-heliostat-cleaning.toml", {}, CoupledJobOptions{});
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->to_json()["loop"]["drone"].contains("range_km"));
}

TEST(DesignJob, TheOtherJobsRunFromTheLibrary) {
  // The coupled job, the sweep and the flight path, with no command line.
  auto coupled = run_coupled(kSource + "/formulations/thesis-heliostat-cleaning.toml", {}, CoupledJobOptions{});
  ASSERT_TRUE(coupled) << coupled.error().to_string();
  EXPECT_EQ(coupled->status, CoupledStatus::kDesign) << coupled->message;
  EXPECT_EQ(coupled->report.loop.design.devices, 4);
  EXPECT_TRUE(coupled->to_json().contains("defaults"));
  // The drone says which models flew it (the shipped thesis formulation states the thesis's).
  EXPECT_EQ(coupled->to_json()["loop"]["drone"]["models"], "propulsion thesis, battery thesis");
  EXPECT_NE(coupled->to_table().find("  models                  propulsion thesis, battery thesis"), std::string::npos);

  auto f = load_formulation(kSource + "/formulations/thesis-table-4-4.toml");
  ASSERT_TRUE(f);
  const auto sweep = run_sweep_job(*f, nullptr, SweepJobOptions{});
  ASSERT_TRUE(sweep) << sweep.error().to_string();
  EXPECT_FALSE(sweep->result.rows.empty());
  EXPECT_TRUE(sweep->to_json().is_array());

  auto field = load_formulation(kSource + "/formulations/thesis-field.toml");
  ASSERT_TRUE(field);
  const auto path = run_path_job(*field, PathJobOptions{});
  ASSERT_TRUE(path) << path.error().to_string();
  ASSERT_TRUE(path->run);
  EXPECT_EQ(path->to_json()["heliostats"], 540);
}

}  // namespace
}  // namespace heliodrone::jobs
