#include "propulsion/motor_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "core/units.hpp"

namespace heliodrone {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kReferenceDiameterM = 0.6;

double log_d(double diameter_m) { return std::log(diameter_m / kReferenceDiameterM); }

std::array<double, 4> features(double beta, double diameter_m) {
  const double l = log_d(diameter_m);
  return {1.0, beta, l, l * l};
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One table prepared for fitting.
struct Table {
  const Combination* combination = nullptr;
  const Motor* motor = nullptr;
  const Propeller* propeller = nullptr;
  std::string cls, pooled_cls;
  double diameter_m = 0, beta = 0, kt = 0, mass_kg = 0;
  std::optional<double> resistance_ohm, no_load_a;
  std::vector<const ThrustPoint*> band;  // hover-band points with positive thrust and power
  double median_ct = std::nan("");
};

// Which of the four terms a class's data can carry.
std::array<bool, 4> terms_for(const std::vector<double>& betas, const std::vector<double>& diameters, int max_terms) {
  std::array<bool, 4> t{true, false, false, false};
  if (betas.empty()) return t;
  const auto [bmin, bmax] = std::minmax_element(betas.begin(), betas.end());
  const auto [dmin, dmax] = std::minmax_element(diameters.begin(), diameters.end());
  const double l_range = std::log(*dmax / *dmin);
  const std::size_t n = betas.size();
  t[1] = n >= 6 && *bmax - *bmin > 0.05;
  t[2] = n >= 6 && l_range > 0.25;
  t[3] = max_terms >= 4 && n >= 12 && l_range > 0.5;
  return t;
}

// Weighted least squares with columns scaled to unit RMS and a tiny ridge (keeps nearly
// collinear terms finite; far below the data's own residuals).
Eigen::VectorXd weighted_lsq(const std::vector<std::vector<double>>& rows, const std::vector<double>& y,
                             const std::vector<double>& w, int k) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), k);
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double sw = std::sqrt(w[i]);
    for (int j = 0; j < k; ++j) a(static_cast<Eigen::Index>(i), j) = sw * rows[i][static_cast<std::size_t>(j)];
    b(static_cast<Eigen::Index>(i)) = sw * y[i];
  }
  Eigen::VectorXd scale(k);
  for (int j = 0; j < k; ++j) {
    const double s = a.col(j).norm();
    scale(j) = s > 0 ? s : 1.0;
    a.col(j) /= scale(j);
  }
  Eigen::MatrixXd ata = a.transpose() * a;
  ata.diagonal().array() += 1e-10 * std::max(1.0, ata.trace() / k);
  Eigen::VectorXd x = ata.ldlt().solve(a.transpose() * b);
  return x.cwiseQuotient(scale);
}

struct LawSample {
  double beta, diameter_m, value, weight;
};

CoefficientLaw fit_law(const std::vector<LawSample>& samples, int max_terms) {
  CoefficientLaw law;
  std::vector<double> betas, ds;
  for (const auto& s : samples) {
    betas.push_back(s.beta);
    ds.push_back(s.diameter_m);
  }
  const auto terms = terms_for(betas, ds, max_terms);
  std::vector<int> cols;
  for (int j = 0; j < 4; ++j)
    if (terms[static_cast<std::size_t>(j)]) cols.push_back(j);
  std::vector<std::vector<double>> rows;
  std::vector<double> y, w;
  for (const auto& s : samples) {
    const auto f = features(s.beta, s.diameter_m);
    std::vector<double> r;
    for (int j : cols) r.push_back(f[static_cast<std::size_t>(j)] / s.value);  // relative residuals
    rows.push_back(r);
    y.push_back(1.0);
    w.push_back(s.weight);
  }
  const auto x = weighted_lsq(rows, y, w, static_cast<int>(cols.size()));
  for (std::size_t i = 0; i < cols.size(); ++i)
    law.c[static_cast<std::size_t>(cols[i])] = x(static_cast<Eigen::Index>(i));
  law.diameter_min_m = *std::min_element(ds.begin(), ds.end());
  law.diameter_max_m = *std::max_element(ds.begin(), ds.end());
  law.samples = static_cast<int>(samples.size());
  return law;
}

}  // namespace

