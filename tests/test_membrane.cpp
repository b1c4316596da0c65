// The stress-controlled membrane (Cui et al. 2007, Figs 2 and 3): selection rule, pressure
// equilibrium, force sum, update policy, determinism.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <map>
#include <numbers>

#include "dem/boundaries/periodic_wedge.hpp"
#include "dem/membrane/membrane.hpp"
#include "test_support.hpp"

using namespace dem;
using membrane::Membrane;
using membrane::MembraneParams;

TEST(MembraneSelection, OuterNeighbourExcludesLoneOuterSphereIncluded) {
  // Four spheres of r = 1 at one height: an inner one (rho 5), one in the zone with a
  // neighbour further out (rho 9), that neighbour (rho 10.5) and a lone outer sphere (rho 10).
  const std::vector<double> rho{5.0, 9.0, 10.5, 10.0}, z{0.0, 0.0, 0.0, 5.0}, r(4, 1.0);
  const std::vector<bool> outer{false, true, false, false};
  const std::vector<double> phi(4, 0.0);
  const membrane::SelectionSector one_slice{0.01, false};
  const auto in = membrane::select_membrane(rho, phi, z, r, outer, 2.0, one_slice);
  EXPECT_FALSE(in[0]) << "inside the zone: not a membrane sphere";
  EXPECT_FALSE(in[1]) << "it has a neighbour further out";
  EXPECT_TRUE(in[2]);
  EXPECT_TRUE(in[3]) << "a lone outer sphere is a membrane sphere";
  // The zone follows the envelope per band: a necked band still has its membrane.
  const std::vector<double> rho2{10.0, 6.0, 10.0}, z2{0.0, 10.0, 20.0};
  const auto in2 =
      membrane::select_membrane(rho2, std::vector<double>(3, 0.0), z2, std::vector<double>(3, 1.0),
                                std::vector<bool>(3, false), 2.0, one_slice);
  EXPECT_TRUE(in2[0] && in2[1] && in2[2]);
}

TEST(MembraneSelection, ZoneFollowsTheEnvelopeAroundTheCircumference) {
  // A full ring of r = 1 spheres at one height, round (rho 20) but for one sphere that
  // stands 3 out (rho 23), and an inner ring at rho 17 that has no outward contacts (a
  // rattler layer, say). With zone thickness 2, an envelope taken over the whole
  // circumference (24) would leave the ring opposite the outlier out of the membrane; the
  // local envelope keeps every outer sphere in it and every inner sphere out.
  std::vector<double> rho, phi, z, r;
  const int n = 60;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * (k + 0.5) / n;
    rho.push_back(k == 0 ? 23.0 : 20.0), phi.push_back(a), z.push_back(0.0), r.push_back(1.0);
    rho.push_back(17.0), phi.push_back(a), z.push_back(0.0), r.push_back(1.0);
  }
  const std::vector<bool> outer(rho.size(), false);
  const auto in = membrane::select_membrane(
      rho, phi, z, r, outer, 2.0, membrane::SelectionSector{2.0 * std::numbers::pi, true});
  for (std::size_t q = 0; q < rho.size(); ++q) {
    const double a = phi[q];
    const bool near_outlier = a < 0.6 || a > 2.0 * std::numbers::pi - 0.6;
    if (rho[q] > 18.0 && !near_outlier) {
      EXPECT_TRUE(in[q]) << "outer sphere at phi " << a;
    }
    if (rho[q] < 18.0) {
      EXPECT_FALSE(in[q]) << "inner sphere at phi " << a;
    }
  }
  EXPECT_TRUE(in[0]) << "the outlier itself";
  // The band rule (one patch round the circumference) leaves the ring opposite out.
  const auto band = membrane::select_membrane(
      rho, phi, z, r, outer, 2.0, membrane::SelectionSector{2.0 * std::numbers::pi, true, false});
  EXPECT_FALSE(band[2 * (n / 2)]) << "the band rule keeps the sphere opposite the outlier";
}

