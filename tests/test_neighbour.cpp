// Neighbour search against brute force on random polydisperse packings (radius ratio 3),
// through many rebuilds and reorderings; contact history kept across both.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "dem/partition.hpp"
#include "dem/simulation.hpp"
#include "dem/state_io.hpp"
#include "test_support.hpp"

using namespace dem;

namespace {

using IdPair = std::pair<std::uint64_t, std::uint64_t>;

IdPair key(std::uint64_t a, std::uint64_t b) {
  return a < b ? IdPair{a, b} : IdPair{b, a};
}

std::set<IdPair> listed(const Simulation& s) {
  std::set<IdPair> out;
  const auto& p = s.particles();
  for (std::size_t k = 0; k < s.pairs().size(); ++k)
    out.insert(key(p.id[s.pairs().i[k]], p.id[s.pairs().j[k]]));
  return out;
}

std::set<IdPair> brute_force(const Simulation& s, double extra) {
  std::set<IdPair> out;
  const auto& p = s.particles();
  for (std::size_t a = 0; a < p.n_real; ++a)
    for (std::size_t b = a + 1; b < p.n_real; ++b) {
      const double d = std::hypot(p.x[a] - p.x[b], p.y[a] - p.y[b], p.z[a] - p.z[b]);
      if (d < p.radius[a] + p.radius[b] + extra) out.insert(key(p.id[a], p.id[b]));
    }
  return out;
}

void make_scene(Simulation& s, double skin, int reorder_every, double v, double rmin = 0.001,
                double spacing = 1.02) {
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  s.materials.set_default(0.3, 0.7);
  dem::test::add_random_cloud(s, m, 9, 8, 7, rmin, 0.003, v, 42, spacing);
  dem::test::add_box_walls(s, m, Vec3(9, 8, 7) * 2 * 0.003 * spacing);
  s.params.dt = 2e-6;
  s.params.skin = skin;
  s.params.reorder_every = reorder_every;
}

}  // namespace

TEST(Neighbour, MatchesBruteForceThroughRebuildsAndReorders) {
  Simulation s;
  make_scene(s, 0.0004, 1, 2.0);
  s.initialise();
  ASSERT_GT(s.particles().size(), 400u);
  std::uint64_t seen_rebuilds = s.counters().rebuilds;
  int checked_rebuilds = 0;
  for (int step = 0; step < 3000; ++step) {
    s.step();
    const auto have = listed(s);
    ASSERT_EQ(have.size(), s.pairs().size()) << "a pair is listed twice";
    if (s.counters().rebuilds != seen_rebuilds) {
      seen_rebuilds = s.counters().rebuilds;
      ASSERT_EQ(have, brute_force(s, s.params.skin)) << "after rebuild at step " << step;
      ++checked_rebuilds;
    } else if (step % 50 == 0) {
      // Between rebuilds every touching pair must be in the list.
      for (const auto& t : brute_force(s, 0.0)) ASSERT_TRUE(have.count(t)) << "missed a contact";
    }
  }
  EXPECT_GT(checked_rebuilds, 20);
}

