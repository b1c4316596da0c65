// The dump analyses (analysis/core): regions, average stress, fabric, coordination, forces,
// rotations, shape and frame streaming, on frames built in memory (no simulation).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "dem/analysis/frames.hpp"
#include "dem/analysis/measures.hpp"
#include "dem/analysis/region.hpp"
#include "dem/dump.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace dem::analysis;
using dem::dump::Frame;

namespace {

constexpr double kPi = std::numbers::pi;

// ---- building frames ------------------------------------------------------------------------

void add_particle(Frame& f, std::uint64_t id, const Vec3& x, double r,
                  const Vec3& rot = Vec3::Zero()) {
  f.id.push_back(id);
  f.material.push_back(0);
  f.x.push_back(x.x()), f.y.push_back(x.y()), f.z.push_back(x.z());
  f.radius.push_back(r);
  for (auto* a : {&f.vx, &f.vy, &f.vz, &f.wx, &f.wy, &f.wz}) a->push_back(0.0);
  f.rotx.push_back(rot.x()), f.roty.push_back(rot.y()), f.rotz.push_back(rot.z());
}

// A contact between id1 (centre x1) and the image `image` of id2 seen at x2: branch x1 - x2,
// force `force` on the first sphere (split into normal and tangential parts).
void add_contact(Frame& f, std::uint64_t id1, std::uint64_t id2, int image, const Vec3& x1,
                 const Vec3& x2, const Vec3& force) {
  const Vec3 l = x1 - x2, n = l.normalized();
  const Vec3 fn = force.dot(n) * n, ft = force - fn;
  const Vec3 p = 0.5 * (x1 + x2);
  f.c_id1.push_back(id1), f.c_id2.push_back(id2), f.c_image.push_back(image);
  f.c_overlap.push_back(1e-6);
  f.c_fnx.push_back(fn.x()), f.c_fny.push_back(fn.y()), f.c_fnz.push_back(fn.z());
  f.c_ftx.push_back(ft.x()), f.c_fty.push_back(ft.y()), f.c_ftz.push_back(ft.z());
  f.c_bx.push_back(l.x()), f.c_by.push_back(l.y()), f.c_bz.push_back(l.z());
  f.c_px.push_back(p.x()), f.c_py.push_back(p.y()), f.c_pz.push_back(p.z());
}

void add_wall(Frame& f, const std::string& name, double z, double nz) {
  f.wall_name.push_back(name);
  f.wall_px.push_back(0), f.wall_py.push_back(0), f.wall_pz.push_back(z);
  f.wall_nx.push_back(0), f.wall_ny.push_back(0), f.wall_nz.push_back(nz);
  for (auto* a : {&f.wall_fx, &f.wall_fy, &f.wall_fz, &f.wall_tx, &f.wall_ty, &f.wall_tz})
    a->push_back(0.0);
}

// The 12 nearest-neighbour offsets of an FCC lattice of cube edge a.
std::vector<Vec3> fcc_offsets(double a) {
  std::vector<Vec3> o;
  for (int i = 0; i < 3; ++i)
    for (int s1 : {-1, 1})
      for (int s2 : {-1, 1}) {
        Vec3 v = Vec3::Zero();
        v[(i + 1) % 3] = s1 * a / 2, v[(i + 2) % 3] = s2 * a / 2;
        o.push_back(v);
      }
  return o;
}

// FCC sites (cube edge a, a site at the origin) with every coordinate in [-b, b].
std::vector<Vec3> fcc_sites(double a, double b) {
  std::vector<Vec3> s;
  const int m = static_cast<int>(std::ceil(b / a)) + 1;
  const Vec3 basis[4] = {{0, 0, 0}, {a / 2, a / 2, 0}, {a / 2, 0, a / 2}, {0, a / 2, a / 2}};
  for (int i = -m; i <= m; ++i)
    for (int j = -m; j <= m; ++j)
      for (int k = -m; k <= m; ++k)
        for (const Vec3& bv : basis) {
          const Vec3 p = Vec3(i * a, j * a, k * a) + bv;
          if ((p.array().abs() <= b + 1e-12).all()) s.push_back(p);
        }
  return s;
}

// The force of a contact with branch l in a lattice under the uniform stress sigma:
// f = K sigma l with K = v / (2 d^2), v = a^3/4 the volume per sphere and d = a/sqrt(2), so
// that (1/v) sum over a sphere's 6 contacts of l f^T = (K/v) 2 d^2 sigma^T = sigma^T.
Vec3 lattice_force(const Mat3& sigma, const Vec3& l, double a) {
  return (a / 4.0) * sigma * l;
}

struct SiteKey {
  long long i, j, k;
  bool operator<(const SiteKey& o) const { return std::tie(i, j, k) < std::tie(o.i, o.j, o.k); }
};
SiteKey key_of(const Vec3& p, double a) {
  const double h = a / 2;
  return {std::llround(p.x() / h), std::llround(p.y() / h), std::llround(p.z() / h)};
}

// The whole lattice in [-b, b]^3, no periodic images.
Frame lattice_full(double a, double b, const Mat3& sigma) {
  Frame f;
  const auto sites = fcc_sites(a, b);
  std::map<SiteKey, std::uint64_t> id;
  for (std::size_t q = 0; q < sites.size(); ++q) {
    id[key_of(sites[q], a)] = q;
    add_particle(f, q, sites[q], a / std::sqrt(8.0));
  }
  for (std::size_t q = 0; q < sites.size(); ++q)
    for (const Vec3& o : fcc_offsets(a)) {
      auto it = id.find(key_of(sites[q] + o, a));
      if (it == id.end() || it->second < q) continue;
      const Vec3 x2 = sites[it->second], l = sites[q] - x2;
      add_contact(f, q, it->second, 0, sites[q], x2, lattice_force(sigma, l, a));
    }
  return f;
}

bool in_quadrant(const Vec3& p) {
  if (p.x() == 0.0 && p.y() == 0.0) return true;
  return p.y() >= 0.0 && p.x() > 0.0;
}

// The same lattice as a quadrant with circumferential periodic images (the lattice is
// invariant under 90 degree turns about z through a site). Contacts are listed as the
// engine lists them: once per periodic class, a sphere on the axis first with every copy of
// its neighbour, a sphere and its own image once.
Frame lattice_quadrant(double a, double b, const Mat3& sigma) {
  Frame f;
  f.wedge_angle = kPi / 2;
  const auto sites = fcc_sites(a, b);
  std::map<SiteKey, std::uint64_t> id;
  std::vector<Vec3> pos;
  for (const Vec3& s : sites)
    if (in_quadrant(s)) {
      id[key_of(s, a)] = pos.size();
      add_particle(f, pos.size(), s, a / std::sqrt(8.0));
      pos.push_back(s);
    }
  auto home = [&](const Vec3& q, int& k) {
    k = wedge_sector(q.x(), q.y(), kPi / 2);
    return rotate_about_z(q, -k * kPi / 2);
  };
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const bool axis_i = pos[i].x() == 0.0 && pos[i].y() == 0.0;
    for (const Vec3& o : fcc_offsets(a)) {
      const Vec3 q = pos[i] + o;
      if ((q.array().abs() > b + 1e-12).any()) continue;
      int k = 0;
      const Vec3 owner = home(q, k);
      auto it = id.find(key_of(owner, a));
      if (it == id.end()) throw std::logic_error("lattice_quadrant: no owner site");
      const std::uint64_t j = it->second;
      const bool axis_j = pos[j].x() == 0.0 && pos[j].y() == 0.0;
      if (axis_j && !axis_i) continue;  // listed from the axis sphere
      if (!axis_i) {
        if (j < i) continue;            // listed from j
        if (j == i && k > 2) continue;  // (i, i, k) is (i, i, -k)
      }
      add_contact(f, i, j, k, pos[i], q, lattice_force(sigma, pos[i] - q, a));
    }
  }
  return f;
}

