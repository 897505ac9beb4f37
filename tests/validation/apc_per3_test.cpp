// The APC PER3 reader on the shared files (skipped when ../shared is absent) and on bad input.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "physics/propulsion.hpp"
#include "validation/apc_per3.hpp"

namespace heliodrone {
namespace {

const std::string kApc = std::string(HELIODRONE_SHARED_DIR) + "/catalog-sources/apc-per3-large";

TEST(ApcPer3, ReadsTheStaticRowOfEveryBlock) {
  if (!std::filesystem::exists(kApc)) GTEST_SKIP() << "no " << kApc;
  auto s = read_apc_per3_static(kApc + "/PER3_18x55MR.dat");
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_FALSE(s->empty());
  // First block, 1000 rpm: V 0, Ct 0.0839, Cp 0.0284 (SOURCE.md's example).
  EXPECT_EQ(s->front().rpm, 1000);
  EXPECT_NEAR(s->front().ct, 0.0839, 1e-12);
  EXPECT_NEAR(s->front().cp, 0.0284, 1e-12);
  EXPECT_NEAR(s->front().diameter_m, 18 * 0.0254, 1e-12);
  EXPECT_NEAR(s->front().pitch_m, 5.5 * 0.0254, 1e-12);
  EXPECT_EQ(s->front().propeller_class, "APC 2-blade");
  auto all = read_apc_per3_folder(kApc);
  ASSERT_TRUE(all) << all.error().to_string();
  EXPECT_EQ(all->size(), 412u);  // 35 files
}

TEST(ApcPer3, RefusesAFileWithoutASize) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "PER3_bad.dat";
  std::ofstream(path) << "no size here\n";
  auto s = read_apc_per3_static(path.string());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where.line, 1);
  EXPECT_EQ(read_apc_per3_static((path.string() + ".missing")).error().code, ErrorCode::kIo);
}

TEST(MomentumPropulsion, PowerAtIsTheThesisBatteryPowerWithExactDerivatives) {
  PhysicsConstants c;
  MomentumPropulsion m(0.7112, 0.2337, 44.4, c, 60.0);
  EXPECT_FALSE(m.power_includes_esc());
  const double t = 30.0, h = 1e-4;
  auto p = m.power_at(t, {1.225, 44.4});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->battery_power_w, m.at_thrust(t)->electrical_power_w / 0.9, 1e-9);
  const double fd =
      (m.power_at(t + h, {1.225, 44.4})->battery_power_w - m.power_at(t - h, {1.225, 44.4})->battery_power_w) / (2 * h);
  EXPECT_NEAR(p->dpower_w_per_n, fd, 1e-7 * fd);
  const double fd2 =
      (m.power_at(t + h, {1.225, 44.4})->dpower_w_per_n - m.power_at(t - h, {1.225, 44.4})->dpower_w_per_n) / (2 * h);
  EXPECT_NEAR(p->d2power_w_per_n2, fd2, 1e-5 * fd2);
  EXPECT_NEAR(m.max_thrust_at({1.0, 44.4})->thrust_n, 60.0 / 1.225, 1e-12);
}

}  // namespace
}  // namespace heliodrone
