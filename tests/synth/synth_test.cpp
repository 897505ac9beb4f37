// Synthetic catalogues: valid, deterministic per seed, read back exactly, and physically
// plausible (monotone tables, ideal/electrical power in the band real tables show).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"
#include "synth/synth.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  auto dir = fs::path(::testing::TempDir()) / ("heliodrone-synth-" + name);
  fs::remove_all(dir);
  return dir.string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double ideal_over_electrical(double thrust_g, double power_w, double diameter_in) {
  double t = thrust_g * 9.81e-3;
  double r = diameter_in * 0.0254 / 2;
  return std::pow(t, 1.5) / std::sqrt(2 * 1.225 * std::numbers::pi * r * r) / power_w;
}

TEST(Synth, CountsFollowTheOptions) {
  SynthOptions o;
  o.motors = 25;
  o.propellers = 9;
  o.propellers_per_motor = 4;
  o.packs_per_family = 5;
  o.cell_counts = {6, 8, 12};
  o.escs = 7;
  Catalog c = synthesize_catalog(o);
  EXPECT_EQ(c.motors.size(), 25u);
  EXPECT_EQ(c.propellers.size(), 9u);
  EXPECT_EQ(c.combinations.size(), 100u);
  EXPECT_EQ(c.batteries.size(), 15u);
  EXPECT_EQ(c.escs.size(), 7u);
  EXPECT_EQ(c.battery_families().size(), 3u);
  o.propellers_per_motor = 20;  // more than there are propellers: each motor gets all 9
  EXPECT_EQ(synthesize_catalog(o).combinations.size(), 225u);
}

TEST(Synth, IsValidAndRoundTripsExactly) {
  SynthOptions o;
  o.motors = 40;
  o.propellers = 15;
  o.seed = 42;
  auto valid = validate_catalog(synthesize_catalog(o));
  ASSERT_TRUE(valid) << valid.error().to_string();
  std::string dir = temp_dir("roundtrip");
  ASSERT_TRUE(write_catalog(*valid, dir));
  auto back = load_catalog(dir);
  ASSERT_TRUE(back) << back.error().to_string();
  ASSERT_EQ(back->motors.size(), valid->motors.size());
  ASSERT_EQ(back->combinations.size(), valid->combinations.size());
  for (std::size_t i = 0; i < valid->motors.size(); ++i) {
    EXPECT_EQ(back->motors[i].id, valid->motors[i].id);
    EXPECT_EQ(back->motors[i].mass_g, valid->motors[i].mass_g);
    EXPECT_EQ(back->motors[i].kv_rpm_per_v, valid->motors[i].kv_rpm_per_v);
    EXPECT_EQ(back->motors[i].max_current_a, valid->motors[i].max_current_a);
  }
  for (std::size_t i = 0; i < valid->combinations.size(); ++i) {
    const auto& a = valid->combinations[i];
    const auto& b = back->combinations[i];
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t j = 0; j < a.points.size(); ++j) {
      EXPECT_EQ(a.points[j].thrust_g, b.points[j].thrust_g);  // exact: shortest round-trip digits
      EXPECT_EQ(a.points[j].power_w, b.points[j].power_w);
      EXPECT_EQ(a.points[j].rpm, b.points[j].rpm);
    }
  }
  for (std::size_t i = 0; i < valid->batteries.size(); ++i) {
    EXPECT_EQ(back->batteries[i].mass_g, valid->batteries[i].mass_g);
  }
  fs::remove_all(dir);
}

TEST(Synth, SameSeedSameFilesOtherSeedOtherFiles) {
  SynthOptions o;
  o.motors = 12;
  o.seed = 7;
  std::string a = temp_dir("a"), b = temp_dir("b"), d = temp_dir("d");
  ASSERT_TRUE(write_catalog(synthesize_catalog(o), a));
  ASSERT_TRUE(write_catalog(synthesize_catalog(o), b));
  o.seed = 8;
  ASSERT_TRUE(write_catalog(synthesize_catalog(o), d));
  for (const char* f :
       {"motors.csv", "propellers.csv", "combinations.csv", "combination_points.csv", "batteries.csv", "escs.csv"}) {
    EXPECT_EQ(slurp(a + "/" + f), slurp(b + "/" + f)) << f;
    EXPECT_NE(slurp(a + "/" + f), slurp(d + "/" + f)) << f;
  }
  // Pinned values: the generator must give the same catalogue on every platform and build.
  Catalog c = synthesize_catalog(SynthOptions{});
  EXPECT_EQ(c.propellers[0].diameter_in, 13.5);
  EXPECT_EQ(c.propellers[0].pitch_in, 4);
  EXPECT_EQ(c.motors[0].id, "syn-motor-0000");
  EXPECT_EQ(c.motors[0].kv_rpm_per_v, 96);
  EXPECT_EQ(c.motors[0].mass_g, 891);
  EXPECT_EQ(c.combinations[0].id, "syn-motor-0000_syn-prop-0006_12s");
  EXPECT_NEAR(c.combinations[0].points[0].thrust_g, 716.7, 1e-9);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(d);
}

