// Our Pareto fronts (pareto/design_front.hpp) against pagmo2's NSGA-II on the same problem, side
// by side: the shipped catalogue's mass/flight-time front (rotors 4/6/8, 10 min up to the longest
// flight) and synthetic catalogues of about 10^4 and 10^6 combinations. Not a test.
//
//   build/pareto_benchmark [--quick] [--only-1e6] [--max-factor 1|10|100] [--seeds N] [--source-dir DIR]
//
// The peer problem (a thin pagmo adapter, as architecture.md suggests): the catalogue choices as
// the integer genes (pair, ESC, battery family, rotor count, device count: pagmo's last `nix`
// genes), the battery capacity as the one continuous gene; fitness = the two objectives of the
// same model (design_state, objective_value) in minimisation form. NSGA-II refuses constraints,
// so an infeasible design (cell counts incompatible, capacity outside its family's packs, or any
// constraint of the formulation broken, checked by the constraint table) is pushed beyond the
// reference point by a penalty that grows with the violation (a graded death penalty; pagmo's
// unconstrain meta-problem does the same for single objectives only).
//
// Budgets: our evaluations are the exact continuous solves the fronts made (leaf solves, node
// solves of the branch-and-bound, leaf-curve solves of the switch points); an NSGA-II evaluation is
// one fitness call (population 64, generations = budget / 64 - 1). Rows: NSGA-II at our budget,
// at 10x and 100x it, and for our wall time; hypervolume of the feasible non-dominated designs of
// its final population with OUR front's reference point (points beyond it add nothing). "ours,
// finer" is the same front at --hv-tolerance 1e-5: a finite sample of an exact curve holds less
// hypervolume than the curve, so at large budgets NSGA-II's 60 well-spread points can pass our
// default 1e-3 sample without being a better front.
// --quick skips 10^6; --only-1e6 runs it alone; --max-factor 10 leaves out the 100x rows (on 10^6
// they take some 20 min).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "bnb/problem.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "pareto/design_front.hpp"
#include "pareto/front_math.hpp"
#include "synth/synth.hpp"

namespace {

using namespace heliodrone;
using pareto::ParetoObjective;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The shared state of the pagmo problem (pagmo copies its problems; the counter is shared).
struct Shared {
  const bnb::Problem* pb = nullptr;
  std::vector<ParetoObjective> objectives;
  std::vector<double> penalty_base, penalty_scale;  // min-form, per objective
  std::vector<int> free_domains;  // the catalogue choices with more than one item (NSGA-II refuses lb == ub)
  long evaluations = 0;
  // A copy of the problem's setup that each fitness call narrows to its leaf's capacities
  // (set_leaf_capacities: copying the limits per call would slow the peer down, not us).
  bnb::SolveSetup scratch;
};

struct DroneFront {
  Shared* s = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    ++s->evaluations;
    const auto& pb = *s->pb;
    bnb::Leaf leaf{};  // a domain of one item stays at 0
    for (std::size_t g = 0; g < s->free_domains.size(); ++g) {
      leaf.index[static_cast<std::size_t>(s->free_domains[g])] = static_cast<int>(x[1 + g]);
    }
    const std::size_t m = s->objectives.size();
    auto penalised = [&](double violation) {
      pagmo::vector_double f(m);
      for (std::size_t j = 0; j < m; ++j) f[j] = s->penalty_base[j] + s->penalty_scale[j] * (1 + violation);
      return f;
    };
    DesignProperties<double> props;
    if (!pb.leaf_properties(leaf, props)) return penalised(10);
    bnb::SolveSetup& setup = s->scratch;
    pb.set_leaf_capacities(leaf, setup);
    const double cap = x[0];
    double violation = 0;
    if (cap < setup.capacity_min_mAh) violation += (setup.capacity_min_mAh - cap) / setup.capacity_min_mAh;
    if (cap > setup.capacity_max_mAh) violation += (cap - setup.capacity_max_mAh) / setup.capacity_max_mAh;
    const auto st = bnb::state_at(props, setup, pb.constants(), cap, 0.0);
    const auto& lim = pb.parameters().limits;
    for (const auto& d : constraint_table()) {
      if (!lim.on(d.id) || d.id == Constraint::kCellVoltage || !applies(d.id, props)) continue;
      const double v = constraint_value(d.id, props, st), l = lim.limit(d.id);
      const double short_by = d.sense == Sense::kAtLeast ? l - v : v - l;
      if (short_by > 0) violation += short_by / std::max(std::abs(l), 1e-9);
    }
    if (violation > 0) return penalised(violation);
    pagmo::vector_double f;
    for (auto o : s->objectives) {
      const auto& od = pareto::pareto_objective_def(o);
      f.push_back(pareto::to_min_form(o, objective_value(od.design, props, st) * od.factor));
    }
    return f;
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const auto& pb = *s->pb;
    double lo = 1e300, hi = 0;
    for (const auto& f : pb.families()) lo = std::min(lo, f.capacity_min_mAh), hi = std::max(hi, f.capacity_max_mAh);
    pagmo::vector_double l{lo}, u{hi};
    for (int d : s->free_domains) {
      l.push_back(0);
      u.push_back(pb.domain_size(static_cast<bnb::Domain>(d)) - 1);
    }
    return {l, u};
  }
  pagmo::vector_double::size_type get_nobj() const { return s->objectives.size(); }
  pagmo::vector_double::size_type get_nix() const { return s->free_domains.size(); }
  std::string get_name() const { return "heliodrone catalogue front"; }
};

