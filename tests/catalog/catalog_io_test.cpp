// The shipped catalogue loads whole and covers what the thesis chose from; the loader refuses
// each kind of bad input with file:line:column: field: message.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

const std::string kShipped = std::string(HELIODRONE_SOURCE_DIR) + "/catalog";

// Data rows of a CSV file: lines after the header that are neither blank nor comments. The
// shipped files quote no newlines, so a line is a row.
std::size_t data_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    ++n;
  }
  return n;
}

double ideal_over_electrical(double thrust_g, double power_w, double diameter_in) {
  double t = thrust_g * 9.81e-3;
  double r = diameter_in * 0.0254 / 2;
  return std::pow(t, 1.5) / std::sqrt(2 * 1.225 * std::numbers::pi * r * r) / power_w;
}

TEST(ShippedCatalog, EveryRowLoads) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  EXPECT_EQ(c->motors.size(), data_rows(kShipped + "/motors.csv"));
  EXPECT_EQ(c->propellers.size(), data_rows(kShipped + "/propellers.csv"));
  EXPECT_EQ(c->combinations.size(), data_rows(kShipped + "/combinations.csv"));
  std::size_t points = 0;
  for (const auto& k : c->combinations) points += k.points.size();
  EXPECT_EQ(points, data_rows(kShipped + "/combination_points.csv"));
  EXPECT_EQ(c->batteries.size(), data_rows(kShipped + "/batteries.csv"));
  EXPECT_EQ(c->escs.size(), data_rows(kShipped + "/escs.csv"));
  // The counts the build script reports (catalog/README.md); a change must be deliberate.
  EXPECT_EQ(c->motors.size(), 66u);
  EXPECT_EQ(c->propellers.size(), 91u);
  EXPECT_EQ(c->combinations.size(), 321u);
  EXPECT_EQ(points, 2164u);
  EXPECT_GE(c->combinations.size(), 100u);
}

TEST(ShippedCatalog, CoversTheThesisMotorRangeAndKde) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  auto has_prefix = [&](const std::string& prefix) {
    return std::count_if(c->motors.begin(), c->motors.end(),
                         [&](const Motor& m) { return m.id.rfind(prefix, 0) == 0; });
  };
  for (const char* family : {"tmotor-mn501s", "tmotor-mn601s", "tmotor-mn605s", "tmotor-mn701s", "tmotor-mn705s",
                             "tmotor-mn805s", "tmotor-u8ii", "tmotor-u11", "tmotor-u12", "tmotor-u13", "tmotor-u15ii",
                             "tmotor-p60", "tmotor-p80", "kde-7215xf", "kde-8218xf", "kde-10218xf", "kde-13218xf"}) {
    EXPECT_GE(has_prefix(family), 1) << family;
  }
  // Heavy-lift combinations with data at 12S.
  int heavy_12s = 0;
  for (const auto& k : c->combinations) {
    if (k.cells == 12 && c->find_propeller(k.propeller_id)->diameter_in >= 20) ++heavy_12s;
  }
  EXPECT_GE(heavy_12s, 60);
}

TEST(ShippedCatalog, HasSixAndTwelveCellPacksAndTwelveCellEscs) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  std::set<double> caps6, caps12;
  for (const auto& b : c->batteries) {
    if (b.cells == 6) caps6.insert(b.capacity_mAh);
    if (b.cells == 12) caps12.insert(b.capacity_mAh);
  }
  EXPECT_GE(caps6.size(), 5u);
  EXPECT_GE(caps12.size(), 6u);
  EXPECT_LE(*caps12.begin(), 8000);
  EXPECT_GE(*caps12.rbegin(), 30000);
  int escs_12s = 0;
  for (const auto& e : c->escs) escs_12s += e.max_cells >= 12 && e.min_cells <= 12;
  EXPECT_GE(escs_12s, 5);
}

