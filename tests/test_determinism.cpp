// The same scene at 1, 2 and 4 threads, and repeated, gives bit-identical states.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <numeric>

#include "dem/simulation.hpp"
#include "test_support.hpp"

using namespace dem;

namespace {

// How a run_state run went.
struct RunStats {
  std::uint64_t fused = 0, rebuilds = 0, bounded = 0;
};

// What the kick does besides the kick (SimulationParams::bound_displacement,
// accumulate_rotation).
struct Kick {
  bool bound_displacement = true;
  bool accumulate_rotation = true;
};

// The fused step's settings: spheres per block (SimulationParams::fused_block), and the pair
// loop adding the reactions itself (otherwise the gather adds every reaction).
struct Fusion {
  std::ptrdiff_t block = 1024;
  bool add_reactions = false;
};

// `chunk` > 0: the 1500 steps as run(chunk) calls (each step's closing half kick fused into
// the next step's kick and drift, but the last of a call's); 0: as step() calls.
std::vector<double> run_state(int threads, std::uint64_t chunk = 1500, double damping = 0.0,
                              std::vector<double> weights = {}, Fusion fusion = {},
                              RunStats* stats = nullptr, Kick kick = {}) {
  omp_set_num_threads(threads);
  Simulation s;
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  s.materials.set_default(0.3, 0.6);
  dem::test::add_random_cloud(s, m, 10, 10, 10, 0.0015, 0.003, 0.5, 7);
  const Vec3 L = Vec3(10, 10, 10) * 2 * 0.003 * 1.02;
  dem::test::add_box_walls(s, m, L);
  s.walls.back().velocity = Vec3(0, 0, -0.05);  // the top wall compresses the cloud
  s.params.dt = 2e-6;
  s.params.skin = 0.0003;
  s.params.gravity = Vec3(0, 0, -9.81);
  s.params.min_particles_per_thread = 1;  // use every thread even on this small scene
  s.params.thread_weights = weights;
  s.params.local_damping = damping;
  s.params.global_damping = 10 * damping;
  s.params.fused_block = fusion.block;
  s.params.add_reactions_from_spheres = fusion.add_reactions ? 0 : std::size_t(1) << 40;
  s.params.bound_displacement = kick.bound_displacement;
  s.params.accumulate_rotation = kick.accumulate_rotation;
  if (chunk == 0)
    for (int k = 0; k < 1500; ++k) s.step();
  else
    for (std::uint64_t k = 0; k < 1500; k += chunk) s.run(std::min<std::uint64_t>(chunk, 1500 - k));
  if (!weights.empty()) {  // the split asked for is the one the run used
    const std::vector<double> split = s.thread_split();
    EXPECT_EQ(split.size(), weights.size());
    const double sum = std::accumulate(weights.begin(), weights.end(), 0.0);
    for (std::size_t t = 0; t < split.size() && t < weights.size(); ++t)
      EXPECT_NEAR(split[t], weights[t] / sum, 0.01) << "thread " << t;
  }
  EXPECT_EQ(s.pair_loop_adds_reactions(), fusion.add_reactions);
  if (stats) *stats = RunStats{s.fused_steps(), s.counters().rebuilds, s.bounded_steps()};
  const auto& p = s.particles();
  std::vector<double> out;
  for (const auto* a :
       {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.rotx, &p.roty, &p.rotz})
    out.insert(out.end(), a->begin(), a->begin() + p.n_real);
  for (const auto* a : {&s.pairs().sx, &s.pairs().sy, &s.pairs().sz})
    out.insert(out.end(), a->begin(), a->end());
  for (const auto& w : s.walls)
    for (int d = 0; d < 3; ++d) out.push_back(w.force[d]);
  omp_set_num_threads(omp_get_num_procs());
  return out;
}

}  // namespace

TEST(Determinism, BitIdenticalAcrossThreadCounts) {
  const auto one = run_state(1);
  for (int t : {2, 4, 1}) {
    const auto other = run_state(t);
    ASSERT_EQ(one.size(), other.size()) << t << " threads";
    EXPECT_EQ(std::memcmp(one.data(), other.data(), one.size() * sizeof(double)), 0)
        << t << " threads";
  }
}

// Simulation::run defers each closing half kick into the next step's opening kick: the same
// operations in the same order, so the same bits as step() by step(), with and without
// local and global damping, in any chunking and at any thread count.
TEST(Determinism, RunFusingTheKicksEqualsStepByStep) {
  for (double damping : {0.0, 0.3}) {
    const auto ref = run_state(1, 0, damping);
    for (auto [threads, chunk] : {std::pair{1, 1500}, {1, 7}, {2, 64}, {2, 0}}) {
      const auto other = run_state(threads, std::uint64_t(chunk), damping);
      ASSERT_EQ(ref.size(), other.size());
      EXPECT_EQ(std::memcmp(ref.data(), other.data(), ref.size() * sizeof(double)), 0)
          << threads << " threads, chunks of " << chunk << ", damping " << damping;
    }
  }
}