struct PeerRun {
  double hv = 0, seconds = 0;
  long evaluations = 0;
  int points = 0, feasible = 0;
};

// The feasible non-dominated designs of a population and their hypervolume against `ref`.
PeerRun score(const pagmo::population& pop, const pareto::Vec& ref, const Shared& s) {
  PeerRun r;
  std::vector<pareto::Vec> ok;
  for (const auto& f : pop.get_f()) {
    bool feasible = true;
    for (std::size_t j = 0; j < f.size(); ++j) feasible = feasible && f[j] < s.penalty_base[j];
    if (feasible) ok.push_back(f);
  }
  r.feasible = static_cast<int>(ok.size());
  const auto keep = pareto::nondominated(ok, pareto::Vec(ref.size(), 0.0));
  std::vector<pareto::Vec> front;
  for (auto k : keep) front.push_back(ok[k]);
  r.points = static_cast<int>(front.size());
  r.hv = pareto::pagmo_hypervolume(front, ref);
  return r;
}

PeerRun nsga2_budget(Shared& s, long budget, unsigned seed, const pareto::Vec& ref) {
  constexpr unsigned kPop = 64;
  const unsigned gens = static_cast<unsigned>(std::max<long>(1, budget / kPop - 1));
  s.evaluations = 0;
  const auto t0 = Clock::now();
  pagmo::problem prob{DroneFront{&s}};
  pagmo::population pop{prob, kPop, seed};
  pagmo::algorithm algo{pagmo::nsga2(gens, 0.95, 10., 0.01, 50., seed)};
  pop = algo.evolve(pop);
  PeerRun r = score(pop, ref, s);
  r.seconds = seconds_since(t0);
  r.evaluations = s.evaluations;
  return r;
}

PeerRun nsga2_time(Shared& s, double seconds, unsigned seed, const pareto::Vec& ref) {
  constexpr unsigned kPop = 64;
  s.evaluations = 0;
  const auto t0 = Clock::now();
  pagmo::problem prob{DroneFront{&s}};
  pagmo::population pop{prob, kPop, seed};
  pagmo::nsga2 one(1u, 0.95, 10., 0.01, 50., seed);
  while (seconds_since(t0) < seconds) pop = one.evolve(pop);
  PeerRun r = score(pop, ref, s);
  r.seconds = seconds_since(t0);
  r.evaluations = s.evaluations;
  return r;
}

int g_profile = 0;  // --profile N: ours alone, N times per instance (for perf, not a measurement)

