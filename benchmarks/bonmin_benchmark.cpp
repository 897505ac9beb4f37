// Bonmin (the peer baseline) beside branch-and-bound and enumeration: the thesis formulations and
// synthetic catalogues of about 10^3 and 10^4 combinations (Bonmin's one-hot model grows with the
// item count; larger sizes are left to bnb_benchmark). A program, not a timed test:
//
//   ninja -C build-<you> bonmin_benchmark && build-<you>/bonmin_benchmark
//        [--max-combinations N] [--bonmin-time-limit S] [--repeat K]
//
// Prints one markdown table: wall time (best of K runs for bnb and enumerate, one Bonmin run in
// its child process), nodes, NLP solves (leaf solves + node NLPs; Bonmin does not report its
// NLP count), status, objective, and each solver's time over Bonmin's.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <heliodrone/config.hpp>

#include "bnb/problem.hpp"
#include "bnb/solver.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "synth/synth.hpp"
#ifdef HELIODRONE_HAVE_BONMIN
#include "bonmin/bonmin_solver.hpp"
#endif

using namespace heliodrone;

namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Row {
  std::string solver;
  bnb::Summary summary;
  double seconds = 0;
};

Row run_bnb(const bnb::Problem& p, bnb::SolverKind kind, const std::string& nlp, int repeat) {
  bnb::SolverOptions o;
  o.solver = kind;
  o.nlp = nlp;
  Row r;
  r.solver = kind == bnb::SolverKind::kEnumerate ? "enumerate" : "bnb-" + nlp;
  r.seconds = INFINITY;
  for (int k = 0; k < repeat; ++k) {
    const double t0 = now_s();
    r.summary = bnb::solve(p, o);
    r.seconds = std::min(r.seconds, now_s() - t0);
  }
  return r;
}

std::optional<bnb::Problem> synthetic(int motors, std::vector<int> cells, int escs, std::vector<int> rotors,
                                      std::vector<int> devices, DesignObjective objective) {
  SynthOptions so;
  so.motors = motors;
  so.propellers = std::max(10, motors / 2);
  so.cell_counts = std::move(cells);
  so.escs = escs;
  so.seed = 2026;
  const Catalog catalog = synthesize_catalog(so);
  DesignSpec spec;
  spec.objective = objective;
  spec.rotors = std::move(rotors);
  spec.payload.devices = std::move(devices);
  spec.batteries.allow_extrapolation = true;  // as benchmarked before capacities were held to the packs
  if (objective == DesignObjective::kMinMass) {
    (void)spec.constraints.enable(Constraint::kMinFlightTime, 30);
  }
  auto p = bnb::Problem::build(spec, design_parameters(spec, PhysicsConstants{}, PriceRules{}), catalog, "synthetic");
  if (!p) return std::nullopt;
  return std::move(*p);
}

std::optional<bnb::Problem> from_formulation(const std::string& path) {
  auto f = load_formulation(path);
  if (!f) return std::nullopt;
  auto catalog = load_catalog(f->catalog_dir);
  if (!catalog) return std::nullopt;
  auto p = bnb::Problem::build(*f, *catalog);
  if (!p) return std::nullopt;
  return std::move(*p);
}

long arg_long(int argc, char** argv, const char* name, long fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return std::atol(argv[i + 1]);
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
#ifndef HELIODRONE_HAVE_BONMIN
  std::fprintf(stderr, "bonmin_benchmark: this build has no Bonmin\n");
  (void)argc, (void)argv;
  return 1;
#else
  const double max_combinations = static_cast<double>(arg_long(argc, argv, "--max-combinations", 20'000));
  const double time_limit_s = static_cast<double>(arg_long(argc, argv, "--bonmin-time-limit", 300));
  const int repeat = static_cast<int>(std::max(1L, arg_long(argc, argv, "--repeat", 3)));
  const std::string root = HELIODRONE_SOURCE_DIR;
  const auto T = DesignObjective::kMaxFlightTime;
  const auto M = DesignObjective::kMinMass;
  std::vector<std::pair<std::string, std::optional<bnb::Problem> > > cases;
  cases.emplace_back("thesis-reference", from_formulation(root + "/formulations/thesis-reference.toml"));
  cases.emplace_back("thesis-40min", from_formulation(root + "/formulations/thesis-40min.toml"));
  cases.emplace_back("synth 1e3 max-flight-time", synthetic(10, {6, 12}, 6, {4, 6, 8}, {1}, T));
  cases.emplace_back("synth 1e3 min-mass 30 min", synthetic(10, {6, 12}, 6, {4, 6, 8}, {1}, M));
  cases.emplace_back("synth 1e4 max-flight-time", synthetic(28, {6, 12}, 10, {4, 6, 8}, {1, 2}, T));
  cases.emplace_back("synth 1e4 min-mass 30 min", synthetic(28, {6, 12}, 10, {4, 6, 8}, {1, 2}, M));

  std::printf("| case | combinations | solver | status | objective | wall s | nodes | NLP solves | time / bonmin |\n");
  std::printf("|---|---:|---|---|---:|---:|---:|---:|---:|\n");
  for (const auto& [name, problem] : cases) {
    if (!problem) {
      std::fprintf(stderr, "%s: could not be built\n", name.c_str());
      continue;
    }
    const bnb::Problem& p = *problem;
    if (p.combinations() > max_combinations) continue;
    std::vector<Row> rows;
    rows.push_back(run_bnb(p, bnb::SolverKind::kBranchAndBound, "ipopt", repeat));
    rows.push_back(run_bnb(p, bnb::SolverKind::kBranchAndBound, "nlopt", repeat));
    rows.push_back(run_bnb(p, bnb::SolverKind::kEnumerate, "none", repeat));
    Row b;
    b.solver = "bonmin B-BB";
    bonmin::BonminOptions o;
    o.time_limit_s = time_limit_s;
    const double t0 = now_s();
    b.summary = bonmin::solve_with_bonmin(p, o);
    b.seconds = now_s() - t0;
    rows.push_back(b);
    for (const Row& r : rows) {
      const bnb::Summary& s = r.summary;
      std::printf("| %s | %.0f | %s | %s | %.9g | %.4g | %ld | %s | %.3g |\n", name.c_str(), p.combinations(),
                  r.solver.c_str(), bnb::to_string(s.status), s.objective, r.seconds, s.nodes,
                  &r == &rows.back() ? "-" : std::to_string(s.nlp_solves()).c_str(), r.seconds / b.seconds);
      std::fflush(stdout);
    }
    if (b.summary.message.find("abort") != std::string::npos)
      std::printf("|  |  | (bonmin: %s) |  |  |  |  |  |  |\n", b.summary.message.c_str());
  }
  return 0;
#endif
}
