// Bonmin peer baseline: the design problem as a one-hot TMINLP (see bonmin_solver.hpp).

#include "bonmin/bonmin_solver.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <BonBonminSetup.hpp>
#include <BonCbc.hpp>
#include <BonTMINLP.hpp>
#include <BonTNLPSolver.hpp>
#include <CoinError.hpp>

#include "bnb/relaxed_solve.hpp"
#include "core/dual.hpp"
#include "model/constraints.hpp"
#include "model/design_model.hpp"
#include "model/objectives.hpp"
#include "nlp/nlp_detail.hpp"

namespace heliodrone::bonmin {
namespace {

using bnb::Domain;
using Ipopt::Index;
using Ipopt::Number;

constexpr double kBigCurrentA = 1e6;    // stands in for an unlimited rating
constexpr double kBigThrustN = 1e7;     // stands in for missing thrust data
constexpr double kCapacityCapAh = 1e4;  // stands in for an unbounded capacity, as the relaxation does

// The 13 hover-model properties, then capacity [mAh] and extra payload [kg]: the directions of
// the dual numbers.
enum Property : int {
  kMass,
  kRotors,
  kArea,
  kVoltage,
  kThrust,
  kMotorCurrent,
  kEscCurrent,
  kIntercept,
  kSlope,
  kCRate,
  kDevicePayload,
  kCostFixed,
  kUsdPerMAh,
  kNumProperties
};
constexpr int kCapacityDir = kNumProperties;
constexpr int kPayloadDir = kNumProperties + 1;
constexpr int kDirs = kNumProperties + 2;
using D = Dual<kDirs>;

// Property values and their gradients with respect to the MINLP variables at one point.
struct Linearisation {
  std::array<double, kNumProperties> value{};
  std::array<std::vector<double>, kNumProperties> gradient;
};

class DesignMinlp : public Bonmin::TMINLP {
 public:
  DesignMinlp(const bnb::Problem& problem, bool sos1) : problem_(problem), setup_(problem.setup()) {
    const auto& pairs = problem.pairs();
    const auto& escs = problem.escs();
    const auto& fams = problem.families();
    size_[bnb::kPairs] = static_cast<int>(pairs.size());
    size_[bnb::kEscs] = static_cast<int>(escs.size());
    size_[bnb::kFamilies] = static_cast<int>(fams.size());
    size_[bnb::kRotors] = static_cast<int>(problem.rotors().size());
    size_[bnb::kDevices] = static_cast<int>(problem.devices().size());
    int offset = 0;
    for (int d = 0; d < bnb::kNumDomains; ++d) {
      offset_[d] = offset;
      offset += size_[d];
    }
    num_binaries_ = offset;
    screening_ = setup_.objective == DesignObjective::kMaxScreeningScore;
    with_payload_ = setup_.objective == DesignObjective::kMaxPayload;
    n_ = num_binaries_;
    if (!screening_) {
      capacity_index_ = n_++;
      integer_capacity_ = setup_.capacity_step_mAh > 0;
      capacity_unit_mAh_ = integer_capacity_ ? setup_.capacity_step_mAh : 1000.0;
    }
    if (with_payload_) payload_index_ = n_++;

    // Item data with unlimited values replaced where some item of the domain is limited.
    motor_rows_ =
        std::any_of(pairs.begin(), pairs.end(), [](const auto& p) { return std::isfinite(p.motor_max_current_a); });
    esc_rows_ = std::any_of(escs.begin(), escs.end(), [](const auto& e) { return std::isfinite(e.max_current_a); });
    thrust_.assign(pairs.size() * fams.size(), 0.0);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      for (std::size_t f = 0; f < fams.size(); ++f) {
        const double t = pairs[i].max_thrust_n[static_cast<std::size_t>(fams[f].cell_index)];
        thrust_[i * fams.size() + f] = std::isfinite(t) ? t : kBigThrustN;
      }
    }
    frame_.assign(problem.rotors().size() * pairs.size(), 0.0);
    for (std::size_t r = 0; r < problem.rotors().size(); ++r) {
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        frame_[r * pairs.size() + i] = problem.frame_mass_kg(problem.rotors()[r], pairs[i].diameter_m);
      }
    }
    // Capacity bounds [mAh]: the union of the families' ranges; rows narrow it per family.
    cap_lo_mAh_.resize(fams.size());
    cap_hi_mAh_.resize(fams.size());
    double lo = kInfinity(), hi = 0;
    for (std::size_t f = 0; f < fams.size(); ++f) {
      cap_lo_mAh_[f] = fams[f].capacity_min_mAh;
      cap_hi_mAh_[f] = std::isfinite(fams[f].capacity_max_mAh) ? fams[f].capacity_max_mAh : kCapacityCapAh * 1000.0;
      lo = std::min(lo, cap_lo_mAh_[f]);
      hi = std::max(hi, cap_hi_mAh_[f]);
    }
    var_cap_lo_mAh_ = lo;
    var_cap_hi_mAh_ = hi;

