#include "synth/synth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

namespace heliodrone {
namespace {

constexpr double kRho = 1.225;  // kg/m^3
constexpr double kG = 9.81;     // m/s^2
constexpr double kInchM = 0.0254;
constexpr double kTestVoltsPerCell = 3.85;  // as KDE's tables
constexpr double kThrottles[] = {25, 37.5, 50, 62.5, 75, 87.5, 100};

// Own distributions: std:: ones differ between standard libraries.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Log-uniform: for scale-like quantities (thrust, current) whose spread is relative.
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  int index(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }

 private:
  std::mt19937_64 engine_;
};

double disk_area_m2(double diameter_in) {
  double r = diameter_in * kInchM / 2;
  return std::numbers::pi * r * r;
}

// Ideal induced power at static thrust (momentum theory).
double ideal_power_w(double thrust_n, double diameter_in) {
  return std::pow(thrust_n, 1.5) / std::sqrt(2 * kRho * disk_area_m2(diameter_in));
}

// Motor+ESC efficiency over throttle: a broad peak near 60 %, a few percent lower at the ends.
double efficiency(double peak, double throttle_frac) {
  double x = (throttle_frac - 0.6) / 0.6;
  return peak * (1 - 0.15 * x * x);
}

// Static thrust coefficient (T = C_T rho n^2 D^4, n in rev/s) rising with pitch/diameter:
// 0.073 at P/D 0.33, as Xoar's 30x10 and 36x12 tests give.
double thrust_coefficient(double pitch_in, double diameter_in) { return 0.047 + 0.079 * pitch_in / diameter_in; }

// Rounds to 1/per_unit; dividing last gives the double nearest the decimal (716.7, not 716.70000001).
double round_to(double v, double per_unit) { return std::round(v * per_unit) / per_unit; }

std::string pad(int i) { return fmt::format("{:04d}", i); }

}  // namespace

std::string SynthOptions::validate() const {
  // Upper ends keep a run within memory (10^7 combinations of 11 throttle points is a few GB).
  if (motors < 1 || motors > 1000000) return fmt::format("motors = {}, must be in [1, 1000000]", motors);
  if (propellers < 1 || propellers > 100000) return fmt::format("propellers = {}, must be in [1, 100000]", propellers);
  if (propellers_per_motor < 1 || propellers_per_motor > 1000) {
    return fmt::format("propellers_per_motor = {}, must be in [1, 1000]", propellers_per_motor);
  }
  if (static_cast<long long>(motors) * std::min(propellers_per_motor, propellers) > 10000000) {
    return fmt::format("{} motors x {} propellers each is more than 10^7 combinations", motors,
                       std::min(propellers_per_motor, propellers));
  }
  if (cell_counts.empty()) return "cell_counts is empty, need at least one cell count";
  for (int c : cell_counts) {
    if (c < 2 || c > 24) return fmt::format("cell count {} out of range [2, 24]", c);
  }
  if (packs_per_family < 2 || packs_per_family > 10000) {
    return fmt::format("packs_per_family = {}, must be in [2, 10000] (2 to fit a line)", packs_per_family);
  }
  if (escs < 1 || escs > 100000) return fmt::format("escs = {}, must be in [1, 100000]", escs);
  return {};
}

