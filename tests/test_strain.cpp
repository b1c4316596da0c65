// Local strain (analysis/strain): both estimators against displacement fields whose gradient
// is known, built in memory as dump frames (no simulation).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>

#include "dem/analysis/region.hpp"
#include "dem/analysis/strain.hpp"
#include "dem/dump.hpp"
#include "scratch.hpp"

namespace {

namespace st = dem::analysis::strain;
using dem::dump::Frame;
using st::Mat3;
using st::Vec3;

constexpr double kPi = std::numbers::pi;

void push(Frame& f, std::uint64_t id, const Vec3& p, double r) {
  f.id.push_back(id);
  f.material.push_back(0);
  f.x.push_back(p.x());
  f.y.push_back(p.y());
  f.z.push_back(p.z());
  f.radius.push_back(r);
  for (auto* v : {&f.vx, &f.vy, &f.vz, &f.wx, &f.wy, &f.wz, &f.rotx, &f.roty, &f.rotz})
    v->push_back(0.0);
}

// A jittered cubic lattice of spacing a in [lo, hi] (jitter avoids co-spherical points).
std::vector<Vec3> jittered_lattice(const Vec3& lo, const Vec3& hi, double a, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jit(-0.2 * a, 0.2 * a);
  std::vector<Vec3> pts;
  for (double z = lo.z() + 0.5 * a; z < hi.z(); z += a)
    for (double y = lo.y() + 0.5 * a; y < hi.y(); y += a)
      for (double x = lo.x() + 0.5 * a; x < hi.x(); x += a)
        pts.emplace_back(x + jit(rng), y + jit(rng), z + jit(rng));
  return pts;
}

// Rotates p into the sector [0, theta) by a multiple of theta, independently of the library.
Vec3 wrap_into_sector(const Vec3& p, double theta) {
  double phi = std::atan2(p.y(), p.x());
  if (phi < 0) phi += 2 * kPi;
  const double k = std::floor(phi / theta);
  const double a = -k * theta;
  return Vec3(std::cos(a) * p.x() - std::sin(a) * p.y(), std::sin(a) * p.x() + std::cos(a) * p.y(),
              p.z());
}

// Two frames: reference positions X and X + u(X) (the second in a shuffled order with a
// different step, as a dump would have it), optionally wrapped into the wedge.
std::pair<Frame, Frame> frames(const std::vector<Vec3>& X,
                               const std::function<Vec3(const Vec3&)>& u, double radius,
                               double wedge = 0.0) {
  Frame a, b;
  a.step = 100, b.step = 200;
  a.wedge_angle = b.wedge_angle = wedge;
  for (std::size_t i = 0; i < X.size(); ++i) push(a, 1000 + i, X[i], radius);
  for (std::size_t k = 0; k < X.size(); ++k) {
    const std::size_t i = (k * 7919) % X.size();  // a permutation when gcd(7919, n) = 1
    Vec3 x = X[i] + u(X[i]);
    if (wedge > 0) x = wrap_into_sector(x, wedge);
    push(b, 1000 + i, x, radius);
  }
  return {a, b};
}

double max_abs(const Mat3& m) {
  return m.cwiseAbs().maxCoeff();
}

// A region of points well inside a box (margin from every face).
std::vector<Vec3> interior_points(const Vec3& lo, const Vec3& hi, double margin, int n) {
  std::vector<Vec3> p;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 t((i + 0.5) / n, (j + 0.5) / n, (k + 0.5) / n);
        const Vec3 a = lo + Vec3::Constant(margin), b = hi - Vec3::Constant(margin);
        p.push_back(a + (b - a).cwiseProduct(t));
      }
  return p;
}

Mat3 generic_gradient() {
  Mat3 G;
  G << 0.012, -0.034, 0.021,  //
      0.047, -0.015, -0.008,  //
      -0.026, 0.019, -0.041;
  return G;
}