double CoefficientLaw::at(double pitch_over_diameter, double diameter_m) const {
  const auto f = features(pitch_over_diameter, diameter_m);
  return c[0] * f[0] + c[1] * f[1] + c[2] * f[2] + c[3] * f[3];
}

std::string propeller_class(const Propeller& p) { return fmt::format("{} {}-blade", p.maker, p.blades); }
std::string pooled_propeller_class(int blades) { return fmt::format("any {}-blade", blades); }

Expected<MotorConstants> PropulsionFit::motor_constants(const Motor& motor) const {
  if (!(motor.kv_rpm_per_v > 0) || !(motor.mass_g > 0)) {
    return Error{
        ErrorCode::kInvalidInput, fmt::format("motor {} needs a Kv and a mass for the motor model", motor.id), {}};
  }
  MotorConstants m;
  m.kv_rpm_per_v = motor.kv_rpm_per_v;
  const double kt = m.kt_nm_per_a();
  const double mass = units::g_to_kg(motor.mass_g);
  m.resistance_ohm = motor.resistance_ohm ? *motor.resistance_ohm : loss.resistance_ohm_kg_a2_per_nm2 * kt * kt / mass;
  if (motor.no_load_current_a) {
    m.no_load_current_a = *motor.no_load_current_a;
  } else {
    m.no_load_current_a = loss.friction_nm_per_kg * mass / kt;
    m.no_load_current_a_per_rad_s = loss.friction_nm_s_per_kg * mass / kt;
  }
  return m;
}

Expected<MotorPropellerModel> PropulsionFit::model_for(const Motor& motor, const Propeller& propeller) const {
  auto fail = [&](const std::string& why) {
    return Error{
        ErrorCode::kInvalidInput, fmt::format("motor {} with propeller {}: {}", motor.id, propeller.id, why), {}};
  };
  if (!(propeller.diameter_in > 0) || !(propeller.pitch_in > 0))
    return fail("the propeller needs a diameter and a pitch");
  auto mc = motor_constants(motor);
  if (!mc) return mc.error();
  MotorPropellerModel m;
  m.motor = *mc;
  m.motor_id = motor.id;
  m.propeller_id = propeller.id;
  m.esc_efficiency = options.esc_efficiency;
  const double d = units::inch_to_m(propeller.diameter_in);
  const double beta = propeller.pitch_in / propeller.diameter_in;
  m.propeller.diameter_m = d;
  m.pitch_m = units::inch_to_m(propeller.pitch_in);
  std::string cls = propeller_class(propeller);
  if (!cp_law.count(cls) || !ct_law.count(cls)) cls = pooled_propeller_class(propeller.blades);
  if (!cp_law.count(cls) || !ct_law.count(cls)) return fail(fmt::format("no fitted class for {}", cls));
  m.propeller_class = cls;
  const auto own_ct = propeller_ct.find(propeller.id);
  m.propeller.ct = own_ct != propeller_ct.end() ? own_ct->second : ct_law.at(cls).at(beta, d);
  m.propeller.cp = cp_law.at(cls).at(beta, d);
  if (!(m.propeller.ct > 0) || !(m.propeller.cp > 0)) {
    return fail(fmt::format("class {} gives Ct {:.4f}, Cp {:.4f} at {} in: outside what it was fitted on", cls,
                            m.propeller.ct, m.propeller.cp, propeller.diameter_in));
  }
  double effect = 0;
  if (auto it = motor_effect.find(motor.id); it != motor_effect.end()) effect += it->second;
  if (auto it = propeller_effect.find(propeller.id); it != propeller_effect.end()) effect += it->second;
  m.power_factor = std::exp(effect);
  return m;
}

