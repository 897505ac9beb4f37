// `heliodrone design` on a coupled formulation (and `heliodrone` with no arguments), run as a program: the default
// formulation end to end with --out (every file it names exists and parses), JSON on stdout, a period that cannot be
// met reported as infeasible with exit status 3, and bad [coupled] keys refused with exit status 2.
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using heliodrone::cli::testing::RunResult;
using heliodrone::cli::testing::slurp;

fs::path scratch() { return heliodrone::cli::testing::scratch_dir("coupled_cli_"); }

RunResult run(const std::string& args) { return heliodrone::cli::testing::run_heliodrone(scratch(), args); }

bool have_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

const std::string kDefault = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-heliostat-cleaning.toml";

std::string with_lines(const std::string& text, const std::string& after, const std::string& lines) {
  std::string s = text;
  const auto at = s.find(after);
  EXPECT_NE(at, std::string::npos) << after;
  s.insert(at + after.size(), lines);
  return s;
}

TEST(CoupledCli, NoArgumentsRunsTheMainJob) {
  const auto r = run("");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("thesis-heliostat-cleaning"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("The joint optimum"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hover time"), std::string::npos) << r.out;
}

TEST(CoupledCli, DefaultFormulationWritesEveryFileItNames) {
  const fs::path out = scratch() / "results";
  fs::remove_all(out);
  auto r = run("design '" + kDefault + "' --out '" + out.string() + "'");
  if (!have_gnuplot()) {
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("gnuplot"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "design.json"));
    GTEST_SKIP() << "gnuplot is not installed";
  }
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* section :
       {"The loop", "The drone", "The flight path", "The joint optimum", "motor", "propeller", "battery", "ESC",
        "thrust at hover", "mass without payload", "payload", "hover time", "price", "water per device", "airborne",
        "idle per set", "total time", "cycles per day", "drones"}) {
    EXPECT_NE(r.out.find(section), std::string::npos) << section;
  }
  // Every file the summary names exists, and each parses as what it claims to be.
  int named = 0;
  for (const char* name : {"design.json", "path.svg", "timeline.csv", "hover-time.svg", "field-path.svg"}) {
    const fs::path p = out / name;
    EXPECT_NE(r.out.find(p.string()), std::string::npos) << name;
    ASSERT_TRUE(fs::exists(p)) << p;
    ++named;
    const std::string text = slurp(p);
    const std::string n = name;
    if (n.ends_with(".svg")) {
      EXPECT_NE(text.find("<svg"), std::string::npos) << name;
      EXPECT_NE(text.find("</svg>"), std::string::npos) << name;
    }
  }
  EXPECT_EQ(named, 5);
  const auto j = nlohmann::json::parse(slurp(out / "design.json"));
  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_EQ(j.at("loop").at("devices"), 4);
  EXPECT_EQ(j.at("loop").at("cycles_per_day"), 2);
  EXPECT_NEAR(j.at("loop").at("water_per_device_l").get<double>(), 0.8, 1e-9);
  EXPECT_GT(j.at("loop").at("drone").at("flight_time_min").get<double>(), 39.9);
  EXPECT_FALSE(j.at("joint").at("best").is_null());
  EXPECT_LE(j.at("joint").at("value").get<double>(), j.at("joint").at("loop_value").get<double>() + 1e-6);
  const std::string csv = slurp(out / "timeline.csv");
  EXPECT_EQ(csv.rfind("t_s,duration_s,drone", 0), 0u) << csv.substr(0, 80);
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 1000);
  // The hover plot marks the design; the field plot draws the station.
  EXPECT_NE(slurp(out / "hover-time.svg").find("design:"), std::string::npos);
  EXPECT_NE(slurp(out / "field-path.svg").find("station"), std::string::npos);
}

TEST(CoupledCli, JsonOnStdout) {
  auto r = run("design '" + kDefault + "' --format json --no-joint");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_TRUE(j.at("joint").is_null());
  EXPECT_EQ(j.at("loop").at("path").at("cycles"), 2);
  EXPECT_EQ(j.at("loop").at("iterations").size(), 2u);
}

TEST(CoupledCli, PeriodThatCannotBeMetIsInfeasibleWithStatusThree) {
  // One working hour a day and one drone: the field cannot be cleaned in 7 days.
  std::string text = slurp(kDefault);
  text = with_lines(text, "cleaning_period_days = 7\n", "working_hours_per_day = 1\n");
  const std::string limit = "max_drones = 2";
  text.replace(text.find(limit), limit.size(), "max_drones = 1");
  const fs::path f = scratch() / "short-days.toml";
  std::ofstream(f) << text;
  // Keep the shipped catalogue: the formulation's folder changed.
  const std::string catalog = std::string(HELIODRONE_SOURCE_DIR) + "/catalog";
  const fs::path out = scratch() / "none";
  fs::remove_all(out);
  auto r = run("design '" + f.string() + "' --catalog '" + catalog + "' --format json --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "infeasible");
  EXPECT_NE(j.at("message").get<std::string>().find("cleaning period cannot be met"), std::string::npos)
      << j.at("message");
  EXPECT_FALSE(fs::exists(out / "design.json"));  // no design passed off as a result
}

TEST(CoupledCli, MissingGnuplotRefusesOutBeforeWritingAnything) {
  const fs::path out = scratch() / "results";
  fs::remove_all(out);
  // A PATH without gnuplot (the program is named by its full path).
  const std::string cmd = std::string("env PATH=/nonexistent '") + HELIODRONE_BINARY + "' design '" + kDefault +
                          "' --out '" + out.string() + "' > /dev/null 2> '" + (scratch() / "err").string() + "'";
  fs::remove_all(out);
  const int raw = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 1);
  EXPECT_NE(slurp(scratch() / "err").find("gnuplot is not installed"), std::string::npos) << slurp(scratch() / "err");
  EXPECT_FALSE(fs::exists(out / "design.json"));
  EXPECT_FALSE(fs::exists(out / "path.svg"));
}

TEST(CoupledCli, UnknownCoupledKeyIsRefusedWithItsLine) {
  std::string text = slurp(kDefault);
  text = with_lines(text, "[coupled]\n", "cycles_max = 3\n");
  const fs::path f = scratch() / "typo.toml";
  std::ofstream(f) << text;
  auto r = run("design '" + f.string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("typo.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("coupled.cycles_max"), std::string::npos) << r.err;
}

}  // namespace
