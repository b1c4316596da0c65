// Thornton (1979): the strength of a face-centred-cubic array of uniform spheres in
// axisymmetric compression along a cube axis <100> (../shared/research/validation.md §2).
//
// Set-up. An FCC block whose cube axes are x, y, z (cube side a = 2 sqrt(2) r, spheres at
// (a/2)(i, j, k) with i + j + k even, i, j, k = 0 .. 2m, so that each face is a full (100)
// plane), spheres exactly touching, between six frictionless rigid walls that touch the faces.
// All six walls are servo-controlled to sigma3 (isotropic compression), then the bottom wall
// is fixed, the top wall moves down at a constant speed and the four lateral walls hold
// sigma3. Sphere–sphere friction mu, sphere–wall friction 0.
//
// Why this gives the analytical answer. Each sphere has 4 contacts perpendicular to z,
// normals (+-1, +-1, 0)/sqrt2, and 8 inclined at 45 degrees, (+-1, 0, +-1)/sqrt2 and
// (0, +-1, +-1)/sqrt2. Thornton's mechanism is the velocity gradient diag(1, 1, -1): the
// perpendicular contacts separate, and the inclined ones keep their overlap and slide, e.g.
// n = (1, 0, 1)/sqrt2 along s = (1, 0, -1)/sqrt2. The force of a sliding inclined contact on
// the sphere is then N (-n + mu s) = -N D n with D = diag(1 - mu, 1 - mu, 1 + mu), and the
// Love–Weber stress (the sum of f (x) n over the 8) is diag(2 (1 - mu), 2 (1 - mu), 4 (1 + mu)) N:
// sigma1/sigma3 = 2 (1 + mu)/(1 - mu), whatever the spread of the N between contacts, as
// long as x and y are alike. The walls stand in exactly for the missing neighbours: since
// -N D n is linear in n, the neighbours a face, edge or corner sphere lacks would push it with
// -N D (sum of their n), and for the neighbours cut off by (100) faces that sum is a
// combination of those faces' normals with positive weights, which frictionless walls can
// supply. Summed over a (100) cross-section of the cube, 4m(2m+1) inclined contacts carry
// N (1 + mu)/sqrt2 each across a z layer and 2m(2m+1) carry N (1 - mu)/sqrt2 across an x
// layer (the perpendicular ones are open), so even the total wall forces have the
// analytical ratio.
//
// Spins. In the infinite array no sphere spins: the friction torques of a sphere's sliding
// contacts cancel in pairs ((1,0,1) and (-1,0,-1) against (1,0,-1) and (-1,0,1), and so on). A
// sphere on one of the 12 edges of the block keeps only one of such a set of four, receives
// an unbalanced torque and rolls, and that disturbs the sliding of its neighbours two or three
// layers in. Measured with free spins, interior Love ratio / wall ratio at the peak:
//   m = 3, mu = 0.096: 2.4121 / 2.3887 (-0.52 % / -1.5 %)
//   m = 3, mu = 0.3:   3.6625 / 3.5527 (-1.4 % / -4.4 %)
//   m = 4, mu = 0.096: 2.4148 / 2.4008
//   m = 4, mu = 0.3:   3.6721 / 3.6076
// and interior inclined contacts stick with |f_t| down to 0.6 mu f_n. So the mechanism test
// integrates translations only (the kernel without rotation), which is exactly the kinematics
// of Thornton's mechanism; a second test keeps the spins and checks the mu = 0.096 case, which
// stays within 1 %.
//
// Measured (m = 3, spins locked), interior Love ratio / wall ratio at the peak:
//   mu = 0.096: 2.42277 / 2.42281 (analytical 2.42478: -0.08 % / -0.08 %);
//   mu = 0.3:   3.71124 / 3.71032 (analytical 3.71429: -0.08 % / -0.11 %).
// The shortfall is the change of geometry by the peak: the plateau after the peak falls by
// ~0.5 % per 1e-3 of axial strain, and the peak comes at ~2e-4. It is the same when loading
// twice as fast or twice as slowly, so the loading is quasi-static. The walls get the same 1 % as
// the interior: with spins locked the face, edge and corner spheres follow the mechanism too, so
// the edges of the finite block cost nothing beyond that geometric 0.1 % (with free spins they
// cost 1.5-4.4 %, above).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "dem/boundaries/platens.hpp"
#include "dem/simulation.hpp"
#include "test_support.hpp"