    // Linear rows: one-hot sums, cell-count compatibility, family capacity ranges.
    for (int d = 0; d < bnb::kNumDomains; ++d) {
      LinearRow row;
      for (int k = 0; k < size_[d]; ++k) row.terms.push_back({offset_[d] + k, 1.0});
      row.lower = row.upper = 1.0;
      linear_.push_back(row);
    }
    auto compat = [&](int var, unsigned mask) {
      LinearRow row;
      row.terms.push_back({var, 1.0});
      bool all = true;
      for (std::size_t f = 0; f < fams.size(); ++f) {
        if (mask & (1u << fams[f].cell_index))
          row.terms.push_back({offset_[bnb::kFamilies] + static_cast<int>(f), -1.0});
        else
          all = false;
      }
      if (all) return;  // accepts every family: no row
      row.lower = -kInfinity();
      row.upper = 0.0;
      linear_.push_back(row);
    };
    for (std::size_t i = 0; i < pairs.size(); ++i)
      compat(offset_[bnb::kPairs] + static_cast<int>(i), pairs[i].cells_mask);
    for (std::size_t e = 0; e < escs.size(); ++e) compat(offset_[bnb::kEscs] + static_cast<int>(e), escs[e].cells_mask);
    if (capacity_index_ >= 0) {
      // capacity [Ah] - sum y_f hi_f [Ah] <= 0 and sum y_f lo_f - capacity <= 0.
      LinearRow upper, lower;
      upper.terms.push_back({capacity_index_, capacity_unit_mAh_ / 1000.0});
      lower.terms.push_back({capacity_index_, -capacity_unit_mAh_ / 1000.0});
      for (std::size_t f = 0; f < fams.size(); ++f) {
        const int var = offset_[bnb::kFamilies] + static_cast<int>(f);
        upper.terms.push_back({var, -cap_hi_mAh_[f] / 1000.0});
        lower.terms.push_back({var, cap_lo_mAh_[f] / 1000.0});
      }
      upper.lower = lower.lower = -kInfinity();
      upper.upper = lower.upper = 0.0;
      linear_.push_back(upper);
      linear_.push_back(lower);
    }

    // Scales and the nonlinear row set, at the uniform start point.
    start_ = uniform_point();
    const Linearisation lin = linearise(start_);
    DesignProperties<double> p = as_properties(lin.value);
    const double mid_mAh = screening_ ? mean(setup_.screening_capacities_mAh) : capacity_mAh(start_);
    const auto s = design_state<double>(p, mid_mAh, 0.0, problem.constants(), setup_.limits.thrust_factor_2to1());
    scales_.mass_kg = std::max(1e-3, s.auw_kg);
    scales_.current_a = std::max(1e-3, s.battery_current_a);
    scales_.cost_usd = std::max(1e-3, s.cost_usd);
    objective_scale_ = std::max(1e-6, std::abs(objective_value(setup_.objective, p, s)));
    std::vector<double> rows;
    const int repeats = screening_ ? static_cast<int>(setup_.screening_capacities_mAh.size()) : 1;
    for (int j = 0; j < repeats; ++j) {
      append_constraint_rows<double>(p, s, setup_.limits, scales_, rows, &row_kinds_);
    }
    m_ = static_cast<int>(linear_.size() + row_kinds_.size());

    if (sos1) {
      sos_.num = bnb::kNumDomains;
      sos_.numNz = num_binaries_;
      sos_.types = new char[bnb::kNumDomains];
      sos_.priorities = new int[bnb::kNumDomains];
      sos_.starts = new int[bnb::kNumDomains + 1];
      sos_.indices = new int[num_binaries_];
      sos_.weights = new double[num_binaries_];
      for (int d = 0; d < bnb::kNumDomains; ++d) {
        sos_.types[d] = 1;  // the number 1: Cbc asserts 0 < type < 3
        sos_.priorities[d] = 1;
        sos_.starts[d] = offset_[d];
        for (int k = 0; k < size_[d]; ++k) {
          sos_.indices[offset_[d] + k] = offset_[d] + k;
          sos_.weights[offset_[d] + k] = k + 1.0;
        }
      }
      sos_.starts[bnb::kNumDomains] = num_binaries_;
    }
    has_sos_ = sos1;
  }

