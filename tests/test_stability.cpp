// Numerical-stability checks: each failure is provoked and its message asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dem/stability.hpp"
#include "test_support.hpp"

using namespace dem;

namespace {

// A small dense box of spheres (as in the determinism test), at rest.
void packing(Simulation& s, double v = 0.0) {
  const auto m = dem::test::add_material(s, "steel", 2e11, 0.28, 7800);
  s.materials.set_default(0.1, 0.5);
  dem::test::add_random_cloud(s, m, 5, 5, 5, 0.0024, 0.0025, v, 1, 1.0);
  dem::test::add_box_walls(s, m, Vec3(5, 5, 5) * 2 * 0.0025);
  s.params.skin = 2e-4;
}

std::string failure(Simulation& s, std::uint64_t steps, StabilityLimits lim = {}) {
  s.initialise();
  StabilityGuard g(s, lim);
  try {
    g.check(s);
    for (std::uint64_t k = 0; k < steps; ++k) {
      s.step();
      g.check(s);
    }
  } catch (const StabilityError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Stability, TimeStepAboveTheLimit) {
  Simulation s;
  packing(s, 0.5);
  s.params.dt = 30 * s.rayleigh_time_step();
  const std::string m = failure(s, 2000);
  ASSERT_FALSE(m.empty()) << "a time step 30 x Rayleigh must be caught";
  EXPECT_NE(m.find("step "), std::string::npos) << m;
  EXPECT_NE(m.find("dt_rayleigh_fraction"), std::string::npos) << m;
}

TEST(Stability, InitialOverlapOfHalfARadius) {
  Simulation s;
  const auto m = dem::test::add_material(s, "steel", 2e11, 0.28, 7800);
  s.add_particle(7, Vec3(0, 0, 0), 0.001, m);
  s.add_particle(9, Vec3(0.0015, 0, 0), 0.001, m);
  s.params.dt = 1e-8;
  s.params.skin = 1e-4;
  const std::string msg = failure(s, 10);
  EXPECT_NE(msg.find("step 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("spheres 7 and 9 overlap by 0.5 of the smaller radius"), std::string::npos)
      << msg;
}

TEST(Stability, SphereFiredAtOneKilometrePerSecond) {
  Simulation s;
  packing(s);
  s.add_particle(999, Vec3(0.0125, 0.0125, 0.04), 0.0025, 0, Vec3(0, 0, -1000));
  s.walls.back().point.z() = 0.05;  // room for the projectile above the packing
  s.params.dt = 0.2 * s.rayleigh_time_step();
  const std::string msg = failure(s, 5000);
  ASSERT_FALSE(msg.empty());
  EXPECT_NE(msg.find("999"), std::string::npos) << msg;  // the projectile itself
  EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
}

TEST(Stability, NaNInAVelocity) {
  Simulation s;
  packing(s);
  s.params.dt = 0.2 * s.rayleigh_time_step();
  s.initialise();
  StabilityGuard g(s, {});
  s.run(10);
  auto& p = s.particles();
  p.vx[3] = std::numeric_limits<double>::quiet_NaN();
  const std::uint64_t id = p.id[3];
  try {
    g.check(s);
    FAIL() << "NaN not detected";
  } catch (const StabilityError& e) {
    EXPECT_NE(std::string(e.what()).find("sphere " + std::to_string(id) + " has a non-finite"),
              std::string::npos)
        << e.what();
  }
}

TEST(Stability, WallMovingThroughThePacking) {
  Simulation s;
  packing(s);
  s.walls.back().velocity = Vec3(0, 0, -50.0);  // the top wall rams down at 50 m/s
  s.params.dt = 0.2 * s.rayleigh_time_step();
  const std::string msg = failure(s, 20000);
  ASSERT_FALSE(msg.empty());
  EXPECT_TRUE(msg.find("overlap") != std::string::npos ||
              msg.find("left the domain") != std::string::npos)
      << msg;
}

TEST(Stability, QuietRunPasses) {
  Simulation s;
  packing(s, 0.01);
  s.params.dt = 0.2 * s.rayleigh_time_step();
  EXPECT_EQ(failure(s, 2000), "");
}

// A wall of finite extent (a rigid radial wall, say): a sphere deep in it is caught inside
// the extent and left alone outside it, by the fast pass and the detailed loops alike.
TEST(Stability, BoundedWallOnlyWithinItsExtent) {
  auto check_at = [](double x) {
    Simulation s;
    const auto m = dem::test::add_material(s, "steel", 2e11, 0.28, 7800);
    s.materials.set_default(0.1, 0.5);
    s.add_particle(1, Vec3(x, 0.0, 0.00125), 0.0025, m);  // half a radius into the plane
    PlanarWall w;
    w.name = "patch";
    w.point = Vec3::Zero();
    w.normal = Vec3(0, 0, 1);
    w.u_axis = Vec3(1, 0, 0);
    w.v_axis = Vec3(0, 1, 0);
    w.u_min = w.v_min = -0.01;
    w.u_max = w.v_max = 0.01;
    w.material = m;
    s.walls.push_back(w);
    s.params.dt = 1e-7;
    s.params.skin = 2e-4;
    s.initialise();
    StabilityGuard g(s, StabilityLimits{});
    try {
      g.check(s);
    } catch (const StabilityError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(check_at(0.0).find("overlaps wall 'patch'"), std::string::npos) << check_at(0.0);
  EXPECT_EQ(check_at(0.02), "");
}
