// The circumferential periodic wedge (Cui et al. 2007, Fig. 1, Eq. 1) against the full
// cylinder it stands for, and the rigid radial walls and platens of boundaries/.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <map>
#include <numbers>
#include <random>

#include "dem/boundaries/periodic_wedge.hpp"
#include "dem/boundaries/platens.hpp"
#include "dem/simulation.hpp"
#include "test_support.hpp"

using namespace dem;
using boundaries::PeriodicWedge;

namespace {

using dem::test::Sphere;
using dem::test::wedge_spheres;

void setup(Simulation& s, double mu = 0.3) {
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  const auto rigid = dem::test::add_rigid(s, "platen");
  s.materials.set_default(mu, 0.8);
  s.params.dt = 2e-6;
  s.params.skin = 3e-4;
  s.params.gravity = Vec3(0, 0, -9.81);
  PlanarWall bottom = dem::test::floor_wall(rigid, 0.0), top = bottom;
  top.name = "top";
  top.point = Vec3(0, 0, 0.03);
  top.normal = Vec3(0, 0, -1);
  top.velocity = Vec3(0, 0, -0.005);
  s.walls = {bottom, top};
  (void)m;
}

// The wedge run and the full-cylinder run of the same spheres; ids: copy k of sphere q has
// id q + k * count (the on-axis sphere has one copy).
struct Pair {
  Simulation wedge, full;
  std::size_t count = 0;
  int n = 0;
};

void build(Pair& p, int n, bool on_axis, double spin, std::uint64_t seed = 5,
           int min_per_thread = 1000) {
  p.n = n;
  const auto spheres = wedge_spheres(n, 90, unsigned(seed), on_axis, spin);
  p.count = spheres.size();
  setup(p.wedge);
  setup(p.full);
  const double theta = 2 * std::numbers::pi / n;
  for (std::size_t q = 0; q < spheres.size(); ++q) {
    const Sphere& s = spheres[q];
    p.wedge.add_particle(q, s.x, s.r, 0, s.v, s.w);
    const bool axis = on_axis && q == 0;
    for (int k = 0; k < (axis ? 1 : n); ++k) {
      const Mat3 r = rotation_z(k * theta);
      p.full.add_particle(q + k * p.count, r * s.x, s.r, 0, r * s.v, r * s.w);
    }
  }
  auto wedge = std::make_unique<PeriodicWedge>(n);
  wedge->mark_axis_spheres(p.wedge.particles(), 1e-12);
  p.wedge.set_ghost_source(std::move(wedge));
  p.wedge.params.min_particles_per_thread = p.full.params.min_particles_per_thread = min_per_thread;
  p.wedge.initialise();
  p.full.initialise();
}

// Largest distance between each wedge sphere and the copy of it in the full cylinder that
// lies in the same place (the wedge sphere may have wrapped into another copy's place).
double max_position_error(const Pair& p, double* force_error = nullptr) {
  const auto& w = p.wedge.particles();
  const auto& f = p.full.particles();
  std::map<std::uint64_t, std::size_t> at;
  for (std::size_t q = 0; q < f.n_real; ++q) at[f.id[q]] = q;
  double err = 0, ferr = 0;
  for (std::size_t q = 0; q < w.n_real; ++q) {
    double best = INFINITY;
    std::size_t bq = 0;
    for (int k = 0; k < p.n; ++k) {
      auto it = at.find(w.id[q] + k * p.count);
      if (it == at.end()) continue;
      const std::size_t c = it->second;
      const double d = std::hypot(w.x[q] - f.x[c], w.y[q] - f.y[c], w.z[q] - f.z[c]);
      if (d < best) best = d, bq = c;
    }
    err = std::max(err, best);
    ferr = std::max(ferr, std::hypot(w.fx[q] - f.fx[bq], w.fy[q] - f.fy[bq], w.fz[q] - f.fz[bq]));
  }
  if (force_error) *force_error = ferr;
  return err;
}

double max_force(const Simulation& s) {
  double m = 0;
  const auto& p = s.particles();
  for (std::size_t q = 0; q < p.n_real; ++q) m = std::max(m, std::hypot(p.fx[q], p.fy[q], p.fz[q]));
  return m;
}

}  // namespace

class WedgeEquivalence : public ::testing::TestWithParam<int> {};