// The 12S mass line fitted to the catalogue's packs against the thesis's line
// mass_g = 1256.4 + 0.2183 capacity_mAh. Tattu/Gens Ace packs are lighter at zero capacity
// (the thesis's intercept carries its own pack mix) with a similar slope.
TEST(ShippedCatalog, TwelveCellFamilyHasAPlausibleSlope) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  const BatteryFamily* f12 = nullptr;
  auto families = c->battery_families();
  for (const auto& f : families) {
    if (f.cells == 12) f12 = &f;
  }
  ASSERT_NE(f12, nullptr);
  const double thesis_slope = 0.2183, thesis_intercept = 1256.4;
  std::cout << "[ catalogue 12S line ] mass_g = " << f12->intercept_g << " + " << f12->slope_g_per_mAh
            << " capacity_mAh (thesis: 1256.4 + 0.2183); at 22000 mAh " << f12->mass_g(22000) << " g vs thesis "
            << thesis_intercept + thesis_slope * 22000 << " g\n";
  EXPECT_NEAR(f12->slope_g_per_mAh / thesis_slope, 1.0, 0.2);
  EXPECT_NEAR(f12->mass_g(22000) / (thesis_intercept + thesis_slope * 22000), 1.0, 0.15);
  EXPECT_EQ(f12->max_discharge_c, 15);  // the lowest C of the family's packs
  EXPECT_NEAR(f12->slope_g_per_mAh, 0.2423, 5e-4);
  EXPECT_NEAR(f12->intercept_g, 219.4, 1.0);
}

// Ideal (momentum) power over electrical power in the hover range of each real table
// (30-80 % of maximum thrust). research-sizing.md s. 8 item 4: real tables give 0.45-0.64.
TEST(ShippedCatalog, IdealToElectricalPowerRatioIsPlausible) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  int combos = 0, outside = 0;
  double lo = 1, hi = 0;
  for (const auto& k : c->combinations) {
    double d = c->find_propeller(k.propeller_id)->diameter_in;
    std::vector<double> ratios;
    for (const auto& p : k.points) {
      double r = ideal_over_electrical(p.thrust_g, p.power_w, d);
      EXPECT_LT(r, 0.8) << k.id << " at " << p.throttle_pct << " %: beyond any real rotor";
      if (p.thrust_g >= 0.3 * k.max_thrust_g && p.thrust_g <= 0.8 * k.max_thrust_g) ratios.push_back(r);
    }
    if (ratios.empty()) continue;
    std::sort(ratios.begin(), ratios.end());
    double median = ratios[ratios.size() / 2];
    ++combos;
    lo = std::min(lo, median);
    hi = std::max(hi, median);
    if (median < 0.4 || median > 0.7) {
      ++outside;
      std::cout << "[ ratio outlier ] " << k.id << " median " << median << "\n";
    }
  }
  std::cout << "[ ratio ] " << combos << " combinations, hover-range medians " << lo << " to " << hi << ", " << outside
            << " outside 0.4-0.7\n";
  EXPECT_GE(combos, 300);
  EXPECT_LE(outside, combos / 20);  // at most 5 %
}

// Thrust coefficient Ct = T / (rho n^2 D^4) of every table with rpm, against the median of the
// same propeller's tables (3 or more) or of its class (maker, blade count): the rule of
// scripts/build-catalog.py --report. The U13 KV100 + G26x8.5 at 48 V table had 2.95 x its
// class median (an rpm column copied from another table) before its rpm was dropped.
TEST(ShippedCatalog, ThrustCoefficientsAreNearTheirPropellersAndClasses) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  struct Row {
    std::string prop, cls;
    double ct;
  };
  std::map<std::string, Row> rows;
  for (const auto& k : c->combinations) {
    const Propeller* p = c->find_propeller(k.propeller_id);
    const double d = p->diameter_in * 0.0254;
    std::vector<double> cts;
    for (const auto& q : k.points) {
      if (!q.rpm) break;
      const double n = *q.rpm / 60;
      cts.push_back(q.thrust_g * 9.81e-3 / (1.225 * n * n * d * d * d * d));
    }
    if (cts.size() != k.points.size()) continue;
    std::sort(cts.begin(), cts.end());
    const std::size_t m = cts.size();
    rows[k.id] = {p->id, p->maker + std::to_string(p->blades),
                  m % 2 ? cts[m / 2] : 0.5 * (cts[m / 2 - 1] + cts[m / 2])};
  }
  auto median_of = [&](auto pick) {
    std::vector<double> v;
    for (const auto& [id, r] : rows)
      if (pick(r)) v.push_back(r.ct);
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size();
    return std::make_pair(m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]), m);
  };
  ASSERT_GE(rows.size(), 200u);
  for (const auto& [id, r] : rows) {
    auto [ref, n] = median_of([&](const Row& o) { return o.prop == r.prop; });
    if (n < 3) ref = median_of([&](const Row& o) { return o.cls == r.cls; }).first;
    EXPECT_GT(r.ct / ref, 0.67) << id;
    EXPECT_LT(r.ct / ref, 1.5) << id;
  }
  EXPECT_EQ(rows.count("tmotor-u13-kv100_tmotor-g26x8.5-t_48v"), 0u) << "its copied rpm column is back";
  const Combination* g26 = c->find_combination("tmotor-u13-kv100_tmotor-g26x8.5-t_48v");
  ASSERT_NE(g26, nullptr);  // thrust and power are kept
  EXPECT_EQ(g26->points.size(), 5u);
}

