#include "bnb/relaxed_solve.hpp"

#include <algorithm>
#include <cmath>

namespace heliodrone::bnb {
namespace {

// The problem at fixed properties: m = a0 + b C (+ extra payload), I_batt = kc m^1.5, and the
// bounds every enabled constraint puts on m, C and the payload.
struct Reduced {
  double a0 = 0;  // mass at zero capacity and zero extra payload [kg]
  double b = 0;   // battery slope [kg/mAh]
  double kc = 0;  // battery current = kc * m^1.5 [A]
  ReducedLimits lim;
};

Reduced reduce(const DesignProperties<double>& p, const ConstraintLimits& limits, const PhysicsConstants& c) {
  Reduced r;
  r.a0 = p.mass_fixed_kg + p.battery_intercept_kg;
  r.b = p.battery_slope_kg_per_mAh;
  const double g = c.gravity_m_s2;
  const double rotor_k = std::sqrt(2.0 * c.air_density_kg_m3 * p.disk_area_m2) * c.figure_of_merit * p.voltage_v;
  ReductionInputs in;
  in.km = std::pow(g / p.rotors, 1.5) / rotor_k;  // I_motor = km m^1.5
  in.kc = p.rotors * in.km / c.motor_current_share;
  in.thrust_factor_2to1 = limits.thrust_factor_2to1();
  in.depth_of_discharge = c.depth_of_discharge;
  in.gravity_m_s2 = g;
  r.kc = in.kc;
  for (const auto& d : constraint_table()) {
    if (limits.on(d.id) && applies(d.id, p)) reduce_constraint(d.id, p, limits.limit(d.id), in, r.lim);
  }
  return r;
}

struct Interval {
  double lo = 0, hi = kUnlimited;
  bool empty() const { return !(lo <= hi); }
};

// Capacities with a + b C <= mass_upper and a + b C <= gamma C^(2/3), C >= 0.
Interval feasible_capacities(const Reduced& r, double a) {
  Interval iv;
  if (std::isfinite(r.lim.mass_upper_kg)) {
    if (a > r.lim.mass_upper_kg) return {1, 0};
    iv.hi = (r.lim.mass_upper_kg - a) / r.b;
  }
  if (std::isfinite(r.lim.gamma)) {
    // s = C^(1/3): phi(s) = gamma s^2 - b s^3 - a, concave for s >= 0 near the peak; peak at
    // s* = 2 gamma / (3 b), phi(s*) = gamma s*^2 / 3 - a.
    const double gamma = r.lim.gamma;
    const double s_peak = 2.0 * gamma / (3.0 * r.b);
    if (gamma * s_peak * s_peak / 3.0 - a < 0) return {1, 0};
    auto phi = [&](double s) { return gamma * s * s - r.b * s * s * s - a; };
    auto dphi = [&](double s) { return 2.0 * gamma * s - 3.0 * r.b * s * s; };
    // The root of phi in [lo, hi] (phi monotone there), on the side where phi >= 0: Newton's
    // steps kept inside the bracket (bisection when one leaves it), about 6 evaluations where
    // bisection to the same 1e-15 took 50; the bracket is kept so the answer is never infeasible.
    auto bisect = [&](double lo, double hi, bool rising) {
      double x = 0.5 * (lo + hi);
      for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, hi); ++i) {
        const double f = phi(x);
        if ((f >= 0) == rising) hi = x; else lo = x;
        const double d = dphi(x);
        double next = d != 0 ? x - f / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - x) <= 0.25e-15 * std::max(1.0, hi)) {
          // Converged: close the bracket around the root with two probes a tolerance apart.
          const double t = 1e-15 * std::max(1.0, hi);
          for (double probe : {next - t, next + t}) {
            if (probe <= lo || probe >= hi) continue;
            if ((phi(probe) >= 0) == rising) hi = probe; else lo = probe;
          }
          break;
        }
        x = next;
      }
      return rising ? hi : lo;  // the side where phi >= 0
    };
    const double s1 = a <= 0 ? 0.0 : bisect(0.0, s_peak, true);
    const double s2 = bisect(s_peak, gamma / r.b, false);
    iv.lo = std::max(iv.lo, s1 * s1 * s1);
    iv.hi = std::min(iv.hi, s2 * s2 * s2);
  }
  iv.hi = std::min(iv.hi, r.lim.capacity_upper_mAh);
  return iv;
}

double flight_time_min(const Reduced& r, const PhysicsConstants& c, double a, double capacity_mAh) {
  const double m = a + r.b * capacity_mAh;
  return c.depth_of_discharge * 3.6 * capacity_mAh / (r.kc * m * std::sqrt(m)) / 60.0;
}

// Multiples of step inside [lo, hi] nearest to x (one or two candidates).
std::vector<double> step_candidates(double x, double lo, double hi, double step) {
  std::vector<double> out;
  if (step <= 0) {
    out.push_back(std::clamp(x, lo, hi));
    return out;
  }
  const double first = step * std::ceil(lo / step - 1e-12);
  const double last = step * std::floor(hi / step + 1e-12);
  if (first > last) return out;
  const double down = std::clamp(step * std::floor(x / step), first, last);
  const double up = std::clamp(step * std::ceil(x / step), first, last);
  out.push_back(down);
  if (up != down) out.push_back(up);
  return out;
}

}  // namespace

