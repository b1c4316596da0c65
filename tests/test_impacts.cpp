// Chung & Ooi (2011) impact benchmarks (inputs and analytical values:
// ../shared/research/validation.md §1 and §3.3).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/simulation.hpp"
#include "test_support.hpp"

using namespace dem;
using dem::test::add_material;
using dem::test::add_rigid;

namespace {

struct Impact {
  double peak_force = 0, max_overlap = 0, duration = 0;
  Vec3 v_after, w_after;
  double energy_before = 0, energy_after = 0;
};

// Hertz collision (validation.md §3.3).
struct Hertz {
  double delta_max, f_max, t_c;
};
Hertz hertz(double e_star, double r_star, double m_star, double v) {
  const double dm = std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
  return {dm, 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(dm, 1.5),
          2.9432 * std::pow(15.0 * m_star / (16.0 * e_star * std::sqrt(r_star)), 0.4) *
              std::pow(v, -0.2)};
}

double mass(double rho, double r) {
  return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

// Runs until the contact has opened again; records peak force, overlap and duration.
template <class Overlap, class Force>
Impact run_impact(Simulation& s, Overlap overlap, Force force, std::uint64_t watch_id) {
  s.initialise();
  const std::size_t watch = s.index_of_id(watch_id);
  Impact r;
  r.energy_before = s.kinetic_energy_translational() + s.kinetic_energy_rotational();
  bool started = false;
  double t_start = 0;
  double prev_d = overlap();
  for (int k = 0; k < 5000000; ++k) {
    s.step();
    const double d = overlap();
    const double t = s.counters().time;
    if (!started && d > 0) {
      started = true;
      // Linear interpolation of the first zero crossing of the overlap.
      t_start = t - s.params.dt * d / (d - prev_d);
    }
    if (started) {
      r.peak_force = std::max(r.peak_force, force());
      r.max_overlap = std::max(r.max_overlap, d);
      if (d <= 0) {
        r.duration = (t - s.params.dt * d / (d - prev_d)) - t_start;
        break;
      }
    }
    prev_d = d;
  }
  const auto& p = s.particles();
  r.v_after = Vec3(p.vx[watch], p.vy[watch], p.vz[watch]);
  r.w_after = Vec3(p.wx[watch], p.wy[watch], p.wz[watch]);
  r.energy_after = s.kinetic_energy_translational() + s.kinetic_energy_rotational();
  return r;
}

// Sphere 1 (radius R, falling at v) meets sphere 2 below it: of the same size and density,
// coming up at v (tests 1 and 7), or, with `big` (test 8), of 5 R and 1000 times the density
// (the same elastic constants: the paper's case B), at rest.
Impact sphere_sphere(double E, double nu, double rho, double R, double v, double e, double mu,
                     double dt, const Vec3& w1 = Vec3::Zero(), const Vec3& w2 = Vec3::Zero(),
                     bool big = false) {
  Simulation s;
  const auto m = add_material(s, "m", E, nu, rho);
  const auto m2 = big ? add_material(s, "big", E, nu, 1000 * rho) : m;
  const double R2 = big ? 5 * R : R;
  s.materials.set_default(mu, e);
  s.params.dt = dt;
  s.params.skin = 0.2 * R;
  s.add_particle(1, Vec3(0, 0, R), R, m, Vec3(0, 0, -v), w1);
  s.add_particle(2, Vec3(0, 0, -R2), R2, m2, Vec3(0, 0, big ? 0.0 : v), w2);
  auto overlap = [&] {
    const auto& p = s.particles();
    return R + R2 - std::abs(p.z[0] - p.z[1]);
  };
  auto force = [&] { return std::abs(s.pairs().fz.size() ? s.pairs().fz[0] : 0.0); };
  return run_impact(s, overlap, force, 1);
}

Impact sphere_wall(double E, double nu, double rho, double R, const Vec3& v, double e, double mu,
                   double dt, const Vec3& w = Vec3::Zero()) {
  Simulation s;
  const auto m = add_material(s, "m", E, nu, rho);
  const auto wall = add_rigid(s, "rigid");
  s.materials.set_default(mu, e);
  s.params.dt = dt;
  s.params.skin = 0.2 * R;
  s.walls.push_back(dem::test::floor_wall(wall));
  s.add_particle(1, Vec3(0, 0, R), R, m, v, w);
  auto overlap = [&] { return R - s.particles().z[0]; };
  auto force = [&] { return s.walls[0].force.norm(); };
  return run_impact(s, overlap, force, 1);
}

// Test 6 / 8: beta = -(v_y' + R w_x') / (R w) of a sphere with spin w about x.
double beta_of(const Impact& r, double R, double w) {
  return -(r.v_after.y() + R * r.w_after.x()) / (R * w);
}

void expect_rel(double got, double want, double tol, const char* what) {
  EXPECT_NEAR(got, want, tol * std::abs(want)) << what;
}

}  // namespace

// Test 1: elastic normal impact of two identical spheres at +-10 m/s.
TEST(ChungOoi, Test1ElasticSphereSphere) {
  struct M {
    const char* name;
    double E, nu, rho;
  };
  for (const M& m : {M{"glass", 4.8e10, 0.20, 2800}, M{"limestone", 2.0e10, 0.25, 2500}}) {
    const double R = 0.010;
    const Impact r = sphere_sphere(m.E, m.nu, m.rho, R, 10.0, 1.0, 0.35, 1e-8);
    const double e_star = m.E / (2 * (1 - m.nu * m.nu));
    const Hertz h = hertz(e_star, R / 2, mass(m.rho, R) / 2, 20.0);
    SCOPED_TRACE(m.name);
    expect_rel(r.peak_force, h.f_max, 0.005, "peak force");
    expect_rel(r.max_overlap, h.delta_max, 0.005, "largest overlap");
    expect_rel(r.duration, h.t_c, 0.005, "contact duration");
    expect_rel(r.energy_after, r.energy_before, 1e-4, "energy");
  }
  // The table of validation.md §1.3 for glass.
  const Hertz g = hertz(2.5e10, 0.005, mass(2800, 0.01) / 2, 20.0);
  EXPECT_NEAR(g.f_max, 10.697e3, 5.0);
  EXPECT_NEAR(g.delta_max, 274.11e-6, 0.05e-6);
  EXPECT_NEAR(g.t_c, 40.34e-6, 0.01e-6);
}

// Test 2: elastic normal impact of a sphere on a rigid plane at 0.2 m/s.
TEST(ChungOoi, Test2ElasticSphereWall) {
  struct M {
    const char* name;
    double E, nu, rho, f_max, d_max, t_c;
  };
  for (const M& m : {M{"Al alloy", 7.0e10, 0.30, 2699, 11.370e3, 49.72e-6, 731.7e-6},
                     M{"Mg alloy", 4.0e10, 0.35, 1800, 7.233e3, 52.12e-6, 767.1e-6}}) {
    const double R = 0.10;
    const Impact r = sphere_wall(m.E, m.nu, m.rho, R, Vec3(0, 0, -0.2), 1.0, 0.0, 1e-7);
    SCOPED_TRACE(m.name);
    expect_rel(r.peak_force, m.f_max, 0.005, "peak force");
    expect_rel(r.max_overlap, m.d_max, 0.005, "largest overlap");
    expect_rel(r.duration, m.t_c, 0.005, "contact duration");
    expect_rel(r.energy_after, r.energy_before, 1e-4, "energy");
  }
}

// Test 3: normal restitution on a rigid plane at 3.9 m/s.
TEST(ChungOoi, Test3Restitution) {
  struct M {
    const char* name;
    double E, nu, rho;
  };
  for (const M& m : {M{"Al oxide", 3.8e11, 0.23, 4000}, M{"cast iron", 1.0e11, 0.25, 7000}})
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      const Impact r = sphere_wall(m.E, m.nu, m.rho, 0.0025, Vec3(0, 0, -3.9), e, 0.0, 2e-9);
      SCOPED_TRACE(std::string(m.name) + " e=" + std::to_string(e));
      expect_rel(r.v_after.z() / 3.9, e, 0.01, "restitution");
    }
}