namespace {

struct Confined {
  Simulation sim;
  std::shared_ptr<Membrane> membrane;
};

// A loose quadrant packing between two fixed platens, confined by the membrane alone.
void confined(Confined& c, double pressure, double tolerance, double limit, int threads_min,
              double platen_friction = 0.0) {
  Simulation& s = c.sim;
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  const auto rigid = dem::test::add_rigid(s, "platen");
  s.materials.set_default(0.2, 0.5);
  s.materials.set_pair(m, rigid, platen_friction, 0.5);
  const double H = 0.03;
  for (const auto& sp : dem::test::wedge_spheres(4, 220, 3, false, 0.0, 1.0, 0.03, H))
    s.add_particle(s.particles().size(), sp.x, sp.r, m);
  PlanarWall bottom = dem::test::floor_wall(rigid, 0.0), top = bottom;
  bottom.name = "bottom";
  top.name = "top";
  top.point = Vec3(0, 0, H);
  top.normal = Vec3(0, 0, -1);
  s.walls = {bottom, top};
  s.params.dt = 1e-5;
  s.params.skin = 3e-4;
  s.params.local_damping = 0.4;
  s.params.min_particles_per_thread = threads_min;
  s.set_ghost_source(std::make_unique<boundaries::PeriodicWedge>(4));
  MembraneParams p;
  p.pressure = pressure;
  p.sectors = 4;
  p.stress_tolerance = tolerance;
  p.displacement_limit = limit;
  p.check_interval = 50;
  c.membrane = std::make_shared<Membrane>(p);
  s.add_force_contributor(c.membrane);
  s.initialise();
}

}  // namespace

TEST(Membrane, ConfinesToRestAtItsPressure) {
  Confined c;
  const double p = 2e4;
  confined(c, p, 0.02, 0.0005, 1000);
  c.sim.run(30000);
  const Membrane& m = *c.membrane;
  EXPECT_GT(m.sphere_count(), 20u);
  // The forces add up to pressure times the lateral area of S' (exact coverage).
  EXPECT_NEAR(m.total_force(c.sim), p * m.lateral_area(), 1e-9 * p * m.lateral_area());
  EXPECT_LT(m.last_update().coverage_error, 1e-9);
  // At rest the internal radial stress is the confining pressure.
  EXPECT_LT(c.sim.kinetic_energy_translational(), 1e-9);
  EXPECT_NEAR(m.radial_stress(c.sim), p, 0.02 * p);
}

// Confined at twice the pressure and then unloaded, the specimen comes to rest with its ends
// held where the frictional platens let them: its internal radial stress (5% below the
// pressure here; above it in the triaxial scenes, docs/validation.md) is not the membrane's.
// The membrane's share of it (carried_stress: the walls' moment taken out) is the membrane's
// own moment.
TEST(Membrane, CarriedStressLeavesOutThePlatensFriction) {
  Confined c;
  const double p = 2e4;
  confined(c, 2.0 * p, 1e9, 0.0005, 1000, 0.5);
  c.sim.run(15000);
  c.membrane->set_pressure(p);
  c.sim.run(15000);
  const Membrane& m = *c.membrane;
  ASSERT_LT(c.sim.kinetic_energy_translational(), 1e-9);
  // The membrane's own moment: p sum(A rho) / 2V, V the wedge of radius R_c between the
  // platens (the cells are on S', so the sum is p (sum A) R_c up to the spread of rho).
  const auto ids = m.member_ids(c.sim);
  const auto& q = c.sim.particles();
  double a_rho = 0.0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::size_t i = c.sim.index_of_id(ids[k]);
    a_rho += m.member_areas()[k] * std::hypot(q.x[i], q.y[i]);
  }
  const double rc = m.last_update().radius;
  const double h = c.sim.walls[1].point.z() - c.sim.walls[0].point.z();
  const double own = p * a_rho / (2.0 * 0.25 * std::numbers::pi * rc * rc * h);
  const double radial = m.radial_stress(c.sim), carried = m.carried_stress(c.sim);
  EXPECT_NEAR(carried, own, 1e-3 * p);
  EXPECT_GT(std::abs(radial - carried), 0.02 * p) << "the platens' friction carries part of it";
  // The walls' moment is friction only: its horizontal trace vanishes without friction.
  Confined f;
  confined(f, p, 1e9, 0.0005, 1000, 0.0);
  f.sim.run(300);
  const Mat3 w = f.sim.wall_moment();
  EXPECT_EQ(w(0, 0) + w(1, 1), 0.0);
}