TEST_P(WedgeEquivalence, SameForcesAndTrajectoriesAsTheFullCylinder) {
  const int n = GetParam();
  Pair p;
  build(p, n, /*on_axis=*/true, /*spin=*/20.0);
  // Forces at the start: the same to round-off.
  double ferr = 0;
  EXPECT_LT(max_position_error(p, &ferr), 1e-15);
  const double fscale = max_force(p.full);
  ASSERT_GT(fscale, 0.0);
  EXPECT_LT(ferr, 1e-12 * fscale);
  // Self-image contacts and spheres touching both planes are exercised.
  const auto& w = p.wedge.particles();
  int self = 0;
  for (std::size_t k = 0; k < p.wedge.pairs().size(); ++k) {
    const auto j = p.wedge.pairs().j[k];
    if (std::size_t(j) >= w.n_real && w.ghost_owner[j - w.n_real] == p.wedge.pairs().i[k]) ++self;
  }
  EXPECT_GT(self, 0) << "no sphere near the axis touches its own image";
  const std::uint64_t r0 = p.wedge.counters().rebuilds;
  for (int step = 0; step < 1000; ++step) {
    p.wedge.step();
    p.full.step();
  }
  EXPECT_GT(p.wedge.counters().rebuilds, r0 + 3) << "spheres should have wrapped";
  const double R = 0.02;
  EXPECT_LT(max_position_error(p), 1e-9 * R);
  // The sphere on the axis stays on it.
  const std::size_t a = p.wedge.index_of_id(0);
  EXPECT_EQ(w.x[a], 0.0);
  EXPECT_EQ(w.y[a], 0.0);
}

INSTANTIATE_TEST_SUITE_P(Wedge, WedgeEquivalence, ::testing::Values(4, 6),
                         [](const auto& info) { return "n" + std::to_string(info.param); });

TEST(Wedge, PairAcrossTheBoundaryGetsExactlyTheForceWithoutIt) {
  // A just inside plane y = 0; B just inside plane x = 0, whose image R(-90) B touches A
  // with an overlap of 10 um.
  const Mat3 back = rotation_z(-std::numbers::pi / 2);
  const Vec3 a(0.01, 0.0008, 0.01), b = back.transpose() * (a + 0.00199 * Vec3(0.6, -0.8, 0));
  ASSERT_GT(b.x(), 0.0);
  Simulation ws, ps;
  setup(ws);
  setup(ps);
  ws.params.gravity = ps.params.gravity = Vec3::Zero();
  ws.walls.clear();
  ps.walls.clear();
  const Vec3 va(0.01, -0.02, 0.003), vb(-0.03, 0.0, 0.01), oa(1, 2, 3), ob(-2, 0.5, 1);
  ws.add_particle(0, a, 0.001, 0, va, oa);
  ws.add_particle(1, b, 0.001, 0, vb, ob);
  ws.set_ghost_source(std::make_unique<PeriodicWedge>(4));
  ps.add_particle(0, a, 0.001, 0, va, oa);
  ps.add_particle(1, back * b, 0.001, 0, back * vb, back * ob);
  ws.initialise();
  ps.initialise();
  int checked = 0;
  for (int step = 0; step < 50; ++step) {
    const auto& w = ws.particles();
    const auto& q = ps.particles();
    const std::size_t wa = ws.index_of_id(0), qa = ps.index_of_id(0);
    if (q.fx[qa] == 0.0) break;  // the pair has separated
    ++checked;
    EXPECT_EQ(w.fx[wa], q.fx[qa]);
    EXPECT_EQ(w.fy[wa], q.fy[qa]);
    EXPECT_EQ(w.fz[wa], q.fz[qa]);
    EXPECT_EQ(w.tx[wa], q.tx[qa]);
    // B feels the reaction, rotated back exactly.
    const std::size_t wb = ws.index_of_id(1), qb = ps.index_of_id(1);
    const Vec3 fb = rotation_z(std::numbers::pi / 2) * Vec3(q.fx[qb], q.fy[qb], q.fz[qb]);
    EXPECT_EQ(w.fx[wb], fb.x());
    EXPECT_EQ(w.fy[wb], fb.y());
    EXPECT_EQ(w.fz[wb], fb.z());
    ws.step();
    ps.step();
  }
  EXPECT_GE(checked, 20);
}

