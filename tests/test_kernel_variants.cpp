// Every kernel instance chosen for a scene gives the same results as the general kernel
// (friction, rotation, damping all on) on the scenes it serves: bit for bit.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <memory>
#include <stdexcept>

#include "dem/boundaries/periodic_wedge.hpp"
#include "dem/simulation.hpp"
#include "test_support.hpp"

using namespace dem;

namespace {

// n^3 spheres of radii in [rmin, rmax] in a box whose top wall moves down.
void boxed_cloud(Simulation& s, double mu, double e, int n, double rmin, double rmax,
                 unsigned seed) {
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  s.materials.set_default(mu, e);
  dem::test::add_random_cloud(s, m, n, n, n, rmin, rmax, 0.3, seed, 0.99);
  dem::test::add_box_walls(s, m, Vec3(n, n, n) * 2 * rmax * 0.99);
  s.walls.back().velocity = Vec3(0, 0, -0.02);
  s.params.dt = 2e-6;
  s.params.skin = 3e-4;
}

// The spheres' state and the walls' forces, as bits.
std::vector<double> state_and_wall_bits(Simulation& s) {
  auto out = dem::test::state_bits(s.particles());
  for (const auto& w : s.walls)
    for (int d = 0; d < 3; ++d) out.push_back(w.force[d]);
  return out;
}

std::vector<double> run(double mu, double e, bool force_general, KernelFeatures* chosen) {
  Simulation s;
  boxed_cloud(s, mu, e, 8, 0.002, 0.003, 21);
  if (force_general) s.force_features(KernelFeatures{true, true, true});
  s.initialise();
  if (chosen) *chosen = s.features();
  s.run(800);
  return state_and_wall_bits(s);
}

}  // namespace

TEST(KernelVariants, EachSpecialisationMatchesTheGeneralKernel) {
  struct Case {
    double mu, e;
    KernelFeatures expect;
  };
  for (const Case& c : {Case{0.0, 1.0, {false, false, false}}, Case{0.0, 0.5, {false, false, true}},
                        Case{0.3, 1.0, {true, true, false}}, Case{0.3, 0.5, {true, true, true}}}) {
    KernelFeatures chosen;
    const auto special = run(c.mu, c.e, false, &chosen);
    EXPECT_TRUE(chosen == c.expect) << "mu " << c.mu << " e " << c.e;
    const auto general = run(c.mu, c.e, true, nullptr);
    ASSERT_EQ(special.size(), general.size());
    EXPECT_EQ(std::memcmp(special.data(), general.data(), special.size() * sizeof(double)), 0)
        << "mu " << c.mu << " e " << c.e;
  }
}

namespace {

std::vector<double> run_uniform(bool allow, double r_other, bool* used) {
  Simulation s;
  boxed_cloud(s, 0.3, 0.5, 8, 0.0025, 0.0025, 21);
  s.particles().radius[100] = r_other;  // before initialise: the masses follow
  s.params.uniform_spheres_kernel = allow;
  s.initialise();
  s.run(800);
  *used = s.uniform_spheres().on;
  return dem::test::state_bits(s.particles());
}

}  // namespace

// The pair loop with one radius and mass as loop constants (monodisperse scenes) gives the
// bits of the per-pair reads; it is used only when every sphere has them.
TEST(KernelVariants, UniformSpheresKernelMatchesThePerPairOne) {
  bool used = false;
  const auto fast = run_uniform(true, 0.0025, &used);
  EXPECT_TRUE(used);
  const auto general = run_uniform(false, 0.0025, &used);
  EXPECT_FALSE(used);
  ASSERT_EQ(fast.size(), general.size());
  EXPECT_EQ(std::memcmp(fast.data(), general.data(), fast.size() * sizeof(double)), 0);
  // One sphere of another size: the per-pair kernel.
  run_uniform(true, 0.0024, &used);
  EXPECT_FALSE(used);
}

// A change of radii (scale_radii, as the specimen generator grows its spheres) is seen at
// the rebuild it asks for: the loop's constants follow it.
TEST(KernelVariants, UniformSpheresFollowAChangeOfRadii) {
  Simulation s;
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  s.materials.set_default(0.3, 0.5);
  dem::test::add_random_cloud(s, m, 6, 6, 6, 0.0025, 0.0025, 0.1, 5, 1.1);
  s.params.dt = 2e-6;
  s.params.skin = 3e-4;
  s.initialise();
  s.run(10);
  ASSERT_TRUE(s.uniform_spheres().on);
  EXPECT_EQ(s.uniform_spheres().radius, 0.0025);
  s.scale_radii(1.05);
  s.run(1);
  ASSERT_TRUE(s.uniform_spheres().on);
  EXPECT_EQ(s.uniform_spheres().radius, s.particles().radius[0]);
  EXPECT_EQ(s.uniform_spheres().inv_mass, s.particles().inv_mass[0]);
  EXPECT_NE(s.uniform_spheres().radius, 0.0025);
}

// Prefetching the pair loop's far j is a hint: the same bits with it and without it.
TEST(KernelVariants, FarPrefetchChangesNoResult) {
  auto run = [](std::size_t from, bool* on) {
    Simulation s;
    boxed_cloud(s, 0.3, 0.5, 16, 0.002, 0.003, 9);
    s.params.prefetch_from_spheres = from;
    s.initialise();
    s.run(300);
    *on = s.prefetches_far();
    return dem::test::state_bits(s.particles());
  };
  bool on = false, off = true;
  const auto with = run(0, &on), without = run(std::size_t(1) << 40, &off);
  EXPECT_TRUE(on);
  EXPECT_FALSE(off);
  ASSERT_EQ(with.size(), without.size());
  EXPECT_EQ(std::memcmp(with.data(), without.data(), with.size() * sizeof(double)), 0);
}