// The walls' two sums against one sphere sliding on a frictional floor: the branch from the
// contact point and the contact point itself add up to the centre, f (x) x.
TEST(Membrane, WallVirialAndMomentAddUpToTheForceTimesTheCentre) {
  Simulation s;
  const auto m = dem::test::add_material(s, "m", 7e10, 0.3, 2700);
  const auto rigid = dem::test::add_rigid(s, "floor");
  s.materials.set_default(0.3, 0.5);
  s.params.dt = 1e-8;
  s.params.skin = 1e-4;
  s.walls.push_back(dem::test::floor_wall(rigid, 0.0));
  const double r = 0.002;
  s.add_particle(1, Vec3(0.03, -0.02, r - 1e-6), r, m, Vec3(0.5, 0.2, 0.0));
  s.initialise();
  s.run(20);
  const Vec3 f = s.walls[0].force;  // on the wall: minus the force on the sphere
  ASSERT_GT(std::hypot(f.x(), f.y()), 1e-3 * std::abs(f.z())) << "the contact is sliding";
  const auto& q = s.particles();
  const Vec3 x(q.x[0], q.y[0], q.z[0]);
  const Mat3 want = -f * x.transpose();
  const Mat3 got = s.wall_virial() + s.wall_moment();
  EXPECT_LT((got - want).norm(), 1e-12 * want.norm());
  // Horizontal trace of the moment: the friction's, f_t . x_c.
  const Mat3 w = s.wall_moment();
  EXPECT_NEAR(w(0, 0) + w(1, 1), -(f.x() * x.x() + f.y() * x.y()), 1e-12 * f.norm());
}

TEST(Membrane, UpdatePolicyFiresOnEachTriggerAndNotOtherwise) {
  const double p = 2e4;
  {
    // Huge limits: only the start update.
    Confined c;
    confined(c, p, 1e9, 1.0, 1000);
    c.sim.run(2000);
    EXPECT_EQ(c.membrane->updates(), 1u);
  }
  {
    // Displacement only: a loose packing moves a lot at first.
    Confined c;
    confined(c, p, 1e9, 0.0002, 1000);
    c.sim.run(2000);
    EXPECT_GT(c.membrane->updates(), 2u);
    for (const auto& u : c.membrane->history())
      EXPECT_TRUE(u.trigger == "start" || u.trigger == "displacement") << u.trigger;
  }
  {
    // Stress only: at first the loose packing carries no radial stress at all.
    Confined c;
    confined(c, p, 0.05, 1.0, 1000);
    c.sim.run(2000);
    EXPECT_GT(c.membrane->updates(), 2u);
    for (const auto& u : c.membrane->history()) {
      EXPECT_TRUE(u.trigger == "start" || u.trigger == "stress") << u.trigger;
      if (u.trigger == "stress") {
        EXPECT_GT(std::abs(u.carried_stress - p), 0.05 * p);
      }
    }
  }
}

// The displacement trigger against an independent oracle: the positions recorded at each
// update (by id; through the periodic planes the nearest image counts). The membrane skips
// its pass over all spheres while a bound says no sphere can have moved the limit, so this
// checks the bound never hides a trigger and never fires one early.
TEST(Membrane, DisplacementTriggerFiresExactlyWhenASphereHasMovedTheLimit) {
  Confined c;
  const double limit = 0.0002;
  confined(c, 2e4, 1e9, limit, 1000);
  const auto& p = c.sim.particles();
  const boundaries::PeriodicWedge wedge(4);
  std::map<std::uint64_t, Vec3> ref;
  auto record = [&] {
    ref.clear();
    for (std::size_t q = 0; q < p.n_real; ++q) ref[p.id[q]] = Vec3(p.x[q], p.y[q], p.z[q]);
  };
  auto worst = [&] {
    double w = 0.0;
    for (std::size_t q = 0; q < p.n_real; ++q) {
      const Vec3 x(p.x[q], p.y[q], p.z[q]), r = ref.at(p.id[q]);
      double best = 1e300;
      for (const Mat3& rot : wedge.images().rotation) best = std::min(best, (x - rot * r).norm());
      w = std::max(w, best);
    }
    return w;
  };
  record();
  std::size_t fired = 0, quiet = 0, rebuilds_between = 0;
  const std::uint64_t rebuilds0 = c.sim.counters().rebuilds;
  for (int s = 0; s < 4000; ++s) {
    const std::size_t before = c.membrane->updates();
    c.sim.step();
    const double w = worst();
    if (c.membrane->updates() > before) {
      EXPECT_EQ(c.membrane->last_update().trigger, "displacement");
      EXPECT_GT(w, limit * (1 - 1e-12)) << "step " << s << ": fired early";
      ++fired;
      record();
    } else {
      EXPECT_LE(w, limit * (1 + 1e-12)) << "step " << s << ": a trigger was missed";
      ++quiet;
    }
  }
  rebuilds_between = c.sim.counters().rebuilds - rebuilds0;
  EXPECT_GT(fired, 10u);
  EXPECT_GT(quiet, 1000u);
  EXPECT_GT(rebuilds_between, 5u) << "the bound must also be tested across rebuilds";
}

