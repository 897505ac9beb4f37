// `heliodrone catalog synth` and `heliodrone catalog check`: make a synthetic catalogue, or load
// a catalogue folder strictly and print what it holds.
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "catalog/catalog_io.hpp"
#include "cli/command.hpp"
#include "core/output_files.hpp"
#include "synth/synth.hpp"

namespace heliodrone::cli {
namespace {

void print_counts(const Catalog& c) {
  std::size_t points = 0;
  for (const auto& k : c.combinations) points += k.points.size();
  std::cout << fmt::format(
      "motors {}\npropellers {}\ncombinations {}\ncombination_points {}\nbatteries {}\n"
      "escs {}\n",
      c.motors.size(), c.propellers.size(), c.combinations.size(), points, c.batteries.size(), c.escs.size());
  for (const auto& f : c.battery_families()) {
    std::cout << fmt::format("battery family {}: mass_g = {:.1f} + {:.4f} capacity_mAh ({}-{} mAh)\n", f.name,
                             f.intercept_g, f.slope_g_per_mAh, f.min_capacity_mAh, f.max_capacity_mAh);
  }
}

struct Args {
  SynthOptions synth;
  std::string out;
  std::string check_dir;
};

CommandRegistration reg(50, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<Args>();
  CLI::App* cat = app.add_subcommand("catalog", "Make a synthetic component catalogue or check a catalogue folder");
  cat->require_subcommand(1);

  CLI::App* synth = cat->add_subcommand(
      "synth",
      "Write a synthetic but physically plausible catalogue (same CSV format as catalog/) for scaling\n"
      "tests and benchmarks. Same seed, same files. Combinations = motors x propellers-per-motor;\n"
      "design combinations = combinations x cell counts (battery families) x ESCs x rotor counts x devices.");
  synth->add_option("--motors", args->synth.motors, "Number of motors (>= 1)")->capture_default_str();
  synth->add_option("--propellers", args->synth.propellers, "Number of propellers, 10-36 in (>= 1)")
      ->capture_default_str();
  synth
      ->add_option("--propellers-per-motor", args->synth.propellers_per_motor,
                   "Propellers each motor is tested with: the ones nearest its design size (>= 1)")
      ->capture_default_str();
  synth->add_option("--seed", args->synth.seed, "Random seed (any 64-bit unsigned integer)")->capture_default_str();
  synth->add_option("--cells", args->synth.cell_counts, "LiPo cell counts, one battery family each (e.g. --cells 6 12)")
      ->capture_default_str();
  synth->add_option("--packs", args->synth.packs_per_family, "Battery packs per cell count, distinct capacities (>= 2)")
      ->capture_default_str();
  synth->add_option("--escs", args->synth.escs, "Number of ESCs, about half of them high-voltage (>= 1)")
      ->capture_default_str();
  synth->add_option("--out", args->out, "Folder to write motors.csv ... escs.csv into (created if missing)")
      ->required();

  CLI::App* check = cat->add_subcommand(
      "check",
      "Load a catalogue folder with every rule of the loader and print its counts; exit status 2 and\n"
      "file:line:column: field: message on the first bad value, 1 when a file cannot be read");
  check->add_option("DIR", args->check_dir, "Catalogue folder (holding motors.csv ... escs.csv)")->required();

  return [args, synth, check]() -> int {
    if (synth->parsed()) {
      if (auto bad = args->synth.validate(); !bad.empty()) {
        std::cerr << "heliodrone: catalog synth: " << bad << "\n";
        return kExitBadInput;
      }
      // The six files are reserved first (a folder that cannot be written is refused now) and
      // appear together at the end, or not at all (an interrupt leaves nothing).
      OutputFiles out;
      stage_catalog(args->out, out);
      Catalog c = synthesize_catalog(args->synth);
      auto valid = validate_catalog(std::move(c));
      if (!valid) {  // a bug in the generator, not the user's input
        std::cerr << "heliodrone: internal error: synthetic catalogue breaks a rule: " << valid.error().to_string()
                  << "\n";
        return kExitFailure;
      }
      write_catalog(*valid, args->out, out);
      out.commit();
      std::cout << "wrote " << args->out << "\n";
      print_counts(*valid);
      return kExitOk;
    }
    if (check->parsed()) {
      auto c = load_catalog(args->check_dir);
      if (!c) throw HeliodroneError(c.error());  // main maps it: 2 bad content, 1 unreadable
      print_counts(*c);
      return kExitOk;
    }
    return kExitBadInput;
  };
});

}  // namespace
}  // namespace heliodrone::cli