TEST(StrainMeasures, GreenLagrangeAndCylindrical) {
  const Mat3 G = generic_gradient();
  const Mat3 F = Mat3::Identity() + G;
  EXPECT_LT(max_abs(st::green_lagrange(G) - 0.5 * (F.transpose() * F - Mat3::Identity())), 1e-15);
  EXPECT_LT(max_abs(st::small_strain(G) - 0.5 * (G + G.transpose())), 1e-16);
  // A radial extension eps at phi = 30 deg: only the radial component.
  const double phi = kPi / 6, e = 0.01;
  const Vec3 er(std::cos(phi), std::sin(phi), 0);
  const Mat3 S = e * er * er.transpose();
  const st::Cylindrical c = st::cylindrical(S, Vec3(0.02 * er.x(), 0.02 * er.y(), 0.05));
  EXPECT_NEAR(c.rad, e, 1e-16);
  EXPECT_NEAR(c.circ, 0, 1e-16);
  EXPECT_NEAR(c.vol, e, 1e-16);
  EXPECT_NEAR(c.gamma_rad_circ, 0, 1e-16);
  // Engineering shear: S_{phi z} = g/2 gives gamma_z_circ = g.
  const Vec3 ef(-std::sin(phi), std::cos(phi), 0), ez(0, 0, 1);
  const Mat3 T = 0.5 * 0.03 * (ef * ez.transpose() + ez * ef.transpose());
  EXPECT_NEAR(st::cylindrical(T, Vec3(er.x(), er.y(), 0)).gamma_z_circ, 0.03, 1e-16);
  EXPECT_NEAR(st::measures(Mat3::Identity() * 0.1, Vec3(1, 0, 0)).J_minus_1, 0.331, 1e-14);
}

// A constant, non-symmetric gradient plus a translation in a plain box: both methods give G
// exactly at points away from the free surface.
TEST(StrainAffine, BoxBothMethodsExact) {
  const double a = 0.005;  // spacing, 'diameter'
  const Vec3 lo(0, 0, 0), hi(0.06, 0.05, 0.07);
  const auto X = jittered_lattice(lo, hi, a, 1);
  const Mat3 G = generic_gradient();
  const Vec3 c(0.001, -0.002, 0.0005);
  auto [f0, f1] = frames(
      X, [&](const Vec3& p) { return Vec3(G * p + c); }, 0.5 * a);
  const st::Displacements d = st::match(f0, f1);
  ASSERT_EQ(d.X.size(), X.size());
  EXPECT_EQ(d.only_in_from, 0u);
  EXPECT_EQ(d.unwrapped, 0u);
  st::Options opt;
  const st::Field field(d, opt);
  EXPECT_NEAR(field.support(), 3.0 * a, 1e-15);
  EXPECT_GT(field.tetrahedra(), 1000u);
  const auto pts = interior_points(lo, hi, field.support(), 5);
  const auto res = st::evaluate(field, pts);
  for (const auto& r : res) {
    ASSERT_TRUE(r.mls.ok()) << st::to_string(r.mls.status) << " at " << r.x.transpose();
    ASSERT_TRUE(r.del.ok()) << st::to_string(r.del.status) << " at " << r.x.transpose();
    EXPECT_GE(r.mls.count, opt.min_neighbours);
    EXPECT_LT(max_abs(r.mls.G - G), 1e-10) << r.x.transpose();
    EXPECT_LT(max_abs(r.del.G - G), 1e-10) << r.x.transpose();
  }
  // Near and on the free surface the fits are one-sided, still exact for a linear field.
  for (const Vec3& p : {Vec3(0.001, 0.025, 0.035), Vec3(0.03, 0.049, 0.069)}) {
    const auto e = field.mls(p);
    ASSERT_TRUE(e.ok()) << st::to_string(e.status);
    EXPECT_LT(max_abs(e.G - G), 1e-10);
  }
  // The whole-box Delaunay average.
  const auto box = dem::analysis::Region::box(lo, hi);
  const auto avg = field.delaunay_in(box);
  ASSERT_TRUE(avg.ok());
  EXPECT_LT(max_abs(avg.G - G), 1e-10);
  EXPECT_GT(avg.quality, 0.8 * 0.05 * 0.04 * 0.06);  // most of the hull's volume is kept
}

