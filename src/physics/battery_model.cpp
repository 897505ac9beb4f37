#include "physics/battery_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace heliodrone {
namespace {

// Resting volts per cell against SoC (ArduPilot SITL SIM_Battery.cpp), ascending SoC.
constexpr std::array<double, 12> kSoc{0.077, 0.154, 0.192, 0.231, 0.308, 0.385, 0.5, 0.577, 0.692, 0.808, 0.923, 1.0};
constexpr std::array<double, 12> kVolt{3.165, 3.296, 3.379, 3.462, 3.543, 3.636,
                                       3.742, 3.801, 3.887, 3.987, 4.085, 4.173};

// 4-point Gauss-Legendre on [-1, 1].
constexpr std::array<double, 4> kGaussX{-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                        0.8611363115940526};
constexpr std::array<double, 4> kGaussW{0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};

}  // namespace

BatteryModel BatteryModel::thesis(int cells, double capacity_ah, double depth_of_discharge) {
  BatteryModel b;
  b.cells_series = cells;
  b.capacity_ah = capacity_ah;
  b.ocv = OcvCurve::kNominal;
  b.usable_depth_of_discharge = depth_of_discharge;
  b.cell_resistance_ohm = 0;
  b.cutoff_cell_voltage_v = 0;
  return b;
}

double lipo_cell_ocv_v(double soc, double* slope) {
  std::size_t k = 0;
  while (k + 2 < kSoc.size() && soc > kSoc[k + 1]) ++k;
  const double s = (kVolt[k + 1] - kVolt[k]) / (kSoc[k + 1] - kSoc[k]);
  if (slope) *slope = s;
  return kVolt[k] + s * (soc - kSoc[k]);
}

double pack_ocv_v(const BatteryModel& b, double soc) {
  const double cell = b.ocv == OcvCurve::kNominal ? b.nominal_cell_voltage_v : lipo_cell_ocv_v(soc);
  return b.cells_series * cell;
}

Expected<double> pack_current_a(const BatteryModel& b, double soc, double power_w, double* loaded_v) {
  const double e = pack_ocv_v(b, soc);
  const double r = b.pack_resistance_ohm();
  double i = 0;
  if (r <= 0) {
    i = power_w / e;
  } else {
    const double disc = e * e - 4 * r * power_w;
    if (disc < 0) {
      return Error{ErrorCode::kInfeasible,
                   fmt::format("the pack cannot deliver {:.0f} W at {:.0f} % charge: at most OCV^2/(4R) = {:.0f} W "
                               "({:.1f} V, {:.4f} ohm)",
                               power_w, 100 * soc, e * e / (4 * r), e, r),
                   {}};
    }
    i = 2 * power_w / (e + std::sqrt(disc));  // = (e - sqrt(disc)) / (2 r), without cancellation
  }
  if (loaded_v) *loaded_v = e - r * i;
  return i;
}