void run_instance(const std::string& name, bnb::Problem& pb, int seeds, long max_factor) {
  const std::vector<ParetoObjective> objs{ParetoObjective::kMass, ParetoObjective::kFlightTime};
  pareto::FrontOptions o;
  if (g_profile > 0) {
    const auto t0 = Clock::now();
    long evaluations = 0;
    double hv = 0;
    for (int k = 0; k < g_profile; ++k) {
      const auto f = pareto::design_front(pb, objs, o).value();
      evaluations = f.stats.evaluations();
      hv = f.hypervolume.points;
    }
    fmt::print("{}: {} fronts, {:.4f} s each, {} evaluations, hypervolume {:.10g}\n", name, g_profile,
               seconds_since(t0) / g_profile, evaluations, hv);
    return;
  }
  // Ours: the median of five runs (the same deterministic front each time; the first run also
  // pays for first-touch page faults and lazy symbol binding, which NSGA-II's runs, after it, do not).
  pareto::DesignFront front;
  std::vector<double> times;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = Clock::now();
    front = pareto::design_front(pb, objs, o).value();
    times.push_back(seconds_since(t0));
  }
  std::sort(times.begin(), times.end());
  const double ours_s = times[times.size() / 2];
  if (front.status != pareto::FrontStatus::kFront) {
    fmt::print("{}: no front ({})\n", name, front.message);
    return;
  }
  pareto::Vec ref;
  for (std::size_t j = 0; j < objs.size(); ++j)
    ref.push_back(pareto::to_min_form(objs[j], front.hypervolume.reference[j]));
  Shared s;
  s.pb = &pb;
  s.scratch = pb.setup();
  s.objectives = objs;
  for (int d = 0; d < bnb::kNumDomains; ++d) {
    if (pb.domain_size(static_cast<bnb::Domain>(d)) > 1) s.free_domains.push_back(d);
  }
  for (std::size_t j = 0; j < objs.size(); ++j) {
    double lo = 1e300;
    for (const auto& p : front.points) lo = std::min(lo, pareto::to_min_form(objs[j], p.values[j]));
    s.penalty_base.push_back(ref[j]);  // infeasible designs land beyond the reference
    s.penalty_scale.push_back(std::max(ref[j] - lo, 1e-9));
  }
  // The same front sampled finer: a point set of an exact front holds less hypervolume than the
  // front's curves; this row shows how much of NSGA-II's lead at large budgets is sampling.
  pareto::FrontOptions fine = o;
  fine.hv_tolerance = 1e-5;
  fine.max_points = 2000;
  const auto t1 = Clock::now();
  const auto tight = pareto::design_front(pb, objs, fine).value();
  const double tight_s = seconds_since(t1);
  const double tight_hv = pareto::pagmo_hypervolume(
      [&] {
        std::vector<pareto::Vec> ys;
        for (const auto& p : tight.points) {
          pareto::Vec y;
          for (std::size_t j = 0; j < objs.size(); ++j) y.push_back(pareto::to_min_form(objs[j], p.values[j]));
          ys.push_back(y);
        }
        return ys;
      }(),
      ref);
  const long budget = front.stats.evaluations();
  fmt::print("\n{} ({:.0f} combinations)\n", name, pb.combinations());
  fmt::print("  {:<28} {:>12} {:>10} {:>8} {:>10} {:>9}\n", "method", "evaluations", "seconds", "points", "hypervol.",
             "HV/ours");
  fmt::print("  {:<28} {:>12} {:>10.4f} {:>8} {:>10.5g} {:>9.4f}   ({} B&B solves, {} combinations on the front)\n",
             "ours (epsilon-constraint)", budget, ours_s, front.points.size(), front.hypervolume.points, 1.0,
             front.stats.solves, front.combinations);
  fmt::print(
      "  {:<28} {:>12} {:>10.4f} {:>8} {:>10.5g} {:>9.4f}   (--hv-tolerance 1e-5: the same front sampled finer)\n",
      "ours, finer", tight.stats.evaluations(), tight_s, tight.points.size(), tight_hv,
      tight_hv / front.hypervolume.points);
  auto row = [&](const std::string& label, std::vector<PeerRun> runs, const std::vector<double>& paired = {}) {
    PeerRun mean;
    double worst = 0, best = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const auto& r = runs[i];
      mean.evaluations += r.evaluations;
      mean.seconds += r.seconds;
      mean.points += r.points;
      mean.hv += r.hv;
      worst = i == 0 ? r.hv : std::min(worst, r.hv);
      best = i == 0 ? r.hv : std::max(best, r.hv);
    }
    const double n = static_cast<double>(runs.size());
    fmt::print(
        "  {:<28} {:>12.0f} {:>10.4f} {:>8.1f} {:>10.5g} {:>9.4f}   (over {} seeds: {:.4f} to {:.4f}; {:.4f} of ours, "
        "finer; "
        "time x{:.0f} ours)\n",
        label, mean.evaluations / n, mean.seconds / n, mean.points / n, mean.hv / n,
        mean.hv / n / front.hypervolume.points, runs.size(), worst / front.hypervolume.points,
        best / front.hypervolume.points, mean.hv / n / tight_hv, mean.seconds / n / ours_s);
    if (!paired.empty()) {
      auto r = paired;
      std::sort(r.begin(), r.end());
      fmt::print(
          "  {:<28} paired with a run of ours just before each seed: NSGA-II's time / ours {:.1f}x (median; "
          "{:.1f}x to {:.1f}x)\n",
          "", r[r.size() / 2], r.front(), r.back());
    }
    std::fflush(stdout);
  };
  for (long factor : {1L, 10L, 100L}) {
    if (factor > max_factor) continue;
    std::vector<PeerRun> runs;
    std::vector<double> paired;  // at 1x: each seed's time over a run of ours just before it (the VM's speed drifts)
    for (int k = 0; k < seeds; ++k) {
      double ours_k = 0;
      if (factor == 1) {
        const auto t0 = Clock::now();
        (void)pareto::design_front(pb, objs, o);
        ours_k = seconds_since(t0);
      }
      runs.push_back(nsga2_budget(s, budget * factor, 1000u + static_cast<unsigned>(k), ref));
      if (factor == 1) paired.push_back(runs.back().seconds / ours_k);
    }
    row(fmt::format("NSGA-II, {}x our budget", factor), runs, paired);
  }
  std::vector<PeerRun> runs;
  for (int k = 0; k < seeds; ++k) runs.push_back(nsga2_time(s, ours_s, 2000u + static_cast<unsigned>(k), ref));
  row("NSGA-II, our wall time", runs);
}