// --- provenance ------------------------------------------------------------------------------

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kSources = std::string(HELIODRONE_SHARED_DIR) + "/catalog-sources";

// The committed CSVs are exactly what scripts/build-catalog.py makes from the shared sources.
TEST(ShippedCatalog, IsReproducedByTheBuildScript) {
  if (!fs::exists(kSources + "/toombs-heavylift")) GTEST_SKIP() << "no " << kSources;
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
  std::string out = (fs::path(::testing::TempDir()) / "heliodrone-build-catalog").string();
  fs::remove_all(out);
  std::string cmd = "python3 " + std::string(HELIODRONE_SOURCE_DIR) + "/scripts/build-catalog.py --sources " +
                    kSources + " --out " + out + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* f :
       {"motors.csv", "propellers.csv", "combinations.csv", "combination_points.csv", "batteries.csv", "escs.csv"}) {
    EXPECT_EQ(slurp(out + "/" + f), slurp(kShipped + "/" + f)) << f << " differs from the script's output";
  }
  fs::remove_all(out);
}

// Writing is reading's inverse, column by column: the shipped catalogue written, read back and
// written again gives the same six files byte for byte, with the shipped files' headers (every
// column, in the shipped order), and the thrust points in the shipped order of combinations.
TEST(ShippedCatalog, WritingAndReadingBackChangesNothing) {
  auto shipped = load_catalog(kShipped);
  ASSERT_TRUE(shipped) << shipped.error().to_string();
  const std::string a =
      (fs::path(::testing::TempDir()) / ("heliodrone-write-a-" + std::to_string(::getpid()))).string();
  const std::string b =
      (fs::path(::testing::TempDir()) / ("heliodrone-write-b-" + std::to_string(::getpid()))).string();
  ASSERT_TRUE(write_catalog(*shipped, a));
  auto back = load_catalog(a);
  ASSERT_TRUE(back) << back.error().to_string();
  ASSERT_TRUE(write_catalog(*back, b));
  for (const char* f :
       {"motors.csv", "propellers.csv", "combinations.csv", "combination_points.csv", "batteries.csv", "escs.csv"}) {
    const std::string written = slurp(a + "/" + f);
    EXPECT_EQ(written, slurp(b + "/" + f)) << f;
    const std::string shipped_text = slurp(kShipped + "/" + f);
    EXPECT_EQ(written.substr(0, written.find('\n')), shipped_text.substr(0, shipped_text.find('\n'))) << f;
  }
  ASSERT_EQ(back->combinations.size(), shipped->combinations.size());
  for (std::size_t i = 0; i < back->combinations.size(); ++i) {
    ASSERT_EQ(back->combinations[i].points.size(), shipped->combinations[i].points.size()) << i;
    for (std::size_t j = 0; j < back->combinations[i].points.size(); ++j) {
      EXPECT_EQ(back->combinations[i].points[j].thrust_g, shipped->combinations[i].points[j].thrust_g);
      EXPECT_EQ(back->combinations[i].points[j].current_a, shipped->combinations[i].points[j].current_a);
    }
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// Motor masses our build ESTIMATES from Toombs's (motor + propeller) masses, against the KDE
// datasheet masses in FAST-UAV's motor list (GPL-3.0: read here, never copied into the repo).
TEST(ShippedCatalog, EstimatedKdeMassesAgreeWithFastUav) {
  std::string path = std::string(HELIODRONE_SHARED_DIR) + "/catalog-sources/fast-uav/Motors_Data.csv";
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path;
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  std::map<std::string, double> fast_uav_mass_g;  // model -> mass
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ';');) cells.push_back(cell);
    if (cells.size() > 7) fast_uav_mass_g[cells[1]] = std::atof(cells[7].c_str());
  }
  int compared = 0;
  for (const char* id : {"kde-3520xf-400", "kde-4012xf-400", "kde-4213xf-360"}) {
    const Motor* m = c->find_motor(id);
    ASSERT_NE(m, nullptr) << id;
    ASSERT_EQ(m->source.rfind("mass ESTIMATED", 0), 0u) << id << " is meant to be an estimated mass";
    auto it = fast_uav_mass_g.find(m->model);
    ASSERT_NE(it, fast_uav_mass_g.end()) << m->model;
    EXPECT_NEAR(m->mass_g / it->second, 1.0, 0.02) << id << ": " << m->mass_g << " g vs " << it->second << " g";
    ++compared;
  }
  EXPECT_EQ(compared, 3);
}

