// Google Benchmark cases for the neighbour build and the contact-force kernel, on the peer
// packing of ../shared/bench (4,000 steel spheres, six walls).
#include <benchmark/benchmark.h>
#include <omp.h>

#include "dem/scene/scene.hpp"

namespace {

std::unique_ptr<dem::scene::Scene> peer_scene(int threads) {
  omp_set_num_threads(threads);
  auto sc = dem::scene::load_scene(std::string(DEM_SOURCE_DIR) + "/scenes/bench/peer-4k.toml");
  sc->sim.initialise();
  sc->sim.run(200);  // settle the history so the kernel sees sticking and sliding contacts
  return sc;
}

void BM_NeighbourBuild(benchmark::State& st) {
  auto sc = peer_scene(int(st.range(0)));
  for (auto _ : st) sc->sim.rebuild();
  st.counters["particles/s"] = benchmark::Counter(double(sc->sim.particles().size()),
                                                  benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_NeighbourBuild)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ContactForces(benchmark::State& st) {
  auto sc = peer_scene(int(st.range(0)));
  for (auto _ : st) sc->sim.compute_forces();
  st.counters["pairs/s"] = benchmark::Counter(double(sc->sim.pairs().size()),
                                              benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ContactForces)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

// Each phase of a step on its own, to see how it scales with threads.
void BM_Phase(benchmark::State& st) {
  auto sc = peer_scene(int(st.range(0)));
  const auto ph = static_cast<dem::Phase>(st.range(1));
  for (auto _ : st) sc->sim.run_phase(ph);
  st.SetLabel(std::string(dem::phase_name(ph)));
}
BENCHMARK(BM_Phase)
    ->ArgsProduct({{1, 2},
                   {int(dem::Phase::Contact), int(dem::Phase::Walls), int(dem::Phase::Gather),
                    int(dem::Phase::Integrate)}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void BM_FullStep(benchmark::State& st) {
  auto sc = peer_scene(int(st.range(0)));
  for (auto _ : st) sc->sim.step();
  st.counters["particle-steps/s"] = benchmark::Counter(
      double(sc->sim.particles().size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_FullStep)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

namespace {
// The pair kernel after the half kick (mode 1), the gather (2) or both (3): in isolation it
// scales with threads, after a phase that writes the particle arrays it does not
// (docs/performance.md, "Why 2 threads do not help yet").
void BM_Pairs(benchmark::State& st) {
  auto sc = peer_scene(int(st.range(0)));
  const int mode = int(st.range(1));
  for (auto _ : st) {
    if (mode & 1) sc->sim.run_phase(dem::Phase::Integrate);
    if (mode & 2) sc->sim.run_phase(dem::Phase::Gather);
    sc->sim.run_phase(dem::Phase::Contact);
  }
}
BENCHMARK(BM_Pairs)
    ->ArgsProduct({{1, 2}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
}  // namespace
namespace {
// The pair kernel instance per feature set on the same packing (1 thread): the cost of what a
// scene does not need (issue "Fast and accurate", §3). Arg: friction*4 + rotation*2 + damping.
void BM_KernelVariant(benchmark::State& st) {
  auto sc = peer_scene(1);
  const int k = int(st.range(0));
  sc->sim.force_features(dem::KernelFeatures{(k & 4) != 0, (k & 2) != 0, (k & 1) != 0});
  for (auto _ : st) sc->sim.run_phase(dem::Phase::Contact);
  st.SetLabel(std::string((k & 4) ? "friction " : "frictionless ") +
              ((k & 2) ? "rotation " : "no-rotation ") + ((k & 1) ? "damping" : "no-damping"));
  st.counters["pairs/s"] = benchmark::Counter(double(sc->sim.pairs().size()),
                                              benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_KernelVariant)
    ->Arg(7)
    ->Arg(6)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
}  // namespace

BENCHMARK_MAIN();