using namespace dem;

namespace {

double thornton_ratio(double mu) {
  return 2.0 * (1.0 + mu) / (1.0 - mu);
}

// A servo platen that can be switched off (the engine keeps its hooks for good).
class SwitchableServo : public StepHook {
 public:
  explicit SwitchableServo(std::shared_ptr<boundaries::ServoPlaten> s) : servo_(std::move(s)) {}
  void after_step(Simulation& sim) override {
    if (on) servo_->after_step(sim);
  }
  bool on = true;

 private:
  std::shared_ptr<boundaries::ServoPlaten> servo_;
};

// Walls in this order; the top wall moves, the bottom one is fixed during loading.
enum Wall { kXMinus, kXPlus, kYMinus, kYPlus, kBottom, kTop };

struct Config {
  double mu = 0.096;
  bool spins = false;
  int cells = 3;             // m: cubic cells per side
  double r = 2.5e-3;         // sphere radius [m]
  double sigma3 = 1e5;       // confining stress [Pa]
  double restitution = 0.5;  // contact damping
  double local_damping = 0.3;
  int iso_steps = 5000;
  int load_steps = 10000;
  double strain_end = 5e-4;  // the peak is at an axial strain of ~2.2e-4
  int every = 20;            // sampling interval [steps]
};

// Forces of the contacts of interior spheres, by kind.
struct ContactStats {
  double inplane_mean = 0, inplane_min = INFINITY, inplane_max = 0;  // normal force [N]
  double inclined_mean = 0;
  // | |f_t| / (mu f_n) - 1 | over the inclined contacts: 0 when sliding.
  double slip_dev_min = INFINITY, slip_dev_max = 0;
  int n_inplane = 0, n_inclined = 0;
};

struct Sample {
  double love = 0;     // sigma_zz / sigma_xx of the interior spheres (Love–Weber)
  double love_yx = 0;  // sigma_yy / sigma_xx
  double walls = 0;    // (F_top / A_top) / (F_lateral / A_lateral)
  ContactStats contacts;
};

class Block {
 public:
  explicit Block(const Config& cfg) : cfg_(cfg), n_(2 * cfg.cells + 1) {
    Simulation& s = sim_;
    const double G = 7.9e10, nu = 0.28;
    const auto steel = dem::test::add_material(s, "steel", 2 * G * (1 + nu), nu, 7800);
    const auto rigid = dem::test::add_rigid(s, "wall");
    s.materials.set_default(cfg.mu, cfg.restitution);
    s.materials.set_pair(steel, rigid, 0.0, cfg.restitution);
    const double r = cfg.r, a = 2 * std::sqrt(2.0) * r;
    for (int k = 0; k < n_; ++k)
      for (int j = 0; j < n_; ++j)
        for (int i = 0; i < n_; ++i)
          if ((i + j + k) % 2 == 0)
            s.add_particle(i + n_ * (j + n_ * k), 0.5 * a * Vec3(i, j, k), r, steel);
    const double lo = -r, hi = cfg.cells * a + r;
    const double side = hi - lo;
    for (int d = 0; d < 3; ++d)
      for (int up = 0; up < 2; ++up) {
        PlanarWall w;
        w.name = std::string(1, char('x' + d)) + (up ? "+" : "-");
        w.point = Vec3::Zero();
        w.point[d] = up ? hi : lo;
        w.normal = Vec3::Zero();
        w.normal[d] = up ? -1.0 : 1.0;
        w.material = rigid;
        s.walls.push_back(w);
      }
    s.params.dt = 0.3 * s.rayleigh_time_step();
    s.params.skin = 0.1 * r;
    s.params.local_damping = cfg.local_damping;
    for (int w = 0; w < 6; ++w) {
      servos_.push_back(std::make_shared<SwitchableServo>(
          std::make_shared<boundaries::ServoPlaten>(w, cfg.sigma3, side * side, 0.2, 2e-3)));
      s.add_step_hook(servos_.back());
    }
    if (!cfg.spins)
      s.force_features(KernelFeatures{.friction = true, .rotation = false, .damping = true});
    s.initialise();
  }

