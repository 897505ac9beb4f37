// The physics a sensitivity study of the site needs: altitude and temperature
// move both sides of the thrust-ratio constraint. Full-throttle thrust falls with the density
// (tested combinations exactly in proportion; rule-paired motors by blade-element thrust at the
// loaded rpm or the power limit), hover power rises as sqrt(rho0 / rho), so the optimum needs a
// bigger battery and its hover thrust (its weight) rises too.
#include <cmath>

#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "physics/atmosphere.hpp"
#include "sensitivity/study.hpp"

namespace heliodrone::sensitivity {
namespace {

const std::string kSource = HELIODRONE_SOURCE_DIR;

bnb::Problem thesis_40min(const std::vector<Override>& overrides = {}) {
  static const Catalog catalog = *load_catalog(kSource + "/catalog");
  auto f = load_formulation(kSource + "/formulations/thesis-40min.toml", overrides);
  if (!f) throw HeliodroneError(f.error());
  auto p = bnb::Problem::build(*f, catalog);
  if (!p) throw HeliodroneError(p.error());
  return std::move(*p);
}

bnb::Problem at_site(bnb::Problem p, double altitude_m, double temperature_c) {
  EXPECT_TRUE(p.set_parameter("physics.altitude_m", altitude_m));
  EXPECT_TRUE(p.set_parameter("physics.temperature_c", temperature_c));
  return p;
}

double thrust_ratio(const bnb::DesignCheck& c) {
  for (const auto& row : c.constraints) {
    if (row.name == "thrust_to_weight") return row.value;
  }
  return NAN;
}

TEST(SiteAir, AltitudeAndTemperatureDerateEveryTestedCombinationsFullThrottleThrustByDensity) {
  const bnb::Problem sea = thesis_40min();
  const bnb::Problem site = at_site(sea, 1500, 40);
  const double rho = density_from_altitude_and_temperature(1500, 40);
  EXPECT_NEAR(site.constants().air_density_kg_m3, rho, 1e-12);
  EXPECT_LT(rho, 0.95);  // 1500 m and 40 C: about 0.94 kg/m^3
  const double share = rho / sea.constants().air_density_kg_m3;
  ASSERT_EQ(sea.pairs().size(), site.pairs().size());
  int compared = 0;
  for (std::size_t i = 0; i < sea.pairs().size(); ++i) {
    for (std::size_t c = 0; c < sea.cell_counts().size(); ++c) {
      const double t0 = sea.pairs()[i].max_thrust_n[c];
      if (!(t0 > 0) || !std::isfinite(t0)) continue;
      EXPECT_NEAR(site.pairs()[i].max_thrust_n[c], t0 * share, 1e-12 * t0) << sea.pairs()[i].label;
      ++compared;
    }
  }
  EXPECT_GT(compared, 50);
}

TEST(SiteAir, RulePairedMotorsLoseFullThrottleThrustWithDensityToo) {
  const bnb::Problem sea = thesis_40min({{"design.pairing.mode", "\"rule\""}});
  const bnb::Problem site = at_site(sea, 1500, 40);
  const double share = site.constants().air_density_kg_m3 / sea.constants().air_density_kg_m3;
  int compared = 0;
  for (std::size_t i = 0; i < sea.pairs().size(); ++i) {
    for (std::size_t c = 0; c < sea.cell_counts().size(); ++c) {
      const double t0 = sea.pairs()[i].max_thrust_n[c], t1 = site.pairs()[i].max_thrust_n[c];
      if (!(t0 > 0) || !std::isfinite(t0)) continue;
      // Blade-element thrust at the loaded rpm scales with rho; a power-limited motor's with rho^(1/3).
      EXPECT_LE(t1, t0 * std::cbrt(share) * (1 + 1e-12)) << sea.pairs()[i].label;
      EXPECT_GE(t1, t0 * share * (1 - 1e-12)) << sea.pairs()[i].label;
      ++compared;
    }
  }
  EXPECT_GT(compared, 20);
}

TEST(SiteAir, BothSidesOfTheThrustRatioMoveAtTheOptimum) {
  const bnb::Problem sea = thesis_40min({{"design.batteries.capacity_step_mAh", "0"}});
  const bnb::Problem site = at_site(sea, 1500, 40);
  bnb::SolverOptions so;
  so.nlp = "none";
  const bnb::Summary s0 = bnb::solve(sea, so);
  ASSERT_TRUE(s0.best);
  const double share = site.constants().air_density_kg_m3 / sea.constants().air_density_kg_m3;
  // The sea-level design flown at the site: the same weight, less full-throttle thrust, more
  // hover power (momentum theory: sqrt(rho0 / rho)).
  const bnb::DesignCheck c0 = bnb::check_design(sea, *s0.best);
  const bnb::DesignCheck c1 = bnb::check_design(site, *s0.best);
  EXPECT_NEAR(c1.auw_kg, c0.auw_kg, 1e-12);
  EXPECT_NEAR(thrust_ratio(c1) / thrust_ratio(c0), share, 1e-9);
  EXPECT_NEAR(c1.hover_power_w / c0.hover_power_w, std::sqrt(1 / share), 1e-9);
  EXPECT_LT(c1.flight_time_min, 40.0);  // it no longer makes the required time
  // Re-solved at the site, the same choice needs a bigger battery: the weight (the hover-thrust
  // side) rises as well, so the thrust ratio falls by more than the density alone.
  const bnb::RelaxedSolution own = site.solve_leaf(s0.best->leaf);
  ASSERT_TRUE(own.feasible);
  const bnb::DesignCheck c2 =
      bnb::check_design(site, bnb::DesignPoint{s0.best->leaf, own.capacity_mAh, 0, own.objective});
  EXPECT_GT(own.capacity_mAh, s0.best->capacity_mAh);
  EXPECT_GT(c2.auw_kg, c0.auw_kg);
  EXPECT_LT(thrust_ratio(c2) / thrust_ratio(c0), share * (1 - 1e-3));
  // The study says the same in derivatives: heavier with altitude and heat, lighter with denser air.
  StudyOptions o;
  o.parameters = {"physics.altitude_m", "physics.temperature_c", "physics.air_density_kg_m3"};
  o.ranges = false;
  const auto r = run_study(sea, o);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->parameters[0].valid && r->parameters[1].valid && r->parameters[2].valid);
  EXPECT_GT(r->parameters[0].d_auw_g, 0);
  EXPECT_GT(r->parameters[1].d_auw_g, 0);
  EXPECT_LT(r->parameters[2].d_auw_g, 0);
}

}  // namespace
}  // namespace heliodrone::sensitivity