Expected<PropulsionFit> fit_propulsion(const Catalog& catalog, const std::vector<PropellerSample>& shaft_samples,
                                       const PropulsionFitOptions& options) {
  PropulsionFit fit;
  fit.options = options;
  const double rho = options.bench_density_kg_m3;
  const double g = 9.81 / 1000.0;  // N per g, as the catalogue loader's thrust conversion

  // --- prepare the tables ------------------------------------------------------------------
  std::vector<Table> tables;
  for (const auto& c : catalog.combinations) {
    if (options.exclude_combinations.count(c.id) || options.exclude_motors.count(c.motor_id) ||
        options.exclude_propellers.count(c.propeller_id)) {
      continue;
    }
    const Motor* m = catalog.find_motor(c.motor_id);
    const Propeller* p = catalog.find_propeller(c.propeller_id);
    if (!m || !p || !(p->diameter_in > 0) || !(p->pitch_in > 0) || !(m->kv_rpm_per_v > 0) || !(m->mass_g > 0)) continue;
    Table t;
    t.combination = &c;
    t.motor = m;
    t.propeller = p;
    t.cls = propeller_class(*p);
    t.pooled_cls = pooled_propeller_class(p->blades);
    t.diameter_m = units::inch_to_m(p->diameter_in);
    t.beta = p->pitch_in / p->diameter_in;
    MotorConstants mc;
    mc.kv_rpm_per_v = m->kv_rpm_per_v;
    t.kt = mc.kt_nm_per_a();
    t.mass_kg = units::g_to_kg(m->mass_g);
    t.resistance_ohm = m->resistance_ohm;
    t.no_load_a = m->no_load_current_a;
    double tmax = c.max_thrust_g;
    for (const auto& q : c.points) tmax = std::max(tmax, q.thrust_g);
    std::vector<double> cts;
    const double d4 = std::pow(t.diameter_m, 4);
    for (const auto& q : c.points) {
      if (!(q.thrust_g > 0) || !(q.power_w > 0)) continue;
      if (q.rpm && *q.rpm > 0) {
        const double n = *q.rpm / 60.0;
        cts.push_back(q.thrust_g * g / (rho * n * n * d4));
      }
      if (q.thrust_g >= options.hover_band_min * tmax && q.thrust_g <= options.hover_band_max * tmax)
        t.band.push_back(&q);
    }
    t.median_ct = median(cts);
    if (!t.band.empty()) tables.push_back(std::move(t));
  }
  if (tables.size() < 3) {
    return Error{ErrorCode::kInvalidInput,
                 fmt::format("the motor model needs at least 3 thrust tables with hover-band points to fit, has {}",
                             tables.size()),
                 {}};
  }

  // --- 1. thrust coefficient ---------------------------------------------------------------
  std::map<std::string, std::vector<LawSample>> ct_samples;
  std::map<std::string, std::vector<double>> own_ct;
  for (const auto& t : tables) {
    if (!std::isfinite(t.median_ct)) continue;
    const LawSample s{t.beta, t.diameter_m, t.median_ct, 1.0};
    ct_samples[t.cls].push_back(s);
    ct_samples[pooled_propeller_class(t.propeller->blades)].push_back(s);
    own_ct[t.propeller->id].push_back(t.median_ct);
  }
  std::map<std::string, int> per_prop;
  for (const auto& s : shaft_samples) ++per_prop[s.propeller_id];
  for (const auto& s : shaft_samples) {
    ct_samples[s.propeller_class].push_back(
        {s.pitch_m / s.diameter_m, s.diameter_m, s.ct, 1.0 / per_prop[s.propeller_id]});
  }
  for (const auto& [cls, samples] : ct_samples) fit.ct_law[cls] = fit_law(samples, 3);
  for (const auto& [id, v] : own_ct) fit.propeller_ct[id] = median(v);

  auto ct_of = [&](const Table& t) {
    if (auto it = fit.propeller_ct.find(t.propeller->id); it != fit.propeller_ct.end()) return it->second;
    const auto& law =
        fit.ct_law.count(t.cls) ? fit.ct_law.at(t.cls) : fit.ct_law.at(pooled_propeller_class(t.propeller->blades));
    return law.at(t.beta, t.diameter_m);
  };
  for (const auto& t : tables) {
    if (!fit.ct_law.count(t.cls) && !fit.ct_law.count(pooled_propeller_class(t.propeller->blades))) {
      return Error{ErrorCode::kInvalidInput,
                   fmt::format("no table of class {} has rpm, so its thrust coefficient cannot be fitted", t.cls),
                   {}};
    }
  }

  // --- 2. power coefficient and the loss law -----------------------------------------------
  // Column layout: each class's enabled terms, then f0, f1, r (loss columns used by a table
  // only when the catalogue lacks that figure).
  auto cp_solve = [&](bool pooled, const std::optional<MotorLossLaw>& fixed_loss,
                      const std::map<std::string, CoefficientLaw>* previous_cp, const MotorLossLaw& previous_loss)
      -> Expected<std::pair<std::map<std::string, CoefficientLaw>, MotorLossLaw>> {
    auto cls_of = [&](const Table& t) -> const std::string& { return pooled ? t.pooled_cls : t.cls; };
    std::map<std::string, std::vector<double>> betas, ds;
    for (const auto& t : tables) {
      betas[cls_of(t)].push_back(t.beta);
      ds[cls_of(t)].push_back(t.diameter_m);
    }
    if (!pooled) {
      for (const auto& s : shaft_samples) {
        betas[s.propeller_class].push_back(s.pitch_m / s.diameter_m);
        ds[s.propeller_class].push_back(s.diameter_m);
      }
    }
    std::map<std::string, std::vector<int>> col_of;  // class -> column per term (-1 unused)
    int k = 0;
    for (const auto& [cls, b] : betas) {
      const auto terms = terms_for(b, ds[cls], 4);
      auto& cols = col_of[cls];
      for (int j = 0; j < 4; ++j) cols.push_back(terms[static_cast<std::size_t>(j)] ? k++ : -1);
    }
    const int base_cols = k;
    std::array<bool, 3> loss_used{false, false, false};
    if (!fixed_loss) {
      for (const auto& t : tables) {
        if (!t.no_load_a) loss_used[0] = loss_used[1] = true;
        if (!t.resistance_ohm) loss_used[2] = true;
      }
    }
    std::array<bool, 3> loss_on = loss_used;
    for (int attempt = 0; attempt < 4; ++attempt) {
      std::array<int, 3> loss_col{-1, -1, -1};
      int kk = base_cols;
      for (int j = 0; j < 3; ++j)
        if (loss_on[static_cast<std::size_t>(j)]) loss_col[static_cast<std::size_t>(j)] = kk++;
      std::vector<std::vector<double>> rows;
      std::vector<double> y, w;
      for (const auto& t : tables) {
        const auto& cols = col_of.at(cls_of(t));
        const auto f = features(t.beta, t.diameter_m);
        const double ct = ct_of(t);
        const double d4 = std::pow(t.diameter_m, 4), d5 = d4 * t.diameter_m;
        const CoefficientLaw* prev = nullptr;
        if (previous_cp) {
          const auto it = previous_cp->find(t.cls);
          if (it != previous_cp->end()) prev = &it->second;
        }
        for (const ThrustPoint* q : t.band) {
          const double thrust = q->thrust_g * g;
          const double n = (q->rpm && *q->rpm > 0) ? *q->rpm / 60.0 : std::sqrt(thrust / (ct * rho * d4));
          const double omega = kTwoPi * n;
          const double base = rho * n * n * n * d5;
          // Motor current: from the previous pass's model when there is one, else shaft ~ 85 %.
          double shaft = 0.85 * options.esc_efficiency * q->power_w;
          if (prev) shaft = std::max(0.0, prev->at(t.beta, t.diameter_m)) * base;
          const MotorLossLaw& l = fixed_loss ? *fixed_loss : previous_loss;
          const double i0 =
              t.no_load_a ? *t.no_load_a : (l.friction_nm_per_kg + l.friction_nm_s_per_kg * omega) * t.mass_kg / t.kt;
          const double im = shaft / omega / t.kt + (previous_cp || t.no_load_a ? i0 : 0.0);
          std::vector<double> row(static_cast<std::size_t>(kk), 0.0);
          double rhs = options.esc_efficiency * q->power_w;
          for (int j = 0; j < 4; ++j)
            if (cols[static_cast<std::size_t>(j)] >= 0)
              row[static_cast<std::size_t>(cols[static_cast<std::size_t>(j)])] = base * f[static_cast<std::size_t>(j)];
          if (t.no_load_a) {
            rhs -= t.kt * *t.no_load_a * omega;
          } else if (fixed_loss) {
            rhs -= (fixed_loss->friction_nm_per_kg + fixed_loss->friction_nm_s_per_kg * omega) * t.mass_kg * omega;
          } else {
            if (loss_col[0] >= 0) row[static_cast<std::size_t>(loss_col[0])] = t.mass_kg * omega;
            if (loss_col[1] >= 0) row[static_cast<std::size_t>(loss_col[1])] = t.mass_kg * omega * omega;
          }
          if (t.resistance_ohm) {
            rhs -= *t.resistance_ohm * im * im;
          } else if (fixed_loss) {
            rhs -= fixed_loss->resistance_ohm_kg_a2_per_nm2 * t.kt * t.kt / t.mass_kg * im * im;
          } else if (loss_col[2] >= 0) {
            row[static_cast<std::size_t>(loss_col[2])] = t.kt * t.kt / t.mass_kg * im * im;
          }
          for (auto& v : row) v /= q->power_w;
          rows.push_back(std::move(row));
          y.push_back(rhs / q->power_w);
          w.push_back(1.0 / static_cast<double>(t.band.size()));
        }
      }
      if (!pooled) {
        for (const auto& s : shaft_samples) {
          const auto& cols = col_of.at(s.propeller_class);
          const auto f = features(s.pitch_m / s.diameter_m, s.diameter_m);
          std::vector<double> row(static_cast<std::size_t>(kk), 0.0);
          for (int j = 0; j < 4; ++j)
            if (cols[static_cast<std::size_t>(j)] >= 0)
              row[static_cast<std::size_t>(cols[static_cast<std::size_t>(j)])] = f[static_cast<std::size_t>(j)] / s.cp;
          rows.push_back(std::move(row));
          y.push_back(1.0);
          w.push_back(1.0 / per_prop[s.propeller_id]);
        }
      }
      const auto x = weighted_lsq(rows, y, w, kk);
      MotorLossLaw loss = fixed_loss ? *fixed_loss : MotorLossLaw{};
      bool negative = false;
      for (int j = 0; j < 3; ++j) {
        if (loss_col[static_cast<std::size_t>(j)] < 0) continue;
        const double v = x(loss_col[static_cast<std::size_t>(j)]);
        if (v < 0) {
          loss_on[static_cast<std::size_t>(j)] = false;  // unphysical: drop the term and refit
          negative = true;
        }
        if (j == 0) loss.friction_nm_per_kg = std::max(0.0, v);
        if (j == 1) loss.friction_nm_s_per_kg = std::max(0.0, v);
        if (j == 2) loss.resistance_ohm_kg_a2_per_nm2 = std::max(0.0, v);
      }
      if (negative) continue;
      std::map<std::string, CoefficientLaw> laws;
      for (const auto& [cls, cols] : col_of) {
        CoefficientLaw law;
        for (int j = 0; j < 4; ++j)
          if (cols[static_cast<std::size_t>(j)] >= 0)
            law.c[static_cast<std::size_t>(j)] = x(cols[static_cast<std::size_t>(j)]);
        law.diameter_min_m = *std::min_element(ds[cls].begin(), ds[cls].end());
        law.diameter_max_m = *std::max_element(ds[cls].begin(), ds[cls].end());
        law.samples = static_cast<int>(ds[cls].size());
        laws[cls] = law;
      }
      return std::make_pair(laws, loss);
    }
    return Error{ErrorCode::kInvalidInput, "the motor loss law could not be fitted with non-negative terms", {}};
  };

  // Passes: each takes the motor current of the R I^2 term from the previous pass's model (the
  // first guesses shaft = 85 % of supply power), until the laws settle.
  auto pass = cp_solve(false, std::nullopt, nullptr, MotorLossLaw{});
  if (!pass) return pass.error();
  for (int k = 0; k < 12; ++k) {
    auto next = cp_solve(false, std::nullopt, &pass->first, pass->second);
    if (!next) return next.error();
    double change = 0;
    for (const auto& [cls, law] : next->first) {
      const auto& old = pass->first.at(cls);
      for (std::size_t j = 0; j < 4; ++j) change = std::max(change, std::abs(law.c[j] - old.c[j]));
    }
    pass = std::move(next);
    if (change < 1e-7) break;  // Cp is about 0.03: 1e-7 is far below any effect on power
  }
  fit.cp_law = pass->first;
  fit.loss = pass->second;
  auto pooled = cp_solve(true, fit.loss, &fit.cp_law, fit.loss);
  if (!pooled) return pooled.error();
  for (const auto& [cls, law] : pooled->first) fit.cp_law[cls] = law;

  // --- 3. calibration effects ------------------------------------------------------------
  struct Residual {
    std::size_t motor, propeller;  // indices into the name lists below
    double r, w;
  };
  std::vector<Residual> res;
  std::vector<std::string> motor_names, prop_names;
  std::map<std::string, std::size_t> motor_index, prop_index;
  auto index_of = [](std::map<std::string, std::size_t>& idx, std::vector<std::string>& names, const std::string& id) {
    auto [it, fresh] = idx.emplace(id, names.size());
    if (fresh) names.push_back(id);
    return it->second;
  };
  for (const auto& t : tables) {
    auto m = fit.model_for(*t.motor, *t.propeller);
    if (!m) continue;
    const std::size_t mi = index_of(motor_index, motor_names, t.motor->id);
    const std::size_t pi = index_of(prop_index, prop_names, t.propeller->id);
    for (const ThrustPoint* q : t.band) {
      const auto p = motor_rotor_power(*m, q->thrust_g * g, {rho, t.combination->voltage_v});
      res.push_back({mi, pi, std::log(q->power_w / p.battery_power_w), 1.0 / static_cast<double>(t.band.size())});
    }
    ++fit.combinations;
    fit.points += static_cast<int>(t.band.size());
  }
  std::vector<double> me(motor_names.size(), 0.0), pe(prop_names.size(), 0.0);
  for (int iteration = 0; iteration < 20; ++iteration) {
    std::vector<double> s(me.size(), 0.0), ws(me.size(), 0.0);
    for (const auto& r : res) {
      s[r.motor] += r.w * (r.r - pe[r.propeller]);
      ws[r.motor] += r.w;
    }
    for (std::size_t k = 0; k < me.size(); ++k) me[k] = s[k] / (ws[k] + options.effect_shrinkage);
    std::vector<double> sp(pe.size(), 0.0), wp(pe.size(), 0.0);
    for (const auto& r : res) {
      sp[r.propeller] += r.w * (r.r - me[r.motor]);
      wp[r.propeller] += r.w;
    }
    for (std::size_t k = 0; k < pe.size(); ++k) pe[k] = sp[k] / (wp[k] + options.effect_shrinkage);
  }
  std::map<std::string, double> motor_effect, propeller_effect;
  for (std::size_t k = 0; k < me.size(); ++k) motor_effect[motor_names[k]] = me[k];
  for (std::size_t k = 0; k < pe.size(); ++k) propeller_effect[prop_names[k]] = pe[k];
  fit.motor_effect = std::move(motor_effect);
  fit.propeller_effect = std::move(propeller_effect);
  return fit;
}

}  // namespace heliodrone