  Simulation& sim() { return sim_; }

  /// Fixes the bottom wall and drives the top one at the axial strain rate `rate`.
  void start_loading(double rate) {
    servos_[kBottom]->on = servos_[kTop]->on = false;
    sim_.walls[kBottom].velocity = Vec3::Zero();
    boundaries::set_platen_strain_rate(sim_, kTop, rate, extent().z(), 1.0);
  }

  /// The box the walls enclose.
  Vec3 extent() const {
    const auto& w = sim_.walls;
    return Vec3(w[kXPlus].point.x() - w[kXMinus].point.x(),
                w[kYPlus].point.y() - w[kYMinus].point.y(),
                w[kTop].point.z() - w[kBottom].point.z());
  }
  double wall_force(Wall w) const { return boundaries::ServoPlaten::normal_force(sim_, w); }
  double wall_stress(Wall w) const {
    const Vec3 e = extent();
    const int d = w / 2;
    return wall_force(w) / (e.prod() / e[d]);
  }

  /// A sphere with all 12 neighbours: not on a face of the block.
  bool interior(std::uint64_t id) const {
    const int idx[3] = {int(id % n_), int(id / n_ % n_), int(id / (n_ * n_))};
    for (int v : idx)
      if (v == 0 || v == n_ - 1) return false;
    return true;
  }

  Sample sample() const {
    const ParticleStore& p = sim_.particles();
    const PairList& pl = sim_.pairs();
    Sample out;
    Mat3 love = Mat3::Zero();
    ContactStats& c = out.contacts;
    for (std::size_t k = 0; k < pl.size(); ++k) {
      const int i = pl.i[k], j = pl.j[k];
      // Each end's share of the contact: f (x) l / 2 for each interior sphere.
      const double share = 0.5 * (interior(p.id[i]) + interior(p.id[j]));
      if (share == 0.0) continue;
      const Vec3 l(p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]);
      if (l.norm() > 2.2 * cfg_.r) continue;  // a next-nearest neighbour within the skin
      const Vec3 f(pl.fx[k], pl.fy[k], pl.fz[k]);
      love += share * f * l.transpose();
      const Vec3 n = l.normalized();
      const double fn = f.dot(n), ft = (f - fn * n).norm();
      if (std::abs(n.z()) < 0.3) {
        c.inplane_mean += fn;
        c.inplane_min = std::min(c.inplane_min, fn);
        c.inplane_max = std::max(c.inplane_max, fn);
        ++c.n_inplane;
      } else {
        c.inclined_mean += fn;
        const double dev = fn > 0.0 ? std::abs(ft / (cfg_.mu * fn) - 1.0) : 1.0;
        c.slip_dev_min = std::min(c.slip_dev_min, dev);
        c.slip_dev_max = std::max(c.slip_dev_max, dev);
        ++c.n_inclined;
      }
    }
    c.inplane_mean /= std::max(1, c.n_inplane);
    c.inclined_mean /= std::max(1, c.n_inclined);
    out.love = love(2, 2) / love(0, 0);
    out.love_yx = love(1, 1) / love(0, 0);
    const double lateral = 0.25 * (wall_stress(kXMinus) + wall_stress(kXPlus) +
                                   wall_stress(kYMinus) + wall_stress(kYPlus));
    out.walls = 0.5 * (wall_stress(kBottom) + wall_stress(kTop)) / lateral;
    return out;
  }

 private:
  Config cfg_;
  int n_;  // lattice sites per side
  Simulation sim_;
  std::vector<std::shared_ptr<SwitchableServo>> servos_;
};

struct Triaxial {
  double target_force = 0;
  double iso_force_error = 0;  // largest |F - target| / target of the six walls
  Sample iso;                  // after the isotropic compression
  Sample half;                 // the first sample past half way from 1 to the analytical ratio
  Sample peak;                 // the sample with the largest interior Love ratio
  double peak_walls = 0;       // the largest wall ratio
};