// The wedge: a field compatible with the periodic images (radial-horizontal dilation a,
// rotation b about z - non-symmetric - and vertical c) moves particles through both periodic
// planes of a quadrant; the frames hold the wrapped positions. Points on and next to the
// planes need the images.
TEST(StrainAffine, QuadrantAcrossThePeriodicPlanes) {
  const double theta = kPi / 2, a = 0.005, R = 0.05, H = 0.06;
  std::vector<Vec3> X;
  for (const Vec3& p : jittered_lattice(Vec3(0, 0, 0), Vec3(R, R, H), a, 2))
    if (std::hypot(p.x(), p.y()) < R && p.x() >= 0 && p.y() >= 0) X.push_back(p);
  Mat3 G;
  const double da = 0.02, b = 0.3, dc = -0.05;  // b: 0.3 rad, the outer particles move 15 mm
  G << da, -b, 0, b, da, 0, 0, 0, dc;
  auto [f0, f1] = frames(
      X, [&](const Vec3& p) { return Vec3(G * p + Vec3(0, 0, 0.001)); }, 0.5 * a, theta);
  const st::Displacements d = st::match(f0, f1);
  ASSERT_EQ(d.X.size(), X.size());
  EXPECT_EQ(d.sectors, 4);
  EXPECT_GT(d.unwrapped, X.size() / 10);  // many went through the plane at 90 degrees
  const st::Field field(d, st::Options{});
  EXPECT_GT(field.cloud().X.size(), X.size());  // images
  std::vector<Vec3> pts;
  const double h = field.support();
  for (double z : {0.02, 0.03, 0.04})
    for (double rho : {0.005, 0.015, 0.025, 0.03})
      for (double phi_deg : {0.0, 1.0, 5.0, 30.0, 45.0, 85.0, 89.0, 90.0}) {
        const double phi = phi_deg * kPi / 180;
        pts.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
      }
  pts.emplace_back(0, 0, 0.03);  // on the axis
  ASSERT_GT(H - 0.04, h);
  const auto res = st::evaluate(field, pts);
  for (const auto& r : res) {
    ASSERT_TRUE(r.mls.ok()) << st::to_string(r.mls.status) << " at " << r.x.transpose();
    ASSERT_TRUE(r.del.ok()) << st::to_string(r.del.status) << " at " << r.x.transpose();
    EXPECT_LT(max_abs(r.mls.G - G), 1e-10) << r.x.transpose();
    EXPECT_LT(max_abs(r.del.G - G), 1e-10) << r.x.transpose();
  }
  // The region average in the wedge counts each tetrahedron once.
  const auto region = dem::analysis::Region::cylinder(0.035, 0.015, 0.045).in_wedge(theta);
  const auto avg = field.delaunay_in(region);
  ASSERT_TRUE(avg.ok());
  EXPECT_LT(max_abs(avg.G - G), 1e-10);
  EXPECT_NEAR(avg.quality, region.volume(), 0.1 * region.volume());
  // Without the unwrapping (displacements from the raw wrapped positions) the gradient near
  // the plane at 90 degrees, where particles went through, is wrong.
  st::Displacements raw = d;
  for (std::size_t i = 0; i < raw.X.size(); ++i)
    raw.u[i] = wrap_into_sector(raw.X[i] + G * raw.X[i] + Vec3(0, 0, 0.001), theta) - raw.X[i];
  const st::Field wrong(raw, st::Options{});
  const double phi = 88.0 * kPi / 180;
  const auto e = wrong.mls(Vec3(0.03 * std::cos(phi), 0.03 * std::sin(phi), 0.03));
  EXPECT_GT(max_abs(e.G - G), 0.1);
}

