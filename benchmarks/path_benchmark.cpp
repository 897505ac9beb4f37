// Flight-path simulation speed: Heliopod fields of 10 000 and 100 000 heliostats, 4 devices per
// drone, every visiting order tried and the best one simulated with its full timeline (what
// `heliodrone path` does). Targets: under 1 s and under 10 s. Results: .notes/bench-path.md.
#include <benchmark/benchmark.h>

#include "field/field.hpp"
#include "fieldsim/path_model.hpp"

namespace {

heliodrone::Field make_field(int heliostats) {
  heliodrone::HeliopodParams p;
  p.heliostats = heliostats;
  p.pods_per_row = heliostats >= 100000 ? 120 : 40;  // a roughly square field
  p.first_row_distance_m = 60;
  p.far_from_m = 75;
  p.pod_gap_m = 3.0;
  return heliodrone::generate_heliopod_field(p);
}

void BM_BestPath(benchmark::State& state) {
  const auto field = make_field(static_cast<int>(state.range(0)));
  heliodrone::PathParams params;
  params.devices = 4;
  params.record_timeline = state.range(1) != 0;
  std::size_t events = 0;
  for (auto _ : state) {
    auto r = heliodrone::simulate_best_path(field, params);
    benchmark::DoNotOptimize(r.total_s);
    events = r.timeline.size();
  }
  state.counters["events"] = static_cast<double>(events);
  state.counters["heliostats"] = static_cast<double>(field.heliostats.size());
}
BENCHMARK(BM_BestPath)
    ->Args({10000, 1})
    ->Args({10000, 0})
    ->Args({100000, 1})
    ->Args({100000, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_OneOrder(benchmark::State& state) {
  const auto field = make_field(static_cast<int>(state.range(0)));
  heliodrone::PathParams params;
  params.record_timeline = false;
  const auto order = static_cast<heliodrone::VisitOrder>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(heliodrone::simulate_path(field, params, order).total_s);
  state.SetLabel(heliodrone::to_string(order));
}
BENCHMARK(BM_OneOrder)
    ->Args({100000, static_cast<int>(heliodrone::VisitOrder::kRowByRow)})
    ->Args({100000, static_cast<int>(heliodrone::VisitOrder::kZigZag)})
    ->Args({100000, static_cast<int>(heliodrone::VisitOrder::kOptimised)})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ImportedLikeField(benchmark::State& state) {
  // No pods: every heliostat is its own node for the optimised order (the real-plant case).
  heliodrone::RadialStaggerParams p;
  p.heliostats = static_cast<int>(state.range(0));
  p.heliostat_width_m = 10;
  p.heliostat_height_m = 10;
  p.mirror_area_m2 = 2.23;
  p.min_radius_m = 100;
  const auto field = heliodrone::generate_radial_stagger_field(p);
  heliodrone::PathParams params;
  params.record_timeline = false;
  for (auto _ : state) benchmark::DoNotOptimize(heliodrone::simulate_best_path(field, params).total_s);
}
BENCHMARK(BM_ImportedLikeField)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
