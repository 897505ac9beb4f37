// The sensitivity report's cost, side by side with what it is built on: for thesis-40min, for
// thesis-40min under the default physics for new formulations (data propulsion, lipo battery: the
// certified leaf's continuous problem) and for the default formulation's final drone
// (thesis-heliostat-cleaning), the plain job (the design job with its explanations; the coupled
// loop) against the whole sensitivity report (JSON only, and with the plots' curves and the files
// written through gnuplot), and `heliodrone sensitivity` as a fresh process. Also the re-solves
// the ranging spent against what a grid at the same tolerance over the same window would need.
// Target: the whole report in under 1 s for both. Not a test.
//
//   build-<you>/sensitivity_benchmark [--repeat N] [--source-dir DIR]
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/design_job.hpp"
#include "jobs/sensitivity_job.hpp"

namespace {

using namespace heliodrone;
using Clock = std::chrono::steady_clock;

struct Timing {
  double best = 1e300, median = 0;
};

Timing time_it(int repeat, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return {t.front(), t[t.size() / 2]};
}

void row(const std::string& what, const Timing& t, double baseline) {
  fmt::print("  {:<52} best {:>8.4f} s  median {:>8.4f} s  {:>7.1f}x the baseline\n", what, t.best, t.median,
             t.median / std::max(1e-9, baseline));
}

}  // namespace

int main(int argc, char** argv) {
  std::string source = HELIODRONE_SOURCE_DIR;
  int repeat = 5;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    if (!std::strcmp(argv[i], "--source-dir") && i + 1 < argc) source = argv[++i];
  }
  const std::string binary = (std::filesystem::path(argv[0]).parent_path() / "heliodrone").string();
  const auto out_dir = std::filesystem::temp_directory_path() / "heliodrone-sensitivity-benchmark";
  struct Case {
    const char* name;
    std::vector<Override> overrides;
    const char* sets;  // the same overrides on the command line
  };
  const std::vector<Case> cases = {
      {"thesis-40min.toml", {}, ""},
      {"thesis-40min.toml",
       {{"physics.propulsion", "\"data\""}, {"design.batteries.model", "\"lipo\""}},
       " --set physics.propulsion=data --set design.batteries.model=lipo"},
      {"thesis-heliostat-cleaning.toml", {}, ""},
  };
  for (const auto& c : cases) {
    const char* name = c.name;
    const std::string file = source + "/formulations/" + name;
    auto f = load_formulation(file, c.overrides);
    if (!f) {
      fmt::print("{}: {}\n", name, f.error().to_string());
      return 1;
    }
    auto catalog = load_catalog(f->catalog_dir);
    if (!catalog) {
      fmt::print("{}: {}\n", name, catalog.error().to_string());
      return 1;
    }
    fmt::print("{}{} ({} repeats in one process)\n", name, c.sets, repeat);
    Timing base;
    if (f->field) {
      jobs::CoupledJobOptions co;
      co.joint = false;
      base = time_it(repeat, [&] { (void)jobs::run_coupled(*f, &*catalog, co); });
      row("baseline: the coupled loop (no joint search)", base, base.median);
    } else {
      base = time_it(repeat, [&] {
        auto job = jobs::DesignJob::create(*f, *catalog);
        (void)job->run({});
      });
      row("baseline: the design job (build, solve, explanations)", base, base.median);
    }
    jobs::SensitivityJobOptions so;
    std::optional<jobs::SensitivityJobResult> last;
    const Timing json = time_it(repeat, [&] { last = *jobs::run_sensitivity(*f, *catalog, so); });
    row("sensitivity report (JSON, every default parameter)", json, base.median);
    so.curves = true;
    const Timing with_plots = time_it(repeat, [&] {
      auto r = jobs::run_sensitivity(*f, *catalog, so);
      std::filesystem::remove_all(out_dir);
      auto w = r->write_outputs(out_dir.string());
      if (!w) fmt::print("  write_outputs: {}\n", w.error().to_string());
    });
    row("the same with curves, sensitivity.json and the plots", with_plots, base.median);
    const std::string cmd =
        fmt::format("'{}' sensitivity '{}'{} --out '{}' > /dev/null", binary, file, c.sets, out_dir.string());
    const Timing process = time_it(std::min(repeat, 3), [&] {
      std::filesystem::remove_all(out_dir);
      if (std::system(cmd.c_str()) != 0) fmt::print("  {} failed\n", cmd);
    });
    row("`heliodrone sensitivity --out` (a fresh process)", process, base.median);
    // Ranging: re-solves spent against a grid at the same tolerance over the same window.
    const auto& rep = last->report;
    double grid = 0;
    int spent = 0;
    for (const auto& p : rep.parameters) {
      const double window = 2 * 10 * p.scale;  // ranging's default search window, p0 +- 10 scale
      grid += window / std::max(1e-300, p.range.tolerance);
      spent += p.range.solves;
    }
    fmt::print(
        "  ranging: {} parameters, {} re-solves ({:.1f} per end); a grid at the same tolerance: {:.2g} "
        "re-solves ({:.1g}x)\n",
        rep.parameters.size(), spent, spent / (2.0 * std::max<std::size_t>(1, rep.parameters.size())), grid,
        grid / std::max(1, spent));
    fmt::print("  report total: {} re-solves\n", rep.resolves);
  }
  std::filesystem::remove_all(out_dir);
  return 0;
}