DesignSpec synthetic_spec(int rotor_counts, int device_counts) {
  DesignSpec d;
  d.objective = DesignObjective::kMinMass;
  d.rotors = std::vector<int>{4, 6, 8};
  d.rotors.resize(static_cast<std::size_t>(rotor_counts));
  d.payload.devices.clear();
  for (int k = 1; k <= device_counts; ++k) d.payload.devices.push_back(k);
  d.payload.device_g = 2000;
  d.payload.water_g = 800;
  d.masses.frame_g = 1971;
  d.batteries.families = {"catalog"};
  d.batteries.capacity_min_mAh = 1000;
  d.batteries.capacity_max_mAh = 60000;
  d.batteries.allow_extrapolation = true;  // the synthetic packs span less than the capacity range
  (void)d.constraints.enable(Constraint::kMinFlightTime, 10);
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, only_1e6 = false, only_shipped = false;
  int seeds = 3;
  long max_factor = 100;
  std::string source = HELIODRONE_SOURCE_DIR;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    if (std::strcmp(argv[i], "--only-1e6") == 0) only_1e6 = true;
    if (std::strcmp(argv[i], "--only-shipped") == 0) only_shipped = true;
    if (std::strcmp(argv[i], "--max-factor") == 0 && i + 1 < argc) max_factor = std::max(1, std::atoi(argv[++i]));
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::max(1, std::atoi(argv[++i]));
    if (std::strcmp(argv[i], "--source-dir") == 0 && i + 1 < argc) source = argv[++i];
    if (std::strcmp(argv[i], "--profile") == 0 && i + 1 < argc) g_profile = std::max(1, std::atoi(argv[++i]));
  }
  {
    auto form =
        load_formulation(source + "/formulations/thesis-40min.toml", {{"design.rotors", "[4, 6, 8]"},
                                                                      {"design.batteries.capacity_step_mAh", "0"},
                                                                      {"design.required_flight_time_min", "10"}});
    if (!form) {
      fmt::print(stderr, "{}\n", form.error().to_string());
      return 1;
    }
    auto cat = load_catalog(form->catalog_dir);
    if (!cat) {
      fmt::print(stderr, "{}\n", cat.error().to_string());
      return 1;
    }
    auto pb = bnb::Problem::build(*form, *cat);
    if (!pb) {
      fmt::print(stderr, "{}\n", pb.error().to_string());
      return 1;
    }
    if (!only_1e6) run_instance("shipped catalogue, thesis-40min, rotors 4/6/8, from 10 min", *pb, seeds, max_factor);
  }
  if (only_shipped) return 0;
  struct Size {
    const char* name;
    int motors, escs, rotors, devices;
    std::vector<int> cells;
  };
  std::vector<Size> sizes = {{"1e4", 30, 6, 3, 3, {6, 12}}, {"1e6", 400, 12, 3, 6, {4, 6, 8, 12}}};
  if (quick) sizes.pop_back();
  if (only_1e6) sizes.erase(sizes.begin());
  for (const auto& z : sizes) {
    SynthOptions so;
    so.motors = z.motors;
    so.propellers = std::max(10, z.motors / 4);
    so.propellers_per_motor = 3;
    so.escs = z.escs;
    so.cell_counts = z.cells;
    so.seed = 2026;
    const Catalog cat = synthesize_catalog(so);
    const DesignSpec spec = synthetic_spec(z.rotors, z.devices);
    auto pb = bnb::Problem::build(spec, design_parameters(spec, PhysicsConstants{}, PriceRules{}), cat, "synthetic");
    if (!pb) {
      fmt::print(stderr, "{}\n", pb.error().to_string());
      return 1;
    }
    run_instance(fmt::format("synthetic {} (seed 2026), from 10 min", z.name), *pb, seeds, max_factor);
  }
  return 0;
}