// A periodic but non-linear field (axisymmetric): at points on and near the periodic planes
// the wedge (with images) gives what the full cylinder built from four copies of the quadrant
// gives, for both methods - the images stand in for the neighbours across the planes.
TEST(StrainWedge, ImagesEqualTheFullCylinder) {
  const double theta = kPi / 2, a = 0.005, R = 0.04, H = 0.05;
  std::vector<Vec3> X;
  for (const Vec3& p : jittered_lattice(Vec3(0, 0, 0), Vec3(R, R, H), a, 7))
    if (std::hypot(p.x(), p.y()) < R) X.push_back(p);
  const auto field = [](const Vec3& p) {
    const double rho = std::hypot(p.x(), p.y());
    const Vec3 er = rho > 0 ? Vec3(p.x() / rho, p.y() / rho, 0) : Vec3(1, 0, 0);
    const Vec3 ef(-er.y(), er.x(), 0);
    return Vec3(3.0 * rho * rho * er + 0.1 * rho * p.z() / 0.01 * ef +
                Vec3(0, 0, 2.0 * p.z() * p.z() - 0.5 * rho * rho));
  };
  std::vector<Vec3> full;
  for (int k = 0; k < 4; ++k)
    for (const Vec3& p : X) full.push_back(st::sector_rotation(theta, k) * p);
  auto [w0, w1] = frames(X, field, 0.5 * a, theta);
  auto [c0, c1] = frames(full, field, 0.5 * a);
  const st::Displacements dw = st::match(w0, w1), dc = st::match(c0, c1);
  EXPECT_GT(dw.unwrapped, 0u);  // the e_phi part moves the outer particles through a plane
  const st::Field fw(dw, st::Options{}), fc(dc, st::Options{});
  for (double phi_deg : {0.0, 2.0, 45.0, 88.0, 90.0})
    for (double rho : {0.0, 0.004, 0.012, 0.02})
      for (double z : {0.02, 0.025}) {
        const double phi = phi_deg * kPi / 180;
        const Vec3 p(rho * std::cos(phi), rho * std::sin(phi), z);
        const auto mw = fw.mls(p), mc = fc.mls(p);
        ASSERT_TRUE(mw.ok() && mc.ok()) << p.transpose();
        EXPECT_EQ(mw.count, mc.count) << p.transpose();
        EXPECT_LT(max_abs(mw.G - mc.G), 1e-10) << p.transpose();
        const auto tw = fw.delaunay(p), tc = fc.delaunay(p);
        ASSERT_TRUE(tw.ok() && tc.ok()) << p.transpose();
        EXPECT_EQ(tw.count, tc.count) << p.transpose();
        EXPECT_LT(max_abs(tw.G - tc.G), 1e-10) << p.transpose();
        EXPECT_GT(max_abs(mw.G), 1e-3);  // a real gradient, not a trivial one
      }
  // A region average over the whole wedge is the average over the full cylinder.
  const auto all = dem::analysis::Region::cylinder(R, 0.0, H);
  const auto aw = fw.delaunay_in(all.in_wedge(theta)), ac = fc.delaunay_in(all);
  ASSERT_TRUE(aw.ok() && ac.ok());
  EXPECT_NEAR(4.0 * aw.quality, ac.quality, 1e-3 * ac.quality);
}