Expected<Discharge> constant_power_discharge(const BatteryModel& b, double power_w) {
  if (!(power_w > 0) || !std::isfinite(power_w)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("discharge power {} W must be positive", power_w), {}};
  }
  if (!(b.capacity_ah > 0)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("battery capacity {} Ah must be positive", b.capacity_ah), {}};
  }
  const double r = b.pack_resistance_ohm();
  const double q_ah = b.capacity_ah;
  const double soc_floor = 1.0 - b.usable_depth_of_discharge;
  Discharge d;
  double start_v = 0;
  auto start = pack_current_a(b, 1.0, power_w, &start_v);
  if (!start) return start.error();
  d.start_voltage_v = start_v;

  // Where the loaded voltage reaches the cut-off (it falls monotonically as SoC falls).
  const double cutoff_v = b.cells_series * b.cutoff_cell_voltage_v;
  auto loaded = [&](double soc, double& v) -> bool {
    auto i = pack_current_a(b, soc, power_w, &v);
    if (!i) {
      v = -1;  // beyond deliverable power: below any cut-off
      return false;
    }
    return true;
  };
  double soc_end = soc_floor;
  double v_end = 0;
  loaded(soc_floor, v_end);
  if (cutoff_v > 0 && v_end < cutoff_v) {
    if (start_v < cutoff_v) {
      return Error{ErrorCode::kInfeasible,
                   fmt::format("at {:.0f} W the full pack's loaded voltage {:.2f} V is already below the cut-off "
                               "{:.2f} V",
                               power_w, start_v, cutoff_v),
                   {}};
    }
    if (b.ocv == OcvCurve::kLipoTable && cutoff_v * cutoff_v >= r * power_w) {
      // V = E - R I with I = P / V: the loaded voltage is the cut-off where the OCV is
      // E* = V_c + R P / V_c (on the high-voltage branch, V_c^2 >= R P), and the OCV is piecewise
      // linear in SoC, so the stop is one inversion of the table (exact; a bisection took 80 steps).
      const double v_cell = (cutoff_v + r * power_w / cutoff_v) / b.cells_series;
      std::size_t k = 0;
      while (k + 2 < kSoc.size() && v_cell > kVolt[k + 1]) ++k;
      const double slope = (kVolt[k + 1] - kVolt[k]) / (kSoc[k + 1] - kSoc[k]);
      soc_end = std::clamp(kSoc[k] + (v_cell - kVolt[k]) / slope, soc_floor, 1.0);
      // Round-off: keep the stop on the side where the loaded voltage is at the cut-off or above.
      for (int it = 0; it < 8; ++it) {
        double v = 0;
        loaded(soc_end, v);
        if (v >= cutoff_v || soc_end >= 1.0) break;
        soc_end = std::min(1.0, soc_end + 4 * std::numeric_limits<double>::epsilon());
      }
    } else {
      double lo = soc_floor, hi = 1.0;  // v(lo) < cutoff <= v(hi)
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        double v = 0;
        loaded(mid, v);
        (v < cutoff_v ? lo : hi) = mid;
      }
      soc_end = hi;
    }
    d.stopped_by_voltage = true;
  }
  // t = Q integral_{soc_end}^{1} dsoc / I(soc) [h]; dt/dP = -Q integral I_P / I^2 (+ the moving
  // end when the cut-off binds: dsoc_end/dP = -(dV/dP) / (dV/dsoc) at the end, V = E - R I).
  double t_h = 0, dt_h = 0;
  const double span = 1.0 - soc_end;
  // Pieces between the OCV table's nodes, where 1/I is smooth, so Gauss-Legendre is accurate to
  // round-off and its derivative in P is the derivative of the integral.
  std::vector<double> cuts{soc_end};
  if (b.ocv == OcvCurve::kLipoTable) {
    for (double s : kSoc)
      if (s > soc_end && s < 1.0) cuts.push_back(s);
  }
  cuts.push_back(1.0);
  constexpr int kPerPiece = 4;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double piece = cuts[c + 1] - cuts[c];
    if (b.ocv == OcvCurve::kLipoTable && piece > 0) {
      // The OCV is linear on the piece (e = cells v(soc), de/dsoc = g), so the integral is closed:
      // 1/I = (e + sqrt(e^2 - A)) / (2P), A = 4 R P, and
      // integral de (e + sqrt(e^2 - A)) = Phi(e) = e^2/2 + (e sqrt(e^2 - A) - A ln(e + sqrt(e^2 - A))) / 2,
      // dPhi/dP = -2 R ln(e + sqrt(e^2 - A)) (+ a constant that cancels).
      double slope = 0;
      lipo_cell_ocv_v(0.5 * (cuts[c] + cuts[c + 1]), &slope);
      const double g = b.cells_series * slope;
      const double ea = pack_ocv_v(b, cuts[c]), eb = pack_ocv_v(b, cuts[c + 1]);
      const double big_a = 4 * r * power_w;
      if (ea * ea < big_a) {
        auto i = pack_current_a(b, cuts[c], power_w);
        return i.error();
      }
      auto phi = [&](double e, double& log_term) {
        const double root = std::sqrt(e * e - big_a);
        log_term = std::log(e + root);
        return 0.5 * e * e + 0.5 * (e * root - big_a * log_term);
      };
      double la = 0, lb = 0;
      const double fa = phi(ea, la), fb = phi(eb, lb);
      const double integral = (fb - fa) / (2 * power_w * g);
      t_h += integral;
      dt_h += -integral / power_w + (-2 * r) * (lb - la) / (2 * power_w * g);
      continue;
    }
    for (int k = 0; k < kPerPiece; ++k) {
      const double a = cuts[c] + piece * k / kPerPiece;
      const double h = piece / kPerPiece;
      for (int g = 0; g < 4; ++g) {
        const double soc = a + 0.5 * h * (kGaussX[static_cast<std::size_t>(g)] + 1);
        const double e = pack_ocv_v(b, soc);
        auto i = pack_current_a(b, soc, power_w);
        if (!i) return i.error();
        const double di_dp = r > 0 ? 1.0 / std::sqrt(e * e - 4 * r * power_w) : 1.0 / e;
        const double w = 0.5 * h * kGaussW[static_cast<std::size_t>(g)];
        t_h += w / *i;
        dt_h -= w * di_dp / (*i * *i);
      }
    }
  }
  t_h *= q_ah;
  dt_h *= q_ah;
  double end_v = 0;
  auto i_end = pack_current_a(b, soc_end, power_w, &end_v);
  if (!i_end) return i_end.error();
  if (d.stopped_by_voltage) {
    double slope = 0;
    lipo_cell_ocv_v(soc_end, &slope);
    const double e = pack_ocv_v(b, soc_end);
    const double de_dsoc = b.ocv == OcvCurve::kNominal ? 0.0 : b.cells_series * slope;
    const double di_de = r > 0 ? (1.0 - e / std::sqrt(e * e - 4 * r * power_w)) / (2 * r) : -power_w / (e * e);
    const double di_dp = r > 0 ? 1.0 / std::sqrt(e * e - 4 * r * power_w) : 1.0 / e;
    const double dv_dsoc = de_dsoc - r * di_de * de_dsoc;
    const double dv_dp = -r * di_dp;
    const double dsoc_dp = -dv_dp / dv_dsoc;
    // t depends on the lower limit: dt/dsoc_end = -Q / I(soc_end).
    dt_h += -q_ah / *i_end * dsoc_dp;
  }
  // Peukert (only meaningful without R): capacity scaled at the mean current.
  if (b.peukert_exponent != 1.0) {
    const double mean_i = q_ah * span / t_h;
    const double f = std::pow(b.capacity_ah / (mean_i * b.peukert_rated_hours), b.peukert_exponent - 1.0);
    // With I ~ 1/t: t' = f t; df/dt = (k - 1) f / t, so dt'/dP = f (1 + (k - 1)) dt/dP = k f dt/dP.
    dt_h *= b.peukert_exponent * f;
    t_h *= f;
  }
  d.time_s = t_h * 3600.0;
  d.dtime_s_per_w = dt_h * 3600.0;
  d.charge_ah = q_ah * span;
  d.energy_wh = power_w * t_h;
  d.end_voltage_v = end_v;
  d.end_soc = soc_end;
  d.peak_current_a = *i_end;
  // End voltage: the cut-off itself when it stops the flight; else E - R I at the DoD, with
  // dI/dP = 1 / (E - 2 R I) = 1 / sqrt(E^2 - 4 R P).
  if (d.stopped_by_voltage) {
    d.dend_voltage_v_per_w = 0;
  } else {
    const double e = pack_ocv_v(b, soc_end);
    d.dend_voltage_v_per_w = r > 0 ? -r / std::sqrt(e * e - 4 * r * power_w) : 0.0;
  }
  d.dpeak_current_a_per_w = 1.0 / end_v - power_w * d.dend_voltage_v_per_w / (end_v * end_v);
  return d;
}