TEST(Wedge, CrossingBackAndForthConservesEnergyAndAngularMomentum) {
  // A spinning cluster without gravity or walls: spheres wrap through the planes; reversing
  // every velocity and spin sends them back across, several times. The angular momentum
  // about z is conserved with and without friction; the frictionless elastic run also keeps
  // its energy and, being time-reversible, returns to where it started.
  for (double mu : {0.0, 0.4}) {
    Simulation s;
    setup(s, mu);
    s.materials.set_default(mu, 1.0);
    s.params.gravity = Vec3::Zero();
    s.walls.clear();
    const auto spheres = wedge_spheres(4, 60, 11, false, 150.0, 1.0);
    for (std::size_t q = 0; q < spheres.size(); ++q)
      s.add_particle(q, spheres[q].x, spheres[q].r, 0, spheres[q].v, spheres[q].w);
    s.set_ghost_source(std::make_unique<PeriodicWedge>(4));
    s.initialise();
    const auto& p = s.particles();
    auto lz = [&] {
      double l = 0;
      for (std::size_t q = 0; q < p.n_real; ++q)
        l += (p.x[q] * p.vy[q] - p.y[q] * p.vx[q]) / p.inv_mass[q] + p.wz[q] / p.inv_inertia[q];
      return l;
    };
    auto energy = [&] {
      return s.kinetic_energy_translational() + s.kinetic_energy_rotational() + s.elastic_energy();
    };
    auto reverse = [&] {
      auto& m = s.particles();
      for (std::size_t q = 0; q < m.n_real; ++q) {
        m.vx[q] = -m.vx[q], m.vy[q] = -m.vy[q], m.vz[q] = -m.vz[q];
        m.wx[q] = -m.wx[q], m.wy[q] = -m.wy[q], m.wz[q] = -m.wz[q];
      }
      s.request_rebuild();
    };
    std::map<std::uint64_t, Vec3> start;
    for (std::size_t q = 0; q < p.n_real; ++q) start[p.id[q]] = Vec3(p.x[q], p.y[q], p.z[q]);
    const double l0 = lz(), e0 = energy();
    std::map<std::uint64_t, double> phi;
    int wraps = 0;
    for (int leg = 0; leg < 6; ++leg) {
      for (int step = 0; step < 1500; ++step) {
        s.step();
        for (std::size_t q = 0; q < p.n_real; ++q) {
          const double a = std::atan2(p.y[q], p.x[q]);
          auto it = phi.find(p.id[q]);
          if (it != phi.end() && std::abs(a - it->second) > 0.5) ++wraps;
          phi[p.id[q]] = a;
        }
      }
      reverse();
      EXPECT_NEAR(std::abs(lz()), std::abs(l0), 1e-9 * std::abs(l0)) << "mu " << mu;
    }
    EXPECT_GT(wraps, 60) << "mu = " << mu;
    if (mu == 0.0) {
      EXPECT_NEAR(energy(), e0, 1e-6 * e0);
      double err = 0;
      for (std::size_t q = 0; q < p.n_real; ++q)
        err = std::max(err, (Vec3(p.x[q], p.y[q], p.z[q]) - start[p.id[q]]).norm());
      EXPECT_LT(err, 1e-9) << "after three round trips the spheres are back where they were";
    }
  }
}

// The rebuild keeps only the ghosts that are in a pair (a ghost in none cannot touch before
// the next rebuild), still listed by owner; the forces are checked against the full
// cylinder by WedgeEquivalence.
TEST(Wedge, KeepsExactlyTheGhostsThatAreInAPair) {
  Pair p;
  build(p, 4, false, 0.0);
  std::uint64_t rebuilds = 0;
  for (int step = 0; step < 3000 && p.wedge.counters().rebuilds < 4; ++step) {
    p.wedge.step();
    if (p.wedge.counters().rebuilds == rebuilds) continue;
    rebuilds = p.wedge.counters().rebuilds;
    const auto& ps = p.wedge.particles();
    ASSERT_GT(ps.n_ghost, 0u);
    std::vector<int> in_pairs(ps.n_ghost, 0);
    const auto& pl = p.wedge.pairs();
    for (std::size_t k = 0; k < pl.size(); ++k)
      if (std::size_t(pl.j[k]) >= ps.n_real) ++in_pairs[pl.j[k] - ps.n_real];
    for (std::size_t g = 0; g < ps.n_ghost; ++g) {
      EXPECT_GT(in_pairs[g], 0) << "ghost " << g << " is in no pair";
      if (g > 0) {
        EXPECT_LE(ps.ghost_owner[g - 1], ps.ghost_owner[g]) << "ghost " << g;
      }
    }
    // Fewer than the wedge lists within the cutoff: some were dropped.
    double r_max = 0;
    for (std::size_t q = 0; q < ps.n_real; ++q) r_max = std::max(r_max, ps.radius[q]);
    std::vector<std::pair<std::int32_t, std::int32_t>> listed;
    PeriodicWedge(4).list_ghosts(ps, 2 * r_max + p.wedge.params.skin, listed);
    EXPECT_LT(ps.n_ghost, listed.size());
  }
  EXPECT_GE(rebuilds, 2u);
}