// --- bad input -------------------------------------------------------------------------------

class BadCatalog : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::path(::testing::TempDir()) /
            ("heliodrone-bad-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())))
               .string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    files_ = {
        {"motors.csv",
         "id,maker,model,kv_rpm_per_v,mass_g,min_cells,max_cells,source\n"
         "m1,Mk,M,100,500,6,12,test\n"},
        {"propellers.csv",
         "id,maker,model,diameter_in,pitch_in,blades,source\n"
         "p1,Mk,P,28,9.2,2,test\n"},
        {"combinations.csv",
         "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
         "c1,m1,p1,48,12,9000,test\n"},
        {"combination_points.csv",
         "combination_id,throttle_pct,thrust_g,power_w,source\n"
         "c1,50,2500,250,test\n"
         "c1,100,9000,1500,test\n"
         "c1,75,5500,700,test\n"},
        {"batteries.csv",
         "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,source\n"
         "b1,Mk,B,12,16000,4000,15,test\n"
         "b2,Mk,B,12,22000,5400,25,test\n"},
        {"escs.csv",
         "id,maker,model,max_current_a,min_cells,max_cells,mass_g,source\n"
         "e1,Mk,E,80,6,12,109,test\n"},
    };
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes the files with one replaced and returns the loader's message ("" when it loads).
  std::string load_with(const std::string& file, const std::string& text) {
    files_[file] = text;
    for (const auto& [name, body] : files_) std::ofstream(fs::path(dir_) / name) << body;
    auto c = load_catalog(dir_);
    return c ? "" : c.error().to_string();
  }
  std::string at(const std::string& file) { return (fs::path(dir_) / file).string(); }

  std::string dir_;
  std::map<std::string, std::string> files_;
};

TEST_F(BadCatalog, TheBaseCaseLoadsWithPointsSortedByThrottle) {
  EXPECT_EQ(load_with("motors.csv", files_["motors.csv"]), "");
  auto c = load_catalog(dir_);
  ASSERT_TRUE(c);
  ASSERT_EQ(c->combinations[0].points.size(), 3u);
  EXPECT_EQ(c->combinations[0].points[1].throttle_pct, 75);
  EXPECT_EQ(c->combinations[0].points[2].thrust_g, 9000);
}

TEST_F(BadCatalog, MissingColumn) {
  EXPECT_EQ(load_with("motors.csv", "id,maker,model,kv_rpm_per_v,min_cells,max_cells,source\nm1,Mk,M,100,6,12,t\n"),
            at("motors.csv") + ":1: mass_g: missing column in the header");
}

TEST_F(BadCatalog, UnknownColumn) {
  EXPECT_EQ(load_with("escs.csv",
                      "id,maker,model,max_current_a,min_cells,max_cells,mass_g,source,colour\n"
                      "e1,Mk,E,80,6,12,109,test,red\n"),
            at("escs.csv") +
                ":1: colour: unknown column; expected one of: id, maker, model, max_current_a, "
                "burst_current_a, min_cells, max_cells, mass_g, price_usd, source");
}

TEST_F(BadCatalog, NotANumber) {
  EXPECT_EQ(load_with("motors.csv",
                      "id,maker,model,kv_rpm_per_v,mass_g,min_cells,max_cells,source\n"
                      "m1,Mk,M,100,heavy,6,12,test\n"),
            at("motors.csv") + ":2:13: mass_g: 'heavy' is not a finite number");
}

TEST_F(BadCatalog, NanAndInfinity) {
  EXPECT_EQ(load_with("propellers.csv",
                      "id,maker,model,diameter_in,pitch_in,blades,source\n"
                      "p1,Mk,P,nan,9.2,2,test\n"),
            at("propellers.csv") + ":2:9: diameter_in: 'nan' is not a finite number");
  EXPECT_EQ(load_with("propellers.csv",
                      "id,maker,model,diameter_in,pitch_in,blades,source\n"
                      "p1,Mk,P,28,inf,2,test\n"),
            at("propellers.csv") + ":2:12: pitch_in: 'inf' is not a finite number");
}