TEST(Synth, ThrustTablesAreMonotoneAndPhysicallyPlausible) {
  SynthOptions o;
  o.motors = 200;
  o.propellers = 40;
  o.seed = 3;
  Catalog c = synthesize_catalog(o);
  double lo = 1, hi = 0;
  for (const auto& k : c.combinations) {
    double d = c.find_propeller(k.propeller_id)->diameter_in;
    for (std::size_t j = 0; j < k.points.size(); ++j) {
      const auto& p = k.points[j];
      if (j > 0) {
        EXPECT_GT(p.thrust_g, k.points[j - 1].thrust_g) << k.id;
        EXPECT_GT(p.power_w, k.points[j - 1].power_w) << k.id;
        EXPECT_GT(*p.rpm, *k.points[j - 1].rpm) << k.id;
      }
      double r = ideal_over_electrical(p.thrust_g, p.power_w, d);
      lo = std::min(lo, r);
      hi = std::max(hi, r);
      EXPECT_GE(r, 0.4) << k.id << " at " << p.throttle_pct;
      EXPECT_LE(r, 0.7) << k.id << " at " << p.throttle_pct;
      // Shaft power = torque x omega matches electrical power x efficiency (<= electrical).
      double shaft_w = *p.torque_nm * 2 * std::numbers::pi * *p.rpm / 60;
      EXPECT_LT(shaft_w, p.power_w);
      EXPECT_GT(shaft_w, 0.6 * p.power_w);
      // Both rounded: power to 0.1 W, current to 1 mA (times up to ~100 V).
      EXPECT_NEAR(*p.current_a * k.voltage_v, p.power_w, 0.05 + 0.0005 * k.voltage_v + 1e-9 * p.power_w);
    }
    EXPECT_EQ(k.max_thrust_g, k.points.back().thrust_g);
  }
  std::cout << "[ synth ratio ] ideal/electrical power " << lo << " to " << hi << "\n";
}

// Trends of the real catalogue: heavy 12S motors weigh about 0.04-0.12 g per g of maximum
// thrust, and the 12S pack line has a similar slope.
TEST(Synth, FollowsTheRealCatalogueTrends) {
  auto real = load_catalog(std::string(HELIODRONE_SOURCE_DIR) + "/catalog");
  ASSERT_TRUE(real) << real.error().to_string();
  SynthOptions o;
  o.motors = 300;
  o.propellers = 40;
  Catalog syn = synthesize_catalog(o);
  auto median_mass_per_thrust = [](const Catalog& c) {
    std::vector<double> v;
    for (const auto& k : c.combinations) {
      if (k.cells == 12) v.push_back(c.find_motor(k.motor_id)->mass_g / k.max_thrust_g);
    }
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  double real_ratio = median_mass_per_thrust(*real), syn_ratio = median_mass_per_thrust(syn);
  std::cout << "[ trend ] motor mass / max thrust at 12S: real " << real_ratio << ", synthetic " << syn_ratio << "\n";
  EXPECT_NEAR(syn_ratio / real_ratio, 1.0, 0.5);
  auto slope12 = [](const Catalog& c) {
    for (const auto& f : c.battery_families()) {
      if (f.cells == 12) return f.slope_g_per_mAh;
    }
    return 0.0;
  };
  EXPECT_NEAR(slope12(syn) / slope12(*real), 1.0, 0.15);
}

TEST(Synth, RefusesBadOptions) {
  SynthOptions o;
  o.motors = 0;
  EXPECT_EQ(o.validate(), "motors = 0, must be in [1, 1000000]");
  EXPECT_THROW(synthesize_catalog(o), HeliodroneError);
  o = SynthOptions{};
  o.packs_per_family = 1;
  EXPECT_EQ(o.validate(), "packs_per_family = 1, must be in [2, 10000] (2 to fit a line)");
  o = SynthOptions{};
  o.motors = 100000;
  o.propellers = 1000;
  o.propellers_per_motor = 200;
  EXPECT_EQ(o.validate(), "100000 motors x 200 propellers each is more than 10^7 combinations");
  o = SynthOptions{};
  o.cell_counts = {};
  EXPECT_EQ(o.validate(), "cell_counts is empty, need at least one cell count");
}

TEST(Synth, CliWritesACatalogueThatChecks) {
  std::string dir = temp_dir("cli");
  std::string bin = HELIODRONE_BINARY;
  int status =
      std::system((bin + " catalog synth --motors 5 --propellers 4 --seed 9 --out " + dir + " > /dev/null").c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0);
  auto c = load_catalog(dir);
  ASSERT_TRUE(c) << c.error().to_string();
  EXPECT_EQ(c->combinations.size(), 15u);
  status = std::system((bin + " catalog synth --motors 0 --out " + dir + " > /dev/null 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace heliodrone