TEST(Neighbour, HistorySurvivesRebuildsAndReordering) {
  // A: a huge skin, never rebuilt or reordered. B: a small skin, rebuilt every 10 steps and
  // reordered at every rebuild. With the history kept by stable key the springs agree.
  Simulation a, b;
  make_scene(a, 0.01, 0, 0.05, 0.0028, 0.99);
  make_scene(b, 0.0002, 1, 0.05, 0.0028, 0.99);
  a.initialise();
  b.initialise();
  for (int step = 0; step < 600; ++step) {
    a.step();
    if (step % 10 == 0) b.request_rebuild();
    b.step();
  }
  EXPECT_EQ(a.counters().rebuilds, 1u);
  EXPECT_GT(b.counters().rebuilds, 55u);
  // Each spring as seen from the sphere of lower id (a pair is listed from the sphere of
  // higher index, which a reorder may change: the spring then changes sign).
  auto spring = [](const Simulation& s, std::size_t k, IdPair* id) -> Vec3 {
    const auto& p = s.particles();
    const std::uint64_t a = p.id[s.pairs().i[k]], b = p.id[s.pairs().j[k]];
    *id = key(a, b);
    return (a < b ? 1.0 : -1.0) * Vec3(s.pairs().sx[k], s.pairs().sy[k], s.pairs().sz[k]);
  };
  std::map<IdPair, Vec3> springs_a;
  for (std::size_t k = 0; k < a.pairs().size(); ++k) {
    IdPair id;
    const Vec3 sa = spring(a, k, &id);
    springs_a[id] = sa;
  }
  int compared = 0, higher_first = 0;
  for (std::size_t k = 0; k < b.pairs().size(); ++k) {
    IdPair id;
    const Vec3 sb = spring(b, k, &id);
    if (sb.norm() == 0) continue;
    higher_first += b.particles().id[b.pairs().i[k]] == id.second;
    ASSERT_TRUE(springs_a.count(id));
    EXPECT_NEAR((springs_a[id] - sb).norm(), 0.0, 1e-6 * sb.norm());
    ++compared;
  }
  EXPECT_GT(compared, 50);
  // Listed from the sphere of higher id: their springs pass through the key with their sign
  // changed at every rebuild, and back.
  EXPECT_GT(higher_first, compared / 2);
}

// A pair's force is computed from the sphere of higher index. Two spheres pressed together
// and sheared, listed in either order (reorder_every = 0) and rebuilt every step (the spring
// passes through the history's key, seen from the sphere of lower id, each time): the same
// trajectory bit for bit, which holds only if the contact law is exactly antisymmetric and the
// spring changes sign with the pair's orientation.
TEST(Neighbour, EitherOrderOfAPairGivesTheSameBits) {
  auto run = [](bool swapped) {
    Simulation s;
    const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
    s.materials.set_default(0.4, 0.7);
    const Vec3 xa(0, 0, 0), xb(0.0019, 0.0004, 0.0002);
    const Vec3 va(0.05, -0.02, 0.01), vb(-0.04, 0.03, 0.0);
    const Vec3 wa(3, -1, 2), wb(-2, 4, 1);
    if (swapped) {
      s.add_particle(1, xb, 0.0011, m, vb, wb);
      s.add_particle(0, xa, 0.001, m, va, wa);
    } else {
      s.add_particle(0, xa, 0.001, m, va, wa);
      s.add_particle(1, xb, 0.0011, m, vb, wb);
    }
    s.params.dt = 1e-7;
    s.params.skin = 0.0005;
    s.params.reorder_every = 0;
    s.initialise();
    double largest = 0.0;  // the largest tangential force on sphere 0
    for (int step = 0; step < 2000; ++step) {
      s.request_rebuild();
      s.step();
      const auto& p = s.particles();
      const std::size_t q = p.id[0] == 0 ? 0 : 1;
      largest = std::max(largest, std::hypot(p.fy[q], p.fz[q]));
    }
    EXPECT_GT(largest, 0.0);
    EXPECT_GT(s.counters().rebuilds, 1999u);
    const auto& p = s.particles();
    std::vector<double> bits;
    for (std::uint64_t id : {0u, 1u}) {
      const std::size_t q = p.id[0] == id ? 0 : 1;
      for (const auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx,
                            &p.fy, &p.fz, &p.tx, &p.ty, &p.tz})
        bits.push_back((*a)[q]);
    }
    return bits;
  };
  const auto one = run(false), other = run(true);
  for (std::size_t v = 0; v < one.size(); ++v) EXPECT_EQ(one[v], other[v]) << "value " << v;
}

namespace {

// The thread of a team of T whose static share of n items holds q (partition.hpp's split,
// written out again here so that the test does not share the engine's code).
int holder(std::size_t q, std::size_t n, int T) {
  for (int t = 0; t < T; ++t) {
    const std::size_t a = (n / T) * t + std::min<std::size_t>(t, n % T);
    const std::size_t b = a + n / T + (std::size_t(t) < n % T ? 1 : 0);
    if (q >= a && q < b) return t;
  }
  return -1;
}

std::string checkpoint_bytes(int threads, int steps) {
  omp_set_num_threads(threads);
  Simulation s;
  make_scene(s, 0.0004, 1, 0.5);
  s.params.min_particles_per_thread = 1;
  s.run(steps);
  std::ostringstream os;
  {
    cereal::BinaryOutputArchive ar(os);
    s.save_state(ar);
  }
  omp_set_num_threads(omp_get_num_procs());
  return os.str();
}

}  // namespace