TEST_F(BadCatalog, ZeroOrNegativeMassCapacityVoltageDiameter) {
  EXPECT_EQ(load_with("motors.csv",
                      "id,maker,model,kv_rpm_per_v,mass_g,min_cells,max_cells,source\n"
                      "m1,Mk,M,100,0,6,12,test\n"),
            at("motors.csv") + ":2:13: mass_g: 0 must be greater than 0");
  files_["motors.csv"] = "id,maker,model,kv_rpm_per_v,mass_g,min_cells,max_cells,source\nm1,Mk,M,100,500,6,12,test\n";
  EXPECT_EQ(load_with("batteries.csv",
                      "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,source\n"
                      "b1,Mk,B,12,-16000,4000,15,test\n"),
            at("batteries.csv") + ":2:12: capacity_mAh: -16000 must be greater than 0");
  files_["batteries.csv"] =
      "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,source\n"
      "b1,Mk,B,12,16000,4000,15,test\n";
  EXPECT_EQ(load_with("combinations.csv",
                      "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
                      "c1,m1,p1,0,12,9000,test\n"),
            at("combinations.csv") + ":2:10: voltage_v: 0 must be greater than 0");
  files_["combinations.csv"] =
      "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
      "c1,m1,p1,48,12,9000,test\n";
  EXPECT_EQ(load_with("propellers.csv",
                      "id,maker,model,diameter_in,pitch_in,blades,source\n"
                      "p1,Mk,P,-28,9.2,2,test\n"),
            at("propellers.csv") + ":2:9: diameter_in: -28 must be greater than 0");
}

TEST_F(BadCatalog, ValuesBeyondAnyMultirotorPartAreRefused) {
  // Hardening against malformed input: every numeric cell has a finite, physically meaningful
  // range, not only a sign.
  const std::string motor_header = "id,maker,model,kv_rpm_per_v,mass_g,min_cells,max_cells,source\n";
  EXPECT_EQ(load_with("motors.csv", motor_header + "m1,Mk,M,1e300,500,6,12,test\n"),
            at("motors.csv") + ":2:9: kv_rpm_per_v: 1e+300 is out of range (0, 100000]");
  EXPECT_EQ(load_with("motors.csv", motor_header + "m1,Mk,M,100,2e6,6,12,test\n"),
            at("motors.csv") + ":2:13: mass_g: 2000000 is out of range (0, 1000000]");
  files_["motors.csv"] = motor_header + "m1,Mk,M,100,500,6,12,test\n";
  EXPECT_EQ(load_with("batteries.csv",
                      "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,price_usd,source\n"
                      "b1,Mk,B,12,16000,4000,15,1e9,test\n"),
            at("batteries.csv") + ":2:26: price_usd: 1000000000 is out of range [0, 10000000]");
  EXPECT_EQ(load_with("batteries.csv",
                      "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,source\n"
                      "b1,Mk,B,12,16000,4000,5000,test\n"),
            at("batteries.csv") + ":2:23: max_discharge_c: 5000 is out of range (0, 1000]");
  files_["batteries.csv"] =
      "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,source\n"
      "b1,Mk,B,12,16000,4000,15,test\n";
  EXPECT_EQ(load_with("combination_points.csv",
                      "combination_id,throttle_pct,thrust_g,power_w,source\n"
                      "c1,50,2500,250,test\n"
                      "c1,100,9000,1e12,test\n"),
            at("combination_points.csv") + ":3:13: power_w: 1000000000000 is out of range (0, 10000000]");
}

TEST_F(BadCatalog, DuplicatedId) {
  EXPECT_EQ(load_with("motors.csv",
                      "id,maker,model,kv_rpm_per_v,mass_g,min_cells,max_cells,source\n"
                      "m1,Mk,M,100,500,6,12,test\n"
                      "m1,Mk,M2,120,600,6,12,test\n"),
            at("motors.csv") + ":3:1: id: duplicated id 'm1' (first on line 2)");
}

TEST_F(BadCatalog, UnknownMotorOrPropeller) {
  EXPECT_EQ(load_with("combinations.csv",
                      "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
                      "c1,m9,p1,48,12,9000,test\n"),
            at("combinations.csv") + ":2:4: motor_id: unknown motor 'm9': no such id in motors.csv");
  EXPECT_EQ(load_with("combinations.csv",
                      "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
                      "c1,m1,p9,48,12,9000,test\n"),
            at("combinations.csv") + ":2:7: propeller_id: unknown propeller 'p9': no such id in propellers.csv");
}

