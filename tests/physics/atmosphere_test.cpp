// ISA atmosphere against the check values of research-physics.md section 3 (computed there with
// the StdAtm formulas), and density derating against momentum theory, where it is exact.
#include <cmath>

#include <gtest/gtest.h>

#include "core/dual.hpp"
#include "physics/atmosphere.hpp"
#include "physics/rotor.hpp"

namespace heliodrone {
namespace {

TEST(Atmosphere, IsaDensityMatchesTheTabulatedCheckValues) {
  struct Row {
    double altitude_m, delta_k, density;
  };
  // Rounded to 4 decimals in the note, hence the 6e-5 tolerance.
  const Row rows[] = {{0, 0, 1.2250},  {1000, 0, 1.1116},  {2000, 0, 1.0065}, {3000, 0, 0.9091},
                      {0, 20, 1.1455}, {1000, 20, 1.0379}, {2000, 20, 0.9383}};
  for (const auto& r : rows) {
    EXPECT_NEAR(isa_density_kg_m3(r.altitude_m, r.delta_k), r.density, 6e-5) << r.altitude_m << " m ISA+" << r.delta_k;
  }
  EXPECT_NEAR(isa_temperature_k(1000.0), 281.65, 1e-12);
  EXPECT_NEAR(isa_pressure_pa(0.0), 101325.0, 1e-9);
  EXPECT_NEAR(speed_of_sound_m_s(288.15), 340.29, 0.01);
}

TEST(Atmosphere, SiteTemperatureGivesTheSameDensityAsTheIsaOffset) {
  // 1000 m at 28.5 deg C is ISA+20 (281.65 K + 20 K = 301.65 K).
  EXPECT_NEAR(density_from_altitude_and_temperature(1000, 28.5), isa_density_kg_m3(1000.0, 20.0), 1e-12);
}

TEST(Atmosphere, DensityDeratingIsExactForMomentumTheory) {
  // Power at thrust T and density rho from a bench curve at rho0: (rho/rho0) P0(T rho0/rho).
  PhysicsConstants bench;  // rho0 = 1.225
  const double area = disk_area_m2(0.7112);
  for (double rho : {0.9, 1.0065, 1.1455, 1.3}) {
    PhysicsConstants site = bench;
    site.air_density_kg_m3 = rho;
    for (double thrust : {20.0, 45.0, 120.0}) {
      const double t0 = bench_equivalent_thrust_n(thrust, rho, bench.air_density_kg_m3);
      const double mapped = rho / bench.air_density_kg_m3 * hover_shaft_power_w(t0, area, bench);
      const double direct = hover_shaft_power_w(thrust, area, site);
      EXPECT_NEAR(mapped, direct, 1e-12 * direct);
      EXPECT_NEAR(direct / hover_shaft_power_w(thrust, area, bench),
                  hover_power_density_factor(rho, bench.air_density_kg_m3), 1e-12);
    }
    EXPECT_NEAR(derated_max_thrust_n(100.0, rho, 1.225), 100.0 * rho / 1.225, 1e-12);
  }
}

TEST(Atmosphere, DensityDerivativeMatchesFiniteDifferences) {
  for (double h : {0.0, 1500.0, 4000.0}) {
    const auto d = isa_density_kg_m3(Dual<1>::variable(h, 0), 15.0);
    const double fd = (isa_density_kg_m3(h + 0.5, 15.0) - isa_density_kg_m3(h - 0.5, 15.0)) / 1.0;
    EXPECT_NEAR(d.d[0], fd, 1e-9);
    EXPECT_LT(d.d[0], 0.0);  // density falls with altitude
  }
}

}  // namespace
}  // namespace heliodrone
