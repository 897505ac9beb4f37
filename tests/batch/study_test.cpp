// The study reader: designs of experiments make the cases they should, the reference documents
// every key and the corpus holds each, and bad studies are refused with their position.
#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "batch/doe.hpp"
#include "batch/study.hpp"
#include "batch/study_keys.hpp"
#include "batch_test_support.hpp"
#include "cli/cli_runner.hpp"

namespace heliodrone::batch {
namespace {

using testing::kCorpus;
using testing::kSource;
namespace fs = std::filesystem;

const std::string kFormulation = (kSource / "formulations" / "thesis-40min.toml").string();

Expected<Study> parse(const std::string& body, const std::string& file = "study.toml") {
  return parse_study("[study]\nformulation = \"" + kFormulation + "\"\n" + body, file);
}

TEST(Doe, AFullFactorialVariesTheFirstParameterSlowest) {
  const auto cases = full_factorial({2, 3}, 100);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[0], (std::vector<int>{0, 0}));
  EXPECT_EQ(cases[1], (std::vector<int>{0, 1}));
  EXPECT_EQ(cases[3], (std::vector<int>{1, 0}));
  EXPECT_EQ(cases[5], (std::vector<int>{1, 2}));
  EXPECT_THROW(full_factorial({1000, 1000, 1000}, 1000000), std::length_error);
}

TEST(Doe, ALatinHypercubeUsesEveryStratumOnceInEachDimensionAndRepeatsWithItsSeed) {
  const int n = 50;
  const auto u = latin_hypercube(n, 3, 7);
  for (int d = 0; d < 3; ++d) {
    std::set<int> strata;
    for (const auto& p : u) {
      ASSERT_GE(p[d], 0.0);
      ASSERT_LT(p[d], 1.0);
      strata.insert(static_cast<int>(p[d] * n));
    }
    EXPECT_EQ(strata.size(), static_cast<std::size_t>(n)) << "dimension " << d;
  }
  EXPECT_EQ(u, latin_hypercube(n, 3, 7));
  EXPECT_NE(u, latin_hypercube(n, 3, 8));
  // The dimensions are paired by independent permutations, not the same one.
  int same = 0;
  for (const auto& p : u) same += static_cast<int>(p[0] * n) == static_cast<int>(p[1] * n);
  EXPECT_LT(same, 10);
}

TEST(Doe, DistributionsHaveTheirQuantiles) {
  Distribution uni{Distribution::Kind::kUniform, 2, 6};
  EXPECT_DOUBLE_EQ(uni.quantile(0.25), 3.0);
  Distribution log{Distribution::Kind::kLogUniform, 1, 100};
  EXPECT_NEAR(log.quantile(0.5), 10.0, 1e-12);
  const double inf = std::numeric_limits<double>::infinity();
  Distribution normal{Distribution::Kind::kNormal, -inf, inf, 5, 2};
  EXPECT_NEAR(normal.quantile(0.5), 5.0, 1e-12);
  EXPECT_NEAR(normal.quantile(0.8413447460685429), 7.0, 1e-9);  // one sd above
  Distribution truncated{Distribution::Kind::kNormal, 4, 6, 5, 10};
  for (double u : {0.0, 0.01, 0.5, 0.99}) {
    const double v = truncated.quantile(u);
    EXPECT_GE(v, 4.0);
    EXPECT_LE(v, 6.0);
  }
  EXPECT_NEAR(truncated.quantile(0.5), 5.0, 1e-12);  // symmetric truncation keeps the median
  EXPECT_FALSE(Distribution({Distribution::Kind::kUniform, 3, 3}).validate().empty());
  EXPECT_FALSE(Distribution({Distribution::Kind::kLogUniform, 0, 3}).validate().empty());
  EXPECT_FALSE(Distribution({Distribution::Kind::kNormal, 100, 200, 0, 1}).validate().empty());
}

TEST(Study, ValuesAndRangesMakeAFullFactorialInFileOrder) {
  auto s = parse(
      "[[study.parameters]]\nkey = \"design.payload.water_g\"\nvalues = [800, 1000]\n"
      "[[study.parameters]]\nkey = \"design.required_flight_time_min\"\nfrom = 0.1\nto = 0.5\nstep = 0.1\n"
      "[[study.parameters]]\nkey = \"design.rotors\"\nvalues = [[4], [4, 6]]\n");
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_EQ(s->size(), 2u * 5u * 2u);
  const auto& t = s->keys[1];
  ASSERT_EQ(t.levels.size(), 5u);
  EXPECT_EQ(t.levels[2].value.get<double>(), 0.3);  // decimal, not 0.30000000000000004
  EXPECT_EQ(t.levels[4].value.get<double>(), 0.5);  // the end is reached
  EXPECT_EQ(s->inputs(0).dump(),
            R"({"design.payload.water_g":800,"design.required_flight_time_min":0.1,"design.rotors":[4]})");
  EXPECT_EQ(s->inputs(19).dump(),
            R"({"design.payload.water_g":1000,"design.required_flight_time_min":0.5,"design.rotors":[4,6]})");
  EXPECT_EQ(s->keys[2].levels[1].toml, "[4,6]");
}

TEST(Study, ALatinHypercubeSamplesEachDistributionWithinItsRange) {
  auto s = load_study((kCorpus / "lhs-distributions.toml").string());
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_EQ(s->size(), 8u);
  std::set<int> strata;
  for (std::size_t c = 0; c < s->size(); ++c) {
    const auto in = s->inputs(c);
    const double w = in["design.payload.water_g"].get<double>();
    EXPECT_GE(w, 500);
    EXPECT_LT(w, 1500);
    strata.insert(static_cast<int>((w - 500) / 1000 * 8));
    const double fom = in["physics.figure_of_merit"].get<double>();
    EXPECT_GE(fom, 0.5);
    EXPECT_LE(fom, 0.7);
    const double t = in["design.required_flight_time_min"].get<double>();
    EXPECT_GE(t, 25);
    EXPECT_LT(t, 45);
  }
  EXPECT_EQ(strata.size(), 8u);
  // Discrete levels are strata too: half the cases each.
  int four = 0;
  for (std::size_t c = 0; c < s->size(); ++c)
    four += s->inputs(c)["design.rotors"] == nlohmann::ordered_json::array({4});
  EXPECT_EQ(four, 4);
}

TEST(Study, ACaseListTakesOneColumnPerKeyPathAndLeavesEmptyCellsAlone) {
  auto s = load_study((kCorpus / "case-list.toml").string());
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_EQ(s->size(), 4u);
  EXPECT_EQ(s->inputs(0).dump(),
            R"({"design.payload.water_g":800,"design.constraints.thrust_to_weight":2.0,"design.rotors":[4]})");
  EXPECT_EQ(s->inputs(1).dump(),
            R"({"design.payload.water_g":1000,"design.rotors":[4,6],"design.pairing.mode":"combinations"})");
  EXPECT_EQ(s->inputs(2)["design.constraints.thrust_to_weight"], false);
  // A bare word and a quoted TOML string are the same level.
  EXPECT_EQ(s->keys[3].levels.size(), 1u);
}

// A study refused: the message has the file, line and column, and says `what`.
void expect_refused(const Expected<Study>& s, const std::string& where, const std::string& what) {
  ASSERT_FALSE(s) << "accepted";
  EXPECT_EQ(s.error().code, ErrorCode::kInvalidInput);
  const std::string text = s.error().to_string();
  EXPECT_EQ(text.rfind(where, 0), 0u) << text;
  EXPECT_NE(text.find(what), std::string::npos) << text;
}

TEST(Study, BadStudiesAreRefusedWithTheirPosition) {
  expect_refused(parse("[[study.parameters]]\nkey = \"design.payload.waterg\"\nvalues = [1]\n"),
                 "study.toml:4:7:", "'design.payload.waterg' is not a formulation key");
  expect_refused(parse("[[study.parameters]]\nkey = \"design.payload.water_g\"\nfrom = 10\nto = 5\nstep = 1\n"),
                 "study.toml:6:6:", "empty range");
  expect_refused(parse("[[study.parameters]]\nkey = \"design.payload.water_g\"\nvalues = []\n"),
                 "study.toml:5:10:", "no values");
  expect_refused(parse("[[study.parameters]]\nkey = \"design.payload.water_g\"\nfrom = 1\nto = 5\nstep = 0\n"),
                 "study.toml:7:8:", "out of range");
  const std::string lhs = "[study.doe]\nkind = \"latin-hypercube\"\nsamples = 4\nseed = 1\n";
  expect_refused(parse(lhs + "[[study.parameters]]\nkey = \"design.payload.water_g\"\ndistribution = \"gaussian\"\n"),
                 "study.toml:9:16:", "'gaussian' is not one of");
  expect_refused(
      parse(lhs +
            "[[study.parameters]]\nkey = \"design.payload.water_g\"\ndistribution = \"uniform\"\nmin = 5\nmax = 1\n"),
      "study.toml:9:16:", "min < max");
  expect_refused(
      parse(lhs +
            "[[study.parameters]]\nkey = \"design.payload.water_g\"\ndistribution = \"normal\"\nmean = 1\nsd = -1\n"),
      "study.toml:11:6:", "out of range");
  expect_refused(
      parse("[[study.parameters]]\nkey = \"design.payload.water_g\"\ndistribution = \"uniform\"\nmin = 1\nmax = 2\n"),
      "study.toml:5:16:", "latin-hypercube");
  expect_refused(parse("[[study.parameters]]\nkey = \"design.payload.water_g\"\nvalues = [-5]\n"),
                 "study.toml:5:11:", "out of range, must be in [0, inf]");
  expect_refused(parse("[[study.parameters]]\nkey = \"design.rotors\"\nvalues = [{ a = 1 }]\n"),
                 "study.toml:5:11:", "vary a table's keys");
  expect_refused(parse("[[study.parameters]]\nkey = \"design.payload\"\nvalues = [1]\n"),
                 "study.toml:4:7:", "is a table");
  expect_refused(parse("[[study.parameters]]\nkey = \"field.heliostats\"\nvalues = [1]\n"),
                 "study.toml:4:7:", "does not enter the design job");
  expect_refused(parse("[[study.parameters]]\nkey = \"design.payload.water_g\"\nvalues = [1]\nvalue = 3\n"),
                 "study.toml:6:9:", "unknown key");
  expect_refused(parse("[study.doe]\nkind = \"latin-hypercube\"\nsamples = 4\n[[study.parameters]]\nkey = "
                       "\"design.payload.water_g\"\nvalues = [1]\n"),
                 "study.toml:4:8:", "needs seed");
}

TEST(Study, ACaseListWithAnUnknownColumnIsRefusedAtItsHeaderCell) {
  const fs::path dir = testing::fresh_dir("list");
  {
    std::ofstream(dir / "cases.csv") << "# comment\ndesign.payload.water_g,\"design.rotorz\"\n800,[4]\n";
    std::ofstream(dir / "s.toml") << "[study]\nformulation = \"" << kFormulation
                                  << "\"\n[study.doe]\nkind = \"case-list\"\ncases_file = \"cases.csv\"\n";
  }
  auto s = load_study((dir / "s.toml").string());
  expect_refused(s, (dir / "cases.csv").string() + ":2:24:", "'design.rotorz' is not a formulation key");
}

TEST(StudyReference, TheReferenceDocumentsEveryStudyKeyAndTheCorpusHoldsEach) {
  // The reader is held to the table by its registry (an undocumented read is a bug); here every
  // documented key is used by some study that loads, and the shipped reference is the table's.
  std::set<std::string> present;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kCorpus)) {
    if (e.path().extension() == ".toml") files.push_back(e.path());
  }
  for (const auto& e : fs::directory_iterator(kSource / "formulations" / "studies")) files.push_back(e.path());
  for (const auto& f : files) {
    const auto s = load_study(f.string());
    ASSERT_TRUE(s) << s.error().to_string();
    std::function<void(const toml::table&, const std::string&)> walk = [&](const toml::table& t,
                                                                           const std::string& prefix) {
      for (const auto& [k, node] : t) {
        const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        present.insert(path);
        if (const auto* sub = node.as_table()) walk(*sub, path);
        if (const auto* arr = node.as_array()) {
          for (const auto& item : *arr) {
            if (const auto* sub = item.as_table()) walk(*sub, path + "[]");
          }
        }
      }
    };
    walk(toml::parse_file(f.string()), "");
  }
  for (const auto& k : study_keys()) EXPECT_TRUE(present.count(k.path)) << k.path << " is in no corpus study";
  for (const auto& p : present) EXPECT_NE(find_study_key_doc(p), nullptr) << p;
  EXPECT_NE(reference_markdown().find("## [study]"), std::string::npos);
}

}  // namespace
}  // namespace heliodrone::batch