// With two threads, a pair whose second sphere is written by the other thread reads that
// sphere's copy in the thread halo; every other pair reads the sphere itself. The copies hold
// the positions of this step, are grouped by the thread that writes them, and are left out
// of checkpoints (which are then the same at 1 and 2 threads). The other way, the other
// thread gathers such a pair's force from its copy in the pair lists' tail.
TEST(Neighbour, ThreadHaloCopiesWhatTheOtherThreadWrites) {
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "needs two processors";
  omp_set_num_threads(2);
  Simulation s;
  make_scene(s, 0.0004, 1, 0.5);
  s.params.min_particles_per_thread = 1;
  s.params.balance_threads = false;  // the equal split that holder() writes out
  s.run(300);
  ASSERT_GT(s.counters().rebuilds, 1u);
  const ParticleStore& p = s.particles();
  const PairList& pl = s.pairs();
  const std::size_t nr = p.n_real, nt = p.total();
  ASSERT_GT(p.n_halo, 0u);
  ASSERT_EQ(pl.j_read.size(), pl.size());
  auto writer = [&](std::size_t q) { return holder(q < nr ? q : p.ghost_owner[q - nr], nr, 2); };
  std::size_t crossing = 0;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const std::size_t i = pl.i[k], j = pl.j[k], r = pl.j_read[k];
    if (writer(i) == writer(j)) {
      EXPECT_EQ(r, j) << "pair " << k;
      continue;
    }
    ++crossing;
    ASSERT_GE(r, nt) << "pair " << k;
    ASSERT_LT(r, nt + p.n_halo) << "pair " << k;
    EXPECT_EQ(std::size_t(p.halo_source[r - nt]), j) << "pair " << k;
  }
  EXPECT_GT(crossing, 0u);
  int last_writer = 0;
  for (std::size_t h = 0; h < p.n_halo; ++h) {
    const std::size_t src = p.halo_source[h], q = nt + h;
    EXPECT_GE(writer(src), last_writer) << "slot " << h << ": not grouped by writer";
    last_writer = writer(src);
    EXPECT_EQ(p.x[q], p.x[src]);
    EXPECT_EQ(p.y[q], p.y[src]);
    EXPECT_EQ(p.z[q], p.z[src]);
    EXPECT_EQ(p.radius[q], p.radius[src]);
    EXPECT_EQ(p.inv_mass[q], p.inv_mass[src]);
    EXPECT_EQ(p.id[q], p.id[src]);
  }
  // The force side: the j side of a crossing pair is gathered from its copy in the tail.
  const std::size_t np = pl.size();
  ASSERT_GT(pl.n_export, 0u);
  ASSERT_EQ(pl.j_gather.size(), pl.j_index.size());
  ASSERT_EQ(pl.fx.size(), np + pl.n_export);
  std::size_t exported = 0;
  for (std::size_t m = 0; m < pl.j_index.size(); ++m) {
    const std::size_t k = pl.j_index[m], at = pl.j_gather[m];
    if (writer(pl.i[k]) == writer(pl.j[k])) {
      EXPECT_EQ(at, k) << "entry " << m;
      continue;
    }
    ++exported;
    ASSERT_GE(at, np) << "entry " << m;
    ASSERT_LT(at, np + pl.n_export) << "entry " << m;
    EXPECT_EQ(std::size_t(pl.export_source[at - np]), k) << "entry " << m;
    EXPECT_EQ(pl.fx[at], pl.fx[k]);
    EXPECT_EQ(pl.fz[at], pl.fz[k]);
    EXPECT_EQ(pl.tjy[at], pl.tjy[k]);
  }
  EXPECT_GT(exported, 0u);
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_EQ(checkpoint_bytes(1, 300), checkpoint_bytes(2, 300));
}