namespace {

// A box of "soft" spheres whose walls are of a second material with other friction and
// restitution, so that the sphere-sphere and sphere-wall rows of the table differ; with
// `second`, one sphere is of a third material.
std::vector<double> run_one_material(bool allow, bool second, std::int32_t* used) {
  Simulation s;
  boxed_cloud(s, 0.3, 0.5, 8, 0.002, 0.003, 21);  // material 0, "soft"
  const auto w = dem::test::add_material(s, "wall", 8e7, 0.25, 2500);
  const auto o = dem::test::add_material(s, "other", 6e7, 0.3, 2500);
  s.materials.set_pair(0, w, 0.1, 0.8);
  for (auto& wl : s.walls) wl.material = w;
  if (second) s.particles().material[100] = o;
  s.params.one_material_kernel = allow;
  s.initialise();
  s.run(800);
  *used = s.sphere_material();
  return state_and_wall_bits(s);
}

}  // namespace

// The pair and wall loops with the coefficients of the one sphere material as constants
// (its row with itself and with each wall's material) give the bits of the table reads.
TEST(KernelVariants, OneMaterialKernelMatchesTheTableReads) {
  std::int32_t used = -2;
  const auto fast = run_one_material(true, false, &used);
  EXPECT_EQ(used, 0);
  const auto general = run_one_material(false, false, &used);
  EXPECT_EQ(used, -1);
  ASSERT_EQ(fast.size(), general.size());
  EXPECT_EQ(std::memcmp(fast.data(), general.data(), fast.size() * sizeof(double)), 0);
  // One sphere of another material: the table reads.
  run_one_material(true, true, &used);
  EXPECT_EQ(used, -1);
}

namespace {

// The same run at `threads` threads, the spheres split by `weights` (empty: equal shares),
// the pair loop adding the reactions on earlier spheres itself (`adds`) or the gather all.
template <class Setup>
std::vector<double> run_team(Setup setup, int threads, const std::vector<double>& weights,
                             bool adds, int steps, bool fuse = true) {
  omp_set_num_threads(threads);
  Simulation s;
  setup(s);
  s.params.min_particles_per_thread = 1;
  s.params.thread_weights = weights;
  s.params.add_reactions_from_spheres = adds ? 0 : std::size_t(1) << 40;
  if (!fuse) s.params.fused_block = 0;
  s.initialise();
  s.run(steps);
  EXPECT_EQ(s.pair_loop_adds_reactions(), adds);
  // Fused steps where the scene allows them (one thread, no ghosts): most of them.
  if (!fuse || threads > 1) {
    EXPECT_EQ(s.fused_steps(), 0u);
  } else if (s.particles().n_ghost == 0) {
    EXPECT_GT(s.fused_steps(), std::uint64_t(steps) / 2);
  }
  omp_set_num_threads(omp_get_num_procs());
  return state_and_wall_bits(s);
}

template <class Setup>
void expect_teams_change_nothing(Setup setup, int steps) {
  // One thread, the gather adding every reaction, no fused step.
  const auto one = run_team(setup, 1, {}, false, steps, false);
  const std::vector<std::pair<int, std::vector<double>>> teams = {
      {1, {}}, {2, {}}, {2, {0.8, 0.2}}, {3, {}}, {3, {0.2, 0.5, 0.3}}};
  for (const bool adds : {true, false})
    for (const auto& [threads, weights] : teams) {
      const auto other = run_team(setup, threads, weights, adds, steps);
      ASSERT_EQ(other.size(), one.size());
      EXPECT_EQ(std::memcmp(other.data(), one.data(), one.size() * sizeof(double)), 0)
          << threads << " threads, " << weights.size() << " weights, adds " << adds;
    }
}

}  // namespace

// The pair loop adds a reaction itself (from add_reactions_from_spheres spheres on) only on
// an earlier sphere of its own thread; the gather adds the others (a ghost's, another
// thread's, and from a sphere on the axis, which comes first in its pairs whatever its
// index), or all of them. Every team, split and choice (and one thread with fused steps) must
// give the bits of one thread with the gather adding all and no fused step: in a box of
// walls, and in a periodic wedge (ghosts, spheres on the axis).
TEST(KernelVariants, ReactionsAddUpTheSameForAnyTeam) {
  expect_teams_change_nothing([](Simulation& s) { boxed_cloud(s, 0.3, 0.5, 12, 0.002, 0.003, 4); },
                              300);
  expect_teams_change_nothing(
      [](Simulation& s) {
        const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
        s.materials.set_default(0.3, 0.8);
        s.params.dt = 2e-6;
        s.params.skin = 3e-4;
        for (const auto& sp : dem::test::wedge_spheres(4, 150, 3, true, 20.0))
          s.add_particle(s.particles().n_real, sp.x, sp.r, m, sp.v, sp.w);
        auto wedge = std::make_unique<boundaries::PeriodicWedge>(4);
        wedge->mark_axis_spheres(s.particles(), 1e-12);
        s.set_ghost_source(std::move(wedge));
        s.walls = {dem::test::floor_wall(m, 0.0)};
      },
      400);
}
