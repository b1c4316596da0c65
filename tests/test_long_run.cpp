// Long-run stability tests (the "fast and accurate" issue, §2): energy over a million steps,
// no creep at rest, and no drift over a loading–unloading cycle. CTest label "long": the
// Release suite runs them; the sanitizer build skips them (the same code paths are
// sanitised by the short tests), see tools/test.sh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "dem/simulation.hpp"
#include "test_support.hpp"

using namespace dem;
using dem::test::add_box_walls;
using dem::test::add_material;
using dem::test::add_rigid;

namespace {

constexpr double kR = 0.001;  // sphere radius [m]

// n^3 spheres of radius kR on a simple cubic lattice squeezed by `squeeze` (relative
// overlap of neighbours 2 kR squeeze), walls touching with half that, in a box.
double build_lattice(Simulation& s, int n, double squeeze, double friction, double restitution,
                     double v0, unsigned seed) {
  const std::uint32_t m = add_material(s, "elastic", 1.0e8, 0.3, 2500.0);
  const std::uint32_t w = add_rigid(s, "wall");
  s.materials.set_default(friction, restitution);
  const double a = 2.0 * kR * (1.0 - squeeze);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uint64_t id = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        s.add_particle(id++, Vec3((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a), kR, m,
                       v0 * Vec3(u(rng), u(rng), u(rng)));
  add_box_walls(s, w, Vec3::Constant(n * a));
  s.params.dt = 0.2 * s.rayleigh_time_step();
  s.params.skin = 0.1 * kR;
  return a;
}

double total_energy(const Simulation& s) {
  return s.kinetic_energy_translational() + s.kinetic_energy_rotational() + s.elastic_energy();
}

}  // namespace

// Velocity Verlet is symplectic: for a smooth potential it conserves a shadow energy within
// O((omega dt)^2) of the true one for exponentially long times, so the true energy
// oscillates without drifting (Hairer, Lubich & Wanner, Geometric Numerical Integration,
// ch. IX). For a harmonic contact of frequency omega the relative amplitude is
// (omega dt)^2 / 4; Hertz contacts are stiffer as they close, so omega is taken at the
// largest overlap seen. The test states that bound, checks the whole million-step record
// stays inside it, and checks for drift: the mean energy of the last tenth may differ from
// the first tenth's by no more than a tenth of the bound, nor by more than a tenth of the
// largest excursion (measured: excursion 4.9e-5 of E0 against the bound 1.7e-2 at
// omega dt = 0.26, drift of the mean 2.2e-7).
TEST(LongRun, ElasticFrictionlessPackingKeepsItsEnergyOverAMillionSteps) {
  Simulation s;
  build_lattice(s, 4, 0.01, 0.0, 1.0, 0.05, 7);
  s.initialise();
  ASSERT_FALSE(s.features().friction);
  ASSERT_FALSE(s.features().damping);
  const double e0 = total_energy(s);
  constexpr int kSteps = 1000000, kEvery = 1000;
  std::vector<double> rec;
  double max_overlap = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    s.step();
    if ((k + 1) % kEvery) continue;
    rec.push_back(total_energy(s));
    const ParticleStore& p = s.particles();
    const PairList& pl = s.pairs();
    for (std::size_t c = 0; c < pl.size(); ++c) {
      const int i = pl.i[c], j = pl.j[c];
      const double d = std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]);
      max_overlap = std::max(max_overlap, 2 * kR - d);
    }
  }
  // omega of two spheres at the largest overlap: k = dF/d(delta) = 2 E* sqrt(R* delta),
  // m* = m/2, E* = E / (2 (1 - nu^2)), R* = R/2.
  const double e_star = 1.0e8 / (2 * (1 - 0.09)), r_star = kR / 2;
  const double m = 2500.0 * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const double omega = std::sqrt(2 * e_star * std::sqrt(r_star * max_overlap) / (m / 2));
  const double bound = std::pow(omega * s.params.dt, 2) / 4;
  double worst = 0.0;
  for (double e : rec) worst = std::max(worst, std::abs(e - e0) / e0);
  const std::size_t tenth = rec.size() / 10;
  double first = 0, last = 0;
  for (std::size_t k = 0; k < tenth; ++k) first += rec[k], last += rec[rec.size() - 1 - k];
  const double drift = std::abs(last - first) / tenth / e0;
  RecordProperty("omega_dt", std::to_string(omega * s.params.dt));
  RecordProperty("worst_relative_error", std::to_string(worst));
  RecordProperty("drift", std::to_string(drift));
  std::printf("omega dt %.4f, bound %.3e, worst |E - E0|/E0 %.3e, drift %.3e\n",
              omega * s.params.dt, bound, worst, drift);
  EXPECT_LT(worst, bound);
  EXPECT_LT(drift, 0.1 * bound);
  // And the error is an oscillation, not a trend: the drift of the mean is a small part of
  // the largest excursion.
  EXPECT_LT(drift, 0.1 * worst);
}

