// The stress-controlled membrane (Cui et al. 2007, Figs 2 and 3): selection rule, pressure
// equilibrium, force sum, update policy, determinism.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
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
  const auto in = membrane::select_membrane(rho, z, r, outer, 2.0);
  EXPECT_FALSE(in[0]) << "inside the zone: not a membrane sphere";
  EXPECT_FALSE(in[1]) << "it has a neighbour further out";
  EXPECT_TRUE(in[2]);
  EXPECT_TRUE(in[3]) << "a lone outer sphere is a membrane sphere";
  // The zone follows the envelope per band: a necked band still has its membrane.
  const std::vector<double> rho2{10.0, 6.0, 10.0}, z2{0.0, 10.0, 20.0};
  const auto in2 = membrane::select_membrane(rho2, z2, std::vector<double>(3, 1.0),
                                             std::vector<bool>(3, false), 2.0);
  EXPECT_TRUE(in2[0] && in2[1] && in2[2]);
}

namespace {

struct Confined {
  Simulation sim;
  std::shared_ptr<Membrane> membrane;
};

// A loose quadrant packing between two fixed platens, confined by the membrane alone.
void confined(Confined& c, double pressure, double tolerance, double limit, int threads_min) {
  Simulation& s = c.sim;
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  const auto rigid = dem::test::add_rigid(s, "platen");
  s.materials.set_default(0.2, 0.5);
  s.materials.set_pair(m, rigid, 0.0, 0.5);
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
  EXPECT_NEAR(m.total_force(), p * m.lateral_area(), 1e-9 * p * m.lateral_area());
  EXPECT_LT(m.last_update().coverage_error, 1e-9);
  // At rest the internal radial stress is the confining pressure.
  EXPECT_LT(c.sim.kinetic_energy_translational(), 1e-9);
  EXPECT_NEAR(m.radial_stress(c.sim), p, 0.02 * p);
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
        EXPECT_GT(std::abs(u.radial_stress - p), 0.05 * p);
      }
    }
  }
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