Mat3 sym_stress() {
  Mat3 s;
  s << 3.0e5, 0.4e5, -0.7e5, 0.4e5, 1.5e5, 0.2e5, -0.7e5, 0.2e5, 2.2e5;
  return s;
}

double rel_err(const Mat3& a, const Mat3& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// ---- regions --------------------------------------------------------------------------------

TEST(AnalysisRegion, ParsesEveryShapeAndRoundTrips) {
  const Region c =
      parse_region("cylinder:r_out=0.04,z0=0.01,z1=0.05,r_in=0.01,phi0=10,phi1=80,name=R1");
  EXPECT_EQ(c.shape(), Shape::cylinder);
  EXPECT_EQ(c.name(), "R1");
  EXPECT_DOUBLE_EQ(c.r_in(), 0.01);
  EXPECT_DOUBLE_EQ(c.phi1_deg(), 80);
  const Region b = parse_region("box:lo=0,0,0;hi=1,2,3");
  EXPECT_EQ(b.shape(), Shape::box);
  EXPECT_DOUBLE_EQ(b.volume(), 6.0);
  const Region s = parse_region("sphere:c=1,2,3,r=0.5");
  EXPECT_NEAR(s.volume(), 4.0 / 3.0 * kPi * 0.125, 1e-15);
  const Region sl = parse_region("slab:n=0,0,2,d0=0.1,d1=0.2");
  EXPECT_TRUE(sl.contains(Vec3(5, -3, 0.15)));
  // Offsets along the unit normal; the lower face is in, the upper out.
  EXPECT_TRUE(sl.contains(Vec3(0, 0, 0.1)));
  EXPECT_FALSE(sl.contains(Vec3(0, 0, 0.2)));
  EXPECT_FALSE(sl.contains(Vec3(0, 0, 0.25)));
  EXPECT_TRUE(std::isinf(sl.volume()));
  for (const Region& r : {c, b, s, sl}) {
    const Region again = parse_region(r.spec());
    EXPECT_EQ(again.spec(), r.spec());
    EXPECT_EQ(again.volume(), r.volume());
  }
}

TEST(AnalysisRegion, ErrorsNameTheKeyAndValue) {
  auto message = [](const std::string& spec) {
    try {
      parse_region(spec);
    } catch (const RegionError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message("cone:r=1").find("unknown shape 'cone'"), std::string::npos);
  EXPECT_NE(message("cylinder:r_out=0.04,z0=0").find("key 'z1': is required"), std::string::npos);
  EXPECT_NE(message("cylinder:r_out=abc,z0=0,z1=1").find("key 'r_out': 'abc' is not a number"),
            std::string::npos);
  EXPECT_NE(message("cylinder:r_out=1,z0=0,z1=1,height=3").find("key 'height': unknown key"),
            std::string::npos);
  EXPECT_NE(message("box:lo=0,0,hi=1,1,1").find("key 'lo': needs three numbers"),
            std::string::npos);
  EXPECT_NE(message("box:lo=0,0,0,hi=1,1,0").find("hi must exceed lo"), std::string::npos);
  EXPECT_NE(message("cylinder:r_out=0.01,r_in=0.02,z0=0,z1=1").find("r_out must exceed r_in"),
            std::string::npos);
  EXPECT_NE(message("sphere:c=0,0,0,r=1,r=2").find("key 'r' given twice"), std::string::npos);
  EXPECT_NE(message("sphere").find("expected SHAPE:key=value"), std::string::npos);
  EXPECT_NE(message("slab:n=0,0,0,d0=0,d1=1").find("normal n must not be zero"), std::string::npos);
  EXPECT_NE(message("cylinder:r_out=1,z0=0,z1=1,phi0=0,phi1=400").find("phi1 <= phi0 + 360"),
            std::string::npos);
  // Every message quotes the spec.
  EXPECT_NE(message("box:lo=0,0,0,hi=1,1,x").find("region 'box:lo=0,0,0,hi=1,1,x'"),
            std::string::npos);
}

TEST(AnalysisRegion, TomlFileAndItsErrors) {
  const fs::path dir = dem::test::scratch_path("dem_analysis_toml");
  fs::create_directories(dir);
  const std::string good = (dir / "regions.toml").string();
  std::ofstream(good)
      << "[[region]]\nshape = \"cylinder\"\nname = \"R1\"\nr_out = 0.04\nz0 = 0.01\nz1 = 0.05\n"
         "[[region]]\nshape = \"box\"\nlo = [0, 0, 0]\nhi = [1, 1, 1]\n";
  const auto rs = regions_from_argument("@" + good);
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_EQ(rs[0].name(), "R1");
  EXPECT_NEAR(rs[0].volume(), kPi * 0.04 * 0.04 * 0.04, 1e-15);
  EXPECT_EQ(rs[1].shape(), Shape::box);
  const std::string bad = (dir / "bad.toml").string();
  std::ofstream(bad) << "[[region]]\nshape = \"box\"\nlo = [0, 0, 0]\n\n[[region]]\nshape = "
                        "\"sphere\"\nc = [0, 0]\nr = 1\n";
  try {
    read_regions_toml(bad);
    FAIL() << "no error";
  } catch (const RegionError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(bad), std::string::npos) << m;
    EXPECT_NE(m.find("[region[1]]"), std::string::npos) << m;
    EXPECT_NE(m.find("key 'hi'"), std::string::npos) << m;
  }
  std::ofstream(bad) << "[[region]]\nshape = \"sphere\"\nc = [0, 0]\nr = 1\n";
  try {
    read_regions_toml(bad);
    FAIL() << "no error";
  } catch (const RegionError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ":3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_regions_toml((dir / "missing.toml").string()), RegionError);
  fs::remove_all(dir);
}

TEST(AnalysisRegion, VolumesInAWedgeAreExact) {
  const double q = kPi / 2;
  const Region cyl = Region::cylinder(0.04, 0.01, 0.05);
  EXPECT_NEAR(cyl.volume(), kPi * 0.04 * 0.04 * 0.04, 1e-18);
  EXPECT_NEAR(cyl.in_wedge(q).volume(), kPi * 0.04 * 0.04 * 0.04 / 4, 1e-18);
  // phi 45..135 in the quadrant [0, 90): only 45..90 remains.
  const Region part = Region::cylinder(1.0, 0.0, 1.0, 0.5, 45, 135).in_wedge(q);
  EXPECT_NEAR(part.volume(), (kPi / 4) / 2 * (1 - 0.25), 1e-14);
  // A range through 0 (330..400 = -30..40 degrees): 0..40 in the quadrant.
  EXPECT_NEAR(Region::cylinder(1.0, 0.0, 1.0, 0.0, 330, 400).in_wedge(q).volume(),
              40 * kPi / 180 / 2, 1e-14);
  // Boxes: symmetric about the axis gives a quarter; one inside the quadrant all of it; a
  // box across the plane y = 0 its part with y >= 0.
  EXPECT_NEAR(Region::box(Vec3(-1, -1, 0), Vec3(1, 1, 2)).in_wedge(q).volume(), 2.0, 1e-14);
  EXPECT_NEAR(Region::box(Vec3(0.1, 0.2, 0), Vec3(1, 1, 2)).in_wedge(q).volume(), 0.9 * 0.8 * 2,
              1e-14);
  EXPECT_NEAR(Region::box(Vec3(0.5, -0.3, 0), Vec3(1, 0.7, 1)).in_wedge(q).volume(), 0.5 * 0.7,
              1e-14);
  // In a wedge of 60 degrees, the square [-1, 1]^2 between the rays at 0 and 60 degrees: a
  // triangle up to 45 degrees (area 1/2) and one from 45 to 60 (area (1 - cot 60)/2).
  EXPECT_NEAR(Region::box(Vec3(-1, -1, 0), Vec3(1, 1, 1)).in_wedge(kPi / 3).volume(),
              0.5 + 0.5 * (1 - 1 / std::sqrt(3.0)), 1e-14);
  // Spheres: on the axis a quarter; centred on the plane y = 0 far out a half; inside whole.
  const double vs = 4.0 / 3.0 * kPi;
  EXPECT_NEAR(Region::sphere(Vec3(0, 0, 3), 1.0).in_wedge(q).volume(), vs / 4, 1e-9 * vs);
  EXPECT_NEAR(Region::sphere(Vec3(5, 0, 3), 1.0).in_wedge(q).volume(), vs / 2, 1e-9 * vs);
  EXPECT_DOUBLE_EQ(Region::sphere(Vec3(3, 3, 0), 1.0).in_wedge(q).volume(), vs);
  EXPECT_THROW(cyl.in_wedge(1.0), RegionError);  // not 2 pi / n
}

TEST(AnalysisRegion, PeriodicMembershipInAWedge) {
  const double q = kPi / 2;
  const Region r = Region::cylinder(1.0, 0.0, 1.0, 0.0, 0, 30).in_wedge(q);
  EXPECT_TRUE(r.contains(Vec3(0.5, 0.1, 0.5)));
  EXPECT_FALSE(r.contains(Vec3(0.1, 0.5, 0.5)));
  // (-0.1, 0.5) is in sector 1 at 101 degrees; turned home it is at 11 degrees: inside.
  EXPECT_TRUE(r.contains(Vec3(-0.1, 0.5, 0.5)));
  EXPECT_TRUE(r.contains(Vec3(0.0, 0.0, 0.5)));  // the axis
  EXPECT_EQ(wedge_sector(-0.1, 0.5, q), 1);
  EXPECT_EQ(wedge_sector(0.3, -0.01, q), 3);
}

TEST(AnalysisRegion, SegmentSharesAreCutExactly) {
  const Region box = Region::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_DOUBLE_EQ(box.segment_fraction(Vec3(0.5, 0.5, 0.5), Vec3(1.5, 0.5, 0.5)), 0.5);
  EXPECT_NEAR(box.segment_fraction(Vec3(-0.5, 0.2, 0.2), Vec3(1.5, 0.4, 0.6)), 0.5, 1e-15);
  EXPECT_EQ(box.segment_fraction(Vec3(2, 2, 2), Vec3(3, 3, 3)), 0.0);
  // Annulus: a chord through the hole keeps its two outer parts.
  const Region ring = Region::cylinder(1.0, -1, 1, 0.5);
  EXPECT_NEAR(ring.segment_fraction(Vec3(-1, 0, 0), Vec3(1, 0, 0)), 0.5, 1e-15);
  const Region ball = Region::sphere(Vec3::Zero(), 1.0);
  EXPECT_NEAR(ball.segment_fraction(Vec3(0, 0, 0), Vec3(4, 0, 0)), 0.25, 1e-15);
  // A cylinder sector: x from -1 to 1 at y = 0.2 crosses the ray at 45 degrees at x = 0.2.
  const Region sec = Region::cylinder(10.0, -1, 1, 0.0, 0, 45);
  EXPECT_NEAR(sec.segment_fraction(Vec3(-1, 0.2, 0), Vec3(1, 0.2, 0)), 0.4, 1e-15);
  // In a quadrant, a segment from sector 0 into sector 3: its part at y < 0 is turned by
  // +90 degrees to x < 0, ... i.e. into azimuth ~90, outside phi 0..45: only half counts;
  // with the full circle both halves count, the second in sector 3.
  const Vec3 a(0.5, 0.1, 0), b(0.5, -0.1, 0);
  EXPECT_NEAR(sec.in_wedge(kPi / 2).segment_fraction(a, b), 0.5, 1e-15);
  std::vector<SectorShare> shares;
  Region::cylinder(10.0, -1, 1).in_wedge(kPi / 2).segment_shares(a, b, shares);
  ASSERT_EQ(shares.size(), 2u);
  EXPECT_EQ(shares[0].sector, 0);
  EXPECT_NEAR(shares[0].fraction, 0.5, 1e-15);
  EXPECT_EQ(shares[1].sector, 3);
  EXPECT_NEAR(shares[1].fraction, 0.5, 1e-15);
}

// ---- stress ---------------------------------------------------------------------------------

TEST(AnalysisStress, FccBlockUnderUniformStressGivesIt) {
  const double a = 0.01;
  const Mat3 sigma = sym_stress();
  const Frame f = lattice_full(a, 4 * a, sigma);
  const FrameView v(f);
  // A box of 2 x 3 x 2 cells at a generic offset is a union of fundamental domains of the
  // lattice: the shares of the cut branch vectors add up to the contacts of whole cells.
  const Vec3 lo = Vec3(-0.863, -1.709, -1.137) * a;
  const Region box = Region::box(lo, lo + Vec3(2, 3, 2) * a);
  const StressResult s = average_stress(v, box);
  EXPECT_LT(rel_err(s.sigma, sigma), 1e-9) << s.sigma;
  EXPECT_NEAR(s.volume, 12 * a * a * a, 1e-18);
  EXPECT_NEAR(s.contacts, 12 * 4 * 6, 1e-9);  // 4 spheres and 6 contacts per sphere per cell
  const Eigen::Vector3d pv = principal_values(sigma);
  EXPECT_NEAR(s.principal[0], pv[0], 1e-9 * pv[0]);
  EXPECT_NEAR(s.ratio(), (pv[0] - pv[2]) / (pv[0] + pv[2]), 1e-9);
}

TEST(AnalysisStress, TwoHalvesGiveTheVolumeWeightedMean) {
  const double a = 0.01;
  const Frame f = lattice_full(a, 4 * a, sym_stress());
  const FrameView v(f);
  const Region whole = Region::box(Vec3(-2.1, -1.7, -2.3) * a, Vec3(1.9, 2.2, 1.4) * a);
  const Region lower = Region::box(Vec3(-2.1, -1.7, -2.3) * a, Vec3(1.9, 2.2, -0.37) * a);
  const Region upper = Region::box(Vec3(-2.1, -1.7, -0.37) * a, Vec3(1.9, 2.2, 1.4) * a);
  const StressResult w = average_stress(v, whole), l = average_stress(v, lower),
                     u = average_stress(v, upper);
  const Mat3 mix = (l.volume * l.sigma + u.volume * u.sigma) / (l.volume + u.volume);
  EXPECT_LT(rel_err(mix, w.sigma), 1e-12);
  EXPECT_NEAR(l.contacts + u.contacts, w.contacts, 1e-9);

  // The same in a quadrant with periodic images, splitting a cylinder by azimuth (37
  // degrees) and by radius: the cut branch vectors cross the periodic planes too.
  Mat3 axi = Mat3::Zero();
  axi.diagonal() << 2e5, 2e5, 5e5;
  const Frame fq = lattice_quadrant(a, 4 * a, axi);
  const FrameView vq(fq);
  const Region cyl = Region::cylinder(2.7 * a, -1.9 * a, 2.1 * a);
  const Region p1 = Region::cylinder(2.7 * a, -1.9 * a, 2.1 * a, 0.0, 0, 37);
  const Region p2 = Region::cylinder(2.7 * a, -1.9 * a, 2.1 * a, 0.0, 37, 360);
  const StressResult c = average_stress(vq, cyl), c1 = average_stress(vq, p1),
                     c2 = average_stress(vq, p2);
  EXPECT_NEAR(c.volume, kPi * 2.7 * 2.7 * 4.0 * a * a * a / 4, 1e-15);
  EXPECT_NEAR(c1.volume + c2.volume, c.volume, 1e-18);
  EXPECT_LT(rel_err((c1.volume * c1.sigma + c2.volume * c2.sigma) / c.volume, c.sigma), 1e-12);
  const Region in = Region::cylinder(1.3 * a, -1.9 * a, 2.1 * a);
  const Region out = Region::cylinder(2.7 * a, -1.9 * a, 2.1 * a, 1.3 * a);
  const StressResult ci = average_stress(vq, in), co = average_stress(vq, out);
  EXPECT_LT(rel_err((ci.volume * ci.sigma + co.volume * co.sigma) / c.volume, c.sigma), 1e-12);
}

TEST(AnalysisStress, QuadrantWithImagesEqualsTheFullLattice) {
  // The quadrant dump and the full lattice describe the same assembly: the stress of a box
  // about the axis in the full lattice is the average over the four turned copies of the
  // quadrant's, exactly, and near the applied (axisymmetric) stress.
  const double a = 0.01;
  Mat3 axi = Mat3::Zero();
  axi.diagonal() << 2e5, 2e5, 5e5;
  const Frame full = lattice_full(a, 4 * a, axi), quad = lattice_quadrant(a, 4 * a, axi);
  const Region box =
      Region::box(Vec3(-2.37 * a, -2.37 * a, -1.61 * a), Vec3(2.37 * a, 2.37 * a, 1.83 * a));
  const StressResult sf = average_stress(FrameView(full), box);
  const StressResult sq = average_stress(FrameView(quad), box);
  EXPECT_NEAR(sq.volume * 4, sf.volume, 1e-18);
  Mat3 avg = Mat3::Zero();
  for (int k = 0; k < 4; ++k) {
    Mat3 r;
    const double c = std::cos(k * kPi / 2), s = std::sin(k * kPi / 2);
    r << c, -s, 0, s, c, 0, 0, 0, 1;
    avg += r * sq.sigma * r.transpose() / 4;
  }
  EXPECT_LT(rel_err(avg, sf.sigma), 1e-12) << avg << "\n" << sf.sigma;
  EXPECT_LT(rel_err(sf.sigma, axi), 0.2);  // the box is not a union of cells: near, not equal
  // The quadrant lists fewer contacts, weighting those of the sphere on the axis 1/4.
  EXPECT_LT(quad.contacts(), full.contacts() / 3);
  EXPECT_GT(quad.contacts(), full.contacts() / 5);
}

TEST(AnalysisStress, UnboundedOrEmptyRegionsAreRefused) {
  const Frame f = lattice_full(0.01, 0.02, sym_stress());
  const FrameView v(f);
  EXPECT_THROW(average_stress(v, Region::slab(Vec3::UnitZ(), 0, 1)), RegionError);
  // Far from the assembly: no contacts, zero stress, NaN ratio.
  const StressResult s = average_stress(v, Region::box(Vec3(5, 5, 5), Vec3(6, 6, 6)));
  EXPECT_EQ(s.touching, 0u);
  EXPECT_EQ(s.sigma.norm(), 0.0);
  EXPECT_TRUE(std::isnan(s.ratio()));
}

// ---- porosity and void ratio ---------------------------------------------------------------

TEST(AnalysisPorosity, FccBlockGivesTheLatticePorosity) {
  // A box of 2 x 2 x 2 unit cells at an arbitrary offset, strictly inside the lattice: the
  // solid fraction of whole cells of FCC is pi / (3 sqrt 2), whatever the offset.
  const double a = 0.01;
  const Frame f = lattice_full(a, 4 * a, sym_stress());
  const Vec3 lo(-1.13 * a, -0.71 * a, -0.87 * a);
  const PorosityResult p = porosity(FrameView(f), Region::box(lo, lo + Vec3::Constant(2 * a)));
  const double n_fcc = 1.0 - kPi / (3.0 * std::sqrt(2.0));  // 0.25952
  EXPECT_NEAR(p.volume, 8 * a * a * a, 1e-18);
  EXPECT_NEAR(p.porosity, n_fcc, 2e-3);
  EXPECT_NEAR(p.void_ratio, n_fcc / (1 - n_fcc), 4e-3);
  EXPECT_GT(p.spheres_cut, 32u);  // 32 spheres' worth of solid, cut by every face
}

TEST(AnalysisPorosity, SingleSphereWholeHalfAndCapAreExact) {
  Frame f;
  const double r = 0.2;
  add_particle(f, 1, Vec3(0.5, 0.5, 0.5), r);
  const FrameView v(f);
  const double vs = 4.0 / 3.0 * kPi * r * r * r;
  // Wholly inside the unit box: its exact volume fraction.
  const PorosityResult in = porosity(v, Region::box(Vec3::Zero(), Vec3::Ones()));
  EXPECT_NEAR(1.0 - in.porosity, vs, 1e-3);
  EXPECT_NEAR(in.solid, vs, 1e-12 * vs);
  EXPECT_EQ(in.spheres_cut, 1u);
  // Cut through its centre by the box face: half of it.
  const PorosityResult half = porosity(v, Region::box(Vec3(0, 0, 0.5), Vec3(1, 1, 1.5)));
  EXPECT_NEAR(half.solid / vs, 0.5, 1e-3);
  // A cap cut by a vertical plane x = 0.5 + d: the columns are cut sideways, so the error
  // is first order in the spacing (a column counts wholly in or out); the cap volume is
  // pi (r - d)^2 (2 r + d) / 3, at the default spacing r/5 and at r/40.
  const double d = 0.37 * r;
  const double cap = kPi * (r - d) * (r - d) * (2 * r + d) / 3.0;
  const Region side = Region::box(Vec3(0.5 + d, 0, 0), Vec3(1, 1, 1));
  EXPECT_NEAR(porosity(v, side).solid / vs, cap / vs, 0.05);
  EXPECT_NEAR(porosity(v, side, r / 40).solid / vs, cap / vs, 5e-3);
}

TEST(AnalysisPorosity, QuadrantWithImagesEqualsTheFullLattice) {
  // A cylinder about the axis: the quadrant's solid (sphere on the axis at 1/4, spheres
  // sticking out of the sector counted through their images) is a quarter of the full one.
  const double a = 0.01;
  const Frame full = lattice_full(a, 4 * a, sym_stress()),
              quad = lattice_quadrant(a, 4 * a, sym_stress());
  const Region cyl = Region::cylinder(2.3 * a, -1.6 * a, 1.9 * a);
  const PorosityResult pf = porosity(FrameView(full), cyl), pq = porosity(FrameView(quad), cyl);
  EXPECT_NEAR(4 * pq.volume, pf.volume, 1e-12 * pf.volume);
  EXPECT_NEAR(4 * pq.solid, pf.solid, 1e-9 * pf.solid);
  EXPECT_NEAR(pq.porosity, pf.porosity, 1e-9);
  EXPECT_NEAR(pf.porosity, 1.0 - kPi / (3.0 * std::sqrt(2.0)), 0.05);  // not whole cells
}

TEST(AnalysisPorosity, EmptyRegionHasPorosityOneAndSlabsAreRefused) {
  const Frame f = lattice_full(0.01, 0.02, sym_stress());
  const FrameView v(f);
  const PorosityResult e = porosity(v, Region::box(Vec3(5, 5, 5), Vec3(6, 6, 6)));
  EXPECT_EQ(e.solid, 0.0);
  EXPECT_EQ(e.porosity, 1.0);
  EXPECT_TRUE(std::isinf(e.void_ratio));
  EXPECT_EQ(e.spheres_cut, 0u);
  EXPECT_THROW(porosity(v, Region::slab(Vec3::UnitZ(), 0, 1)), RegionError);
}

// ---- fabric ---------------------------------------------------------------------------------

TEST(AnalysisFabric, FccNeighboursGiveAThirdOfTheIdentity) {
  const FabricResult fr = fabric_of_normals(fcc_offsets(1.0));
  EXPECT_LT((fr.F - Mat3::Identity() / 3).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(fr.deviator(), 1e-15);
  // Through a frame: the lattice's fabric, in a region and over all contacts.
  const Frame f = lattice_full(0.01, 0.03, sym_stress());
  const FrameView v(f);
  const FabricResult all = fabric(v, std::nullopt);
  EXPECT_LT((all.F - Mat3::Identity() / 3).cwiseAbs().maxCoeff(), 0.03);  // boundary
  const FabricResult inner =
      fabric(v, Region::box(Vec3(-0.0101, -0.0101, -0.0101), Vec3(0.0099, 0.0099, 0.0099)));
  EXPECT_LT((inner.F - Mat3::Identity() / 3).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(inner.F.trace(), 1.0, 1e-14);
  // In the quadrant, contacts are turned home by their contact point: the average of the
  // four turned copies of the quadrant's fabric is the full lattice's, exactly.
  const Frame full = lattice_full(0.01, 0.04, Mat3::Identity());
  const Frame fq = lattice_quadrant(0.01, 0.04, Mat3::Identity());
  const Region cyl = Region::cylinder(0.0213, -0.0187, 0.0191);
  const FabricResult ff = fabric(FrameView(full), cyl), q = fabric(FrameView(fq), cyl);
  Mat3 avg = Mat3::Zero();
  for (int k = 0; k < 4; ++k) {
    Mat3 r;
    const double c = std::cos(k * kPi / 2), s = std::sin(k * kPi / 2);
    r << c, -s, 0, s, c, 0, 0, 0, 1;
    avg += r * q.F * r.transpose() / 4;
  }
  EXPECT_LT((avg - ff.F).cwiseAbs().maxCoeff(), 1e-12) << avg << "\n" << ff.F;
  EXPECT_NEAR(q.F.trace(), 1.0, 1e-14);
  EXPECT_NEAR(q.contacts * 4, ff.contacts, 1e-9);
}

TEST(AnalysisFabric, RandomIsotropicNormalsAreIsotropicWithinStatistics) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> g;
  std::vector<Vec3> n;
  const int N = 20000;
  for (int i = 0; i < N; ++i) n.emplace_back(g(rng), g(rng), g(rng));
  const FabricResult fr = fabric_of_normals(n);
  // Each diagonal entry has standard deviation sqrt(4/45 / N) ~ 0.0021, off-diagonal
  // sqrt(1/15 / N) ~ 0.0018: 5 standard deviations.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(fr.F(i, j), i == j ? 1.0 / 3 : 0.0, 0.0105) << i << j;
  EXPECT_LT(fr.deviator(), 0.03);
  // Normals all within 20 degrees of z: strongly anisotropic.
  std::vector<Vec3> cone;
  for (const Vec3& u : n)
    if (std::abs(u.normalized().z()) > std::cos(20 * kPi / 180)) cone.push_back(u);
  const FabricResult c = fabric_of_normals(cone);
  EXPECT_GT(c.principal[0], 0.85);
  EXPECT_GT(c.deviator(), 0.8);
}

// ---- coordination ---------------------------------------------------------------------------

Frame small_assembly() {
  // Triangle 0-1-2, sphere 3 hanging on 0, sphere 4 alone; spheres 5-6-7 a chain (5-6, 6-7).
  Frame f;
  const double r = 1.0;
  add_particle(f, 0, Vec3(0, 0, 0), r);
  add_particle(f, 1, Vec3(2, 0, 0), r);
  add_particle(f, 2, Vec3(1, std::sqrt(3.0), 0), r);
  add_particle(f, 3, Vec3(-2, 0, 0), 2 * r);
  add_particle(f, 4, Vec3(10, 10, 10), 2 * r);
  add_particle(f, 5, Vec3(20, 0, 0), 2 * r);
  add_particle(f, 6, Vec3(22, 0, 0), 2 * r);
  add_particle(f, 7, Vec3(24, 0, 0), 2 * r);
  const Vec3 F(1, 0, 0);
  auto c = [&](int i, int j) {
    add_contact(f, i, j, 0, Vec3(f.x[i], f.y[i], f.z[i]), Vec3(f.x[j], f.y[j], f.z[j]), F);
  };
  c(0, 1), c(1, 2), c(0, 2), c(0, 3), c(5, 6), c(6, 7);
  return f;
}

TEST(AnalysisCoordination, HandBuiltAssemblyWithRattlersAndSizes) {
  const Frame f = small_assembly();
  const FrameView v(f);
  const ContactCounts cc = contact_counts(v);
  // (Element by element: GCC 12.2's SLP vectoriser with -march=native builds the literal
  // std::vector<double>{2, 2, 2, 0, 0, 0, 0, 0} here as eight 2s at -O2 and above.)
  const double all_counts[] = {3, 2, 2, 1, 0, 1, 2, 1};
  // 3 and 4 are rattlers, then the chain 5-6-7 falls apart; the triangle stays.
  const int rattler[] = {0, 0, 0, 1, 1, 1, 1, 1};
  const double mech[] = {2, 2, 2, 0, 0, 0, 0, 0};
  ASSERT_EQ(cc.all.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(cc.all[i], all_counts[i]) << i;
    EXPECT_EQ(cc.rattler[i], rattler[i]) << i;
    EXPECT_EQ(cc.mech[i], mech[i]) << i;
  }
  const SizeClasses sc = size_classes_auto(f);
  ASSERT_EQ(sc.classes(), 2u);
  EXPECT_EQ(sc.labels[0], "r=1");
  EXPECT_EQ(sc.labels[1], "r=2");
  const CoordinationResult all = coordination(v, cc, std::nullopt, sc);
  EXPECT_DOUBLE_EQ(all.total.spheres, 8);
  EXPECT_DOUBLE_EQ(all.total.z, 12.0 / 8);
  EXPECT_DOUBLE_EQ(all.total.n0, 1);
  EXPECT_DOUBLE_EQ(all.total.n1, 3);
  EXPECT_DOUBLE_EQ(all.total.z_thornton, (12.0 - 3) / (8 - 1 - 3));
  EXPECT_DOUBLE_EQ(all.total.spheres_mech, 3);
  EXPECT_DOUBLE_EQ(all.total.z_mech, 2);
  EXPECT_DOUBLE_EQ(all.total.rattlers, 5);
  EXPECT_DOUBLE_EQ(all.by_class[0].z, 7.0 / 3);  // spheres 0, 1, 2
  EXPECT_DOUBLE_EQ(all.by_class[0].z_mech, 2.0);
  EXPECT_DOUBLE_EQ(all.by_class[1].z, 5.0 / 5);  // spheres 3..7
  EXPECT_TRUE(std::isnan(all.by_class[1].z_mech));
  // In a region: spheres by centre, their contacts counted whole.
  const CoordinationResult part =
      coordination(v, cc, Region::box(Vec3(-3, -1, -1), Vec3(0.5, 1, 1)), sc);
  EXPECT_DOUBLE_EQ(part.total.spheres, 2);  // 0 and 3
  EXPECT_DOUBLE_EQ(part.total.z, 2.0);
  EXPECT_DOUBLE_EQ(part.total.z_mech, 2.0);
  EXPECT_DOUBLE_EQ(part.total.rattlers, 1);
  // Explicit edges.
  const SizeClasses e = size_classes_from_edges({0.5, 1.5, 2.5});
  EXPECT_EQ(e.classify(1.0), 0u);
  EXPECT_EQ(e.classify(2.5), 1u);
  EXPECT_EQ(e.classify(3.0), 2u);
  EXPECT_THROW(size_classes_from_edges({1.0, 1.0}), std::invalid_argument);
}

TEST(AnalysisCoordination, WedgeWeightsForTheAxisAndSelfImages) {
  // Quadrant: A on the axis touches the four copies of B; C touches its own image half way
  // round (1/2 per end).
  Frame f;
  f.wedge_angle = kPi / 2;
  add_particle(f, 0, Vec3(0, 0, 0), 1.0);      // A
  add_particle(f, 1, Vec3(1.5, 1.5, 0), 1.0);  // B, at 45 degrees
  add_particle(f, 2, Vec3(5, 1e-3, 0), 2.5);   // C
  for (int k = 0; k < 4; ++k) {
    const Vec3 bk = rotate_about_z(Vec3(1.5, 1.5, 0), k * kPi / 2);
    add_contact(f, 0, 1, k, Vec3::Zero(), bk, Vec3(1, 0, 0));
  }
  add_contact(f, 2, 2, 2, Vec3(5, 1e-3, 0), rotate_about_z(Vec3(5, 1e-3, 0), kPi), Vec3(1, 0, 0));
  const FrameView v(f);
  EXPECT_DOUBLE_EQ(v.contact_weight(0), 0.25);
  EXPECT_DOUBLE_EQ(v.contact_weight(4), 0.5);
  EXPECT_DOUBLE_EQ(v.particle_weight(0), 0.25);
  EXPECT_TRUE(v.on_axis(0));
  const ContactCounts cc = contact_counts(v);
  EXPECT_DOUBLE_EQ(cc.all[0], 4);  // a contact with each copy of B
  EXPECT_DOUBLE_EQ(cc.all[1], 1);
  EXPECT_DOUBLE_EQ(cc.all[2], 1);
  // Per wedge: A counts 1/4 with its 4 contacts, B 1 with 1, C 1 with 1 (its contact with
  // its image is shared by two wedges).
  const CoordinationResult r = coordination(v, cc, std::nullopt, size_classes_auto(f));
  EXPECT_DOUBLE_EQ(r.total.spheres, 2.25);
  EXPECT_DOUBLE_EQ(r.total.contacts, 0.25 * 4 + 1 + 1);
}

// ---- forces, rotations, shape ---------------------------------------------------------------

TEST(AnalysisForces, ThresholdAndStrongContacts) {
  Frame f;
  for (int i = 0; i < 5; ++i) add_particle(f, i, Vec3(2.0 * i, 0, 0), 1.0);
  const double mags[4] = {1, 2, 3, 10};
  for (int c = 0; c < 4; ++c)
    add_contact(f, c, c + 1, 0, Vec3(2.0 * c, 0, 0), Vec3(2.0 * c + 2, 0, 0), Vec3(-mags[c], 0, 0));
  const FrameView v(f);
  const ForceStats s = force_stats(v, 1.0);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_NEAR(s.stddev, std::sqrt((9 + 4 + 1 + 36) / 4.0), 1e-12);
  EXPECT_NEAR(s.threshold, 4.0 + std::sqrt(12.5), 1e-12);
  EXPECT_EQ(strong_contacts(v, std::nullopt, s.threshold), (std::vector<std::size_t>{3}));
  EXPECT_EQ(strong_contacts(v, std::nullopt, 1.5).size(), 3u);
  EXPECT_EQ(strong_contacts(v, Region::box(Vec3(0, -1, -1), Vec3(4, 1, 1)), 1.5),
            (std::vector<std::size_t>{1}));
}

TEST(AnalysisRotations, DifferenceMatchedByIdAndTurnedThroughTheWedge) {
  Frame a, b;
  a.wedge_angle = b.wedge_angle = kPi / 2;
  add_particle(a, 7, Vec3(1, 0.5, 0), 0.1, Vec3(0.1, 0.2, 0.3));
  add_particle(a, 9, Vec3(0.01, 1.0, 0), 0.1, Vec3(1.0, 0.0, 0.5));  // near the 90 degree plane
  add_particle(a, 11, Vec3(3, 3, 3), 0.1);                           // gone later
  // Later: 9 went through the plane and was turned by -90 degrees with its rotation record,
  // and then turned by a further 0.2 about z.
  add_particle(b, 9, rotate_about_z(Vec3(-0.01, 1.0, 0), -kPi / 2), 0.1,
               rotate_about_z(Vec3(1.0, 0.0, 0.5), -kPi / 2) + Vec3(0, 0, 0.2));
  add_particle(b, 7, Vec3(1, 0.5, 0), 0.1, Vec3(0.1, 0.2, 0.3) + Vec3(0, -0.05, 0));
  const auto rows = rotations_between(particle_states(a), b);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].id, 9u);
  EXPECT_EQ(rows[0].wrap, 3);
  EXPECT_LT((rows[0].rotation - Vec3(0, 0, 0.2)).norm(), 1e-14);
  EXPECT_EQ(rows[1].id, 7u);
  EXPECT_LT((rows[1].rotation - Vec3(0, -0.05, 0)).norm(), 1e-15);
  // In the x-z view the axis toward the viewer is -y: a rotation -0.05 about y is +0.05,
  // counter-clockwise; about z (the x-y view) +0.2 is counter-clockwise.
  EXPECT_DOUBLE_EQ(rotation_in_view(rows[1].rotation, "xz"), 0.05);
  EXPECT_DOUBLE_EQ(rotation_in_view(rows[0].rotation, "xy"), 0.2);
  EXPECT_DOUBLE_EQ(rotation_in_view(Vec3(1, 0, 0), "yz"), 1.0);
  EXPECT_THROW(rotation_in_view(Vec3(1, 0, 0), "xx"), std::invalid_argument);
  // Meridian view: at azimuth 90 degrees e_phi = -x and the axis toward the viewer -e_phi = +x,
  // so a rotation +1 about x is +1 (counter-clockwise).
  EXPECT_DOUBLE_EQ(rotation_in_view(Vec3(1, 0, 0), "rz", Vec3(0, 2, 0)), 1.0);
  // At azimuth 0 it is the x-z view.
  EXPECT_DOUBLE_EQ(rotation_in_view(Vec3(0, -0.05, 0), "rz", Vec3(2, 0, 0)),
                   rotation_in_view(Vec3(0, -0.05, 0), "xz"));
}

TEST(AnalysisShape, OuterRadiusPerBand) {
  Frame f;
  add_particle(f, 0, Vec3(0.03, 0.0, 0.01), 0.002);
  add_particle(f, 1, Vec3(0.0, 0.04, 0.015), 0.003);
  add_particle(f, 2, Vec3(0.01, 0.01, 0.05), 0.002);
  const auto bands = outer_radius_profile(f, 4, 0.0, 0.08);
  ASSERT_EQ(bands.size(), 4u);
  EXPECT_NEAR(bands[0].r_max, 0.043, 1e-15);
  EXPECT_EQ(bands[0].spheres, 2u);
  EXPECT_TRUE(std::isnan(bands[1].r_max));
  EXPECT_NEAR(bands[2].r_max, std::hypot(0.01, 0.01) + 0.002, 1e-15);
  EXPECT_NEAR(bands[3].z_hi, 0.08, 1e-15);
}

TEST(AnalysisRegions, PaperRegionsAndZones) {
  const auto r = paper_stress_regions();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[1].name(), "R2");
  EXPECT_DOUBLE_EQ(r[1].z0(), 0.06);
  EXPECT_NEAR(r[2].in_wedge(kPi / 2).volume(), kPi * 0.04 * 0.04 * 0.04 / 4, 1e-18);
  const auto z = paper_zones(0.0, 0.18);
  ASSERT_EQ(z.size(), 3u);
  EXPECT_TRUE(z[2].contains(Vec3(0.04, 0.0, 0.08)));
  EXPECT_FALSE(z[2].contains(Vec3(0.04, 0.0, 0.095)));
}

