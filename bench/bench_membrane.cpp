// Google Benchmark of the membrane's Voronoi areas (Cui et al. 2007, Fig. 3): uniform random
// points on the unrolled surface of a 90-degree wedge, R = 50 mm, H = 200 mm.
#include <benchmark/benchmark.h>

#include <numbers>
#include <random>

#include "dem/membrane/voronoi_areas.hpp"

namespace {

void BM_StripVoronoi(benchmark::State& st) {
  const double width = 0.05 * std::numbers::pi / 2, zb = 0.0, zt = 0.2;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> us(0, width), uz(zb, zt);
  std::vector<dem::membrane::StripPoint> pts(std::size_t(st.range(0)));
  for (auto& p : pts) p = {us(rng), uz(rng)};
  double worst = 0;
  for (auto _ : st) {
    const auto r = dem::membrane::strip_voronoi_areas(pts, width, zb, zt);
    worst = std::max(worst, r.coverage_error);
    benchmark::DoNotOptimize(r.total);
  }
  st.counters["points/s"] =
      benchmark::Counter(double(pts.size()), benchmark::Counter::kIsIterationInvariantRate);
  st.counters["coverage_error"] = worst;
}
BENCHMARK(BM_StripVoronoi)
    ->Arg(250)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(2000)
    ->Arg(4000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