  // --- TMINLP ---
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    Ipopt::TNLP::IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = n_ * m_;  // dense: the problems are small
    nnz_h_lag = 0;        // limited-memory Hessian
    index_style = Ipopt::TNLP::C_STYLE;
    return true;
  }

  bool get_variables_types(Index n, VariableType* types) override {
    for (Index j = 0; j < n; ++j) types[j] = j < num_binaries_ ? BINARY : CONTINUOUS;
    if (capacity_index_ >= 0 && integer_capacity_) types[capacity_index_] = INTEGER;
    return true;
  }

  bool get_variables_linearity(Index n, Ipopt::TNLP::LinearityType* types) override {
    for (Index j = 0; j < n; ++j) types[j] = Ipopt::TNLP::NON_LINEAR;
    return true;
  }

  bool get_constraints_linearity(Index m, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < m; ++i) {
      types[i] = i < static_cast<Index>(linear_.size()) ? Ipopt::TNLP::LINEAR : Ipopt::TNLP::NON_LINEAR;
    }
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index j = 0; j < n; ++j) x_l[j] = 0, x_u[j] = 1;
    if (capacity_index_ >= 0) {
      if (integer_capacity_) {
        x_l[capacity_index_] = std::ceil(var_cap_lo_mAh_ / capacity_unit_mAh_ - 1e-9);
        x_u[capacity_index_] = std::floor(var_cap_hi_mAh_ / capacity_unit_mAh_ + 1e-9);
      } else {
        x_l[capacity_index_] = var_cap_lo_mAh_ / 1000.0;
        x_u[capacity_index_] = var_cap_hi_mAh_ / 1000.0;
      }
    }
    if (payload_index_ >= 0) {
      x_l[payload_index_] = setup_.extra_payload_min_kg;
      x_u[payload_index_] = setup_.extra_payload_max_kg;
    }
    for (Index i = 0; i < m; ++i) {
      if (i < static_cast<Index>(linear_.size())) {
        g_l[i] = linear_[static_cast<std::size_t>(i)].lower;
        g_u[i] = linear_[static_cast<std::size_t>(i)].upper;
      } else {
        g_l[i] = -kInfinity();
        g_u[i] = 0.0;
      }
    }
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    std::copy_n(start_.data(), n, x);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    D value;
    if (!evaluate(x, n, &value, nullptr)) return false;
    f = value.v;
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    D value;
    Linearisation lin;
    if (!evaluate(x, n, &value, nullptr, &lin)) return false;
    chain(value, lin, grad);
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    std::vector<D> rows;
    if (!evaluate(x, n, nullptr, &rows)) return false;
    std::size_t i = 0;
    for (const LinearRow& row : linear_) g[i++] = row.value(x);
    for (const D& row : rows) g[i++] = row.v;
    return static_cast<Index>(i) == m;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index nele, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) iRow[k] = k / n, jCol[k] = k % n;
      return true;
    }
    std::vector<D> rows;
    Linearisation lin;
    if (!evaluate(x, n, nullptr, &rows, &lin)) return false;
    std::fill_n(values, static_cast<std::size_t>(n) * m, 0.0);
    std::size_t i = 0;
    for (const LinearRow& row : linear_) {
      for (const auto& [var, coefficient] : row.terms) values[i * n + var] += coefficient;
      ++i;
    }
    for (const D& row : rows) chain(row, lin, values + (i++) * n);
    return true;
  }

  bool eval_h(Index, const Number*, bool, Number, Index, const Number*, bool, Index, Index*, Index*, Number*) override {
    return false;  // limited-memory
  }

  void finalize_solution(SolverReturn, Index, const Number*, Number) override {}
  const BranchingInfo* branchingInfo() const override { return nullptr; }
  const SosInfo* sosConstraints() const override { return has_sos_ ? &sos_ : nullptr; }

  // --- reading results ---
  int num_variables() const { return n_; }
  bnb::Leaf leaf_of(const double* x) const {
    bnb::Leaf leaf;
    for (int d = 0; d < bnb::kNumDomains; ++d) {
      const double* first = x + offset_[d];
      leaf.index[static_cast<std::size_t>(d)] = static_cast<int>(std::max_element(first, first + size_[d]) - first);
    }
    return leaf;
  }
  double capacity_mAh(const std::vector<double>& x) const { return capacity_mAh(x.data()); }
  double capacity_mAh(const double* x) const {
    return capacity_index_ >= 0 ? x[capacity_index_] * capacity_unit_mAh_ : 0.0;
  }
  double payload_kg(const double* x) const { return payload_index_ >= 0 ? x[payload_index_] : 0.0; }
  bool screening() const { return screening_; }
  // Bonmin's minimised objective back in objective units.
  double to_units(double minimised) const {
    return (is_maximised(setup_.objective) ? -1.0 : 1.0) * minimised * objective_scale_;
  }

 private:
  struct LinearRow {
    std::vector<std::pair<int, double>> terms;
    double lower = 0, upper = 0;
    double value(const double* x) const {
      double v = 0;
      for (const auto& [var, coefficient] : terms) v += coefficient * x[var];
      return v;
    }
  };

  static double kInfinity() { return nlp::kInfinity; }
  static double mean(const std::vector<double>& v) {
    double sum = 0;
    for (double e : v) sum += e;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
  }

  std::vector<double> uniform_point() const {
    std::vector<double> x(static_cast<std::size_t>(n_), 0.0);
    for (int d = 0; d < bnb::kNumDomains; ++d) {
      for (int k = 0; k < size_[d]; ++k) x[static_cast<std::size_t>(offset_[d] + k)] = 1.0 / size_[d];
    }
    if (capacity_index_ >= 0) {
      const double mid = 0.5 * (var_cap_lo_mAh_ + var_cap_hi_mAh_);
      x[static_cast<std::size_t>(capacity_index_)] =
          integer_capacity_ ? std::round(mid / capacity_unit_mAh_) : mid / 1000.0;
    }
    if (payload_index_ >= 0) x[static_cast<std::size_t>(payload_index_)] = setup_.extra_payload_min_kg;
    return x;
  }

  double y(const double* x, Domain d, std::size_t k) const { return x[offset_[d] + static_cast<int>(k)]; }
  int var(Domain d, std::size_t k) const { return offset_[d] + static_cast<int>(k); }

  // Properties as expressions in the binaries (exact at 0/1 points) and their gradients.
  Linearisation linearise(const std::vector<double>& x) const { return linearise(x.data()); }
  Linearisation linearise(const double* x) const {
    const auto& pairs = problem_.pairs();
    const auto& escs = problem_.escs();
    const auto& fams = problem_.families();
    const auto& rotors = problem_.rotors();
    const auto& devices = problem_.devices();
    Linearisation lin;
    for (auto& g : lin.gradient) g.assign(static_cast<std::size_t>(n_), 0.0);
    auto& v = lin.value;
    auto grad = [&](Property p, int j) -> double& { return lin.gradient[p][static_cast<std::size_t>(j)]; };

    double n_rot = 0, pair_mass = 0, esc_mass = 0, pair_price = 0, esc_price = 0, count = 0;
    for (std::size_t r = 0; r < rotors.size(); ++r) n_rot += y(x, bnb::kRotors, r) * rotors[r];
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      pair_mass += y(x, bnb::kPairs, i) * pairs[i].mass_kg;
      pair_price += y(x, bnb::kPairs, i) * pairs[i].price_usd;
    }
    for (std::size_t e = 0; e < escs.size(); ++e) {
      esc_mass += y(x, bnb::kEscs, e) * escs[e].mass_kg;
      esc_price += y(x, bnb::kEscs, e) * escs[e].price_usd;
    }
    for (std::size_t k = 0; k < devices.size(); ++k) count += y(x, bnb::kDevices, k) * devices[k];
    double frame = 0;
    for (std::size_t r = 0; r < rotors.size(); ++r) {
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        const double fr = frame_[r * pairs.size() + i];
        frame += y(x, bnb::kRotors, r) * y(x, bnb::kPairs, i) * fr;
        grad(kMass, var(bnb::kRotors, r)) += y(x, bnb::kPairs, i) * fr;
        grad(kMass, var(bnb::kPairs, i)) += y(x, bnb::kRotors, r) * fr;
      }
    }
    const double ppd = problem_.payload_per_device_kg();
    v[kMass] = n_rot * (pair_mass + esc_mass) + frame + problem_.fixed_mass_kg() + count * ppd;
    v[kRotors] = n_rot;
    v[kDevicePayload] = count * ppd;
    v[kCostFixed] = n_rot * (pair_price + esc_price) + problem_.frame_cost_usd();
    for (std::size_t r = 0; r < rotors.size(); ++r) {
      const int j = var(bnb::kRotors, r);
      grad(kMass, j) += rotors[r] * (pair_mass + esc_mass);
      grad(kRotors, j) = rotors[r];
      grad(kCostFixed, j) = rotors[r] * (pair_price + esc_price);
    }
    for (std::size_t k = 0; k < devices.size(); ++k) {
      const int j = var(bnb::kDevices, k);
      grad(kMass, j) += devices[k] * ppd;
      grad(kDevicePayload, j) = devices[k] * ppd;
    }
    v[kArea] = 0, v[kThrust] = 0;
    v[kMotorCurrent] = motor_rows_ ? 0.0 : kUnlimited;
    v[kEscCurrent] = esc_rows_ ? 0.0 : kUnlimited;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const int j = var(bnb::kPairs, i);
      const double yi = y(x, bnb::kPairs, i);
      grad(kMass, j) += n_rot * pairs[i].mass_kg;
      grad(kCostFixed, j) = n_rot * pairs[i].price_usd;
      v[kArea] += yi * pairs[i].disk_area_m2;
      grad(kArea, j) = pairs[i].disk_area_m2;
      if (motor_rows_) {
        const double rating = std::isfinite(pairs[i].motor_max_current_a) ? pairs[i].motor_max_current_a : kBigCurrentA;
        v[kMotorCurrent] += yi * rating;
        grad(kMotorCurrent, j) = rating;
      }
      for (std::size_t f = 0; f < fams.size(); ++f) {
        const double t = thrust_[i * fams.size() + f];
        const double yf = y(x, bnb::kFamilies, f);
        v[kThrust] += yi * yf * t;
        grad(kThrust, j) += yf * t;
        grad(kThrust, var(bnb::kFamilies, f)) += yi * t;
      }
    }
    for (std::size_t e = 0; e < escs.size(); ++e) {
      const int j = var(bnb::kEscs, e);
      grad(kMass, j) += n_rot * escs[e].mass_kg;
      grad(kCostFixed, j) += n_rot * escs[e].price_usd;
      if (esc_rows_) {
        const double rating = std::isfinite(escs[e].max_current_a) ? escs[e].max_current_a : kBigCurrentA;
        v[kEscCurrent] += y(x, bnb::kEscs, e) * rating;
        grad(kEscCurrent, j) = rating;
      }
    }
    v[kVoltage] = v[kIntercept] = v[kSlope] = v[kCRate] = v[kUsdPerMAh] = 0;
    for (std::size_t f = 0; f < fams.size(); ++f) {
      const int j = var(bnb::kFamilies, f);
      const double yf = y(x, bnb::kFamilies, f);
      const BatteryFamily& fam = fams[f].family;
      const double props[] = {fams[f].voltage_v, fam.intercept_g / 1000.0, fam.slope_g_per_mAh / 1000.0,
                              fams[f].max_discharge_c, fams[f].price_per_mAh.usd};
      const Property which[] = {kVoltage, kIntercept, kSlope, kCRate, kUsdPerMAh};
      for (int k = 0; k < 5; ++k) {
        v[which[k]] += yf * props[k];
        grad(which[k], j) = props[k];
      }
    }
    return lin;
  }

  static DesignProperties<double> as_properties(const std::array<double, kNumProperties>& v) {
    DesignProperties<double> p;
    p.mass_fixed_kg = v[kMass];
    p.rotors = v[kRotors];
    p.disk_area_m2 = v[kArea];
    p.voltage_v = v[kVoltage];
    p.max_thrust_per_rotor_n = v[kThrust];
    p.motor_max_current_a = v[kMotorCurrent];
    p.esc_max_current_a = v[kEscCurrent];
    p.battery_intercept_kg = v[kIntercept];
    p.battery_slope_kg_per_mAh = v[kSlope];
    p.battery_max_discharge_c = v[kCRate];
    p.device_payload_kg = v[kDevicePayload];
    p.cost_fixed_usd = v[kCostFixed];
    p.battery_usd_per_mAh = v[kUsdPerMAh];
    return p;
  }

  // Objective (minimised, scaled) and nonlinear rows as duals over the property directions.
  bool evaluate(const double* x, Index n, D* f, std::vector<D>* rows, Linearisation* lin_out = nullptr) const {
    if (n != n_) return false;
    try {
      Linearisation lin = linearise(x);
      const auto& v = lin.value;
      if (!(v[kMass] > 0) || !(v[kRotors] > 0) || !(v[kArea] > 0) || !(v[kVoltage] > 0)) return false;
      DesignProperties<D> p;
      D* fields[] = {&p.mass_fixed_kg,
                     &p.rotors,
                     &p.disk_area_m2,
                     &p.voltage_v,
                     &p.max_thrust_per_rotor_n,
                     &p.motor_max_current_a,
                     &p.esc_max_current_a,
                     &p.battery_intercept_kg,
                     &p.battery_slope_kg_per_mAh,
                     &p.battery_max_discharge_c,
                     &p.device_payload_kg,
                     &p.cost_fixed_usd,
                     &p.battery_usd_per_mAh};
      for (int k = 0; k < kNumProperties; ++k) {
        *fields[k] = std::isfinite(v[k]) ? D::variable(v[k], k) : D(v[k]);
      }
      const D payload = payload_index_ >= 0 ? D::variable(x[payload_index_], kPayloadDir) : D(0.0);
      const PhysicsConstants& c = problem_.constants();
      if (rows) rows->clear();
      if (screening_) {
        D sum(0.0);
        for (double cap : setup_.screening_capacities_mAh) {
          const auto s = design_state<D>(p, D(cap), payload, c, setup_.limits.thrust_factor_2to1());
          sum = sum + s.flight_time_s / 60.0;
          if (rows) append_constraint_rows<D>(p, s, setup_.limits, scales_, *rows, nullptr);
        }
        if (f) *f = -(sum / static_cast<double>(setup_.screening_capacities_mAh.size())) / objective_scale_;
      } else {
        const D cap = D::variable(capacity_mAh(x), kCapacityDir);
        if (!(cap.v > 0)) return false;
        const auto s = design_state<D>(p, cap, payload, c, setup_.limits.thrust_factor_2to1());
        if (!(s.auw_kg.v > 0)) return false;
        if (f) *f = minimised_objective(setup_.objective, p, s, objective_scale_);
        if (rows) append_constraint_rows<D>(p, s, setup_.limits, scales_, *rows, nullptr);
      }
      if (rows && rows->size() != row_kinds_.size()) return false;
      if (f && !std::isfinite(f->v)) return false;
      if (rows) {
        for (const D& r : *rows) {
          if (!std::isfinite(r.v)) return false;
        }
      }
      if (lin_out) *lin_out = std::move(lin);
      return true;
    } catch (...) {
      return false;  // never across Bonmin's callbacks
    }
  }

  // d(value)/dx = sum_k d/dq_k * dq_k/dx + d/dC * dC/dx + d/dpayload.
  void chain(const D& value, const Linearisation& lin, double* out) const {
    std::fill_n(out, n_, 0.0);
    for (int k = 0; k < kNumProperties; ++k) {
      const double dk = value.d[static_cast<std::size_t>(k)];
      if (dk == 0 || !std::isfinite(dk)) continue;
      const auto& g = lin.gradient[static_cast<std::size_t>(k)];
      for (int j = 0; j < num_binaries_; ++j) out[j] += dk * g[static_cast<std::size_t>(j)];
    }
    if (capacity_index_ >= 0) out[capacity_index_] += value.d[kCapacityDir] * capacity_unit_mAh_;
    if (payload_index_ >= 0) out[payload_index_] += value.d[kPayloadDir];
  }

  const bnb::Problem& problem_;
  bnb::SolveSetup setup_;
  std::array<int, bnb::kNumDomains> size_{}, offset_{};
  int num_binaries_ = 0, n_ = 0, m_ = 0;
  int capacity_index_ = -1, payload_index_ = -1;
  bool screening_ = false, with_payload_ = false, integer_capacity_ = false;
  double capacity_unit_mAh_ = 1000.0;
  bool motor_rows_ = false, esc_rows_ = false;
  std::vector<double> thrust_, frame_, cap_lo_mAh_, cap_hi_mAh_;
  double var_cap_lo_mAh_ = 0, var_cap_hi_mAh_ = 0;
  std::vector<LinearRow> linear_;
  std::vector<Constraint> row_kinds_;
  ConstraintScales scales_;
  double objective_scale_ = 1;
  std::vector<double> start_;
  SosInfo sos_;
  bool has_sos_ = false;
};

