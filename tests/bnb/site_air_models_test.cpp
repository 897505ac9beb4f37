// The optimiser at a site's air density under the data and motor propulsion:
// the branch-and-bound still equals enumeration in thin air, the measured tables' power at a
// given thrust follows the bench-point scaling exactly (a bench point (T0, P0) is (T0 rho / rho0,
// P0 rho / rho0) at the site), and the best flight time falls.
#include <cmath>

#include <gtest/gtest.h>

#include "bnb/solver.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "physics/atmosphere.hpp"

namespace heliodrone::bnb {
namespace {

const std::string kSource = HELIODRONE_SOURCE_DIR;

Problem shipped(const std::string& propulsion) {
  static const Catalog catalog = *load_catalog(kSource + "/catalog");
  auto f =
      load_formulation(kSource + "/formulations/thesis-40min.toml", {{"physics.propulsion", "\"" + propulsion + "\""},
                                                                     {"design.batteries.model", "\"lipo\""},
                                                                     {"design.objective", "\"max-flight-time\""},
                                                                     {"design.rotors", "[4, 6]"}});
  if (!f) throw HeliodroneError(f.error());
  auto p = Problem::build(*f, catalog);
  if (!p) throw HeliodroneError(p.error());
  return std::move(*p);
}

TEST(SiteAirModels, ThinAirUnderTheDataAndMotorPropulsion) {
  const double rho = density_from_altitude_and_temperature(2500, 30);
  ASSERT_LT(rho, 0.95);
  for (const std::string model : {"data", "motor"}) {
    SCOPED_TRACE(model);
    const Problem sea = shipped(model);
    Problem site = sea;
    ASSERT_TRUE(site.set_parameter("physics.altitude_m", 2500));
    ASSERT_TRUE(site.set_parameter("physics.temperature_c", 30));
    EXPECT_NEAR(site.constants().air_density_kg_m3, rho, 1e-12);

    SolverOptions bnb_opt;
    bnb_opt.nlp = "none";
    SolverOptions enum_opt = bnb_opt;
    enum_opt.solver = SolverKind::kEnumerate;
    const Summary at_sea = solve(sea, bnb_opt);
    const Summary found = solve(site, bnb_opt);
    const Summary truth = solve(site, enum_opt);
    ASSERT_TRUE(at_sea.best && found.best && truth.best);
    EXPECT_NEAR(found.objective, truth.objective, 1e-6 * truth.objective)
        << site.describe(found.best->leaf) << " vs " << site.describe(truth.best->leaf);
    EXPECT_LT(found.objective, at_sea.objective) << "thin air costs flight time";
    EXPECT_LE(check_design(site, *found.best).worst_violation, 1e-7);

    // The sea-level design flown at the site: same mass and thrust; the rotors' power (the
    // terminals' less the avionics) by sqrt(rho0 / rho) under the tables.
    const DesignCheck a = check_design(sea, *at_sea.best), b = check_design(site, *at_sea.best);
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_NEAR(a.auw_kg, b.auw_kg, 1e-12);
    const double avionics = sea.flight_model().extra_power_w();
    const double rho0 = sea.constants().air_density_kg_m3;
    const double ratio = (b.hover_power_w - avionics) / (a.hover_power_w - avionics);
    if (model == "data") {
      // Exactly the bench-point scaling: P_site(T) = P_sea(T rho0 / rho) rho / rho0. The light
      // end of the sea design's leaf at the site against the sea-level design as heavy as
      // rho0 / rho times it (mass is linear in capacity).
      DesignPoint q = *at_sea.best;
      q.capacity_mAh = sea.leaf_setup(q.leaf).capacity_min_mAh;
      DesignPoint r = q;
      r.capacity_mAh = q.capacity_mAh + 1000;
      const double m_q = check_design(sea, q).auw_kg, slope = (check_design(sea, r).auw_kg - m_q) / 1000;
      DesignPoint heavy = q;
      heavy.capacity_mAh = q.capacity_mAh + (m_q * rho0 / rho - m_q) / slope;
      const DesignCheck at_site = check_design(site, q), bench = check_design(sea, heavy);
      ASSERT_TRUE(at_site.ok && bench.ok);
      EXPECT_NEAR(bench.auw_kg, m_q * rho0 / rho, 1e-9);
      EXPECT_NEAR(at_site.hover_power_w - avionics, (bench.hover_power_w - avionics) * rho / rho0,
                  1e-9 * at_site.hover_power_w);
      // And between no change and the momentum model's sqrt(rho0 / rho) (the tables' power
      // grows a little slower than T^1.5 in the hover band).
      EXPECT_GT(ratio, 1.0);
      EXPECT_LT(ratio, std::sqrt(rho0 / rho));
    } else {
      // The motor model: the propeller's power coefficient at the loaded rpm, and the motor's
      // losses on top, so near (not exactly) the momentum scaling.
      EXPECT_GT(ratio, 1.0);
      EXPECT_NEAR(ratio, std::sqrt(sea.constants().air_density_kg_m3 / rho), 0.05);
    }
    EXPECT_LT(b.flight_time_min, a.flight_time_min);
  }
}

}  // namespace
}  // namespace heliodrone::bnb