Catalog synthesize_catalog(const SynthOptions& o) {
  if (auto bad = o.validate(); !bad.empty()) throw_input_error(SourcePos{"", 0, 0, "synth"}, bad);
  Rng rng(o.seed);
  const std::string source = fmt::format("synthetic: heliodrone catalog synth, seed {}", o.seed);
  Catalog c;

  // Propellers: diameters spread over 10-36 in, carbon-fibre mass trend of T-Motor's G series.
  for (int i = 0; i < o.propellers; ++i) {
    Propeller p;
    p.id = "syn-prop-" + pad(i);
    p.maker = "Synthetic";
    p.diameter_in = std::round(rng.uniform(10, 36) * 2) / 2;
    p.pitch_in = std::round(p.diameter_in * rng.uniform(0.28, 0.40) * 10) / 10;
    p.blades = rng.uniform() < 0.15 ? 3 : 2;
    p.model = fmt::format("{}x{}", p.diameter_in, p.pitch_in);
    p.mass_g = std::round(47.5 * std::pow(p.diameter_in / 28, 3) * rng.uniform(0.8, 1.3) * (p.blades / 2.0) * 10) / 10;
    p.max_rpm = std::round(145000 / p.diameter_in / 10) * 10;
    p.price_usd = std::round(0.12 * p.diameter_in * p.diameter_in * rng.uniform(0.7, 1.4));
    p.source = source;
    c.propellers.push_back(p);
  }
  std::vector<int> largest_cells_first = o.cell_counts;
  std::sort(largest_cells_first.rbegin(), largest_cells_first.rend());

  // Motors: each designed around a propeller size and a cell count.
  for (int i = 0; i < o.motors; ++i) {
    double design_d_in = rng.uniform(10, 36);
    // Large propellers go with the highest cell count, small with the lowest (as in the real range).
    int cells = design_d_in >= 20 ? largest_cells_first.front() : largest_cells_first.back();
    if (rng.uniform() < 0.2) cells = largest_cells_first[rng.index(static_cast<int>(largest_cells_first.size()))];
    double v_test = cells * kTestVoltsPerCell;
    double max_thrust_g = 12.0 * design_d_in * design_d_in * rng.log_uniform(0.8, 1.3);
    double t_n = max_thrust_g * 1e-3 * kG;
    // Full-throttle speed of the design propeller (P/D 0.33), loaded at 80 % of Kv x V.
    double n_rev_s = std::sqrt(
        t_n / (thrust_coefficient(0.33 * design_d_in, design_d_in) * kRho * std::pow(design_d_in * kInchM, 4)));
    double i_max = ideal_power_w(t_n, design_d_in) / (0.6 * 0.8) / v_test;
    Motor m;
    m.id = "syn-motor-" + pad(i);
    m.maker = "Synthetic";
    m.kv_rpm_per_v = std::round(60 * n_rev_s / (0.8 * v_test));
    m.model = fmt::format("M{} KV{}", static_cast<int>(design_d_in), m.kv_rpm_per_v);
    m.mass_g = std::round(0.065 * max_thrust_g * rng.log_uniform(0.7, 1.4));
    m.min_cells = std::max(2, cells / 2);
    m.max_cells = cells + (rng.uniform() < 0.3 ? 2 : 0);
    m.max_current_a = std::round(i_max * rng.uniform(1.0, 1.3) * 10) / 10;
    m.max_power_w = std::round(*m.max_current_a * v_test * 1.1);
    m.resistance_ohm = std::round(0.08 * v_test / *m.max_current_a * 1e4) / 1e4;
    m.no_load_current_a = std::round(0.02 * *m.max_current_a * 100) / 100;
    m.price_usd = std::round(0.25 * m.mass_g * rng.uniform(0.8, 1.5));
    m.source = source;
    c.motors.push_back(m);

    // Pair with the propellers nearest the design size (ties broken by index: deterministic).
    std::vector<int> order(c.propellers.size());
    for (std::size_t j = 0; j < order.size(); ++j) order[j] = static_cast<int>(j);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return std::abs(c.propellers[a].diameter_in - design_d_in) < std::abs(c.propellers[b].diameter_in - design_d_in);
    });
    int pairs = std::min<int>(o.propellers_per_motor, static_cast<int>(order.size()));
    for (int k = 0; k < pairs; ++k) {
      const Propeller& p = c.propellers[order[k]];
      double fom = rng.uniform(0.55, 0.68);
      double eta_peak = rng.uniform(0.80, 0.90);
      double ct = thrust_coefficient(p.pitch_in, p.diameter_in);
      double d_m = p.diameter_in * kInchM;
      // Full-throttle thrust: limited by speed (Kv x V loaded), by the motor's power, by the prop.
      double n_full = std::min(m.kv_rpm_per_v * v_test * 0.8, *p.max_rpm) / 60;
      double t_speed = ct * kRho * n_full * n_full * std::pow(d_m, 4);
      double p_cap = *m.max_current_a * v_test * 1.1;
      double t_power = std::pow(
          p_cap * fom * efficiency(eta_peak, 1.0) * std::sqrt(2 * kRho * disk_area_m2(p.diameter_in)), 2.0 / 3.0);
      double t_max_n = std::min(t_speed, t_power);
      Combination k_combo;
      k_combo.id = fmt::format("{}_{}_{}s", m.id, p.id, cells);
      k_combo.motor_id = m.id;
      k_combo.propeller_id = p.id;
      k_combo.cells = cells;
      k_combo.voltage_v = v_test;
      k_combo.source = source;
      double n_max = std::sqrt(t_max_n / (ct * kRho * std::pow(d_m, 4)));
      for (double thr : kThrottles) {
        double f = thr / 100;
        ThrustPoint pt;
        pt.throttle_pct = thr;
        double t = t_max_n * f * f;  // speed ~ throttle, thrust ~ speed^2
        double eta = efficiency(eta_peak, f);
        // Rounded as a maker's table would be (and to keep large catalogues small on disk).
        double power_w = ideal_power_w(t, p.diameter_in) / (fom * eta);
        pt.thrust_g = round_to(t / kG * 1e3, 10);
        pt.power_w = round_to(power_w, 10);
        pt.current_a = round_to(power_w / v_test, 1000);
        pt.rpm = round_to(n_max * f * 60, 1);
        pt.torque_nm = round_to(power_w * eta / (2 * std::numbers::pi * n_max * f), 1e4);
        k_combo.points.push_back(pt);
      }
      k_combo.max_thrust_g = k_combo.points.back().thrust_g;
      c.combinations.push_back(std::move(k_combo));
    }
  }

  // Battery packs: per cell count, a mass line like Tattu's heavy-lift packs (about 20 g per
  // cell of fixed mass and 0.0196 g per mAh per cell), a few percent of scatter.
  int pack = 0;
  for (int cells : o.cell_counts) {
    for (int k = 0; k < o.packs_per_family; ++k) {
      BatteryPack b;
      b.id = "syn-pack-" + pad(pack++);
      b.maker = "Synthetic";
      b.cells = cells;
      // Distinct capacities spread over 3000-30000 mAh, rounded to 500 mAh.
      double lo = 3000, hi = 30000;
      double step = (hi - lo) / std::max(1, o.packs_per_family - 1);
      b.capacity_mAh = std::round((lo + step * k + rng.uniform(-0.2, 0.2) * step) / 500) * 500;
      b.mass_g = std::round((20.0 * cells + 0.0196 * cells * b.capacity_mAh) * rng.uniform(0.96, 1.04));
      b.max_discharge_c = rng.uniform() < 0.5 ? 15 : 25;
      b.burst_discharge_c = 2 * b.max_discharge_c;
      b.price_usd = std::round(b.capacity_mAh * cells * 0.0022 * rng.uniform(0.8, 1.2));
      b.model = fmt::format("{}S {} mAh {}C", cells, b.capacity_mAh, b.max_discharge_c);
      b.source = source;
      c.batteries.push_back(b);
    }
  }
  // Keep capacities distinct within a family (rounding could collide when packs are many).
  std::stable_sort(c.batteries.begin(), c.batteries.end(), [](const BatteryPack& a, const BatteryPack& b) {
    return a.cells != b.cells ? a.cells < b.cells : a.capacity_mAh < b.capacity_mAh;
  });
  for (std::size_t i = 1; i < c.batteries.size(); ++i) {
    auto& b = c.batteries[i];
    const auto& prev = c.batteries[i - 1];
    if (b.cells == prev.cells && b.capacity_mAh <= prev.capacity_mAh) b.capacity_mAh = prev.capacity_mAh + 500;
  }

  // ESCs: alternate high-voltage (to the largest cell count) and 2-6S units.
  int top_cells = largest_cells_first.front();
  for (int i = 0; i < o.escs; ++i) {
    Esc e;
    e.id = "syn-esc-" + pad(i);
    e.maker = "Synthetic";
    bool hv = i % 2 == 0 || top_cells <= 6;
    e.max_current_a = std::round(rng.uniform(hv ? 40 : 20, hv ? 150 : 80) / 5) * 5;
    e.burst_current_a = std::round(e.max_current_a * 1.25);
    e.min_cells = hv ? std::max(2, std::min(6, top_cells)) : 2;
    e.max_cells = hv ? std::max(top_cells, 6) : 6;
    e.mass_g = std::round((1.2 * e.max_current_a + 13) * (hv ? 1.0 : 0.6) * rng.uniform(0.85, 1.15));
    e.price_usd = std::round(e.max_current_a * (hv ? 1.4 : 0.8) * rng.uniform(0.8, 1.2));
    e.model = fmt::format("{}A {}-{}S", e.max_current_a, e.min_cells, e.max_cells);
    e.source = source;
    c.escs.push_back(e);
  }
  return c;
}

}  // namespace heliodrone