// ---- streaming ------------------------------------------------------------------------------

class AnalysisFrames : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = dem::test::scratch_path_of_test("dem_analysis");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write_dump(int frames) {
    const std::string p = (dir_ / "dump.bin").string();
    dem::dump::Writer w;
    w.set_fsync(false);
    w.open(p);
    for (int k = 0; k < frames; ++k) {
      Frame f = small_assembly();
      f.step = 100 * k;
      add_wall(f, "bottom", 0.0, 1.0);
      add_wall(f, "top", 1.0 - 0.1 * k, -1.0);
      w.write(f);
    }
    w.close();
    return p;
  }
  fs::path dir_;
};

TEST_F(AnalysisFrames, SelectionStreamsAndResolves) {
  const std::string p = write_dump(5);
  auto run = [&](const std::string& spec) {
    std::vector<std::size_t> got;
    AxialStrain eps;
    for_each_frame(p, FrameSelection::parse(spec), &eps,
                   [&](const Frame&, std::size_t k) { got.push_back(k); });
    return got;
  };
  EXPECT_EQ(run("all"), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(run("first,last"), (std::vector<std::size_t>{0, 4}));
  EXPECT_EQ(run("-1"), (std::vector<std::size_t>{4}));
  EXPECT_EQ(run("-2"), (std::vector<std::size_t>{3}));
  EXPECT_EQ(run("1..3"), (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_EQ(run("every=2"), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(run("step=300"), (std::vector<std::size_t>{3}));
  EXPECT_EQ(run("strain=0.19"), (std::vector<std::size_t>{2}));  // gaps 1, .9, .8: 0.2
  EXPECT_THROW(run("step=301"), std::invalid_argument);
  EXPECT_THROW(FrameSelection::parse("lastt"), std::invalid_argument);
  AxialStrain eps;
  double last = 0;
  for_each_frame(p, FrameSelection(), &eps, [&](const Frame& f, std::size_t) { last = eps.of(f); });
  EXPECT_NEAR(last, 0.4, 1e-12);
  EXPECT_EQ(eps.source(), "first frame");
}

// With a triaxial run's macro.csv, H0 is the gap when shearing started, and frames before
// that step (consolidation) are no candidates for strain=E: here frame 1 (gap 0.9, strain
// -0.125) would be nearest to -0.1 without that rule; frame 2 (shearing starts, strain 0) is.
TEST_F(AnalysisFrames, StrainSelectionSkipsFramesBeforeShearing) {
  const std::string p = write_dump(5);
  const fs::path macro = dir_ / "macro.csv";
  std::ofstream(macro) << "step,axial_strain,height_m\n200,0,0.8\n300,0.125,0.7\n";
  auto run = [&](const std::string& spec, AxialStrain eps) {
    std::vector<std::size_t> got;
    for_each_frame(p, FrameSelection::parse(spec), &eps,
                   [&](const Frame&, std::size_t k) { got.push_back(k); });
    return got;
  };
  const AxialStrain from_macro = AxialStrain::from_macro(macro.string());
  EXPECT_EQ(from_macro.first_step(), 200);
  EXPECT_NEAR(from_macro.reference_height(), 0.8, 1e-12);
  EXPECT_EQ(run("strain=-0.1", from_macro), (std::vector<std::size_t>{2}));
  EXPECT_EQ(run("strain=0.13", from_macro), (std::vector<std::size_t>{3}));
  // Without macro.csv, H0 is the first frame's gap and every frame is a candidate.
  EXPECT_EQ(run("strain=0.03", AxialStrain()), (std::vector<std::size_t>{0}));
  EXPECT_EQ(run("step=100", from_macro), (std::vector<std::size_t>{1}));  // other items: all
}

TEST_F(AnalysisFrames, TornTailIsAWarningAndErrorsNameFileAndFrame) {
  const std::string p = write_dump(3);
  fs::resize_file(p, fs::file_size(p) - 10);
  std::size_t n = for_each_frame(p, FrameSelection(), nullptr, [](const Frame&, std::size_t) {});
  EXPECT_EQ(n, 2u);
  try {
    for_each_frame(p, FrameSelection(), nullptr, [](const Frame& f, std::size_t) {
      if (f.step == 100) throw std::runtime_error("boom");
    });
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p + ": frame 1 (step 100): boom"), std::string::npos)
        << e.what();
  }
  // A wrong version: the reader's message names the file.
  {
    std::fstream io(p, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(8);
    const char v[4] = {7, 0, 0, 0};
    io.write(v, 4);
  }
  try {
    for_each_frame(p, FrameSelection(), nullptr, [](const Frame&, std::size_t) {});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p + ": dump format version 7"), std::string::npos)
        << e.what();
  }
}

TEST(AnalysisFrameView, UnknownParticleIdIsAnError) {
  Frame f = small_assembly();
  f.c_id2[0] = 99;
  try {
    FrameView v(f);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particle id 99"), std::string::npos);
  }
}

}  // namespace