const char* status_text(Bonmin::Bab::MipStatuses s) {
  switch (s) {
    case Bonmin::Bab::FeasibleOptimal:
      return "FeasibleOptimal";
    case Bonmin::Bab::ProvenInfeasible:
      return "ProvenInfeasible";
    case Bonmin::Bab::Feasible:
      return "Feasible";
    case Bonmin::Bab::UnboundedOrInfeasible:
      return "UnboundedOrInfeasible";
    case Bonmin::Bab::NoSolutionKnown:
      return "NoSolutionKnown";
    default:
      return "unknown";
  }
}

// Our model's objective at a leaf and capacity (the screening score ignores the capacity).
bool leaf_objective(const bnb::Problem& problem, const bnb::Leaf& leaf, double capacity_mAh, double payload_kg,
                    double& objective, double& reported_capacity_mAh) {
  DesignProperties<double> p;
  if (!problem.leaf_properties(leaf, p)) return false;
  const auto& setup = problem.setup();
  reported_capacity_mAh = capacity_mAh;
  if (setup.objective == DesignObjective::kMaxScreeningScore) {
    double sum = 0, longest = -1;
    for (double cap : setup.screening_capacities_mAh) {
      const double t = hover_state<double>(p, cap, 0.0, problem.constants()).flight_time_s / 60.0;
      sum += t;
      if (t > longest) longest = t, reported_capacity_mAh = cap;
    }
    objective = sum / static_cast<double>(std::max<std::size_t>(1, setup.screening_capacities_mAh.size()));
    return true;
  }
  const auto s =
      design_state<double>(p, capacity_mAh, payload_kg, problem.constants(), setup.limits.thrust_factor_2to1());
  objective = objective_value(setup.objective, p, s);
  return std::isfinite(objective);
}

