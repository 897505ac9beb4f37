// heliodrone sensitivity as a user runs it: the documented JSON keys, unknown parameter
// names refused with exit 2 and the list of valid ones, the coupled job's final drone, --out
// writing sensitivity.json and the plots whole, and an infeasible formulation exiting 3.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace heliodrone::cli::testing {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const std::string kSource = HELIODRONE_SOURCE_DIR;

fs::path scratch() { return scratch_dir("heliodrone-sensitivity-cli-"); }

bool have_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

TEST(SensitivityCli, JsonCarriesTheKeysTheIssueNames) {
  const auto r =
      run_heliodrone(scratch(), "sensitivity '" + kSource +
                                    "/formulations/thesis-40min.toml' --format json --params "
                                    "design.payload.water_g,physics.altitude_m,design.constraints.thrust_to_weight");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j["constraints"].is_array());
  ASSERT_FALSE(j["constraints"].empty());
  for (const auto& c : j["constraints"]) {
    for (const char* key :
         {"name", "value", "limit", "slack", "active", "multiplier", "objective_if_off", "design_if_off"}) {
      EXPECT_TRUE(c.contains(key)) << key;
    }
  }
  ASSERT_EQ(j["parameters"].size(), 3u);
  EXPECT_EQ(j["parameters"][0]["name"], "design.payload.water_g");
  EXPECT_EQ(j["parameters"][1]["name"], "physics.altitude_m");
  for (const auto& p : j["parameters"]) {
    for (const char* key : {"name", "value", "unit", "d_objective", "d_capacity_mAh", "d_auw_g", "elasticity", "valid",
                            "range", "d_hover_power_w"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
    for (const char* key : {"low", "high", "design_below", "design_above"})
      EXPECT_TRUE(p["range"].contains(key)) << key;
    EXPECT_TRUE(p["valid"].get<bool>()) << p["name"] << ": " << p["why"];
    EXPECT_LE(p["range"]["low"].get<double>(), p["value"].get<double>());
    EXPECT_GE(p["range"]["high"].get<double>(), p["value"].get<double>());
  }
  // Water: heavier with more of it; the flight time binds with a positive shadow price (kg/min).
  EXPECT_GT(j["parameters"][0]["d_auw_g"].get<double>(), 1.0);
  bool flight_time = false;
  for (const auto& c : j["constraints"]) {
    if (c["name"] == "min_flight_time_min") {
      flight_time = true;
      EXPECT_GT(c["multiplier"].get<double>(), 0);
    }
  }
  EXPECT_TRUE(flight_time);
  EXPECT_TRUE(j["design"].is_object());
  EXPECT_TRUE(j["validity"]["valid"].get<bool>());
}

TEST(SensitivityCli, UnknownParameterIsRefusedWithStatusTwoAndTheValidNames) {
  const auto r = run_heliodrone(
      scratch(),
      "sensitivity '" + kSource + "/formulations/thesis-40min.toml' --params design.payload.water_g,physics.altitud_m");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("physics.altitud_m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("physics.altitude_m"), std::string::npos) << "lists the valid names: " << r.err;
  EXPECT_NE(r.err.find("design.constraints.thrust_to_weight"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// Under the default physics for new formulations (data propulsion, lipo battery) the study
// differentiates the leaf the branch-and-bound certifies: the report comes out, and its numbers
// agree with `design` re-run with the parameter moved (continuous capacity: the design is the
// continuous optimum).
TEST(SensitivityCli, TheDataPropulsionAndLipoBatteryReportComesOutWithItsValuesChecked) {
  const std::string f = "'" + kSource +
                        "/formulations/thesis-40min.toml' --set physics.propulsion=data --set "
                        "design.batteries.model=lipo --set design.batteries.capacity_step_mAh=0";
  const auto r = run_heliodrone(
      scratch(), "sensitivity " + f + " --format json --params design.payload.water_g,design.avionics_w");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["validity"]["valid"].get<bool>()) << j["validity"]["why"];
  EXPECT_EQ(j["continuous"]["multipliers_from"], "ipopt");
  EXPECT_NE(j["continuous"]["method"].get<std::string>().find("certified leaf solve"), std::string::npos);
  auto design_objective = [&](const std::string& set) {
    const auto d = run_heliodrone(scratch(), "design " + f + " --format json --set " + set);
    EXPECT_EQ(d.status, 0) << d.err;
    return json::parse(d.out)["objective"]["value"].get<double>();
  };
  const double f0 = j["objective"]["value"].get<double>();
  EXPECT_NEAR(design_objective("design.payload.water_g=800"), f0, 1e-12 * f0);
  // d(mass)/d(water) and d(mass)/d(avionics watts) against `design` at +-100 g and +-10 W.
  ASSERT_EQ(j["parameters"].size(), 2u);
  const auto& water = j["parameters"][0];
  const auto& avionics = j["parameters"][1];
  ASSERT_TRUE(water["valid"].get<bool>() && avionics["valid"].get<bool>()) << water["why"] << avionics["why"];
  EXPECT_EQ(avionics["value"].get<double>(), 20);  // the default for new formulations' physics
  const double dw =
      (design_objective("design.payload.water_g=900") - design_objective("design.payload.water_g=700")) / 200;
  EXPECT_NEAR(water["d_objective"].get<double>(), dw, 0.02 * dw);
  EXPECT_GT(water["d_auw_g"].get<double>(), 1.0);  // more than its own gram: a bigger battery too
  const double da = (design_objective("design.avionics_w=30") - design_objective("design.avionics_w=10")) / 20;
  EXPECT_NEAR(avionics["d_objective"].get<double>(), da, 0.02 * da);
  // The flight time binds with a positive shadow price (kg per minute), as `design` shows.
  bool flight_time = false;
  for (const auto& c : j["constraints"]) {
    if (c["name"] != "min_flight_time_min") continue;
    flight_time = true;
    // Forward: below about 39.5 min another motor wins.
    const double dt = (design_objective("design.required_flight_time_min=40.5") - f0) / 0.5;
    EXPECT_NEAR(c["multiplier"].get<double>(), dt, 0.03 * dt);
  }
  EXPECT_TRUE(flight_time);
}

TEST(SensitivityCli, StudiesTheCoupledJobsFinalDrone) {
  const auto r = run_heliodrone(scratch(), "sensitivity '" + kSource +
                                               "/formulations/thesis-heliostat-cleaning.toml' --format json --params "
                                               "design.payload.water_g,design.required_flight_time_min");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["subject"], "the coupled job's final drone");
  // The loop's fixed point (docs/guide.md: 0.8 L, 40 min, a hexacopter of MN7005 motors).
  EXPECT_NEAR(j["coupled"]["water_per_device_l"].get<double>(), 0.8, 1e-9);
  EXPECT_NEAR(j["coupled"]["design_flight_time_min"].get<double>(), 40, 1e-9);
  EXPECT_EQ(j["design"]["rotors"], 6);
  EXPECT_NEAR(j["parameters"][0]["value"].get<double>(), 800, 1e-9);
  EXPECT_GT(j["parameters"][1]["d_objective"].get<double>(), 0);  // a longer flight needs a heavier drone
}

TEST(SensitivityCli, InfeasibleFormulationExitsThree) {
  const auto r =
      run_heliodrone(scratch(), "sensitivity '" + kSource +
                                    "/formulations/thesis-40min.toml' --set design.required_flight_time_min=400");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("no design"), std::string::npos) << r.err;
}

TEST(SensitivityCli, OutWritesTheReportAndThePlotsWhole) {
  const fs::path out = scratch() / "report";
  fs::remove_all(out);
  const auto r = run_heliodrone(scratch(), "sensitivity '" + kSource +
                                               "/formulations/thesis-40min.toml' --params "
                                               "design.payload.water_g,physics.temperature_c --out '" +
                                               out.string() + "'");
  if (!have_gnuplot()) {
    EXPECT_EQ(r.status, 1);
    EXPECT_FALSE(fs::exists(out / "sensitivity.json"));
    GTEST_SKIP() << "gnuplot is not installed";
  }
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f :
       {"sensitivity.json", "tornado.svg", "tornado.dat", "tornado.gp", "range-design-payload-water_g.svg",
        "range-design-payload-water_g.dat", "range-physics-temperature_c.svg"}) {
    ASSERT_TRUE(fs::exists(out / f)) << f;
    EXPECT_GT(fs::file_size(out / f), 100u) << f;
  }
  const json j = json::parse(slurp(out / "sensitivity.json"));
  EXPECT_EQ(j["files"].size(), 4u);  // the report, the tornado and two range plots
  EXPECT_NE(slurp(out / "range-design-payload-water_g.svg").find("switch at"), std::string::npos);
  // Nothing else is left (no logs, no staging folders).
  int entries = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 10);  // sensitivity.json + 3 plots x (svg, dat, gp)
}