// The fused step (kick, drift and pair loop block by block, on the steps that cannot need a
// rebuild) gives the bits of the separate passes, with the reactions added by the gather or
// by the pair loop, in blocks of one sphere, a few and many, with and without damping. The
// cloud falls and is compressed: the lists are rebuilt often, so fusion_safe() must tell the
// steps apart, and a step it let through that then needed a rebuild would throw.
TEST(Determinism, FusedStepsGiveTheBitsOfSeparatePasses) {
  for (double damping : {0.0, 0.3})
    for (bool add : {false, true}) {
      RunStats separate, fused;
      const auto ref = run_state(1, 1500, damping, {}, Fusion{0, add}, &separate);
      EXPECT_EQ(separate.fused, 0u);
      EXPECT_GE(separate.rebuilds, 10u) << "the scene should rebuild often";
      for (std::ptrdiff_t block : {1, 7, 1024}) {
        const auto other = run_state(1, 1500, damping, {}, Fusion{block, add}, &fused);
        ASSERT_EQ(ref.size(), other.size());
        EXPECT_EQ(std::memcmp(ref.data(), other.data(), ref.size() * sizeof(double)), 0)
            << "blocks of " << block << ", damping " << damping << ", pair loop adds " << add;
        EXPECT_EQ(fused.rebuilds, separate.rebuilds);
        // Every step but the first of the call, those with a rebuild and those next to one
        // is fused.
        EXPECT_GT(fused.fused, 1500 - 1 - 4 * separate.rebuilds) << "blocks of " << block;
        EXPECT_LT(fused.fused, 1500 - separate.rebuilds);
      }
    }
}

// The results do not depend on where the threads' shares end: a lopsided split, each way,
// and the measured split (balance_threads, the default) give the bits of one thread.
TEST(Determinism, AnySplitOfTheSpheresGivesTheSameBits) {
  const auto one = run_state(1);
  for (const std::vector<double>& w : {std::vector<double>{0.8, 0.2}, {0.15, 0.85}}) {
    const auto other = run_state(2, 64, 0.0, w);
    ASSERT_EQ(one.size(), other.size());
    EXPECT_EQ(std::memcmp(one.data(), other.data(), one.size() * sizeof(double)), 0)
        << "weights " << w[0] << " / " << w[1];
  }
  const auto three = run_state(3, 64, 0.0, {0.5, 0.1, 0.4});
  EXPECT_EQ(std::memcmp(one.data(), three.data(), one.size() * sizeof(double)), 0);
}

// The skin check by a bound on the largest displacement (the kicks read no x0 until the bound
// could call for a rebuild) rebuilds on the same steps as measuring every step: the same
// bits, fused or not, with damping, at one and two threads. The cloud falls and is
// compressed, so the lists are rebuilt often and the bound must hand over to the measurement
// before each rebuild.
TEST(Determinism, BoundedSkinCheckRebuildsOnTheSameSteps) {
  for (double damping : {0.0, 0.3})
    for (auto [threads, block] : {std::pair{1, 1024}, {1, 0}, {2, 1024}}) {
      RunStats measured, bounded;
      const Fusion fusion{block, true};
      const auto ref = run_state(threads, 64, damping, {}, fusion, &measured, Kick{false, true});
      const auto other = run_state(threads, 64, damping, {}, fusion, &bounded, Kick{true, true});
      ASSERT_EQ(ref.size(), other.size());
      EXPECT_EQ(std::memcmp(ref.data(), other.data(), ref.size() * sizeof(double)), 0)
          << threads << " threads, blocks of " << block << ", damping " << damping;
      EXPECT_EQ(bounded.rebuilds, measured.rebuilds);
      EXPECT_GE(measured.rebuilds, 10u) << "the scene should rebuild often";
      EXPECT_EQ(measured.bounded, 0u);
      // Most steps between two rebuilds are within the bound.
      EXPECT_GT(bounded.bounded, 1500 / 4) << threads << " threads, damping " << damping;
    }
}

// Without the accumulated rotation (a scene without dumps) the dynamics are the same bits;
// only the rotation is left at zero.
TEST(Determinism, RotationLeftOutChangesNothingElse) {
  const auto with = run_state(1, 64, 0.3, {}, Fusion{1024, true}, nullptr, Kick{true, true});
  const auto without = run_state(1, 64, 0.3, {}, Fusion{1024, true}, nullptr, Kick{true, false});
  ASSERT_EQ(with.size(), without.size());
  // Layout of run_state's vector: 12 particle arrays of n, then the springs and wall forces.
  const std::size_t n = 1000, rot = 9 * n;
  bool spun = false;
  for (std::size_t k = 0; k < with.size(); ++k) {
    if (k >= rot && k < rot + 3 * n) {
      EXPECT_EQ(without[k], 0.0) << "rotation entry " << k - rot;
      spun = spun || with[k] != 0.0;
    } else {
      ASSERT_EQ(std::memcmp(&with[k], &without[k], sizeof(double)), 0) << "entry " << k;
    }
  }
  EXPECT_TRUE(spun) << "the spheres should have turned";
}