Triaxial run_triaxial(const Config& cfg) {
  Block b(cfg);
  Simulation& s = b.sim();
  Triaxial t;
  const Vec3 e0 = b.extent();
  t.target_force = cfg.sigma3 * e0.x() * e0.y();
  s.run(cfg.iso_steps);
  for (int w = 0; w < 6; ++w)
    t.iso_force_error =
        std::max(t.iso_force_error, std::abs(b.wall_force(Wall(w)) / t.target_force - 1.0));
  t.iso = b.sample();
  b.start_loading(cfg.strain_end / (cfg.load_steps * s.params.dt));
  const double half = 0.5 * (1.0 + thornton_ratio(cfg.mu));
  bool past_half = false;
  for (int k = 1; k <= cfg.load_steps; ++k) {
    s.step();
    if (k % cfg.every) continue;
    const Sample now = b.sample();
    if (!past_half && now.love > half) t.half = now, past_half = true;
    if (now.love > t.peak.love) t.peak = now;
    t.peak_walls = std::max(t.peak_walls, now.walls);
  }
  return t;
}

void expect_mechanism(const Triaxial& t, double mu) {
  const double expected = thornton_ratio(mu);
  // Isotropic state: every wall at its target, the interior stress isotropic, perpendicular
  // and inclined contacts equally loaded, no inclined contact sliding.
  EXPECT_LT(t.iso_force_error, 1e-3);
  EXPECT_NEAR(t.iso.love, 1.0, 1e-3);
  EXPECT_NEAR(t.iso.contacts.inplane_mean / t.iso.contacts.inclined_mean, 1.0, 0.02);
  EXPECT_GT(t.iso.contacts.slip_dev_min, 0.05) << "an inclined contact slides already";
  // Half way to the peak: the perpendicular contacts all still carry force.
  ASSERT_GT(t.half.love, 0.0) << "the ratio never reached half of the analytical one";
  EXPECT_GT(t.half.contacts.inplane_min, 0.2 * t.half.contacts.inclined_mean);
  // At the peak: the perpendicular contacts open, all inclined ones slide, x and y alike.
  EXPECT_EQ(t.peak.contacts.n_inplane, t.iso.contacts.n_inplane);
  EXPECT_LE(t.peak.contacts.inplane_max, 1e-3 * t.peak.contacts.inclined_mean)
      << "the contacts perpendicular to the axis must open";
  EXPECT_LT(t.peak.contacts.slip_dev_max, 1e-6) << "every inclined contact must slide";
  EXPECT_NEAR(t.peak.love_yx, 1.0, 1e-3);
  // The strength, two ways.
  EXPECT_NEAR(t.peak.love, expected, 0.01 * expected) << "interior Love–Weber stress";
  EXPECT_NEAR(t.peak_walls, expected, 0.01 * expected) << "wall forces";
}

}  // namespace

TEST(FccThornton, PeakRatioAndMechanismAlongCubeAxis) {
  for (double mu : {0.096, 0.3}) {
    SCOPED_TRACE("mu = " + std::to_string(mu));
    Config cfg;
    cfg.mu = mu;
    const Triaxial t = run_triaxial(cfg);
    expect_mechanism(t, mu);
    std::printf("mu %.3f: analytical %.5f, interior Love %.5f, walls %.5f\n", mu,
                thornton_ratio(mu), t.peak.love, t.peak_walls);
  }
}

// With spins the edge spheres roll (see the header): the interior still reaches the
// analytical ratio within 1 % for mu = 0.096 (measured 2.4121, -0.52 %).
TEST(FccThornton, FreeSpinsInteriorPeakRatio) {
  Config cfg;
  cfg.spins = true;
  const Triaxial t = run_triaxial(cfg);
  const double expected = thornton_ratio(cfg.mu);
  EXPECT_NEAR(t.iso.love, 1.0, 1e-3);
  EXPECT_NEAR(t.peak.love, expected, 0.01 * expected);
  EXPECT_LE(t.peak.contacts.inplane_max, 1e-3 * t.peak.contacts.inclined_mean);
  std::printf("free spins, mu %.3f: analytical %.5f, interior Love %.5f, walls %.5f\n", cfg.mu,
              expected, t.peak.love, t.peak_walls);
}