TEST(Membrane, BitIdenticalAcrossThreadCounts) {
  dem::test::expect_same_bits_across_threads([] {
    Confined c;
    confined(c, 2e4, 0.05, 0.0003, 1);
    c.sim.run(600);  // several membrane updates (the loose packing moves fast)
    EXPECT_GT(c.membrane->updates(), 2u);
    auto out = dem::test::state_bits(c.sim.particles());
    out.push_back(double(c.membrane->updates()));
    return out;
  });
}

TEST(Membrane, CellsEndAtRigidRadialWalls) {
  // Between rigid radial walls the cells are clipped at the wedge ends: they still cover S'
  // to round-off, no cell vertex lies beyond s = 0 or s = width, and the end cells differ from
  // the periodic ones (which reach across the ends).
  auto build = [](bool walls, Simulation& s) {
    const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
    const auto rigid = dem::test::add_rigid(s, "platen");
    for (const auto& sp : dem::test::wedge_spheres(4, 220, 5, false, 0.0, 1.0, 0.03, 0.03))
      s.add_particle(s.particles().size(), sp.x, sp.r, m);
    PlanarWall bottom = dem::test::floor_wall(rigid, 0.0), top = bottom;
    bottom.name = "bottom";
    top.name = "top";
    top.point = Vec3(0, 0, 0.03);
    top.normal = Vec3(0, 0, -1);
    s.walls = {bottom, top};
    s.params.dt = 1e-5;
    s.params.skin = 3e-4;
    MembraneParams p;
    p.pressure = 1e4;
    p.sectors = 4;
    p.radial_walls = walls;
    auto mem = std::make_shared<Membrane>(p);
    s.add_force_contributor(mem);
    s.initialise();
    mem->update(s, "start");
    return mem;
  };
  Simulation sw, sp;
  const auto walls = build(true, sw), periodic = build(false, sp);
  EXPECT_LT(walls->last_update().coverage_error, 1e-9);
  EXPECT_LT(periodic->last_update().coverage_error, 1e-9);
  ASSERT_EQ(walls->sphere_count(), periodic->sphere_count());
  double differ = 0.0;
  for (std::size_t k = 0; k < walls->member_areas().size(); ++k)
    differ = std::max(differ, std::abs(walls->member_areas()[k] - periodic->member_areas()[k]));
  EXPECT_GT(differ, 1e-7);
  const std::string path = ::testing::TempDir() + "/walls_cells.csv";
  walls->write_cells(sw, path);
  std::FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_TRUE(f);
  char line[512];
  double width = 0.0, smin = 1e9, smax = -1e9;
  ASSERT_TRUE(std::fgets(line, sizeof line, f));
  std::sscanf(std::strstr(line, "width") + 6, "%lf", &width);
  ASSERT_TRUE(std::fgets(line, sizeof line, f));  // column names
  while (std::fgets(line, sizeof line, f)) {
    double v[8];
    unsigned long long id;
    if (std::sscanf(line, "%llu,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &id, &v[0], &v[1], &v[2], &v[3],
                    &v[4], &v[5], &v[6]) == 8) {
      smin = std::min(smin, v[5]);
      smax = std::max(smax, v[5]);
    }
  }
  std::fclose(f);
  EXPECT_GT(width, 0.0);
  EXPECT_GE(smin, -1e-12);
  EXPECT_LE(smax, width + 1e-12);
}