// A checkpoint of a run that did not accumulate the rotation (a scene without dumps) cannot
// be continued by one that records it: the rotations before the checkpoint are missing. The
// other way round it continues; and a checkpoint taken while the skin check runs on its
// displacement bound continues bit for bit (the bound and its mode are state).
TEST(Neighbour, CheckpointsKeepTheSkinBoundAndRefuseAMissingRotation) {
  auto make = [](bool rotation) {
    auto s = std::make_unique<Simulation>();
    make_scene(*s, 0.0004, 1, 0.5);
    s->params.accumulate_rotation = rotation;
    s->initialise();
    return s;
  };
  auto save = [](Simulation& s) {
    std::ostringstream os;
    cereal::BinaryOutputArchive ar(os);
    s.save_state(ar);
    return os.str();
  };
  auto load = [](Simulation& s, const std::string& bytes) {
    std::istringstream is(bytes);
    cereal::BinaryInputArchive ar(is);
    s.load_state(ar);
  };
  auto without = make(false);
  without->run(40);
  ASSERT_GT(without->bounded_steps(), 0u);
  const std::string bytes = save(*without);
  auto with = make(true);
  try {
    load(*with, bytes);
    ADD_FAILURE() << "a checkpoint without the rotation loaded into a scene that records it";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rotation was not accumulated up to step 40"),
              std::string::npos)
        << e.what();
  }
  auto again = make(false);
  load(*again, bytes);
  // The bound and whether the kicks measure come back: the same bound, and the next steps
  // run on it (or on a measurement) alike. (A restart that lost them would give the same bits
  // but measure where the run did not.)
  EXPECT_EQ(again->displacement_bound_since_rebuild(), without->displacement_bound_since_rebuild());
  const std::uint64_t b0 = without->bounded_steps();
  without->run(260);
  again->run(260);
  EXPECT_GT(without->counters().rebuilds, 1u);
  EXPECT_EQ(again->bounded_steps(), without->bounded_steps() - b0);
  EXPECT_EQ(save(*without), save(*again));
}