// A packing settled under gravity stays where it is: over 10^5 further steps no sphere moves
// more than 1e-4 of its radius and the kinetic energy does not grow (frictional
// contacts hold through their Mindlin springs; no creep from the integration).
TEST(LongRun, StaticPackingUnderGravityStaysAtRest) {
  Simulation s;
  const std::uint32_t m = add_material(s, "soft", 1.0e7, 0.3, 2500.0);
  const std::uint32_t w = add_rigid(s, "wall");
  s.materials.set_default(0.5, 0.3);
  dem::test::add_random_cloud(s, m, 5, 5, 4, 0.9 * kR, 1.1 * kR, 0.0, 11, 1.05);
  const double L = 5 * 2 * 1.1 * kR * 1.05;
  add_box_walls(s, w, Vec3(L, L, 4 * L));
  s.params.gravity = Vec3(0, 0, -9.81);
  s.params.dt = 0.2 * s.rayleigh_time_step();
  s.params.skin = 0.1 * kR;
  s.initialise();
  const double m_g_r = 2500.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(kR, 4) * 9.81;
  // Settle with Cundall's local damping and a viscous drag (which also stops a sphere
  // rolling freely on the floor) until no sphere moves faster than 10 nm/s, then switch both
  // off: what follows has only the contacts' own (restitution) damping.
  const std::size_t n = s.particles().size();
  const ParticleStore& p = s.particles();
  s.params.local_damping = 0.7;
  s.params.global_damping = 50.0;  // [1/s]
  auto fastest = [&] {
    double v = 0.0;
    for (std::size_t q = 0; q < n; ++q) v = std::max(v, std::hypot(p.vx[q], p.vy[q], p.vz[q]));
    return v;
  };
  int settle = 0;
  for (; settle < 600000; ++settle) {
    s.step();
    if (settle % 1000 == 0 && settle > 20000 && fastest() < 1e-8) break;
  }
  ASSERT_LT(settle, 600000) << "the packing did not settle";
  s.params.local_damping = s.params.global_damping = 0.0;
  std::vector<double> x0(n), y0(n), z0(n);
  std::vector<std::uint64_t> id(n);
  for (std::size_t q = 0; q < n; ++q)
    x0[q] = p.x[q], y0[q] = p.y[q], z0[q] = p.z[q], id[q] = p.id[q];
  const double ke0 = s.kinetic_energy_translational();
  double ke_max = 0.0;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    if (k % 1000 == 0) ke_max = std::max(ke_max, s.kinetic_energy_translational());
  }
  double moved = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t now = s.index_of_id(id[q]);  // reordering may have moved it
    moved = std::max(moved, std::hypot(p.x[now] - x0[q], p.y[now] - y0[q], p.z[now] - z0[q]));
  }
  std::printf(
      "settled after %d steps; over 1e5 more steps: largest move %.3e m (%.2e r), "
      "kinetic energy %.3e -> max %.3e J\n",
      settle, moved, moved / kR, ke0, ke_max);
  EXPECT_LT(moved, 1e-4 * 0.9 * kR);
  EXPECT_LE(ke_max, std::max(ke0, 1e-6 * m_g_r * double(n)));
}

// Loading then unloading a frictionless packing quasi-statically by the same wall path
// brings it back: the wall force and every sphere return to where they started (the
// elastic response is path-independent; damping removes the waves). Drift here would mean
// the integrator or the wall update does not retrace.
TEST(LongRun, LoadingThenUnloadingReturnsWithoutDrift) {
  Simulation s;
  const double a = build_lattice(s, 4, 0.005, 0.0, 0.3, 0.0, 3);
  s.initialise();
  PlanarWall& top = s.walls[5];  // z+ (add_box_walls order: x-, x+, y-, y+, z-, z+)
  ASSERT_EQ(top.name, "wz+");
  const std::size_t n = s.particles().size();
  // Rest first (the lattice starts squeezed, so it rings).
  for (int k = 0; k < 50000; ++k) s.step();
  const double f0 = top.force.z();
  std::vector<double> z_start(n);
  std::vector<std::uint64_t> id(n);
  const ParticleStore& p = s.particles();
  for (std::size_t q = 0; q < n; ++q) z_start[q] = p.z[q], id[q] = p.id[q];
  // Compress by 0.2% of the height in 50,000 steps, hold, release by the same path, rest.
  const int kMove = 50000;
  const double v = 0.002 * 4 * a / (kMove * s.params.dt);
  top.velocity = Vec3(0, 0, -v);
  for (int k = 0; k < kMove; ++k) s.step();
  const double f_loaded = top.force.z();
  top.velocity = Vec3::Zero();
  for (int k = 0; k < 20000; ++k) s.step();
  top.velocity = Vec3(0, 0, v);
  for (int k = 0; k < kMove; ++k) s.step();
  top.velocity = Vec3::Zero();
  for (int k = 0; k < 50000; ++k) s.step();
  double moved = 0.0;
  for (std::size_t q = 0; q < n; ++q)
    moved = std::max(moved, std::abs(p.z[s.index_of_id(id[q])] - z_start[q]));
  const double f1 = top.force.z();
  std::printf("wall force %.6e N -> loaded %.6e N -> unloaded %.6e N; largest move %.3e m\n", f0,
              f_loaded, f1, moved);
  EXPECT_GT(std::abs(f_loaded), 1.5 * std::abs(f0)) << "the cycle must load the packing";
  EXPECT_NEAR(f1, f0, 1e-3 * std::abs(f0));
  EXPECT_LT(moved, 1e-4 * kR);
}