bnb::Summary solve_in_process(const bnb::Problem& problem, const BonminOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  bnb::Summary summary;
  summary.solver = bnb::SolverKind::kBranchAndBound;  // no Bonmin kind in bnb::SolverKind
  summary.nlp_backend = "bonmin " + options.algorithm + " (ipopt)";
  summary.combinations = problem.combinations();
  summary.notes = problem.notes();
  summary.objective = std::numeric_limits<double>::quiet_NaN();
  summary.gap = std::numeric_limits<double>::infinity();
  auto finish = [&]() -> bnb::Summary& {
    summary.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
  };
  for (int d = 0; d < bnb::kNumDomains; ++d) {
    if (problem.domain_size(static_cast<Domain>(d)) == 0) {
      summary.status = bnb::SolveStatus::kInfeasible;
      summary.message = std::string("empty catalogue domain: ") + bnb::to_string(static_cast<Domain>(d));
      return finish();
    }
  }

  nlp::detail::pad_heap_for_ipopt();
  std::lock_guard<std::mutex> lock(nlp::detail::ipopt_process_mutex());
  try {
    Ipopt::SmartPtr<DesignMinlp> minlp = new DesignMinlp(problem, options.sos1);
    Bonmin::BonminSetup setup;
    setup.initializeOptionsAndJournalist();
    Ipopt::SmartPtr<Ipopt::OptionsList> o = setup.options();
    o->SetStringValue("bonmin.algorithm", options.algorithm);
    o->SetNumericValue("bonmin.time_limit", options.time_limit_s);
    o->SetIntegerValue("bonmin.node_limit", static_cast<int>(std::min<long>(options.node_limit, 2'000'000'000L)));
    o->SetIntegerValue("bonmin.num_resolve_at_node", options.num_resolve_at_node);
    if (!options.variable_selection.empty()) o->SetStringValue("bonmin.variable_selection", options.variable_selection);
    // A failed node NLP is fathomed rather than ending the whole search (Bonmin's default stop).
    o->SetStringValue("bonmin.nlp_failure_behavior", "fathom");
    o->SetStringValue("hessian_approximation", "limited-memory");
    o->SetNumericValue("max_cpu_time", options.nlp_max_cpu_s);
    o->SetIntegerValue("max_iter", options.nlp_max_iterations);
    const int level = options.verbose ? 1 : 0;
    o->SetIntegerValue("bonmin.bb_log_level", level);
    o->SetIntegerValue("bonmin.nlp_log_level", level);
    o->SetIntegerValue("bonmin.lp_log_level", level);
    o->SetIntegerValue("print_level", options.verbose ? 3 : 0);
    o->SetStringValue("sb", "yes");
    if (!options.extra_options.empty()) setup.readOptionsString(options.extra_options);
    setup.initialize(Ipopt::SmartPtr<Bonmin::TMINLP>(GetRawPtr(minlp)));

    Bonmin::Bab bab;
    bab(setup);
    const Bonmin::Bab::MipStatuses status = bab.mipStatus();
    summary.nodes = bab.numNodes();
    summary.message = std::string("Bonmin ") + status_text(status) + ", " + std::to_string(bab.iterationCount()) +
                      " Ipopt iterations";
    const double* x = bab.bestSolution();
    if (x != nullptr) {
      bnb::DesignPoint design;
      design.leaf = minlp->leaf_of(x);
      design.capacity_mAh = minlp->capacity_mAh(x);
      design.extra_payload_kg = minlp->payload_kg(x);
      double objective = 0, capacity = design.capacity_mAh;
      if (leaf_objective(problem, design.leaf, design.capacity_mAh, design.extra_payload_kg, objective, capacity)) {
        design.capacity_mAh = capacity;
        design.objective = objective;
        summary.best = design;
        summary.objective = objective;
        summary.worst_violation = bnb::check_design(problem, design).worst_violation;
      } else {
        summary.message += "; Bonmin's leaf has incompatible items (cell count)";
      }
    }
    const double bound = bab.bestBound();
    if (std::isfinite(bound) && std::abs(bound) < 1e49) summary.best_bound = minlp->to_units(bound);
    switch (status) {
      case Bonmin::Bab::FeasibleOptimal:
        summary.status = summary.best ? bnb::SolveStatus::kOptimal : bnb::SolveStatus::kLimit;
        break;
      case Bonmin::Bab::ProvenInfeasible:
        summary.status = bnb::SolveStatus::kInfeasible;
        break;
      default:
        summary.status = bnb::SolveStatus::kLimit;
        break;
    }
    if (summary.best && std::isfinite(summary.best_bound)) {
      const double score_gap = to_score(problem.setup().objective, summary.best_bound) -
                               to_score(problem.setup().objective, summary.objective);
      summary.gap = std::max(0.0, score_gap) / std::max(std::abs(summary.objective), 1e-12);
    }
  } catch (const CoinError& e) {
    summary.status = bnb::SolveStatus::kLimit;
    summary.message = "Bonmin (Coin) error: " + e.message() + " in " + e.methodName();
  } catch (Bonmin::TNLPSolver::UnsolvedError* e) {
    summary.status = bnb::SolveStatus::kLimit;
    summary.message = "Bonmin: an NLP could not be solved (" + (e ? e->errorName() : std::string("?")) + ")";
    delete e;
  } catch (const std::exception& e) {
    summary.status = bnb::SolveStatus::kLimit;
    summary.message = std::string("Bonmin threw: ") + e.what();
  } catch (...) {
    summary.status = bnb::SolveStatus::kLimit;
    summary.message = "Bonmin threw an unknown exception";
  }
  return finish();
}

// --- running Bonmin in a child process ---
// Bonmin/Cbc stop the process with assert() on some models (OsiSimpleInteger::createBranch,
// coin-or/Bonmin#40, seen here with nlp-strong-branching on pure-binary models), so by default
// the solve runs in a forked child that sends back the summary's fields through a pipe.

struct WireSummary {  // fixed-size part of a Summary
  int status = 0;
  int has_best = 0;
  std::array<int, bnb::kNumDomains> leaf{};
  double capacity_mAh = 0, extra_payload_kg = 0, objective = 0;
  double best_bound = 0, gap = 0, worst_violation = 0;
  long nodes = 0;
  int message_length = 0;
};

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

std::string read_all(int fd) {
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.append(buffer, static_cast<std::size_t>(n));
  }
  return out;
}

bnb::Summary solve_in_child(const bnb::Problem& problem, const BonminOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  int result_pipe[2], error_pipe[2];
  if (::pipe(result_pipe) != 0) return solve_in_process(problem, options);
  if (::pipe(error_pipe) != 0) {
    ::close(result_pipe[0]), ::close(result_pipe[1]);
    return solve_in_process(problem, options);
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {result_pipe[0], result_pipe[1], error_pipe[0], error_pipe[1]}) ::close(fd);
    return solve_in_process(problem, options);
  }
  if (pid == 0) {  // child: solve, send, leave without running the parent's exit handlers
    ::close(result_pipe[0]);
    ::close(error_pipe[0]);
    if (!options.verbose) {
      // Bonmin writes some lines to stdout whatever its log levels (" Adding 5 sos
      // constraints."): keep the caller's stdout clean (JSON output), like its stderr.
      ::dup2(error_pipe[1], STDOUT_FILENO);
      ::dup2(error_pipe[1], STDERR_FILENO);
    }
    const bnb::Summary s = solve_in_process(problem, options);
    WireSummary w;
    w.status = static_cast<int>(s.status);
    w.has_best = s.best.has_value();
    if (s.best) {
      w.leaf = s.best->leaf.index;
      w.capacity_mAh = s.best->capacity_mAh;
      w.extra_payload_kg = s.best->extra_payload_kg;
    }
    w.objective = s.objective;
    w.best_bound = s.best_bound;
    w.gap = s.gap;
    w.worst_violation = s.worst_violation;
    w.nodes = s.nodes;
    w.message_length = static_cast<int>(s.message.size());
    const bool ok =
        write_all(result_pipe[1], &w, sizeof w) && write_all(result_pipe[1], s.message.data(), s.message.size());
    std::fflush(stdout);
    ::_exit(ok ? 0 : 1);
  }
  ::close(result_pipe[1]);
  ::close(error_pipe[1]);
  const std::string errors = read_all(error_pipe[0]);  // child closes both when it ends
  const std::string wire = read_all(result_pipe[0]);
  ::close(error_pipe[0]);
  ::close(result_pipe[0]);
  int wait_status = 0;
  while (::waitpid(pid, &wait_status, 0) < 0 && errno == EINTR) {
  }

  bnb::Summary summary;
  summary.nlp_backend = "bonmin " + options.algorithm + " (ipopt)";
  summary.combinations = problem.combinations();
  summary.notes = problem.notes();
  summary.objective = std::numeric_limits<double>::quiet_NaN();
  summary.gap = std::numeric_limits<double>::infinity();
  summary.status = bnb::SolveStatus::kLimit;
  WireSummary w;
  if (wire.size() >= sizeof w) {
    std::memcpy(&w, wire.data(), sizeof w);
    summary.status = static_cast<bnb::SolveStatus>(w.status);
    summary.message = wire.substr(sizeof w, static_cast<std::size_t>(std::max(0, w.message_length)));
    if (w.has_best) {
      bnb::DesignPoint d;
      d.leaf.index = w.leaf;
      d.capacity_mAh = w.capacity_mAh;
      d.extra_payload_kg = w.extra_payload_kg;
      d.objective = w.objective;
      summary.best = d;
    }
    summary.objective = w.objective;
    summary.best_bound = w.best_bound;
    summary.gap = w.gap;
    summary.worst_violation = w.worst_violation;
    summary.nodes = w.nodes;
  } else {
    // The child died: keep the last line it wrote to stderr (an assertion's text).
    std::string last = errors;
    while (!last.empty() && (last.back() == '\n' || last.back() == '\r')) last.pop_back();
    const auto cut = last.rfind('\n');
    if (cut != std::string::npos) last = last.substr(cut + 1);
    summary.message = "Bonmin aborted";
    if (WIFSIGNALED(wait_status)) summary.message += " (signal " + std::to_string(WTERMSIG(wait_status)) + ")";
    if (!last.empty()) summary.message += ": " + last;
  }
  summary.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace

bnb::Summary solve_with_bonmin(const bnb::Problem& problem, const BonminOptions& options) {
  if (!options.isolate) return solve_in_process(problem, options);
  std::vector<std::string> rules = {options.variable_selection};
  for (const std::string& rule : options.fallback_variable_selections) {
    if (std::find(rules.begin(), rules.end(), rule) == rules.end()) rules.push_back(rule);
  }
  std::string aborts;
  double seconds = 0;
  bnb::Summary s;
  std::string used;
  for (const std::string& rule : rules) {
    BonminOptions attempt = options;
    attempt.variable_selection = rule;
    used = rule;
    s = solve_in_child(problem, attempt);
    seconds += s.seconds_total;
    if (s.message.rfind("Bonmin aborted", 0) != 0) break;
    aborts += (aborts.empty() ? "" : "; ") + rule + ": " + s.message;
  }
  s.seconds_total = seconds;
  if (!aborts.empty() && s.message.rfind("Bonmin aborted", 0) != 0) {
    s.message += " [variable_selection " + used + ", after aborts: " + aborts + "]";
  }
  return s;
}

BonminOptions bonmin_options_from(const bnb::SolverOptions& options) {
  BonminOptions b;
  b.time_limit_s = options.time_limit_s;
  b.node_limit = options.max_nodes;
  return b;
}

}  // namespace heliodrone::bonmin

namespace heliodrone::bnb {

Summary solve_with_bonmin(const Problem& problem, const SolverOptions& options) {
  Summary s = bonmin::solve_with_bonmin(problem, bonmin::bonmin_options_from(options));
  // Self-contained like solve()'s: the design record of Bonmin's leaf and capacity.
  if (s.best) {
    Alternative a;
    a.design = describe_design(problem, *s.best, options.active_tolerance);
    a.objective = s.best->objective;
    s.alternatives = {a};
    s.design = a.design;
  }
  return s;
}

}  // namespace heliodrone::bnb