// Test 4: oblique impact at constant speed 3.9 m/s; where the contact slides throughout
// (incidence >= 40 degrees) the rebound follows the rigid-body gross-sliding limits.
TEST(ChungOoi, Test4ObliqueImpactGrossSliding) {
  const double E = 3.8e11, nu = 0.23, rho = 4000, R = 0.0025, v = 3.9, e = 0.98, mu = 0.092;
  for (double deg = 40; deg <= 85; deg += 5) {
    const double th = deg * std::numbers::pi / 180;
    const Vec3 v0(v * std::sin(th), 0, -v * std::cos(th));
    const Impact r = sphere_wall(E, nu, rho, R, v0, e, mu, 2e-9);
    SCOPED_TRACE("incidence " + std::to_string(deg));
    const double et_lim = 1.0 - mu * (1 + e) / std::tan(th);
    const double w_lim = 2.5 * mu * (1 + e) * v * std::cos(th) / R;
    expect_rel(r.v_after.x() / v0.x(), et_lim, 0.02, "tangential restitution");
    // A sphere sliding in +x under friction spins up about +y.
    expect_rel(r.w_after.y(), w_lim, 0.02, "rebound spin");
    EXPECT_NEAR(r.v_after.z() / -v0.z(), e, 0.01 * e);
  }
}

