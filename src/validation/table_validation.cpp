#include "validation/table_validation.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/units.hpp"
#include "physics/rotor.hpp"
#include "propulsion/data_propulsion.hpp"

namespace heliodrone {
namespace {

struct Sample {
  std::string maker, band;
  double power_error = 0;
  std::optional<double> rpm_error;
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return std::nan("");
  // Linear interpolation between order statistics (type 7).
  const double h = (static_cast<double>(v.size()) - 1) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

ErrorStats stats_of(const std::vector<const Sample*>& s) {
  ErrorStats e;
  std::vector<double> abs_p, signed_p, abs_r;
  for (const Sample* x : s) {
    abs_p.push_back(std::abs(x->power_error));
    signed_p.push_back(x->power_error);
    if (x->rpm_error) abs_r.push_back(std::abs(*x->rpm_error));
  }
  e.points = static_cast<int>(abs_p.size());
  if (abs_p.empty()) return e;
  e.median_abs_power_error = quantile(abs_p, 0.5);
  e.p90_abs_power_error = quantile(abs_p, 0.9);
  e.max_abs_power_error = *std::max_element(abs_p.begin(), abs_p.end());
  e.median_power_error = quantile(signed_p, 0.5);
  e.rpm_points = static_cast<int>(abs_r.size());
  if (!abs_r.empty()) e.median_abs_rpm_error = quantile(abs_r, 0.5);
  return e;
}

ModelValidation summarise(std::string name, std::string description, const std::vector<Sample>& samples,
                          int combinations, int skipped) {
  ModelValidation m;
  m.name = std::move(name);
  m.description = std::move(description);
  std::vector<const Sample*> all;
  std::map<std::string, std::vector<const Sample*>> maker, band;
  for (const auto& s : samples) {
    all.push_back(&s);
    maker[s.maker].push_back(&s);
    band[s.band].push_back(&s);
  }
  m.all = stats_of(all);
  for (const auto& [k, v] : maker) m.by_maker[k] = stats_of(v);
  for (const auto& [k, v] : band) m.by_size_band[k] = stats_of(v);
  m.combinations = combinations;
  m.skipped_points = skipped;
  return m;
}

struct TableRef {
  const Combination* c;
  const Motor* motor;
  const Propeller* prop;
  std::vector<std::size_t> band;  // indices into c->points
};

}  // namespace

std::string size_band(double diameter_in) {
  if (diameter_in < 16) return "<16 in";
  if (diameter_in < 24) return "16-24 in";
  if (diameter_in < 28) return "24-28 in";
  return ">=28 in";
}

Expected<TableValidationReport> validate_tables(const Catalog& catalog,
                                                const std::vector<PropellerSample>& shaft_samples,
                                                const TableValidationOptions& options) {
  TableValidationReport report;
  const double n_per_g = options.thesis.gravity_m_s2 / 1000.0;
  const double rho = options.fit.bench_density_kg_m3;
  std::vector<TableRef> tables;
  for (const auto& c : catalog.combinations) {
    const Motor* m = catalog.find_motor(c.motor_id);
    const Propeller* p = catalog.find_propeller(c.propeller_id);
    if (!m || !p) continue;
    double tmax = c.max_thrust_g;
    for (const auto& q : c.points) tmax = std::max(tmax, q.thrust_g);
    TableRef t{&c, m, p, {}};
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const auto& q = c.points[i];
      if (q.thrust_g > 0 && q.power_w > 0 && q.thrust_g >= options.fit.hover_band_min * tmax &&
          q.thrust_g <= options.fit.hover_band_max * tmax) {
        t.band.push_back(i);
      }
    }
    if (!t.band.empty()) {
      report.points += static_cast<int>(t.band.size());
      tables.push_back(std::move(t));
    }
  }
  report.combinations = static_cast<int>(tables.size());

  std::vector<std::string> motors;
  for (const auto& t : tables) motors.push_back(t.motor->id);
  std::sort(motors.begin(), motors.end());
  motors.erase(std::unique(motors.begin(), motors.end()), motors.end());
  const int total_fits =
      static_cast<int>(tables.size()) + (options.leave_motor_out ? static_cast<int>(motors.size()) : 0);
  int done = 0;

  // Leave-motor-out fits, one per motor.
  std::map<std::string, PropulsionFit> motor_out;
  if (options.leave_motor_out) {
    for (const auto& id : motors) {
      auto o = options.fit;
      o.exclude_motors.insert(id);
      auto f = fit_propulsion(catalog, shaft_samples, o);
      if (!f) return f.error();
      motor_out.emplace(id, std::move(*f));
      if (options.progress) options.progress(++done, total_fits);
    }
  }