// The pair loop sums each sphere's i side block by block and adds the reaction on an earlier
// sphere of its thread; the gather adds the other reactions (engine/src/kernels.cpp). The
// force must be the plain sum in the order of pair_list.hpp, bit for bit: the sphere's own
// pairs, then those of the later spheres, then those of the earlier ones, each in pair
// order. The torque must be the sum of the per-pair torques, -arm (n x F) on each side,
// with one and two threads, on enough pairs that spheres straddle the 512-pair blocks at
// different places for each team.
TEST(Neighbour, ForcesAreEachSpheresPairsSummedInPairOrder) {
  for (int run = 0; run < 4; ++run) {
    const int threads = 1 + run % 2;
    const bool adds = run < 2;  // the pair loop adds the reactions on earlier spheres, or not
    if (threads > omp_get_num_procs()) continue;
    omp_set_num_threads(threads);
    Simulation s;
    s.params.add_reactions_from_spheres = adds ? 0 : std::size_t(1) << 40;
    const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
    s.materials.set_default(0.3, 0.7);
    dem::test::add_random_cloud(s, m, 12, 12, 12, 0.0029, 0.003, 0.5, 11, 0.97);
    s.params.dt = 2e-6;
    s.params.skin = 0.0004;
    s.params.min_particles_per_thread = 1;
    s.run(40);  // the springs loaded, so that there are tangential forces and torques
    ASSERT_EQ(s.pair_loop_adds_reactions(), adds);
    const ParticleStore& p = s.particles();
    const PairList& pl = s.pairs();
    ASSERT_EQ(p.n_ghost, 0u);
    ASSERT_GT(pl.size(), 4u * 512u);
    const std::size_t nr = p.n_real, np = pl.size();
    // The pairs of each sphere as the second one, in pair order.
    std::vector<std::vector<std::size_t>> as_j(nr);
    for (std::size_t k = 0; k < np; ++k) as_j[pl.j[k]].push_back(k);
    double torque_seen = 0.0;
    for (std::size_t q = 0; q < nr; ++q) {
      double f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
      // The torque of pair k on either sphere a: -arm_a (n x F), n = (x_i - x_j) / r and F
      // the force on i (n x F = n x F_t, to rounding).
      auto add_torque = [&](std::size_t k, std::size_t a) {
        const std::size_t i = pl.i[k], j = pl.j[k];
        const double l[3] = {p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]};
        const double r = std::hypot(l[0], l[1], l[2]);
        const double n[3] = {l[0] / r, l[1] / r, l[2] / r};
        const double arm = p.radius[a] - 0.5 * (p.radius[i] + p.radius[j] - r);
        const double F[3] = {pl.fx[k], pl.fy[k], pl.fz[k]};
        t[0] -= arm * (n[1] * F[2] - n[2] * F[1]);
        t[1] -= arm * (n[2] * F[0] - n[0] * F[2]);
        t[2] -= arm * (n[0] * F[1] - n[1] * F[0]);
      };
      for (std::int32_t k = pl.i_begin[q]; k < pl.i_begin[q + 1]; ++k) {
        EXPECT_LT(pl.j[k], pl.i[k]) << "pair " << k << ": not ordered by index";
        f[0] += pl.fx[k], f[1] += pl.fy[k], f[2] += pl.fz[k];
        add_torque(std::size_t(k), q);
      }
      for (int later = 1; later >= 0; --later)
        for (std::size_t k : as_j[q]) {
          if ((std::size_t(pl.i[k]) > q) != bool(later)) continue;
          f[0] -= pl.fx[k], f[1] -= pl.fy[k], f[2] -= pl.fz[k];
          add_torque(k, q);
        }
      ASSERT_EQ(p.fx[q], f[0]) << "sphere " << q << ", " << threads << " threads, adds " << adds;
      ASSERT_EQ(p.fy[q], f[1]) << "sphere " << q;
      ASSERT_EQ(p.fz[q], f[2]) << "sphere " << q;
      const double scale = 1e-9 * (std::abs(t[0]) + std::abs(t[1]) + std::abs(t[2]) + 1e-12);
      ASSERT_NEAR(p.tx[q], t[0], scale) << "sphere " << q << ", " << threads << " threads";
      ASSERT_NEAR(p.ty[q], t[1], scale) << "sphere " << q;
      ASSERT_NEAR(p.tz[q], t[2], scale) << "sphere " << q;
      torque_seen += std::abs(t[0]) + std::abs(t[1]) + std::abs(t[2]);
    }
    EXPECT_GT(torque_seen, 0.0);
  }
  omp_set_num_threads(omp_get_num_procs());
}

// The split of the spheres among the threads: shares in proportion to the weights, every
// thread with a sphere; a thread that took twice as long per sphere gets fewer, half the way
// to the balanced split at gain 0.5, and never below a quarter of the equal share.
TEST(Partition, SharesFollowTheWeightsAndTheMeasuredSpeed) {
  Partition part;
  part.set(1000, {3.0, 1.0});
  EXPECT_EQ(part.of(1000, 0, 2), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{0, 750}));
  EXPECT_EQ(part.of(1000, 1, 2), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{750, 1000}));
  // Another size or team than it was set for: the equal split.
  EXPECT_EQ(part.of(1001, 0, 2), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{0, 501}));
  EXPECT_EQ(part.of(1000, 2, 3), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{667, 1000}));
  part.set(3, {1.0, 1e-9, 1e-9});
  EXPECT_EQ(part.of(3, 1, 3), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{1, 2}));
  EXPECT_EQ(part.of(3, 2, 3), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{2, 3}));

  // 500 spheres each; thread 1 took twice as long: rates 2:1, balanced 2/3 : 1/3.
  const auto w = balanced_weights({500, 500}, {1.0, 2.0}, 0.5);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0], 0.5 + 0.5 * (2.0 / 3.0 - 0.5), 1e-12);
  EXPECT_NEAR(w[1], 0.5 + 0.5 * (1.0 / 3.0 - 0.5), 1e-12);
  EXPECT_NEAR(balanced_weights({500, 500}, {1.0, 1000.0}, 1.0)[1], 0.125, 1e-12);
  // No time measured: the split stays.
  const auto same = balanced_weights({300, 700}, {0.0, 1.0}, 0.5);
  EXPECT_NEAR(same[0], 0.3, 1e-12);
}
