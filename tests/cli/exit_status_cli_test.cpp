// The exit statuses of README.md's table, one test per class, through the program as a user runs
// it: 0 done; 1 a file that cannot be read or written; 2 bad input (file, option, value), with
// nothing on stdout; 3 infeasible. (130 / 143 for SIGINT / SIGTERM: output_cli_test.cpp.)
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using heliodrone::cli::testing::RunResult;

fs::path scratch() { return heliodrone::cli::testing::scratch_dir("exit_cli_"); }

RunResult run(const std::string& args) { return heliodrone::cli::testing::run_heliodrone(scratch(), args); }

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p.string();
}

const std::string kField = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-field.toml";
const std::string kCatalog = std::string(HELIODRONE_SOURCE_DIR) + "/catalog";

void expect_status(const std::string& args, int status, const std::string& message) {
  const RunResult r = run(args);
  EXPECT_EQ(r.status, status) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\nstderr: " << r.err << "\nwanted: " << message;
  if (status != 0) {
    EXPECT_TRUE(r.out.empty()) << args << "\nstdout: " << r.out;
  }
}

TEST(ExitStatus, ZeroWhenDone) {
  EXPECT_EQ(run("path '" + kField + "'").status, 0);
  EXPECT_EQ(run("catalog check '" + kCatalog + "'").status, 0);
}

TEST(ExitStatus, OneWhenAFileCannotBeReadOrWritten) {
  expect_status("path '" + (scratch() / "missing.toml").string() + "'", 1, "cannot open formulation file");
  expect_status("path '" + kField + "' --field '" + (scratch() / "missing.csv").string() + "'", 1,
                "cannot open layout file");
  expect_status("catalog check '" + (scratch() / "no-catalogue").string() + "'", 1, "cannot open file");
  const std::string file = write("plain-file", "a file, not a folder\n");
  expect_status("path '" + kField + "' --svg '" + file + "/path.svg'", 1, "plain-file: is not a folder");
  expect_status("catalog synth --motors 3 --propellers 3 --out '" + file + "/cat'", 1,
                "cannot create the output folder");
  expect_status("path '" + kField + "' --timeline '" + scratch().string() + "'", 1, "is a folder");
  // A formulation outside the repository: its default catalogue (its folder/../catalog) is not
  // there, and the message says where the folder came from and how to give another.
  fs::create_directories(scratch() / "mine");
  const fs::path mine = scratch() / "mine" / "mine.toml";
  std::ofstream(mine) << "[design]\nobjective = \"min-mass\"\nrequired_flight_time_min = 25\nrotors = [4]\n"
                         "[design.masses]\nframe_g = 2000\n[design.payload]\ndevice_g = 2500\n";
  expect_status("design '" + mine.string() + "'", 1, "the catalogue folder does not exist (chosen by: default");
  expect_status("design '" + mine.string() + "'", 1, "give --catalog DIR");
  EXPECT_EQ(run("design '" + mine.string() + "' --catalog '" + kCatalog + "' --no-explain").status, 0);
}

TEST(ExitStatus, TwoForBadInputWithItsPosition) {
  // Options: non-finite, out of range, or meaningless without the option they qualify.
  const std::string layout = write("one.csv", "id,x,y\na,0,50\n");
  expect_status("path '" + kField + "' --field '" + layout + "' --mirror-area-m2 inf", 2,
                "--mirror-area-m2: inf must be in (0, 1000] m^2");
  expect_status("path '" + kField + "' --field '" + layout + "' --mirror-area-m2 0", 2, "--mirror-area-m2");
  expect_status("path '" + kField + "' --mirror-area-m2 3", 2, "--mirror-area-m2: applies to --field only");
  expect_status("path '" + kField + "' --field-format csv", 2, "--field-format: applies to --field only");
  expect_status("path '" + kField + "' --water-l inf", 2, "--water-l: inf must be in (0, 100] L");
  expect_status("path '" + kField + "' --water-l 1e9", 2, "--water-l");
  expect_status("path '" + kField + "' --devices 65", 2, "--devices");
  expect_status("path '" + kField + "' --svg same.svg --timeline same.svg", 2, "--timeline: is the same file as --svg");
  expect_status("path '" + kField + "' --sweep-devices 1..3 --svg s.svg", 2, "--svg: draws one run");
  expect_status("catalog synth --motors 0 --out '" + (scratch() / "cat").string() + "'", 2, "motors = 0");
  // A formulation without a subcommand: which subcommands take it.
  expect_status("'" + kField + "'", 2, "is a formulation: give a subcommand first, e.g. `heliodrone design");
  EXPECT_FALSE(fs::exists(scratch() / "cat"));
  // Files: a cell out of range, named by file, line and column.
  const std::string far = write("far.csv", "id,x,y\na,0,50\nb,1e300,50\n");
  expect_status("path '" + kField + "' --field '" + far + "'", 2, "far.csv:3:3: x: 1e300 is out of range");
  const std::string cr = write("cr.csv", "id,x,y\ra,0,50\rb,nan,50\r");
  expect_status("path '" + kField + "' --field '" + cr + "'", 2, "cr.csv:3:3: x: 'nan' is not a finite number");
}

TEST(ExitStatus, ThreeWhenInfeasible) {
  // A 30 s battery: not one relocation and the way back (a tank smaller than a heliostat's need
  // is cleaned in several fills, so it is no longer infeasible).
  expect_status("path '" + write("tiny-battery.toml", "[path]\nflight_time_min = 0.5\ncharging = true\n") + "'", 3,
                "more than the battery");
  const std::string tiny =
      write("tiny.toml", "[field]\nkind = \"heliopod\"\nheliostats = 60\n[path]\nflight_time_min = 1e-8\n");
  expect_status("path '" + tiny + "'", 3, "battery cycles a day, more than 1440");
}

}  // namespace