RelaxedSolution relaxed_solve(const DesignProperties<double>& p, const SolveSetup& setup, const PhysicsConstants& c) {
  RelaxedSolution out;
  const Reduced r = reduce(p, setup.limits, c);
  if (!(r.b > 0) || !(r.kc > 0) || !std::isfinite(r.kc) || r.lim.infeasible) return out;

  if (setup.objective == DesignObjective::kMaxScreeningScore) {
    // No continuous variable: every listed capacity must be feasible; the score is the mean.
    if (r.lim.payload_lower_kg > 0) return out;
    const Interval iv = feasible_capacities(r, r.a0);
    if (iv.empty() || setup.screening_capacities_mAh.empty()) return out;
    double sum = 0, longest = -1;
    for (double cap : setup.screening_capacities_mAh) {
      if (cap < iv.lo * (1 - 1e-12) || cap > iv.hi * (1 + 1e-12)) return out;
      const double t = flight_time_min(r, c, r.a0, cap);
      sum += t;
      if (t > longest) {
        longest = t;
        out.capacity_mAh = cap;  // reported design: the listed capacity that flies longest
      }
    }
    out.feasible = true;
    out.objective = sum / static_cast<double>(setup.screening_capacities_mAh.size());
    return out;
  }

  const double cap_hi = std::min(setup.capacity_max_mAh, r.lim.capacity_upper_mAh);
  // No thrust stated: the thrust margin is not defined (bnb::Problem refuses the objective then,
  // so no node holds such an item and no bound is cut by this).
  if (setup.objective == DesignObjective::kMaxThrustMargin && !std::isfinite(p.max_thrust_per_rotor_n)) return out;
  if (setup.objective == DesignObjective::kMaxPayload) {
    if (cap_hi < setup.capacity_min_mAh) return out;  // a cost or empty-mass cap below the smallest pack
    // psi(C) = min(mass_upper, gamma C^(2/3)) - a0 - b C is concave: its maximiser is the
    // peak of gamma C^(2/3) - b C, or where gamma C^(2/3) meets mass_upper if that comes first.
    const double mass_upper = r.lim.mass_upper_kg, gamma = r.lim.gamma;
    double c_opt = setup.capacity_min_mAh;
    if (std::isfinite(gamma)) {
      c_opt = std::pow(2.0 * gamma / (3.0 * r.b), 3.0);
      if (std::isfinite(mass_upper)) c_opt = std::min(c_opt, std::pow(mass_upper / gamma, 1.5));
    }
    auto psi = [&](double cap) {
      double m_max = mass_upper;
      if (std::isfinite(gamma)) m_max = std::min(m_max, gamma * std::pow(cap, 2.0 / 3.0));
      return m_max - r.a0 - r.b * cap;
    };
    const double payload_lo = std::max(setup.extra_payload_min_kg, r.lim.payload_lower_kg);
    bool found = false;
    for (double cap : step_candidates(c_opt, setup.capacity_min_mAh, cap_hi, setup.capacity_step_mAh)) {
      const double payload = std::min(psi(cap), setup.extra_payload_max_kg);
      if (payload >= payload_lo && (!found || payload > out.extra_payload_kg)) {
        found = true;
        out.extra_payload_kg = payload;
        out.capacity_mAh = cap;
      }
    }
    if (!found) return out;
    out.feasible = true;
    out.objective = p.device_payload_kg + out.extra_payload_kg;
    return out;
  }

  if (r.lim.payload_lower_kg > 0) return out;  // no extra payload to carry: the devices fall short
  Interval iv = feasible_capacities(r, r.a0);
  iv.lo = std::max(iv.lo, setup.capacity_min_mAh);
  iv.hi = std::min(iv.hi, setup.capacity_max_mAh);
  if (iv.empty()) return out;
  // min-mass, min-cost, min-empty-mass and max-thrust-margin: the smallest feasible battery (each
  // rises with the capacity, or the margin falls with the mass it adds).
  double target = iv.lo;
  if (setup.objective == DesignObjective::kMaxFlightTime) target = 2.0 * r.a0 / r.b;
  const auto candidates = step_candidates(target, iv.lo, iv.hi, setup.capacity_step_mAh);
  if (candidates.empty()) return out;
  double best_cap = candidates.front();
  if (setup.objective == DesignObjective::kMaxFlightTime && candidates.size() == 2 &&
      flight_time_min(r, c, r.a0, candidates[1]) > flight_time_min(r, c, r.a0, candidates[0])) {
    best_cap = candidates[1];
  }
  out.feasible = true;
  out.capacity_mAh = best_cap;
  out.objective = objective_value(setup.objective, p, state_at(p, setup, c, best_cap, 0.0));
  return out;
}

}  // namespace heliodrone::bnb
