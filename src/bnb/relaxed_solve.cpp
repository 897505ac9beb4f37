#include "bnb/relaxed_solve.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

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
  ReductionInputs in;
  // I_motor = km m^1.5, km = (g / n)^1.5 / (sqrt(2 rho A) M V), with one square root.
  const double g_per_rotor = g / p.rotors;
  in.km = std::sqrt(g_per_rotor * g_per_rotor * g_per_rotor / (2.0 * c.air_density_kg_m3 * p.disk_area_m2)) /
          (c.figure_of_merit * p.voltage_v);
  in.kc = p.rotors * in.km / c.motor_current_share;
  in.thrust_factor_2to1 = limits.thrust_factor_2to1();
  in.depth_of_discharge = c.depth_of_discharge;
  in.gravity_m_s2 = g;
  r.kc = in.kc;
  for (const auto& d : constraint_table()) {
    if (limits.on(d.id) && applies(d.id, p)) reduce_constraint(d.id, p, limits.limit(d.id), in, r.lim);
  }
  return r;  // finish_reduction is the caller's (after its early exit)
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
    // The roots of phi start from the cubic's trigonometric solution (with h = s* / 2 and
    // cos(theta) = 1 - a / (2 b h^3): s = h (1 + 2 cos(theta / 3 - 2 pi k / 3)), k = 0 the upper
    // root, k = 1 the lower) and are polished by Newton's steps kept inside the bracket where phi
    // is monotone (bisection when one leaves it): 2-3 evaluations where starting from the middle
    // of the bracket took 12 on average and 50 near a double root. The bracket is kept so the
    // answer is never on the infeasible side.
    auto bisect = [&](double lo, double hi, bool rising, double x) {
      if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
      double& kept = rising ? hi : lo;  // the end where phi >= 0: the answer
      for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, hi); ++i) {
        const double f = phi(x);
        if ((f >= 0) == rising)
          hi = x;
        else
          lo = x;
        // Converged to rounding (phi within a few ulps of its terms): step from x towards the
        // feasible side by 1e-15, 2e-15, ... until phi >= 0 (one probe unless at a double root).
        if (std::abs(f) <= 8 * std::numeric_limits<double>::epsilon() * (gamma * x * x + r.b * x * x * x + a)) {
          if (kept != x) {
            const double dir = rising ? 1.0 : -1.0;
            for (double t = 1e-15 * std::max(1.0, hi); t < hi - lo; t *= 2) {
              const double probe = x + dir * t;
              if (phi(probe) >= 0) {
                kept = probe;
                break;
              }
            }
          }
          break;
        }
        const double d = dphi(x);
        double next = d != 0 ? x - f / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        x = next;
      }
      return kept;
    };
    const double h = 0.5 * s_peak;
    const double third = std::acos(std::clamp(1.0 - a / (2.0 * r.b * h * h * h), -1.0, 1.0)) / 3.0;
    // cos(third) and cos(third - 2 pi / 3) = -cos(third) / 2 + sin(third) sqrt(3) / 2.
    const double cos_t = std::cos(third), sin_t = std::sin(third);
    const double lower = h * (1.0 - cos_t + std::sqrt(3.0) * sin_t), upper = h * (1.0 + 2.0 * cos_t);
    const double s1 = a <= 0 ? 0.0 : bisect(0.0, s_peak, true, lower);
    const double s2 = bisect(s_peak, gamma / r.b, false, upper);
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

// Multiples of step inside [lo, hi] nearest to x (none, one or two; no allocation: this runs
// for every node probe).
struct Candidates {
  std::array<double, 2> v{};
  std::size_t n = 0;
  bool empty() const { return n == 0; }
  std::size_t size() const { return n; }
  double front() const { return v[0]; }
  double operator[](std::size_t i) const { return v[i]; }
  const double* begin() const { return v.data(); }
  const double* end() const { return v.data() + n; }
};

Candidates step_candidates(double x, double lo, double hi, double step) {
  Candidates out;
  if (step <= 0) {
    out.v[out.n++] = std::clamp(x, lo, hi);
    return out;
  }
  const double first = step * std::ceil(lo / step - 1e-12);
  const double last = step * std::floor(hi / step + 1e-12);
  if (first > last) return out;
  const double down = std::clamp(step * std::floor(x / step), first, last);
  const double up = std::clamp(step * std::ceil(x / step), first, last);
  out.v[out.n++] = down;
  if (up != down) out.v[out.n++] = up;
  return out;
}

}  // namespace