double usable_energy_upper_bound_wh(const BatteryModel& b) {
  const double lo = 1.0 - b.usable_depth_of_discharge;
  if (b.ocv == OcvCurve::kNominal) return b.capacity_ah * b.usable_depth_of_discharge * pack_ocv_v(b, 1.0);
  // OCV is piecewise linear: the trapezoid rule on its nodes is exact.
  std::vector<double> nodes{lo};
  for (double s : kSoc)
    if (s > lo && s < 1.0) nodes.push_back(s);
  nodes.push_back(1.0);
  double integral = 0;
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    integral += 0.5 * (pack_ocv_v(b, nodes[k]) + pack_ocv_v(b, nodes[k + 1])) * (nodes[k + 1] - nodes[k]);
  }
  double bound = b.capacity_ah * integral;
  // Peukert's factor (C / (I H))^(k - 1) exceeds 1 below the rated current, without limit as
  // I -> 0: no finite bound then.
  if (b.peukert_exponent != 1.0) bound = std::numeric_limits<double>::infinity();
  return bound;
}

double mean_usable_ocv_v(const BatteryModel& b) {
  if (b.ocv == OcvCurve::kNominal || !(b.capacity_ah > 0)) return pack_ocv_v(b, 1.0);
  BatteryModel finite = b;
  finite.peukert_exponent = 1.0;
  return usable_energy_upper_bound_wh(finite) / (b.capacity_ah * b.usable_depth_of_discharge);
}

