#include "formulation/sweep_section.hpp"

#include <cmath>

#include <fmt/format.h>

namespace heliodrone {
namespace {

// More capacities than this is a typo in step_mAh, not a study.
constexpr double kMaxCapacities = 100000;

SweepPropeller read_propeller(const TomlTable& t, const DroneSpec& drone) {
  SweepPropeller p;
  p.where = t.pos("diameter_in");
  if (t.contains("combination")) {
    p.combination = t.string("combination");
    p.where = t.pos("combination");
    if (p.combination.empty()) t.fail("combination", "catalogue id must not be empty");
    for (const char* k : {"diameter_in", "pitch_in", "max_thrust_g"}) {
      if (t.contains(k)) t.fail(k, "the combination gives the propeller and its maximum thrust; drop this key");
    }
  } else {
    if (drone.propulsion == PropulsionKind::kData) {
      t.fail("combination", "propulsion = \"data\" needs a catalogue combination for every propeller");
    }
    p.diameter_in = t.number("diameter_in", Range::closed(1, 120));
    p.pitch_in = t.number("pitch_in", Range::closed(0.5, 120));
    p.max_thrust_g = t.optional_number("max_thrust_g", Range::left_open(0, 1e6));
  }
  p.mass_g = t.optional_number("mass_g", Range::closed(0, 1e5));
  return p;
}

}  // namespace

std::vector<double> SweepSpec::capacities_mAh() const {
  std::vector<double> out;
  // Counted, not accumulated, so 2000 + 48 x 1000 lands exactly on 50000.
  const auto n = static_cast<long long>(std::floor((stop_mAh - start_mAh) / step_mAh + 1e-9));
  for (long long i = 0; i <= n; ++i) out.push_back(start_mAh + static_cast<double>(i) * step_mAh);
  return out;
}

SweepSpec read_sweep_section(const TomlTable& table, const DroneSpec& drone) {
  SweepSpec s;
  if (drone.propulsion == PropulsionKind::kMotor) {
    table.fail("propellers",
               "propulsion = \"motor\" ([physics]) is the design optimiser's; the sweep flies \"thesis\" "
               "or \"data\" (set [drone] propulsion, or [physics] propulsion to one of them)");
  }
  auto entries = table.array_of_tables("propellers");
  if (entries.empty()) table.fail("propellers", "missing: a sweep needs at least one propeller");
  for (const auto& e : entries) s.propellers.push_back(read_propeller(e, drone));

  if (auto c = table.optional_table("capacities")) {
    s.start_mAh = c->number_or("start_mAh", s.start_mAh, Range::left_open(0, 1e7));
    s.stop_mAh = c->number_or("stop_mAh", s.stop_mAh, Range::left_open(0, 1e7));
    s.step_mAh = c->number_or("step_mAh", s.step_mAh, Range::left_open(0, 1e7));
    if (s.stop_mAh < s.start_mAh) {
      c->fail("stop_mAh", fmt::format("{} is below start_mAh = {}", s.stop_mAh, s.start_mAh));
    }
    if ((s.stop_mAh - s.start_mAh) / s.step_mAh > kMaxCapacities) {
      c->fail("step_mAh", fmt::format("{} gives more than {} capacities", s.step_mAh, kMaxCapacities));
    }
  }
  s.targets_min = table.numbers_or("targets_min", s.targets_min, Range::left_open(0, 1e4));
  s.curve = table.boolean_or("curve", s.curve);
  if (!s.curve && s.targets_min.empty()) table.fail("targets_min", "no targets: give at least one, or curve = true");
  return s;
}

}  // namespace heliodrone