TEST_F(BadCatalog, PointOfUnknownCombination) {
  EXPECT_EQ(load_with("combination_points.csv",
                      "combination_id,throttle_pct,thrust_g,power_w,source\n"
                      "c1,50,2500,250,test\n"
                      "c1,100,9000,1500,test\n"
                      "c2,75,5500,700,test\n"),
            at("combination_points.csv") +
                ":4:1: combination_id: unknown combination 'c2': no such id in "
                "combinations.csv");
}

TEST_F(BadCatalog, CombinationWithOnePoint) {
  EXPECT_EQ(load_with("combination_points.csv",
                      "combination_id,throttle_pct,thrust_g,power_w,source\n"
                      "c1,100,9000,1500,test\n"),
            at("combinations.csv") +
                ":2:1: id: combination 'c1' has 1 thrust point(s) in combination_points.csv, "
                "expected at least 2");
}

TEST_F(BadCatalog, ThrustNotIncreasingWithThrottle) {
  // Rows out of order in the file: the message names the row after sorting and its neighbour.
  EXPECT_EQ(load_with("combination_points.csv",
                      "combination_id,throttle_pct,thrust_g,power_w,source\n"
                      "c1,50,2500,250,test\n"
                      "c1,100,9000,1500,test\n"
                      "c1,75,740,700,test\n"),
            at("combination_points.csv") +
                ":4:7: thrust_g: 740 g at 75 % throttle is not above 2500 g at 50 % "
                "(line 2): thrust must increase with throttle");
}

TEST_F(BadCatalog, CellsOutOfRange) {
  EXPECT_EQ(load_with("batteries.csv",
                      "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,source\n"
                      "b1,Mk,B,30,16000,4000,15,test\n"),
            at("batteries.csv") + ":2:9: cells: 30 is out of range [1, 24]");
  files_["batteries.csv"] =
      "id,maker,model,cells,capacity_mAh,mass_g,max_discharge_c,source\n"
      "b1,Mk,B,12,16000,4000,15,test\n";
  EXPECT_EQ(load_with("combinations.csv",
                      "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
                      "c1,m1,p1,56,14,9000,test\n"),
            at("combinations.csv") + ":2:13: cells: 14 is outside the 6-12 cells of motor 'm1'");
  EXPECT_EQ(load_with("combinations.csv",
                      "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
                      "c1,m1,p1,70,12,9000,test\n"),
            at("combinations.csv") + ":2:10: voltage_v: 70 V over 12 cells is 5.83 V per cell, expected 3 to 4.4");
}

TEST_F(BadCatalog, MaxThrustBelowItsPoints) {
  EXPECT_EQ(load_with("combinations.csv",
                      "id,motor_id,propeller_id,voltage_v,cells,max_thrust_g,source\n"
                      "c1,m1,p1,48,12,8000,test\n"),
            at("combinations.csv") + ":2:16: max_thrust_g: 8000 g is below the largest thrust of its points, 9000 g");
}

TEST_F(BadCatalog, MissingFile) {
  (void)load_with("motors.csv", files_["motors.csv"]);
  fs::remove(fs::path(dir_) / "escs.csv");
  auto c = load_catalog(dir_);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::kIo);
  EXPECT_EQ(c.error().to_string(), at("escs.csv") + ": cannot open file");
}

TEST_F(BadCatalog, CliCheckExitsTwoWithTheMessage) {
  (void)load_with("motors.csv",
                  "id,maker,model,kv_rpm_per_v,mass_g,min_cells,max_cells,source\n"
                  "m1,Mk,M,100,0,6,12,test\n");
  std::string err = (fs::path(dir_) / "stderr.txt").string();
  int status =
      std::system((std::string(HELIODRONE_BINARY) + " catalog check " + dir_ + " > /dev/null 2> " + err).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "heliodrone: " + at("motors.csv") + ":2:13: mass_g: 0 must be greater than 0\n");
}

TEST(ValidateCatalog, NamesTheInMemoryItem) {
  Catalog c;
  c.motors.push_back(Motor{"m1", "Mk", "M", 100, -1, 6, 12, {}, {}, {}, {}, {}, "t"});
  auto v = validate_catalog(c);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().to_string(), "in-memory motors.csv:1: mass_g: -1 must be greater than 0");
}

}  // namespace
}  // namespace heliodrone
