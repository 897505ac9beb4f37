// The README and the documents of docs/ held to the program: their runnable commands run, and
// the figures they quote beside them are read out of their own sentences (a pattern per claim,
// each in the file it lives in) and compared with what the program prints, within the rounding
// the text shows. A sentence reworded so that its pattern no longer matches fails too, so a claim
// cannot drift out of the test unseen; so does a link to a file or heading that is not there. The
// library snippet of docs/library.md is compiled and run against the installed tree by
// tests/consumer/run.sh.
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace heliodrone::cli::testing {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
const std::string kSource = HELIODRONE_SOURCE_DIR;

// The documents, by path from the repository root: README.md and every docs/*.md, as shipped.
using Documents = std::map<std::string, std::string>;
Documents documents() {
  Documents docs{{"README.md", slurp(fs::path(kSource) / "README.md")}};
  for (const auto& e : fs::directory_iterator(fs::path(kSource) / "docs")) {
    if (e.path().extension() == ".md") docs["docs/" + e.path().filename().string()] = slurp(e.path());
  }
  return docs;
}

std::string formulation(const std::string& name) { return "'" + kSource + "/formulations/" + name + "'"; }

// A document with every run of white space (line breaks included) made one space, so that a
// sentence matches whatever its line wrapping.
std::string flattened(const std::string& text) {
  std::string out;
  bool space = false;
  for (char c : text) {
    if (c == ' ' || c == '\n' || c == '\t' || c == '\r') {
      space = true;
      continue;
    }
    if (space && !out.empty()) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

// A figure as a document writes it ("27 000", "0.85", "five"), with the half-unit of its last
// digit: the rounding it shows.
struct Figure {
  double value = 0;
  double rounding = 0;
};
Figure figure(std::string text) {
  static const std::map<std::string, double> words{{"one", 1},  {"two", 2}, {"three", 3}, {"four", 4},
                                                   {"five", 5}, {"six", 6}, {"seven", 7}};
  if (auto w = words.find(text); w != words.end()) return {w->second, 0.5};
  std::string digits;
  for (char c : text) {
    if (c != ' ') digits += c;
  }
  const auto dot = digits.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(digits.size() - dot - 1);
  return {std::stod(digits), 0.5 * std::pow(10.0, -decimals)};
}

struct Claim {
  std::string file;  // the document that says it, from the repository root
  std::string what;
  std::string pattern;  // over the flattened document; each group is a figure
  std::string args;     // heliodrone's arguments (JSON output)
  // The program's values for the groups, in order. A pair of groups "H h M min" is one value in
  // minutes: give it as {minutes, kHoursMinutes} (the next value is skipped).
  std::function<std::vector<double>(const json&)> values;
};
constexpr double kHoursMinutes = -12345.0;

double field_minutes(const json& point) { return point["field_time_s"].get<double>() / 60.0; }

const std::string kGuide = "docs/guide.md";

std::vector<Claim> claims() {
  const std::string coupled = formulation("thesis-heliostat-cleaning.toml");
  const std::string thesis40 = formulation("thesis-40min.toml");
  return {
      {kGuide, "min-fleet-cost joint optimum",
       R"(min-fleet-cost \(default\): (\d+) device per drone, (\d+) cycles a day, ([\d.]+) L per device, a (\d+)-rotor MN7005 drone with ([\d ]+) mAh: (\d+) USD against the loop's (\d+) USD)",
       "design " + coupled + " --format json",
       [](const json& j) {
         const auto& b = j["joint"]["best"];
         return std::vector<double>{b["devices"].get<double>(),
                                    b["cycles_per_day"].get<double>(),
                                    b["water_per_device_l"].get<double>(),
                                    b["drone"]["rotors"].get<double>(),
                                    b["drone"]["capacity_mAh"].get<double>(),
                                    b["fleet_cost_usd"].get<double>(),
                                    j["loop"]["fleet_cost_usd"].get<double>()};
       }},
      {kGuide, "min-fleet-cost field time",
       R"(the field then takes (\d+) h (\d+) min of the 168 h period instead of (\d+) h (\d+) min)",
       "design " + coupled + " --format json",
       [](const json& j) {
         return std::vector<double>{field_minutes(j["joint"]["best"]), kHoursMinutes, field_minutes(j["loop"]),
                                    kHoursMinutes};
       }},
      {kGuide, "min-field-time joint optimum",
       R"(min-field-time: (\d+) drones of (\d+) devices, (\d+) cycles a day, ([\d.]+) L per fill: (\d+) h (\d+) min)",
       "design " + coupled + " --joint-objective min-field-time --format json",
       [](const json& j) {
         const auto& b = j["joint"]["best"];
         return std::vector<double>{b["drones"].get<double>(),
                                    b["devices"].get<double>(),
                                    b["cycles_per_day"].get<double>(),
                                    b["water_per_device_l"].get<double>(),
                                    field_minutes(b),
                                    kHoursMinutes};
       }},
      {kGuide, "max-flight-time joint optimum",
       R"(max-flight-time: an (\d+)-rotor drone with ([\d ]+) mAh, ([\d.]+) min\.)",
       "design " + coupled + " --joint-objective max-flight-time --format json",
       [](const json& j) {
         const auto& d = j["joint"]["best"]["drone"];
         return std::vector<double>{d["rotors"].get<double>(), d["capacity_mAh"].get<double>(),
                                    d["flight_time_min"].get<double>()};
       }},
      {kGuide, "the finite mass/flight-time front",
       R"(`thesis-40min.toml --objectives mass,flight-time`: (\d+) points and (\w+) switch points)",
       "pareto " + thesis40 + " --objectives mass,flight-time --format json",
       [](const json& j) {
         return std::vector<double>{j["listing"]["found"].get<double>(),
                                    static_cast<double>(j["switch_points"].size())};
       }},
      {kGuide, "the finite cost/flight-time front", R"(`cost,flight-time` (\d+) points\))",
       "pareto " + thesis40 + " --objectives cost,flight-time --format json",
       [](const json& j) { return std::vector<double>{static_cast<double>(j["points"].size())}; }},
      {kGuide, "the finite three-objective front",
       R"(`cost,mass,flight-time` on thesis-40min has (\d+) points, (\d+) listed by default)",
       "pareto " + thesis40 + " --objectives cost,mass,flight-time --format json",
       [](const json& j) {
         return std::vector<double>{j["listing"]["found"].get<double>(), j["listing"]["listed"].get<double>()};
       }},
      {kGuide, "the continuous front with 4, 6 and 8 rotors",
       R"((\d+) points from (\d+) g at (\d+) min to (\d+) g at ([\d.]+) min \(the longest flight any design reaches\))",
       "pareto " + thesis40 +
           " --objectives mass,flight-time --set 'design.rotors=[4,6,8]' --set design.batteries.capacity_step_mAh=0 "
           "--set design.required_flight_time_min=10 --format json",
       [](const json& j) {
         const auto& p = j["points"];
         const auto& last = p[p.size() - 1]["objectives"];
         return std::vector<double>{static_cast<double>(p.size()), p[0]["objectives"]["mass"].get<double>(),
                                    p[0]["objectives"]["flight-time"].get<double>(), last["mass"].get<double>(),
                                    last["flight-time"].get<double>()};
       }},
      {kGuide, "its knee", R"(the knee is the MN7005 on 8 rotors at (\d+) g, ([\d.]+) min)",
       "pareto " + thesis40 +
           " --objectives mass,flight-time --set 'design.rotors=[4,6,8]' --set design.batteries.capacity_step_mAh=0 "
           "--set design.required_flight_time_min=10 --format json",
       [](const json& j) {
         const auto& k = j["points"][j["knee"].get<std::size_t>()];
         EXPECT_NE(k["design"]["label"].get<std::string>().find("mn7005"), std::string::npos);
         EXPECT_EQ(k["design"]["rotors"], 8);
         return std::vector<double>{k["objectives"]["mass"].get<double>(),
                                    k["objectives"]["flight-time"].get<double>()};
       }},
      {kGuide, "the water's range",
       R"(to (\d+) g \(from (\d+) g\); then a P80 Kv100 on 32 x 11 in at ([\d ]+) mAh, ([\d.]+) kg; the MN701S wins again from (\d+) g)",
       "sensitivity " + thesis40 + " --params design.payload.water_g --format json",
       [](const json& j) {
         const auto& p = j["parameters"][0];
         const auto& hi = p["range"]["high_end"];
         return std::vector<double>{p["range"]["high"].get<double>(), p["value"].get<double>(),
                                    hi["design"]["capacity_mAh"].get<double>(), hi["objective"].get<double>(),
                                    hi["returns_at"].get<double>()};
       }},
      {kGuide, "the flight time's shadow price",
       R"(The required flight time's shadow price is ([\d.]+) kg per minute \((\d+) mAh per minute\))",
       "sensitivity " + thesis40 + " --params design.required_flight_time_min --format json",
       [](const json& j) {
         double mu = NAN;
         for (const auto& c : j["constraints"]) {
           if (c["name"] == "min_flight_time_min") mu = c["multiplier"].get<double>();
         }
         return std::vector<double>{mu, j["parameters"][0]["d_capacity_mAh"].get<double>()};
       }},
  };
}

// What is wrong with the documents' claims ("" each when right): a document that is not there,
// a pattern that matches nothing in its document, a command that fails, a figure off by more than
// its rounding.
std::vector<std::string> check_claims(const Documents& docs, std::map<std::string, json>& runs) {
  std::map<std::string, std::string> texts;
  for (const auto& [file, text] : docs) texts[file] = flattened(text);
  std::vector<std::string> wrong;
  for (const auto& c : claims()) {
    const auto text = texts.find(c.file);
    if (text == texts.end()) {
      wrong.push_back(c.what + ": " + c.file + " is not there");
      continue;
    }
    std::smatch m;
    if (!std::regex_search(text->second, m, std::regex(c.pattern))) {
      wrong.push_back(c.what + ": " + c.file + " no longer says it (pattern " + c.pattern + ")");
      continue;
    }
    if (!runs.count(c.args)) {
      const auto r = run_heliodrone(scratch_dir("readme-"), c.args);
      if (r.status != 0) {
        wrong.push_back(fmt::format("{}: `heliodrone {}` exited {}: {}", c.what, c.args, r.status, r.err));
        continue;
      }
      runs[c.args] = json::parse(r.out);
    }
    const std::vector<double> v = c.values(runs[c.args]);
    if (v.size() != m.size() - 1) {
      wrong.push_back(fmt::format("{}: {} groups, {} values", c.what, m.size() - 1, v.size()));
      continue;
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i + 1 < v.size() && v[i + 1] == kHoursMinutes) {
        const double said = figure(m[i + 1]).value * 60 + figure(m[i + 2]).value;
        if (!(std::abs(v[i] - said) < 1.0)) {
          wrong.push_back(fmt::format("{}: {} says {} h {} min, the program {:.2f} min", c.what, c.file, m[i + 1].str(),
                                      m[i + 2].str(), v[i]));
        }
        ++i;
        continue;
      }
      const Figure f = figure(m[i + 1]);
      if (!(std::abs(v[i] - f.value) <= f.rounding * (1 + 1e-9) + 1e-12)) {
        wrong.push_back(fmt::format("{}: {} says {}, the program {}", c.what, c.file, m[i + 1].str(), v[i]));
      }
    }
  }
  return wrong;
}

TEST(Readme, EveryQuotedFigureIsWhatTheProgramPrints) {
  std::map<std::string, json> runs;
  const auto wrong = check_claims(documents(), runs);
  for (const auto& w : wrong) ADD_FAILURE() << w;
  EXPECT_GE(runs.size(), 7u);
}

TEST(Readme, AWrongFigureInACopyOfTheDocumentsFails) {
  std::map<std::string, json> runs;
  Documents docs = documents();
  std::string& guide = docs[kGuide];
  const std::string right = "2 cycles a day, 0.85 L per fill";
  const auto at = guide.find(right);
  ASSERT_NE(at, std::string::npos);
  guide.replace(at, right.size(), "2 cycles a day, 0.95 L per fill");
  const auto wrong = check_claims(docs, runs);
  ASSERT_EQ(wrong.size(), 1u);
  EXPECT_NE(wrong[0].find("0.95"), std::string::npos) << wrong[0];
  EXPECT_NE(wrong[0].find(kGuide), std::string::npos) << wrong[0];
  // A sentence reworded out of its pattern fails as well, naming the file it was in.
  docs = documents();
  std::string reworded = flattened(docs[kGuide]);
  const auto knee = reworded.find("the knee is the MN7005");
  ASSERT_NE(knee, std::string::npos);
  reworded.replace(knee, 22, "its knee: the MN7005");
  docs[kGuide] = reworded;
  const auto missing = check_claims(docs, runs);
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_NE(missing[0].find(kGuide + " no longer says it"), std::string::npos) << missing[0];
  // So does a claim whose document is gone (moved without its claims).
  docs = documents();
  docs.erase(kGuide);
  const auto gone = check_claims(docs, runs);
  EXPECT_EQ(gone.size(), claims().size());
  EXPECT_NE(gone[0].find(kGuide + " is not there"), std::string::npos) << gone[0];
}

// The documents' runnable commands (the README quick start's sweep example; the guide's fenced
// Pareto example without its --out, which needs gnuplot) exit 0.
TEST(Readme, ItsCommandsRun) {
  const Documents docs = documents();
  const std::string sweep = "bash scripts/run.sh sweep formulations/thesis-table-4-4.toml --format json";
  ASSERT_NE(docs.at("README.md").find(sweep), std::string::npos) << "README.md no longer shows the sweep example";
  auto r = run_heliodrone(scratch_dir("readme-"), "sweep " + formulation("thesis-table-4-4.toml") + " --format json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NO_THROW((void)json::parse(r.out));
  const std::string pareto =
      "heliodrone pareto formulations/thesis-40min.toml --objectives mass,flight-time \\\n"
      "    --set 'design.rotors=[4,6,8]' --set design.batteries.capacity_step_mAh=0 \\\n"
      "    --set design.required_flight_time_min=10 --out front/";
  EXPECT_NE(docs.at(kGuide).find(pareto), std::string::npos)
      << "the fenced Pareto example of " << kGuide << " changed: update this test";
}

// The anchors of a document's headings as GitHub makes them: lower case, punctuation other than
// '-' and '_' dropped, each space a '-'; a repeated heading gets -1, -2, ...
std::set<std::string> anchors(const std::string& text) {
  std::set<std::string> out;
  std::map<std::string, int> seen;
  bool fence = false;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) fence = !fence;
    const auto start = line.find_first_not_of('#');
    if (fence || line.empty() || line[0] != '#' || start == std::string::npos || line[start] != ' ') continue;
    std::string slug;
    for (const char c : line.substr(start + 1)) {
      const auto u = static_cast<unsigned char>(c);
      if (std::isalnum(u)) slug += static_cast<char>(std::tolower(u));
      if (c == ' ' || c == '-') slug += '-';
      if (c == '_') slug += '_';
    }
    const int n = seen[slug]++;
    out.insert(n == 0 ? slug : slug + "-" + std::to_string(n));
  }
  return out;
}

// Every relative link of the documents leads to a file that is there and, for a document, to one
// of its headings: the split into docs/ moved sections, and a link left pointing at the old place
// fails here.
TEST(Readme, EveryLinkOfTheDocumentsLeadsSomewhere) {
  const Documents docs = documents();
  const std::regex link(R"(\]\(([^)\s]+)\))");
  std::size_t checked = 0;
  for (const auto& [file, text] : docs) {
    std::string prose;  // the text outside fenced code
    bool fence = false;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("```", 0) == 0) fence = !fence;
      if (!fence) prose += line + "\n";
    }
    for (std::sregex_iterator m(prose.begin(), prose.end(), link), end; m != end; ++m) {
      const std::string target = (*m)[1];
      if (target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0) continue;
      const auto hash = target.find('#');
      const std::string path = target.substr(0, hash);
      const fs::path resolved =
          path.empty() ? fs::path(kSource) / file : (fs::path(kSource) / file).parent_path() / path;
      ++checked;
      if (!fs::exists(resolved)) {
        ADD_FAILURE() << file << ": the link to " << target << " leads to no file";
        continue;
      }
      if (hash == std::string::npos) continue;
      const std::string anchor = target.substr(hash + 1);
      if (!anchors(slurp(resolved)).count(anchor)) {
        ADD_FAILURE() << file << ": the link to " << target << " leads to no heading of "
                      << resolved.lexically_normal().lexically_relative(kSource).string();
      }
    }
  }
  EXPECT_GE(checked, 30u);
}

TEST(Readme, AnchorsAreGitHubs) {
  const auto a = anchors(
      "# heliodrone\n## The thesis's sweep: `heliodrone sweep`\n"
      "```sh\n# not a heading\n```\n"
      "### Formulation sections `[drone]`, `[battery]` and `[sweep]`\n## Library layout\n"
      "### Library layout\n## 3. The coupled loop\n");
  EXPECT_EQ(a, (std::set<std::string>{"heliodrone", "the-thesiss-sweep-heliodrone-sweep",
                                      "formulation-sections-drone-battery-and-sweep", "library-layout",
                                      "library-layout-1", "3-the-coupled-loop"}));
}

}  // namespace
}  // namespace heliodrone::cli::testing