RelaxedSolution relaxed_solve(const DesignProperties<double>& p, const SolveSetup& setup, const PhysicsConstants& c,
                              CapacityRange capacity, double prune_below_score) {
  RelaxedSolution out;
  Reduced r = reduce(p, setup.limits, c);
  if (!(r.b > 0) || !(r.kc > 0) || !std::isfinite(r.kc) || r.lim.infeasible) return out;
  if ((setup.objective == DesignObjective::kMinMass || setup.objective == DesignObjective::kMinCost) &&
      prune_below_score > -kUnlimited && !(r.lim.payload_lower_kg > 0)) {
    // A bound without the roots: m^1.5 <= gamma15 C with m = a0 + b C holds from the smallest
    // feasible capacity C1 on, the first zero of the convex h(C) = (a0 + b C)^1.5 / gamma15 - C.
    // The objective rises with C, so the node is pruned when it passes the caller's threshold
    // before C1: at the smallest pack already, or at the capacity C_t where it meets the
    // threshold if C_t < C1, which holds exactly when h > 0 and falls at C_t (h is convex). One
    // Newton step from there stays left of C1 and passes the threshold strictly: the bound.
    const bool mass = setup.objective == DesignObjective::kMinMass;
    const double base = mass ? r.a0 : p.cost_fixed_usd, rate = mass ? r.b : p.battery_usd_per_mAh;
    auto bound_at = [&](double cap) {
      out.feasible = true;
      out.bound_only = true;
      out.capacity_mAh = cap;
      out.objective = base + rate * cap;
      return out;
    };
    if (-(base + rate * capacity.min_mAh) < prune_below_score) return bound_at(capacity.min_mAh);
    if (std::isfinite(r.lim.gamma15) && r.lim.gamma15 > 0 && rate > 0) {
      const double c_t = (-prune_below_score - base) / rate;
      if (c_t > capacity.min_mAh) {
        const double inv_gamma15 = 1.0 / r.lim.gamma15;
        const double m = r.a0 + r.b * c_t, root_m = std::sqrt(m);
        const double h = m * root_m * inv_gamma15 - c_t, slope = 1.5 * r.b * root_m * inv_gamma15 - 1.0;
        if (h > 0 && slope < 0) {
          const double cap = c_t - h / slope;
          if (-(base + rate * cap) < prune_below_score) return bound_at(cap);
        }
      }
    }
  }
  finish_reduction(r.lim);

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

  const double cap_hi = std::min(capacity.max_mAh, r.lim.capacity_upper_mAh);
  // No thrust stated: the thrust margin is not defined (bnb::Problem refuses the objective then,
  // so no node holds such an item and no bound is cut by this).
  if (setup.objective == DesignObjective::kMaxThrustMargin && !std::isfinite(p.max_thrust_per_rotor_n)) return out;
  if (setup.objective == DesignObjective::kMaxPayload) {
    if (cap_hi < capacity.min_mAh) return out;  // a cost or empty-mass cap below the smallest pack
    // psi(C) = min(mass_upper, gamma C^(2/3)) - a0 - b C is concave: its maximiser is the
    // peak of gamma C^(2/3) - b C, or where gamma C^(2/3) meets mass_upper if that comes first.
    const double mass_upper = r.lim.mass_upper_kg, gamma = r.lim.gamma;
    double c_opt = capacity.min_mAh;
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
    for (double cap : step_candidates(c_opt, capacity.min_mAh, cap_hi, setup.capacity_step_mAh)) {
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
  iv.lo = std::max(iv.lo, capacity.min_mAh);
  iv.hi = std::min(iv.hi, capacity.max_mAh);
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
  // The mass and the cost are parts of the state: the same expressions as hover_state's and
  // design_state's (so the same bits, tested) without the state's square roots and divisions.
  switch (setup.objective) {
    case DesignObjective::kMinMass:
      out.objective = p.mass_fixed_kg + 0.0 + p.battery_intercept_kg + p.battery_slope_kg_per_mAh * best_cap;
      break;
    case DesignObjective::kMinCost:
      out.objective = p.cost_fixed_usd + p.battery_usd_per_mAh * best_cap;
      break;
    default:
      out.objective = objective_value(setup.objective, p, state_at(p, setup, c, best_cap, 0.0));
      break;
  }
  return out;
}

}  // namespace heliodrone::bnb