// Every gradient of the grid helper's points, at the grid of a region, in a wedge.
TEST(StrainGrid, RegionGridsInTheWedge) {
  const double theta = kPi / 2, a = 0.005, R = 0.05, H = 0.1;
  std::vector<Vec3> X;
  for (const Vec3& p : jittered_lattice(Vec3(0, 0, 0), Vec3(R, R, H), a, 3))
    if (std::hypot(p.x(), p.y()) < R) X.push_back(p);
  auto [f0, f1] = frames(
      X, [](const Vec3& p) { return Vec3(0.01 * p); }, 0.5 * a, theta);
  const st::Displacements d = st::match(f0, f1);
  // A 10 mm slab centred on the plane y = 0 (zone 1): grid points in y in [0, 5 mm] only.
  const auto slab = dem::analysis::parse_region("slab:n=0,1,0,d0=-0.005,d1=0.005").in_wedge(theta);
  const st::Grid g = st::make_grid(slab, st::GridSpec{}, d);
  EXPECT_FALSE(g.polar);
  EXPECT_NEAR(double(g.points.size()), 1000.0, 200.0);  // layers come in whole numbers
  for (const Vec3& p : g.points) {
    EXPECT_GE(p.y(), 0.0);
    EXPECT_LE(p.y(), 0.005);
    EXPECT_GE(p.x(), 0.0);
  }
  // A shell near the membrane (zone 2): rings, points in the sector only.
  const auto shell = dem::analysis::Region::cylinder(0.05, 0.0, 0.1, 0.045).in_wedge(theta);
  const st::Grid s = st::make_grid(shell, st::parse_grid("2.5mm"), d);
  EXPECT_TRUE(s.polar);
  EXPECT_DOUBLE_EQ(s.spacing, 0.0025);
  for (const Vec3& p : s.points) {
    const double rho = std::hypot(p.x(), p.y()), phi = std::atan2(p.y(), p.x());
    EXPECT_GE(rho, 0.045);
    EXPECT_GE(phi, 0.0);
    EXPECT_LE(phi, theta);
  }
  const auto ps = st::make_grid(shell, st::parse_grid("particles"), d);
  EXPECT_GT(ps.points.size(), 50u);
}

TEST(StrainGrid, ParseGridAndFrames) {
  EXPECT_EQ(st::parse_grid("1000").target, 1000u);
  EXPECT_DOUBLE_EQ(st::parse_grid("2.5mm").spacing, 0.0025);
  EXPECT_DOUBLE_EQ(st::parse_grid("0.004").spacing, 0.004);
  EXPECT_DOUBLE_EQ(st::parse_grid("0.004m").spacing, 0.004);
  EXPECT_TRUE(st::parse_grid("particles").at_particles);
  for (const char* bad : {"", "-3", "0", "abc", "3 cm", "2.5cm", "nan"})
    EXPECT_THROW(st::parse_grid(bad), std::invalid_argument) << bad;
  EXPECT_EQ(st::parse_frame_ref("120000").value, 120000);
  EXPECT_FALSE(st::parse_frame_ref("120000").by_index);
  EXPECT_TRUE(st::parse_frame_ref("@-1").by_index);
  EXPECT_EQ(st::parse_frame_ref("@-1").value, -1);
  EXPECT_EQ(st::parse_frame_ref("last").value, -1);
  EXPECT_EQ(st::parse_frame_ref("first").value, 0);
  for (const char* bad : {"", "@", "-5", "12x", "@1.5", "lst"})
    EXPECT_THROW(st::parse_frame_ref(bad), std::invalid_argument) << bad;
}

// Rigid rotations: a small one gives a skew G whose symmetric part is second order; a finite
// one gives zero Green-Lagrange strain.
TEST(StrainRigid, SmallAndFiniteRotations) {
  const double a = 0.005;
  const Vec3 lo(0, 0, 0), hi(0.05, 0.05, 0.05);
  const auto X = jittered_lattice(lo, hi, a, 4);
  const Vec3 axis = Vec3(1, 2, 3).normalized();
  const Vec3 centre(0.02, 0.03, 0.01);
  for (double angle : {1e-4, 0.7}) {
    const Mat3 Rm = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    auto [f0, f1] = frames(
        X, [&](const Vec3& p) { return Vec3(Rm * (p - centre) + centre - p); }, 0.5 * a);
    const st::Field field(st::match(f0, f1), st::Options{});
    const auto res = st::evaluate(field, interior_points(lo, hi, field.support(), 3));
    for (const auto& r : res)
      for (const st::Estimate* e : {&r.mls, &r.del}) {
        ASSERT_TRUE(e->ok());
        const st::Measures m = st::measures(e->G, r.x);
        EXPECT_LT(max_abs(m.E), 1e-10) << "angle " << angle;
        EXPECT_LT(std::abs(m.J_minus_1), 1e-10);
        if (angle < 1e-3) {
          // G = R - I: skew to first order, sym(G) = O(angle^2) = (1 - cos) terms.
          EXPECT_LT(max_abs(e->G + e->G.transpose()), 2.0 * angle * angle);
          EXPECT_GT(max_abs(e->G), 0.5 * angle);
          EXPECT_LT(max_abs(m.eps), angle * angle);
        } else {
          EXPECT_GT(max_abs(m.eps), 0.1);  // the small strain is wrong for a finite rotation
        }
      }
  }
}

