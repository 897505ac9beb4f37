// The library example of docs/library.md: a design job on a formulation, one key overridden,
// then the same built problem re-solved with another water mass.
#include <iostream>

#include <heliodrone/heliodrone.hpp>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  auto f = heliodrone::load_formulation(argv[1], {{"design.payload.water_g", "800"}});
  auto catalog = heliodrone::load_catalog(f->catalog_dir);
  auto job = heliodrone::jobs::DesignJob::create(*f, *catalog);
  std::cout << job->run({}).to_json()["objective"]["value"] << "\n";
  if (!job->set_parameter("design.payload.water_g", 1000)) return 1;  // re-solve without the catalogue
  std::cout << job->run({}).summary.design->label << "\n";
  return 0;
}