// Test 5: 0.01 mm steel spheres at v_n = 5 m/s; where the contact slides throughout
// (psi1 = v_t / (mu v_n) >= 7), the rebound spin is -2.5 (1 + e) mu v_n / R and the contact
// point leaves at v_t - 3.5 mu (1 + e) v_n. (1% and 0.02: the torque arm is R - delta/2, and
// delta / 2R = 0.3% at the peak.) In partial slip the spin stays between 0 and the limit.
TEST(ChungOoi, Test5TinySpheresGrossSlidingLimits) {
  const double E = 2.08e11, nu = 0.30, rho = 7850, R = 1e-5, vn = 5.0, mu = 0.3;
  const double dt = 9.5e-12;  // about a 4,000th of the contact
  for (double vt : {1.5, 12.0, 21.0}) {
    SCOPED_TRACE("v_t " + std::to_string(vt));
    const Impact r = sphere_wall(E, nu, rho, R, Vec3(vt, 0, -vn), 1.0, mu, dt);
    const double psi1 = vt / (mu * vn), spin = -R * r.w_after.y() / (mu * vn);
    const double psi2 = (r.v_after.x() - R * r.w_after.y()) / (mu * r.v_after.z());
    EXPECT_NEAR(r.v_after.z(), vn, 1e-6 * vn);  // e = 1
    if (psi1 >= 7) {
      expect_rel(spin, -5.0, 0.01, "normalised rebound spin");
      EXPECT_NEAR(psi2, psi1 - 7.0, 0.02);
    } else {
      EXPECT_LT(spin, 0.0);
      EXPECT_GT(spin, -5.0);
    }
  }
}

// Test 6: where the spinning sphere's contact point slides throughout (x = 3.5 mu (1 + e)
// v_n / (R w) < 1), beta is x - 1; test 8 (the same on a sphere of 5 R, 1000 times denser):
// the rigid-body limits do not depend on what is hit, and the Mindlin ratio k_t / k_n is the
// same for a rigid plane and for two spheres of one material, so beta repeats test 6's.
TEST(ChungOoi, Test6And8SpinningSphereOnAPlaneAndOnASphere) {
  const double E = 7.0e10, nu = 0.33, rho = 2700, R = 0.1, vn = 0.2, e = 0.5, mu = 0.4;
  for (double w : {0.3, 2.0, 6.0, 21.0}) {
    SCOPED_TRACE("spin " + std::to_string(w));
    const Impact plane = sphere_wall(E, nu, rho, R, Vec3(0, 0, -vn), e, mu, 1e-7, Vec3(w, 0, 0));
    const Impact big =
        sphere_sphere(E, nu, rho, R, vn, e, mu, 1e-7, Vec3(w, 0, 0), Vec3::Zero(), true);
    const double x = 3.5 * mu * (1 + e) * vn / (R * w);
    const double b6 = beta_of(plane, R, w), b8 = beta_of(big, R, w);
    if (x < 1) {
      EXPECT_NEAR(b6, x - 1, 1e-3);
    }
    EXPECT_LE(b6, e + 1e-9);  // never above the sticking limit
    EXPECT_NEAR(b8, b6, 1e-3);
    EXPECT_NEAR(big.v_after.z(), e * vn, 0.01 * e * vn);
  }
}

// Test 7: two spheres with opposite spins meeting head on: the contact points move
// together, so nothing slides and the spins and tangential velocities are unchanged.
TEST(ChungOoi, Test7OppositeSpinsExactly) {
  for (double w : {0.175, 1.0, 3.5, 10.0, 21.0}) {
    const Impact r =
        sphere_sphere(7.0e10, 0.33, 2700, 0.10, 0.2, 0.5, 0.4, 5e-7, Vec3(w, 0, 0), Vec3(-w, 0, 0));
    EXPECT_DOUBLE_EQ(r.w_after.x(), w);
    EXPECT_EQ(r.v_after.x(), 0.0);
    EXPECT_EQ(r.v_after.y(), 0.0);
    EXPECT_NEAR(r.v_after.z(), 0.5 * 0.2, 0.01 * 0.1);  // restitution 0.5
  }
}