// Points with too few neighbours or a degenerate (planar) neighbourhood are reported, not
// computed.
TEST(StrainChecks, TooFewNeighboursAndPlanarNeighbourhoods) {
  const double a = 0.005;
  const Vec3 lo(0, 0, 0), hi(0.05, 0.05, 0.05);
  const auto X = jittered_lattice(lo, hi, a, 5);
  auto [f0, f1] = frames(
      X, [](const Vec3& p) { return Vec3(0.01 * p); }, 0.5 * a);
  const st::Field field(st::match(f0, f1), st::Options{});
  // Far outside: nobody within the support.
  const auto far = field.mls(Vec3(0.2, 0.2, 0.2));
  EXPECT_EQ(far.status, st::Status::too_few_neighbours);
  EXPECT_EQ(far.count, 0);
  EXPECT_TRUE(std::isnan(far.G(0, 0)));
  const auto far_d = field.delaunay(Vec3(0.2, 0.2, 0.2));
  EXPECT_EQ(far_d.status, st::Status::too_few_tetrahedra);
  EXPECT_TRUE(std::isnan(far_d.G(0, 0)));
  // Just beyond a corner: a few neighbours only.
  const auto corner = field.mls(Vec3(-0.004, -0.004, -0.004));
  EXPECT_EQ(corner.status, st::Status::too_few_neighbours);
  EXPECT_GT(corner.count, 0);
  EXPECT_LT(corner.count, 12);

  // A single plane of particles: plenty of neighbours, singular moment matrix.
  std::vector<Vec3> plane;
  for (const Vec3& p : jittered_lattice(lo, hi, a, 6)) plane.emplace_back(p.x(), p.y(), 0.01);
  auto [g0, g1] = frames(
      plane, [](const Vec3& p) { return Vec3(0.01 * p); }, 0.5 * a);
  st::Options opt;
  opt.delaunay = false;  // a flat cloud has no tetrahedra
  const st::Field flat(st::match(g0, g1), opt);
  const auto e = flat.mls(Vec3(0.025, 0.025, 0.01));
  EXPECT_EQ(e.status, st::Status::ill_conditioned);
  EXPECT_GT(e.count, 12);
  EXPECT_LT(e.quality, 1e-3);
  const auto res = st::evaluate(flat, {Vec3(0.025, 0.025, 0.01)});
  EXPECT_EQ(res[0].del.status, st::Status::not_computed);
}