double end_voltage_upper_bound_v(const BatteryModel& b) {
  if (b.ocv == OcvCurve::kNominal) return pack_ocv_v(b, 1.0);
  const double at_dod = pack_ocv_v(b, 1.0 - b.usable_depth_of_discharge);
  return std::max(b.cells_series * b.cutoff_cell_voltage_v * (1 + 1e-12), at_dod);
}

Expected<MissionDischarge> discharge_legs(const BatteryModel& b, const std::vector<PowerLeg>& legs, double start_soc) {
  MissionDischarge m;
  double soc = start_soc;
  m.min_loaded_voltage_v = pack_ocv_v(b, soc);
  const double q_as = b.capacity_ah * 3600.0;
  const double cutoff_v = b.cells_series * b.cutoff_cell_voltage_v;
  auto rate = [&](double s, double p, double* v) -> Expected<double> {
    auto i = pack_current_a(b, std::max(s, 0.0), p, v);
    if (!i) return i.error();
    return -*i / q_as;
  };
  for (const auto& leg : legs) {
    if (!(leg.duration_s >= 0) || !(leg.power_w >= 0)) {
      return Error{ErrorCode::kInvalidInput, "legs need a non-negative power and duration", {}};
    }
    if (leg.duration_s == 0 || leg.power_w == 0) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil(leg.duration_s / 5.0)));
    const double h = leg.duration_s / steps;
    for (int k = 0; k < steps; ++k) {
      double v = 0;
      auto k1 = rate(soc, leg.power_w, &v);
      if (!k1) return k1.error();
      m.min_loaded_voltage_v = std::min(m.min_loaded_voltage_v, v);
      m.peak_current_a = std::max(m.peak_current_a, -*k1 * q_as);
      auto k2 = rate(soc + 0.5 * h * *k1, leg.power_w, nullptr);
      if (!k2) return k2.error();
      auto k3 = rate(soc + 0.5 * h * *k2, leg.power_w, nullptr);
      if (!k3) return k3.error();
      auto k4 = rate(soc + h * *k3, leg.power_w, nullptr);
      if (!k4) return k4.error();
      soc += h / 6 * (*k1 + 2 * *k2 + 2 * *k3 + *k4);
    }
    double v = 0;
    auto i = rate(soc, leg.power_w, &v);
    if (!i) return i.error();
    m.min_loaded_voltage_v = std::min(m.min_loaded_voltage_v, v);
    m.peak_current_a = std::max(m.peak_current_a, -*i * q_as);
    m.energy_wh += leg.power_w * leg.duration_s / 3600.0;
  }
  m.end_soc = soc;
  m.charge_ah = (start_soc - soc) * b.capacity_ah;
  m.within_depth_of_discharge = soc >= 1.0 - b.usable_depth_of_discharge - 1e-12;
  m.above_cutoff = cutoff_v <= 0 || m.min_loaded_voltage_v >= cutoff_v;
  return m;
}

}  // namespace heliodrone
