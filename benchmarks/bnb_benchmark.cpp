// Branch-and-bound against enumeration, side by side: the thesis formulations on the shipped
// catalogue, and synthetic catalogues of about 10^3 ... 10^6 combinations (motor+propeller pairs
// x battery families x ESCs x rotor counts x device counts). Prints wall time, nodes, NLP solves
// (leaf solves + node NLPs) and the ratios. Not a test.
//
//   build-<you>/bnb_benchmark [--quick] [--model data|motor] [--source-dir DIR]
//
// --quick skips the 10^6 catalogue. --model flies the data (or motor) propulsion with the lipo
// battery and 20 W avionics: every leaf is then a certified leaf solve instead of a closed form,
// so the synthetic sizes stop at 10^5 (10^4 with --quick). Figures go to .notes/bench-bnb.md by
// hand.
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bnb/solver.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "synth/synth.hpp"

namespace {

using namespace heliodrone;

struct Row {
  std::string name;
  double combinations = 0;
  bnb::Summary enumerate, ipopt, nlopt;
};

void print_header() {
  fmt::print("{:<34} {:>9} | {:>9} {:>9} | {:>9} {:>6} {:>7} {:>9} | {:>9} {:>7} {:>9} | {:>8} {:>8} | agree\n",
             "instance", "combos", "enum s", "enum NLP", "bnb-ip s", "nodes", "NLPs", "NLP/enum", "bnb-nl s", "NLPs",
             "NLP/enum", "speedup", "NLP %");
}

void print_row(const Row& r) {
  const auto& e = r.enumerate;
  const auto& a = r.ipopt;
  const auto& b = r.nlopt;
  const double e_nlp = static_cast<double>(e.nlp_solves());
  const bool agree = e.status == a.status && e.status == b.status &&
                     (!e.best || (std::abs(a.objective - e.objective) <= 1e-6 * std::max(1.0, std::abs(e.objective)) &&
                                  std::abs(b.objective - e.objective) <= 1e-6 * std::max(1.0, std::abs(e.objective))));
  fmt::print(
      "{:<34} {:>9.0f} | {:>9.4f} {:>9} | {:>9.4f} {:>6} {:>7} {:>9.4f} | {:>9.4f} {:>7} {:>9.4f} | {:>8.1f} {:>7.3f}% "
      "| {}\n",
      r.name, r.combinations, e.seconds_total, e.nlp_solves(), a.seconds_total, a.nodes, a.nlp_solves(),
      a.nlp_solves() / std::max(1.0, e_nlp), b.seconds_total, b.nlp_solves(), b.nlp_solves() / std::max(1.0, e_nlp),
      e.seconds_total / std::max(1e-9, a.seconds_total), 100.0 * a.nlp_solves() / std::max(1.0, e_nlp),
      agree ? "yes" : "NO");
  std::fflush(stdout);
}

Row run(const std::string& name, const bnb::Problem& problem) {
  Row r;
  r.name = name;
  r.combinations = problem.combinations();
  bnb::SolverOptions o;
  o.solver = bnb::SolverKind::kEnumerate;
  o.nlp = "none";
  r.enumerate = bnb::solve(problem, o);
  o.solver = bnb::SolverKind::kBranchAndBound;
  o.nlp = "ipopt";
  r.ipopt = bnb::solve(problem, o);
  o.nlp = "nlopt";
  r.nlopt = bnb::solve(problem, o);
  return r;
}

// The models of --model (none: the thesis's).
std::optional<PropulsionKind> g_model;

DesignSpec synthetic_spec(DesignObjective objective, int rotor_counts, int device_counts) {
  DesignSpec d;
  if (g_model) {
    d.flight.propulsion = *g_model;
    d.flight.battery = BatteryKind::kLipo;
    d.flight.avionics_w = kDefaultAvionicsW;
  }
  d.objective = objective;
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
  if (objective != DesignObjective::kMaxFlightTime) {
    (void)d.constraints.enable(Constraint::kMinFlightTime, 30);
  }
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string source = HELIODRONE_SOURCE_DIR;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    if (std::strcmp(argv[i], "--source-dir") == 0 && i + 1 < argc) source = argv[++i];
    if (std::strcmp(argv[i], "--model") == 0 && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m != "data" && m != "motor") {
        fmt::print(stderr, "--model {}: must be data or motor\n", m);
        return 2;
      }
      g_model = m == "data" ? PropulsionKind::kData : PropulsionKind::kMotor;
    }
  }
  std::vector<Override> overrides;
  if (g_model) {
    overrides = {{"physics.propulsion", g_model == PropulsionKind::kData ? "\"data\"" : "\"motor\""},
                 {"design.batteries.model", "\"lipo\""}};
    fmt::print("models: propulsion {}, battery lipo, 20 W avionics, usable share 0.8\n",
               propulsion_model_name(*g_model));
  }
  print_header();
  for (const char* f : {"thesis-reference.toml", "thesis-40min.toml"}) {
    auto form = load_formulation(source + "/formulations/" + f, overrides);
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
    print_row(run(f, *pb));
  }
  struct Size {
    const char* name;
    int motors, escs, rotors, devices;
    std::vector<int> cells;
  };
  std::vector<Size> sizes = {
      {"1e3", 10, 4, 2, 2, {6, 12}},
      {"1e4", 30, 6, 3, 3, {6, 12}},
      {"1e5", 100, 8, 3, 6, {6, 12}},
      {"1e6", 400, 12, 3, 6, {4, 6, 8, 12}},
  };
  if (quick) sizes.pop_back();
  if (g_model) sizes.pop_back();
  for (const auto& s : sizes) {
    SynthOptions so;
    so.motors = s.motors;
    so.propellers = std::max(10, s.motors / 4);
    so.propellers_per_motor = 3;
    so.escs = s.escs;
    so.cell_counts = s.cells;
    so.seed = 2026;
    const Catalog cat = synthesize_catalog(so);
    for (auto obj : {DesignObjective::kMaxFlightTime, DesignObjective::kMinMass}) {
      PhysicsConstants physics;
      if (g_model) physics.depth_of_discharge = kDefaultLipoDepthOfDischarge;
      const DesignSpec spec = synthetic_spec(obj, s.rotors, s.devices);
      auto pb = bnb::Problem::build(spec, design_parameters(spec, physics, PriceRules{}), cat, "synthetic");
      if (!pb) {
        fmt::print(stderr, "{}\n", pb.error().to_string());
        return 1;
      }
      print_row(run(fmt::format("synth {} {}", s.name, to_string(obj)), *pb));
    }
  }
  return 0;
}