TEST(StrainMatch, IdsAndErrors) {
  Frame a, b;
  push(a, 1, Vec3(0, 0, 0), 1);
  push(a, 2, Vec3(1, 0, 0), 1);
  push(a, 3, Vec3(2, 0, 0), 1);
  push(b, 3, Vec3(2, 1, 0), 1);
  push(b, 1, Vec3(0, 1, 0), 1);
  push(b, 9, Vec3(5, 1, 0), 1);
  const auto d = st::match(a, b);
  ASSERT_EQ(d.id.size(), 2u);
  EXPECT_EQ(d.id[0], 1u);
  EXPECT_EQ(d.id[1], 3u);
  EXPECT_EQ(d.only_in_from, 1u);
  EXPECT_EQ(d.only_in_to, 1u);
  EXPECT_EQ(d.u[1], Vec3(0, 1, 0));
  push(b, 1, Vec3(0, 1, 0), 1);
  EXPECT_THROW(st::match(a, b), std::invalid_argument);  // duplicate id
  Frame c = a;
  c.wedge_angle = kPi / 2;
  EXPECT_THROW(st::match(a, c), std::invalid_argument);  // different wedges
  a.wedge_angle = c.wedge_angle = 1.0;                   // not 2 pi / n
  EXPECT_THROW(st::match(a, c), std::invalid_argument);
}

// Unwrapping in a quadrant: a particle that went through the plane at 90 degrees is rotated
// back; one near the axis that turned by 40 degrees is unwrapped to its nearest image but
// reported as ambiguous (another image is almost as near).
TEST(StrainMatch, UnwrapAndAmbiguous) {
  const double theta = kPi / 2, r = 0.0025;
  const auto turn = [](const Vec3& p, double a) {
    return Vec3(std::cos(a) * p.x() - std::sin(a) * p.y(),
                std::sin(a) * p.x() + std::cos(a) * p.y(), p.z());
  };
  const Vec3 far(0.03 * std::cos(1.5), 0.03 * std::sin(1.5), 0.05);  // 86 degrees
  const Vec3 near_axis(0.004, 0.001, 0.05);
  Frame a, b;
  a.wedge_angle = b.wedge_angle = theta;
  push(a, 1, far, r);
  push(a, 2, near_axis, r);
  push(b, 1, wrap_into_sector(turn(far, 0.2) + Vec3(0, 0, -0.01), theta), r);
  push(b, 2, wrap_into_sector(turn(near_axis, 40.0 * kPi / 180), theta), r);
  ASSERT_LT(b.y[0], 0.02);  // wrapped: it is near the plane at 0 degrees now
  const auto d = st::match(a, b);
  EXPECT_EQ(d.unwrapped, 1u);
  EXPECT_EQ(d.ambiguous, 1u);
  EXPECT_LT((d.u[0] - (turn(far, 0.2) + Vec3(0, 0, -0.01) - far)).norm(), 1e-15);
  EXPECT_LT((d.u[1] - (turn(near_axis, 40.0 * kPi / 180) - near_axis)).norm(), 1e-15);
}

// The streamed dump: frames found by step and by index, missing frames named.
TEST(StrainDump, ReadFramePair) {
  const std::string path = (dem::test::scratch_path("test_strain") += ".bin").string();
  {
    dem::dump::Writer w;
    w.set_fsync(false);
    w.open(path);
    for (int k = 0; k < 4; ++k) {
      Frame f;
      f.step = 1000 * k;
      push(f, 7, Vec3(0.001 * k, 0, 0), 0.001);
      w.write(f);
    }
  }
  const auto p =
      st::read_frame_pair(path, st::parse_frame_ref("1000"), st::parse_frame_ref("last"));
  EXPECT_EQ(p.from.step, 1000u);
  EXPECT_EQ(p.to.step, 3000u);
  EXPECT_EQ(p.to.frame_index, 3u);
  const auto q = st::read_frame_pair(path, st::parse_frame_ref("@2"), st::parse_frame_ref("first"));
  EXPECT_EQ(q.from.step, 2000u);
  EXPECT_EQ(q.to.step, 0u);
  try {
    st::read_frame_pair(path, st::parse_frame_ref("1500"), st::parse_frame_ref("last"));
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no frame 1500"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0 1000 2000 3000"), std::string::npos) << e.what();
  }
  EXPECT_THROW(st::read_frame_pair(path, st::parse_frame_ref("@-9"), st::parse_frame_ref("last")),
               std::invalid_argument);
  std::filesystem::remove(path);
}

}  // namespace