TEST(Wedge, BitIdenticalAcrossThreadCounts) {
  dem::test::expect_same_bits_across_threads([] {
    Pair p;
    build(p, 4, true, 20.0, 9, /*min_per_thread=*/1);
    p.wedge.run(400);
    return dem::test::state_bits(p.wedge.particles());
  });
}

TEST(RadialWalls, FrictionlessPushesNormallyAndFrictionCapsAtFbd) {
  for (double fbd : {0.0, 0.228}) {
    Simulation s;
    const auto m = dem::test::add_material(s, "steel", 2e11, 0.28, 7800);
    const auto wall = dem::test::add_rigid(s, "wall");
    s.materials.set_default(0.096, 0.5);
    s.materials.set_pair(m, wall, fbd, 0.5);
    s.params.dt = 1e-7;
    s.params.skin = 2e-4;
    boundaries::add_radial_walls(s, 4, wall);
    // A sphere pressed onto the wall y = 0 (overlap 1 um) sliding along x.
    s.add_particle(0, Vec3(0.02, 0.0025 - 1e-6, 0.0), 0.0025, m, Vec3(0.05, 0, 0));
    s.initialise();
    s.params.gravity = Vec3::Zero();
    for (int k = 0; k < 50; ++k) s.step();
    const PlanarWall& w0 = s.walls[0];
    ASSERT_EQ(w0.name, "radial_0");
    const double fn = -w0.force.y();
    ASSERT_GT(fn, 0.0);
    if (fbd == 0.0) {
      EXPECT_EQ(w0.force.x(), 0.0);
      EXPECT_EQ(w0.force.z(), 0.0);
    } else {
      // Sliding: the tangential force sits on the Coulomb cap fbd * F_n (elastic part).
      EXPECT_LE(std::abs(w0.force.x()), fbd * fn * (1 + 1e-12));
      EXPECT_GT(std::abs(w0.force.x()), 0.5 * fbd * fn);
    }
    EXPECT_EQ(s.walls[1].contacts, 0u);  // the other radial wall is far away
  }
}

TEST(Platens, StrainControlMovesAtExactlyTheRate) {
  Simulation s;
  const auto rigid = dem::test::add_rigid(s, "platen");
  dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  s.params.dt = 1e-6;
  s.params.skin = 1e-4;
  PlanarWall top = dem::test::floor_wall(rigid, 0.2);
  top.normal = Vec3(0, 0, -1);
  s.walls = {dem::test::floor_wall(rigid), top};
  s.add_particle(0, Vec3(0, 0, 0.1), 0.002, 1);
  const double rate = 0.01, h0 = 0.2;
  const double v = boundaries::set_platen_strain_rate(s, 1, rate, h0, 1.0);
  EXPECT_DOUBLE_EQ(v, rate * h0);
  s.initialise();
  s.run(10000);
  const double strain = (h0 - (s.walls[1].point.z() - s.walls[0].point.z())) / h0;
  EXPECT_NEAR(strain, rate * s.counters().time, 1e-12);
}

TEST(Platens, ServoReachesAndHoldsItsStress) {
  Simulation s;
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  s.materials.set_default(0.3, 0.5);
  dem::test::add_random_cloud(s, m, 6, 6, 6, 0.0025, 0.003, 0.0, 3, 1.0);
  const Vec3 L = Vec3(6, 6, 6) * 2 * 0.003;
  dem::test::add_box_walls(s, m, L);
  s.params.dt = 1e-5;
  s.params.skin = 3e-4;
  s.params.local_damping = 0.3;  // settle quickly
  const double area = L.x() * L.y(), stress = 2e4;
  auto servo = std::make_shared<boundaries::ServoPlaten>(5, stress, area, 0.2, 0.05);
  s.add_step_hook(servo);
  s.initialise();
  s.run(20000);
  const double f = boundaries::ServoPlaten::normal_force(s, 5);
  EXPECT_NEAR(f, stress * area, 0.01 * stress * area);
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    s.step();
    worst = std::max(worst, std::abs(boundaries::ServoPlaten::normal_force(s, 5) - stress * area));
  }
  EXPECT_LT(worst, 0.01 * stress * area) << "the servo must hold the target";
}