  std::vector<Sample> thesis, data, motor, new_motor;
  int n_thesis = 0, n_data = 0, n_motor = 0, n_new = 0;
  int skip_data = 0, skip_motor = 0, skip_new = 0;
  for (const auto& t : tables) {
    const Combination& c = *t.c;
    const double d_m = units::inch_to_m(t.prop->diameter_in);
    const double pitch_m = units::inch_to_m(t.prop->pitch_in);
    const std::string band = size_band(t.prop->diameter_in);
    auto sample = [&](double predicted_w, double measured_w, std::optional<double> predicted_rpm,
                      const ThrustPoint& q) {
      Sample s{t.motor->maker, band, predicted_w / measured_w - 1, std::nullopt};
      if (q.rpm && *q.rpm > 0 && predicted_rpm && *predicted_rpm > 0) s.rpm_error = *predicted_rpm / *q.rpm - 1;
      return s;
    };
    // thesis
    for (std::size_t i : t.band) {
      const auto& q = c.points[i];
      const double thrust = q.thrust_g * n_per_g;
      const double p =
          hover_shaft_power_w(thrust, disk_area_m2(d_m), options.thesis) / options.thesis.motor_current_share;
      const double rpm = blade_element_hover(thrust, d_m, pitch_m, options.thesis).rpm;
      thesis.push_back(sample(p, q.power_w, rpm, q));
    }
    ++n_thesis;
    // motor, leave-one-combination-out
    auto o = options.fit;
    o.exclude_combinations.insert(c.id);
    auto fit = fit_propulsion(catalog, shaft_samples, o);
    if (options.progress) options.progress(++done, total_fits);
    if (!fit) return fit.error();
    auto model = fit->model_for(*t.motor, *t.prop);
    bool scored_motor = false;
    if (model) {
      for (std::size_t i : t.band) {
        const auto& q = c.points[i];
        const auto p = motor_rotor_power(*model, q.thrust_g * n_per_g, {rho, c.voltage_v});
        motor.push_back(sample(p.battery_power_w, q.power_w, p.rpm, q));
        scored_motor = true;
      }
    } else {
      skip_motor += static_cast<int>(t.band.size());
      report.notes.push_back(fmt::format("motor: {} not predicted: {}", c.id, model.error().message));
    }
    n_motor += scored_motor;
    // data, leave-one-point-out (motor model of this fold outside the remaining points)
    bool scored_data = false;
    for (std::size_t i : t.band) {
      Combination rest = c;
      rest.points.erase(rest.points.begin() + static_cast<std::ptrdiff_t>(i));
      // The table's maximum stays what the maker measured (it is not a power figure).
      auto d = DataPropulsion::from_combination(rest, c.voltage_v, options.thesis, PropellerGeometry{d_m, pitch_m});
      if (!d) {
        ++skip_data;
        continue;
      }
      if (model) d->set_outside_model(*model);
      const auto& q = c.points[i];
      auto p = d->power_at(q.thrust_g * n_per_g, {rho, c.voltage_v});
      if (!p) {
        ++skip_data;
        continue;
      }
      data.push_back(
          sample(p->battery_power_w, q.power_w, p->rpm > 0 ? std::optional<double>(p->rpm) : std::nullopt, q));
      scored_data = true;
    }
    n_data += scored_data;
    // motor-new-motor
    if (options.leave_motor_out) {
      const auto& f = motor_out.at(t.motor->id);
      auto m = f.model_for(*t.motor, *t.prop);
      if (m) {
        for (std::size_t i : t.band) {
          const auto& q = c.points[i];
          const auto p = motor_rotor_power(*m, q.thrust_g * n_per_g, {rho, c.voltage_v});
          new_motor.push_back(sample(p.battery_power_w, q.power_w, p.rpm, q));
        }
        ++n_new;
      } else {
        skip_new += static_cast<int>(t.band.size());
        report.notes.push_back(fmt::format("motor-new-motor: {} not predicted: {}", c.id, m.error().message));
      }
    }
  }
  report.models.push_back(summarise("thesis", "momentum theory, M = 0.6, 0.9 share; blade-element rpm (nothing fitted)",
                                    thesis, n_thesis, 0));
  report.models.push_back(summarise("data",
                                    "the table's other points (monotone log-log interpolation), motor model outside "
                                    "them (leave-one-point-out)",
                                    data, n_data, skip_data));
  report.models.push_back(summarise("motor",
                                    "Kv/R/I0 motor + propeller-class Ct/Cp, calibrated on the motor's and propeller's "
                                    "other tables (leave-one-combination-out)",
                                    motor, n_motor, skip_motor));
  if (options.leave_motor_out) {
    report.models.push_back(
        summarise("motor-new-motor", "the motor model with every table of the motor left out (a motor without a table)",
                  new_motor, n_new, skip_new));
  }
  if (skip_data > 0) {
    report.notes.push_back(
        fmt::format("data: {} hover-band points not predicted (a table left with fewer than two "
                    "points, or thrust beyond the remaining points without a motor model)",
                    skip_data));
  }
  return report;
}

}  // namespace heliodrone
