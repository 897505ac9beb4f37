// The shipped formulations' JSON answers held still: each command's output is compared, key by
// key, with the one stored in tests/golden/ when it was last reviewed. A refactoring that moves
// any answer (a chosen component, a mass, a front's points, a stated default) fails here with the
// path of the first value that moved. Run times ("seconds") are left out; everything else is
// compared, strings and integers exactly, other numbers to 1e-9 relative, which is tighter than
// anything the output rounds to and looser than the last bits an -O1 sanitizer build may differ in.
//
// After a change that is meant to move an answer, review the difference and store the new output:
//   HELIODRONE_UPDATE_GOLDEN=1 build/heliodrone_tests --gtest_filter='Golden*'
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace heliodrone::cli::testing {
namespace {

const std::filesystem::path kSource = HELIODRONE_SOURCE_DIR;

struct GoldenCase {
  std::string name;  // tests/golden/<name>.json
  std::string args;  // run from the source folder, with --format json appended
};

std::ostream& operator<<(std::ostream& os, const GoldenCase& c) { return os << c.name; }

// Run times, the one thing in the JSON that is not an answer.
bool is_volatile(const std::string& key) { return key == "seconds"; }

nlohmann::json without_volatile(const nlohmann::json& j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : j.items()) {
      if (!is_volatile(k)) out[k] = without_volatile(v);
    }
    return out;
  }
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(without_volatile(v));
    return out;
  }
  return j;
}

// The differences between expected and actual, by JSON path; at most `limit` of them.
void compare(const nlohmann::json& want, const nlohmann::json& got, const std::string& path,
             std::vector<std::string>& diffs, std::size_t limit = 20) {
  if (diffs.size() >= limit) return;
  if (want.is_number_float() || got.is_number_float()) {
    if (!want.is_number() || !got.is_number()) {
      diffs.push_back(fmt::format("{}: {} -> {}", path, want.dump(), got.dump()));
      return;
    }
    const double a = want.get<double>(), b = got.get<double>();
    if (std::abs(a - b) > 1e-9 * std::max({1.0, std::abs(a), std::abs(b)})) {
      diffs.push_back(fmt::format("{}: {:.17g} -> {:.17g}", path, a, b));
    }
    return;
  }
  if (want.type() != got.type()) {
    diffs.push_back(fmt::format("{}: {} -> {}", path, want.dump(), got.dump()));
    return;
  }
  if (want.is_object()) {
    for (const auto& [k, v] : want.items()) {
      if (!got.contains(k)) {
        diffs.push_back(fmt::format("{}.{}: gone", path, k));
      } else {
        compare(v, got[k], path + "." + k, diffs, limit);
      }
    }
    for (const auto& [k, v] : got.items()) {
      if (!want.contains(k)) diffs.push_back(fmt::format("{}.{}: new", path, k));
    }
  } else if (want.is_array()) {
    if (want.size() != got.size()) {
      diffs.push_back(fmt::format("{}: {} entries -> {}", path, want.size(), got.size()));
    }
    for (std::size_t i = 0; i < std::min(want.size(), got.size()); ++i) {
      compare(want[i], got[i], fmt::format("{}[{}]", path, i), diffs, limit);
    }
  } else if (want != got) {
    diffs.push_back(fmt::format("{}: {} -> {}", path, want.dump(), got.dump()));
  }
}

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, TheAnswerIsTheStoredOne) {
  const GoldenCase& c = GetParam();
  const auto dir = scratch_dir("golden-");
  // Relative paths, as a user types them and as the JSON then names them.
  std::filesystem::current_path(kSource);
  const auto r = run_heliodrone(dir, c.args + " --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json got = without_volatile(nlohmann::json::parse(r.out));
  const auto file = kSource / "tests" / "golden" / (c.name + ".json");
  if (std::getenv("HELIODRONE_UPDATE_GOLDEN") != nullptr) {
    std::ofstream(file) << got.dump(1) << "\n";
    GTEST_SKIP() << "stored " << file;
  }
  ASSERT_TRUE(std::filesystem::exists(file)) << file << " is missing (HELIODRONE_UPDATE_GOLDEN=1 stores it)";
  const nlohmann::json want = nlohmann::json::parse(slurp(file));
  std::vector<std::string> diffs;
  compare(want, got, c.name, diffs);
  std::string all;
  for (const auto& d : diffs) all += "\n  " + d;
  EXPECT_TRUE(diffs.empty()) << "heliodrone " << c.args << " moved from " << file << ":" << all;
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, Golden,
    ::testing::Values(GoldenCase{"main-job", "design formulations/thesis-heliostat-cleaning.toml"},
                      GoldenCase{"thesis-40min", "design formulations/thesis-40min.toml"},
                      GoldenCase{"thesis-reference", "design formulations/thesis-reference.toml"},
                      GoldenCase{"thesis-table-4-4", "sweep formulations/thesis-table-4-4.toml"},
                      GoldenCase{"thesis-field", "path formulations/thesis-field.toml"},
                      GoldenCase{"range-20km", "design formulations/range-20km.toml"},
                      GoldenCase{"thesis-40min-front",
                                 "pareto formulations/thesis-40min.toml --objectives mass,flight-time"},
                      GoldenCase{"thesis-40min-sensitivity", "sensitivity formulations/thesis-40min.toml"}),
    [](const auto& info) {
      std::string n = info.param.name;
      for (auto& ch : n) {
        if (ch == '-') ch = '_';
      }
      return n;
    });

}  // namespace
}  // namespace heliodrone::cli::testing
