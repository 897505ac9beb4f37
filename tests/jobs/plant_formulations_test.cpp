// The plant formulations (formulations/plants/): the main job converges on each real layout
// with the period met by the fewest drones, sectors balanced, every heliostat's water delivered
// once and no tank below one fill. The GPL-3.0 layouts are read from ../shared (each
// test skips, saying so, when it is absent); Woomera's MIT layout is shipped and always runs.
// The loop runs alone here (the joint search too on the two smallest plants): the full runs of
// the 10^4-heliostat plants, joint search included, are timed in benchmarks/README.md.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "jobs/coupled_job.hpp"

namespace heliodrone::jobs {
namespace {

namespace fs = std::filesystem;

struct Plant {
  const char* name;   // formulations/plants/NAME.toml
  const char* needs;  // a file under ../shared the formulation reads ("": shipped)
  int heliostats;
  bool joint;             // also the joint search (seconds on the small plants)
  bool long_run = false;  // only with HELIODRONE_PLANT_TESTS=all (seconds each; benchmarks/plants.sh times them)
};

void PrintTo(const Plant& p, std::ostream* os) { *os << p.name; }

class PlantFormulation : public ::testing::TestWithParam<Plant> {};

TEST_P(PlantFormulation, MainJobMeetsThePeriodWithTheFewestDrones) {
  const Plant& plant = GetParam();
  const char* all = std::getenv("HELIODRONE_PLANT_TESTS");
  if (plant.long_run && !(all && std::string(all) == "all")) {
    GTEST_SKIP() << "a 10^4-heliostat plant: set HELIODRONE_PLANT_TESTS=all to run it (woomera runs always)";
  }
  if (*plant.needs && !fs::exists(fs::path(HELIODRONE_SHARED_DIR) / plant.needs)) {
    GTEST_SKIP() << "../shared/" << plant.needs << " absent (GPL-3.0 layout, not shipped)";
  }
  std::string name = plant.name;
  if (name.size() > 6 && name.substr(name.size() - 6) == "-joint") name.resize(name.size() - 6);
  const std::string file = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/plants/" + name + ".toml";
  CoupledJobOptions o;
  o.joint = plant.joint;
  auto job = run_coupled(file, {}, o);
  ASSERT_TRUE(job) << job.error().to_string();
  ASSERT_EQ(job->outcome(), heliodrone::Outcome::kDone) << job->message;
  const CoupledReport& r = job->report;
  const Field& field = *job->field;
  ASSERT_EQ(static_cast<int>(field.heliostats.size()), plant.heliostats);
  const PointEvaluation& pe = r.loop.design;
  ASSERT_TRUE(pe.feasible) << pe.why;

  // The period is met: the longest sector of the charging run fits the 7 days of 24 h.
  const double available_s = r.path.cleaning_period_days * r.path.working_hours_per_day * 3600.0;
  EXPECT_TRUE(r.final_run.fits_period);
  EXPECT_LE(r.final_run.total_s, available_s);
  EXPECT_EQ(static_cast<int>(r.final_run.drones.size()), pe.drones);
  EXPECT_LE(pe.cycles_needed, r.spec.max_cycles_per_day);

  // The fewest drones: one fewer, on the same battery, tank and stations, leaves a sector past the
  // period or a day of more cycles than allowed. On the 10^4-heliostat plants the loop's count is
  // the fewest with a fixed point of its own (its battery re-sized for that fleet), and the
  // charging run's sectors are a heuristic: the same drone may still serve a fleet a drone or two
  // smaller (Crescent Dunes: 41 with the 42-drone design's 58 min battery, 41 re-sized to 59 min
  // needs 26 cycles a day); at most two fewer are allowed there.
  auto fits_with = [&](int drones) {
    PathParams fewer = r.path;
    fewer.drones = drones;
    fewer.record_timeline = false;
    fewer.find_drones_needed = false;
    const PathResult less = simulate_path(field, fewer, r.final_run.order);
    return less.fits_period && less.cycles <= r.spec.max_cycles_per_day;
  };
  const int slack = plant.long_run ? 2 : 0;
  int fewer_fit = 0;
  while (fewer_fit <= slack && pe.drones - fewer_fit - 1 >= 1 && fits_with(pe.drones - fewer_fit - 1)) ++fewer_fit;
  EXPECT_LE(fewer_fit, slack) << pe.drones << " drones, and " << pe.drones - fewer_fit
                              << " with the same drone still meet the period";

  // Sectors balanced by work time: the shortest within 5 % of the longest.
  if (r.final_run.drones.size() > 1) {
    EXPECT_LE(r.final_run.total_s / r.final_run.shortest_drone_s - 1, 0.05)
        << r.final_run.total_s / 3600 << " h vs " << r.final_run.shortest_drone_s / 3600 << " h";
  }

  // Water: each heliostat's need delivered once (fills summed), no tank below one fill nor above
  // the largest, and every heliostat whose need passes the tank cleaned in several fills.
  const double need_l = r.path.water_l_per_m2 * field.total_area_m2();
  EXPECT_NEAR(r.final_run.water_total_l, need_l, 1e-6 * need_l);
  const double one_fill = one_fill_water_l(field, r.path.water_l_per_m2, r.spec.max_water_per_device_l);
  EXPECT_GE(pe.water_l, one_fill - 1e-9);
  EXPECT_LE(pe.water_l, r.spec.max_water_per_device_l + 1e-9);
  long over = 0, fills = 0;
  for (const auto& h : field.heliostats) {
    const double need = r.path.water_l_per_m2 * h.area_m2;
    over += need > pe.water_l + 1e-9;
    fills += fills_for(need, pe.water_l);
  }
  EXPECT_EQ(r.final_run.multi_fill_heliostats, over);
  EXPECT_EQ(r.final_run.fills, fills);

  if (plant.joint) {
    ASSERT_TRUE(r.joint && r.joint->best);
    EXPECT_TRUE(r.joint->best->feasible);
    EXPECT_LE(r.joint->best->fleet_cost_usd, pe.fleet_cost_usd + 1e-6);  // never worse than the loop's
    EXPECT_TRUE(r.joint->best->run.fits_period);
  }
}

// A synthetic field of 120 heliostats of 100 m^2 (3 L each) with the plants' drone and path: runs
// in a fraction of a second, with or without ../shared.
std::string synthetic_formulation() {
  const std::string plants = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/plants/ps10.toml";
  std::ifstream in(plants);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const auto a = s.find("[field]"), b = s.find("[path]");
  s.replace(a, b - a,
            "[field]\nkind = \"radial-stagger\"\nname = \"Synthetic 120\"\nheliostats = 120\n"
            "heliostat_width_m = 10\nheliostat_height_m = 10\nmin_radius_m = 80\nradial_spacing_factor = 2.0\n\n");
  const std::string cat = "catalog = \"../../catalog\"";
  s.replace(s.find(cat), cat.size(), "catalog = \"" + std::string(HELIODRONE_SOURCE_DIR) + "/catalog\"");
  const fs::path p = fs::path(::testing::TempDir()) / "synthetic-plant.toml";
  std::ofstream(p) << s;
  return p.string();
}

TEST(SyntheticPlant, AFixedFleetNeverLowersTheTankBelowOneMirrorsNeed) {
  // The old failure: with [path] drones = N the loop lowered the water per device below one
  // mirror's need. With no largest tank, the tank holds a whole 3 L heliostat at least.
  CoupledJobOptions o;
  o.joint = false;
  auto job = run_coupled(synthetic_formulation(), {{"path.drones", "3"}, {"coupled.max_water_per_device_l", "0"}}, o);
  ASSERT_TRUE(job) << job.error().to_string();
  ASSERT_EQ(job->outcome(), heliodrone::Outcome::kDone) << job->message;
  const PointEvaluation& pe = job->report.loop.design;
  EXPECT_GE(pe.water_l, 0.03 * 100 - 1e-9);
  EXPECT_EQ(pe.drones, 3);  // [path] drones is the least the loop uses
  EXPECT_EQ(job->report.final_run.multi_fill_heliostats, 0);
  EXPECT_EQ(job->report.final_run.fills, 120);
  for (const auto& it : job->report.loop.iterations) EXPECT_GE(it.water_in_l, 3.0 - 1e-9) << it.iteration;

  // A 2 L largest tank: each heliostat in two fills of 1.5 L, the tank between one fill and 2 L.
  auto two = run_coupled(synthetic_formulation(), {{"path.drones", "3"}, {"coupled.max_water_per_device_l", "2"}}, o);
  ASSERT_TRUE(two) << two.error().to_string();
  ASSERT_EQ(two->outcome(), heliodrone::Outcome::kDone) << two->message;
  EXPECT_GE(two->report.loop.design.water_l, 1.5 - 1e-9);
  EXPECT_LE(two->report.loop.design.water_l, 2.0 + 1e-9);
  EXPECT_EQ(two->report.final_run.multi_fill_heliostats, 120);
  EXPECT_EQ(two->report.final_run.fills, 240);
  EXPECT_NEAR(two->report.final_run.water_total_l, 0.03 * 100 * 120, 1e-9);
}

TEST(SyntheticPlant, TheJointSearchTriesTheListedDevicesAndStationsOnly) {
  auto job = run_coupled(
      synthetic_formulation(),
      {{"coupled.joint_devices", "[2, 3]"}, {"coupled.joint_stations", "[1, 3]"}, {"coupled.max_stations", "3"}}, {});
  ASSERT_TRUE(job) << job.error().to_string();
  ASSERT_EQ(job->outcome(), heliodrone::Outcome::kDone) << job->message;
  const CoupledReport& r = job->report;
  ASSERT_TRUE(r.joint && r.joint->best);
  const PointEvaluation& best = *r.joint->best;
  const PointEvaluation& loop = r.loop.design;
  // The loop's own point is evaluated first; any other best is on the listed grid.
  const bool is_loop = best.devices == loop.devices && best.stations == loop.stations && best.drones == loop.drones;
  if (!is_loop) {
    EXPECT_TRUE(best.devices == 2 || best.devices == 3) << best.devices;
    EXPECT_TRUE(best.stations == 1 || best.stations == 3) << best.stations;
  }
  EXPECT_LE(best.fleet_cost_usd, loop.fleet_cost_usd + 1e-6);
  bool noted = false;
  for (const auto& n : r.joint->notes) noted |= n.find("searched stations 1, 3, devices 2, 3") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SyntheticPlant, TheCyclesLineAddsUp) {
  // "planned c: A min a day in c flights of A / c min (+ margin = F before rounding ...)".
  CoupledJobOptions o;
  o.joint = false;
  auto job = run_coupled(synthetic_formulation(), {{"path.drones", "1"}}, o);
  ASSERT_TRUE(job) << job.error().to_string();
  const PointEvaluation& pe = job->report.loop.design;
  const std::string table = job->to_table();
  const double a = pe.airborne_per_day_s / 60;
  const std::string expected =
      fmt::format("planned {}: {:.1f} min a day in {} flights of {:.1f} min (+ 7 min margin = {:.1f} min", pe.cycles, a,
                  pe.cycles, a / pe.cycles, a / pe.cycles + 7);
  EXPECT_NE(table.find(expected), std::string::npos) << expected << "\n" << table;
  // cycles = ceil(daily flight / usable flight) with the longest flight the tank allows.
  ASSERT_TRUE(job->report.loop.longest);
  EXPECT_EQ(pe.cycles,
            static_cast<int>(std::ceil(a / (std::floor(job->report.loop.longest->flight_time_min) - 7) - 1e-9)));
  EXPECT_NEAR(pe.design_flight_time_min, std::round(a / pe.cycles + 7), 1e-9);
}

TEST(SyntheticPlant, ARelocationLongerThanABatteryAddsAStationInsteadOfFailing) {
  // One ring of 60 heliostats 2500 m from the tower: from the central charger a relocation and the
  // way back outlast any battery the plan sizes (3413 s against 3180 s); a station inside the
  // field makes it fit.
  CoupledJobOptions o;
  o.joint = false;
  auto job =
      run_coupled(synthetic_formulation(),
                  {{"field.heliostats", "60"}, {"field.min_radius_m", "2500"}, {"coupled.max_stations", "4"}}, o);
  ASSERT_TRUE(job) << job.error().to_string();
  ASSERT_EQ(job->outcome(), heliodrone::Outcome::kDone) << job->message;
  const CoupledReport& r = job->report;
  EXPECT_GE(r.loop.design.stations, 2);
  bool added = false;
  for (const auto& it : r.loop.iterations)
    added |= it.change.find("a station inside the field shortens it") != std::string::npos;
  EXPECT_TRUE(added);
  // The longest relocation with the way to a charger now fits the battery.
  EXPECT_LE(r.final_run.longest_task_s, r.loop.design.design_flight_time_min * 60);
  EXPECT_LT(r.final_run.farthest_station_m, 2500);
  // With one station allowed the same field is infeasible, naming the relocation.
  auto one =
      run_coupled(synthetic_formulation(),
                  {{"field.heliostats", "60"}, {"field.min_radius_m", "2500"}, {"coupled.max_stations", "1"}}, o);
  ASSERT_TRUE(one) << one.error().to_string();
  EXPECT_EQ(one->outcome(), heliodrone::Outcome::kInfeasible);
  EXPECT_NE(one->message.find("relocation"), std::string::npos) << one->message;
}

INSTANTIATE_TEST_SUITE_P(
    Plants, PlantFormulation,
    ::testing::Values(Plant{"nsttf", "field-sources/nsttf/layout.csv", 218, true},
                      Plant{"ps10", "field-sources/ps10/layout.csv", 624, true},
                      Plant{"dunhuang-10mw", "field-sources/dunhuang-10mw/layout.csv", 1525, false},
                      Plant{"solar-two", "field-sources/solar-two/layout.csv", 1926, false},
                      Plant{"gemasolar", "field-sources/gemasolar/layout.csv", 2650, false},
                      Plant{"gemasolar-fluxspt", "field-sources/gemasolar-fluxspt/layout.csv", 2649, false},
                      Plant{"woomera", "", 9846, false}, Plant{"solarpilot-test-field", "", 8661, false, true},
                      Plant{"crescent-dunes", "field-sources/crescent-dunes/layout.csv", 10301, false, true},
                      Plant{"crescent-dunes-joint", "field-sources/crescent-dunes/layout.csv", 10301, true, true}),
    [](const ::testing::TestParamInfo<Plant>& info) {
      std::string s = info.param.name;
      std::replace(s.begin(), s.end(), '-', '_');
      return s;
    });

}  // namespace
}  // namespace heliodrone::jobs