TEST(SensitivityCli, AnUnwritableOutFolderIsRefusedBeforeTheWork) {
  const fs::path blocker = scratch() / "a-file";
  std::ofstream(blocker) << "not a folder";
  const auto r = run_heliodrone(scratch(), "sensitivity '" + kSource + "/formulations/thesis-40min.toml' --out '" +
                                               (blocker / "sub").string() + "'");
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  EXPECT_EQ(r.status, 1);  // an I/O failure
  EXPECT_NE(r.err.find("cannot create the output folder"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(SensitivityCli, EachObjectiveIfOffIsWhatItsCommandGives) {
  // thesis-40min gives its flight time as required_flight_time_min: switched off by that key, its
  // min-mass optimum is 7.4093 kg, the study's objective_if_off.
  const auto dir = scratch();
  auto r = run_heliodrone(dir, "sensitivity '" + kSource +
                                   "/formulations/thesis-40min.toml' --format json --params "
                                   "design.payload.water_g");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  int checked = 0;
  bool flight_time = false;
  for (const auto& c : j["constraints"]) {
    if (c["objective_if_off"].is_null()) continue;
    std::string command = c["if_off_command"].get<std::string>();
    ASSERT_EQ(command.rfind("heliodrone design ", 0), 0u) << command;
    command = command.substr(std::string("heliodrone ").size()) + " --format json";
    const auto d = run_heliodrone(dir, command);
    ASSERT_EQ(d.status, 0) << command << "\n" << d.err;
    const json dj = json::parse(d.out);
    EXPECT_NEAR(dj["objective"]["value"].get<double>(), c["objective_if_off"].get<double>(),
                1e-9 * c["objective_if_off"].get<double>())
        << command;
    EXPECT_EQ(dj["design"]["label"], c["design_if_off"]["label"]) << command;
    if (c["name"] == "min_flight_time_min") {
      flight_time = true;
      EXPECT_NE(command.find("design.required_flight_time_min=false"), std::string::npos) << command;
      EXPECT_NEAR(c["objective_if_off"].get<double>(), 7.4093, 1e-4);
    }
    ++checked;
  }
  EXPECT_TRUE(flight_time);
  EXPECT_GE(checked, 5);
  // The other key switched off while required_flight_time_min gives a number: refused, not ignored.
  r = run_heliodrone(dir, "design '" + kSource +
                              "/formulations/thesis-40min.toml' --set "
                              "design.constraints.min_flight_time_min=false");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.err.find("contradicts"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("thesis-40min.toml:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace heliodrone::cli::testing
