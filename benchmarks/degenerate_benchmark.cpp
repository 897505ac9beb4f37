// Degenerate fields: the optimised visiting order, and the whole best-order run, on
// fields whose shape broke the old nearest-neighbour grid (sized from the bounding box's area:
// 0 for a line) against a square field of as many heliostats, side by side in the same run.
// Each benchmark reports `x_square`, its time over the square field's: the target is that it is
// bounded (a few times at most) whatever the shape. Figures: benchmarks/README.md.
//
//   build/degenerate_benchmark --benchmark_min_time=0.2
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>

#include <benchmark/benchmark.h>

#include "field/field.hpp"
#include "fieldsim/path_model.hpp"

namespace {

using heliodrone::Field;

enum Shape { kSquare, kLineNorth, kLineThroughTower, kOne, kPodsInALine, kFarClusters, kRing };

const char* name(Shape s) {
  switch (s) {
    case kSquare:
      return "square (baseline)";
    case kLineNorth:
      return "line due north";
    case kLineThroughTower:
      return "line through the tower";
    case kOne:
      return "one heliostat";
    case kPodsInALine:
      return "heliopod, 1 per pod, 1 pod per row";
    case kFarClusters:
      return "4 clusters 22 km apart";
    case kRing:
      return "ring round the tower";
  }
  return "?";
}

Field field_of(const std::vector<heliodrone::Point2>& pts) {
  Field f;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    heliodrone::Heliostat h;
    h.id = std::to_string(i + 1);
    h.x_m = pts[i].x_m;
    h.y_m = pts[i].y_m;
    f.heliostats.push_back(h);
  }
  heliodrone::assign_rows_by_bands(f);
  return f;
}

Field make(Shape s, int n) {
  std::vector<heliodrone::Point2> pts;
  switch (s) {
    case kSquare: {
      const int side = static_cast<int>(std::ceil(std::sqrt(n)));
      for (int i = 0; i < n; ++i) pts.push_back({(i % side - side / 2) * 5.0, 50 + (i / side) * 5.0});
      break;
    }
    case kLineNorth:
      for (int i = 0; i < n; ++i) pts.push_back({0, 50 + 5.0 * i});
      break;
    case kLineThroughTower:
      for (int i = 0; i < n; ++i) {
        const int k = i - n / 2 + (i >= n / 2 ? 1 : 0);  // no heliostat on the tower
        pts.push_back({3.0 * k, 4.0 * k});
      }
      break;
    case kOne:
      pts.push_back({0, 50});
      break;
    case kPodsInALine: {
      heliodrone::HeliopodParams p;
      p.heliostats = n;
      p.heliostats_per_pod = 1;
      p.pods_per_row = 1;
      return heliodrone::generate_heliopod_field(p);
    }
    case kFarClusters: {
      const int per = std::max(1, n / 4), side = static_cast<int>(std::ceil(std::sqrt(per)));
      for (int c = 0; c < 4 && static_cast<int>(pts.size()) < n; ++c) {
        for (int i = 0; i < per && static_cast<int>(pts.size()) < n; ++i) {
          pts.push_back({c * 2e4 + (i % side) * 5.0, c * 1e4 + (i / side) * 5.0});
        }
      }
      break;
    }
    case kRing: {
      const double r = std::max(50.0, 5.0 * n / (2 * std::numbers::pi));  // 5 m apart, all equidistant from the tower
      for (int i = 0; i < n; ++i) {
        const double a = 2 * std::numbers::pi * i / n;
        pts.push_back({r * std::sin(a), r * std::cos(a)});
      }
      break;
    }
  }
  return field_of(pts);
}

// Seconds per call of f, the median of a few runs (the baseline for x_square).
template <class F>
double seconds_per_call(F&& f) {
  f();  // warm caches and the allocator first
  std::vector<double> t;
  for (int rep = 0; rep < 5; ++rep) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::nth_element(t.begin(), t.begin() + 2, t.end());
  return t[2];
}

template <class F>
void run(benchmark::State& state, const Field& field, const Field& square, F&& work) {
  const double baseline = seconds_per_call([&] { work(square); });
  const auto a = std::chrono::steady_clock::now();
  for (auto _ : state) work(field);
  const double per = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count() /
                     static_cast<double>(state.iterations());
  state.counters["x_square"] = per / baseline;
  state.counters["heliostats"] = static_cast<double>(field.heliostats.size());
}

void BM_OptimisedOrder(benchmark::State& state) {
  const auto shape = static_cast<Shape>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  const Field field = make(shape, n), square = make(kSquare, n);
  state.SetLabel(name(shape));
  run(state, field, square, [](const Field& f) {
    benchmark::DoNotOptimize(heliodrone::visiting_order(f, heliodrone::VisitOrder::kOptimised, f.tower));
  });
}

void BM_BestPath(benchmark::State& state) {
  const auto shape = static_cast<Shape>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  const Field field = make(shape, n), square = make(kSquare, n);
  state.SetLabel(name(shape));
  heliodrone::PathParams params;
  params.record_timeline = false;
  // A line of 10^4 pods is 70 km long: days of flight, more than 1440 cycles a day of 40 min
  // (infeasible). The longest budget keeps the cycle count a plan; the work is the same.
  params.energy = heliodrone::EnergyModel::from_flight_time(10000);
  run(state, field, square,
      [&](const Field& f) { benchmark::DoNotOptimize(heliodrone::simulate_best_path(f, params).total_s); });
}

void shapes(benchmark::internal::Benchmark* b) {
  for (int n : {540, 10000}) {
    for (Shape s : {kSquare, kLineNorth, kLineThroughTower, kPodsInALine, kFarClusters, kRing}) b->Args({s, n});
  }
  b->Args({kOne, 1});
}

BENCHMARK(BM_OptimisedOrder)->Apply(shapes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BestPath)->Apply(shapes)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
