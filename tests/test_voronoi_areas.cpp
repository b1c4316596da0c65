// Voronoi cell areas of the membrane points on the periodic strip (Cui et al. 2007, Fig. 3):
// coverage of the strip, exact lattice cases, a brute-force reference, invariances, errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "dem/membrane/voronoi_areas.hpp"

using dem::membrane::strip_voronoi_areas;
using dem::membrane::StripPoint;
using dem::membrane::VoronoiResult;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kR = 0.05, kZb = -0.1, kZt = 0.1;  // R = 50 mm, H = 200 mm
constexpr double kTol = 1e-9;                       // the required coverage
constexpr double kAim = 1e-13;  // what the method reaches (round-off): catches regressions
// Arc widths of a 90-degree wedge, a 60-degree wedge and the full circumference.
constexpr double kArc = kPi * kR;  // half the circumference
const std::array<double, 3> kWidths = {kArc / 2, kArc / 3, 2 * kArc};
const char* const kWidthNames[] = {"90 deg", "60 deg", "full"};

std::vector<StripPoint> uniform(int n, double w, double zb, double zt, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> us(0, w), uz(zb, zt);
  std::vector<StripPoint> p(static_cast<std::size_t>(n));
  for (auto& q : p) q = {us(rng), uz(rng)};
  return p;
}

// Rows of a triangular lattice (the membrane layer of an FCC packing seen from outside),
// spacing a, odd rows shifted by a/2, from z_bottom to z_top inclusive; optional jitter.
std::vector<StripPoint> hex_lattice(double w, double zb, double zt, double a, double jitter,
                                    unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<StripPoint> p;
  const double dz = a * std::sqrt(3.0) / 2;
  for (int row = 0; zb + row * dz <= zt; ++row)
    for (double s = (row % 2) * a / 2; s < w; s += a) {
      const double z = std::clamp(zb + row * dz + u(rng), zb, zt);
      p.push_back({s + u(rng), z});
    }
  return p;
}

// Clusters of very different sizes and densities (like the membrane spheres of a strongly
// polydisperse packing), clamped to the band so that some land exactly on the lines. With
// min_sigma = 0 some points come within 1e-9 of each other: the areas are then ill-conditioned
// (a round-off move of a point turns their bisector), though they still tile the strip.
std::vector<StripPoint> clustered(int n, double w, double zb, double zt, unsigned seed,
                                  double min_sigma = 0.002) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> us(0, w), uz(zb, zt), u01(0, 1);
  std::normal_distribution<double> g(0, 1);
  std::vector<StripPoint> p;
  while (int(p.size()) < n) {
    const double cs = us(rng), cz = uz(rng),
                 sigma = (zt - zb) * (min_sigma + 0.1 * std::pow(u01(rng), 3));
    const int m = 1 + int(u01(rng) * 40);
    for (int k = 0; k < m && int(p.size()) < n; ++k)
      p.push_back({cs + sigma * g(rng), std::clamp(cz + sigma * g(rng), zb, zt)});
  }
  return p;
}

// Brute-force reference: the rectangle of half a period about the point, clipped by the
// bisector with every copy (-1, 0, +1 periods) of every other point.
using Poly = std::vector<std::array<double, 2>>;
Poly clip_half_plane(const Poly& in, double nx, double nz, double c) {  // keeps n.x <= c
  Poly out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto& a = in[i];
    const auto& b = in[(i + 1) % in.size()];
    const double fa = nx * a[0] + nz * a[1] - c, fb = nx * b[0] + nz * b[1] - c;
    if (fa <= 0) out.push_back(a);
    if ((fa <= 0) != (fb <= 0)) {
      const double t = fa / (fa - fb);
      out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
    }
  }
  return out;
}

std::vector<double> reference_areas(const std::vector<StripPoint>& pts, double w, double zb,
                                    double zt) {
  std::vector<double> area;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double ps = std::fmod(std::fmod(pts[i].s, w) + w, w), pz = pts[i].z;
    // Coordinates relative to the point.
    Poly cell = {{-w / 2, zb - pz}, {w / 2, zb - pz}, {w / 2, zt - pz}, {-w / 2, zt - pz}};
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (j == i) continue;
      const double qs = std::fmod(std::fmod(pts[j].s, w) + w, w);
      for (int k = -1; k <= 1; ++k) {
        const double ds = qs + k * w - ps, dz = pts[j].z - pz;
        cell = clip_half_plane(cell, ds, dz, 0.5 * (ds * ds + dz * dz));
      }
    }
    double twice = 0;
    for (std::size_t k = 0; k < cell.size(); ++k) {
      const auto& a = cell[k];
      const auto& b = cell[(k + 1) % cell.size()];
      twice += a[0] * b[1] - b[0] * a[1];
    }
    area.push_back(0.5 * twice);
  }
  return area;
}

// Largest difference from the reference, relative to the strip area.
double reference_error(const std::vector<StripPoint>& pts, const VoronoiResult& r, double w,
                       double zb, double zt) {
  const auto ref = reference_areas(pts, w, zb, zt);
  double worst = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    worst = std::max(worst, std::abs(r.area[i] - ref[i]) / (w * (zt - zb)));
  return worst;
}

// Coverage of one set, checked against the total and the requirement.
double coverage(const std::vector<StripPoint>& pts, double w, double zb, double zt) {
  const auto r = strip_voronoi_areas(pts, w, zb, zt);
  EXPECT_EQ(r.area.size(), pts.size());
  double total = 0;
  for (double a : r.area) {
    EXPECT_GT(a, 0.0);
    total += a;
  }
  EXPECT_NEAR(total, r.total, 1e-12 * w * (zt - zb));
  EXPECT_NEAR(r.coverage_error, std::abs(r.total - w * (zt - zb)) / (w * (zt - zb)), 1e-15);
  EXPECT_LT(r.coverage_error, kTol);
  return r.coverage_error;
}

// Prints the worst coverage error of a case, and holds it to the aim.
void report(const char* what, double worst) {
  EXPECT_LT(worst, kAim) << what;
  std::printf("[ worst    ] %-40s coverage error %.3g\n", what, worst);
  ::testing::Test::RecordProperty(std::string("worst_") + what, std::to_string(worst));
}

}  // namespace

TEST(StripVoronoi, CoverageUniformRandom) {
  for (int wi = 0; wi < 3; ++wi) {
    double worst = 0;
    for (int n : {2, 3, 10, 100, 1000, 3000})
      for (unsigned seed = 1; seed <= 4; ++seed)
        worst = std::max(worst,
                         coverage(uniform(n, kWidths[wi], kZb, kZt, seed), kWidths[wi], kZb, kZt));
    report((std::string("uniform, ") + kWidthNames[wi]).c_str(), worst);
  }
}

TEST(StripVoronoi, CoverageHexLattice) {
  for (int wi = 0; wi < 3; ++wi) {
    double worst = 0;
    for (double a : {0.004, 0.0031, 0.01})
      for (double jitter : {0.0, 1e-12, 1e-4}) {
        const auto pts = hex_lattice(kWidths[wi], kZb, kZt, a, jitter, 7);
        worst = std::max(worst, coverage(pts, kWidths[wi], kZb, kZt));
      }
    report((std::string("hex lattice, ") + kWidthNames[wi]).c_str(), worst);
  }
}

TEST(StripVoronoi, CoverageClustered) {
  for (int wi = 0; wi < 3; ++wi) {
    double worst = 0;
    for (int n : {20, 300, 2000})
      for (unsigned seed = 1; seed <= 4; ++seed)
        for (double min_sigma : {0.0, 0.002})
          worst = std::max(worst, coverage(clustered(n, kWidths[wi], kZb, kZt, seed, min_sigma),
                                           kWidths[wi], kZb, kZt));
    report((std::string("clustered, ") + kWidthNames[wi]).c_str(), worst);
  }
}

// Points within 1e-9 (and 1e-13) of the lines and exactly on them, and at the periodic ends.
std::vector<StripPoint> edge_points(double w, unsigned seed, int n) {
  auto p = uniform(n, w, kZb, kZt, seed);
  std::mt19937_64 rng(seed + 100);
  std::uniform_real_distribution<double> us(0, w), uz(kZb, kZt);
  for (double off : {0.0, 1e-13, 1e-9, 3e-9}) {
    p.push_back({us(rng), kZt - off});
    p.push_back({us(rng), kZb + off});
  }
  p.push_back({0.0, uz(rng)});
  p.push_back({1e-15, uz(rng)});
  p.push_back({w - 1e-12, uz(rng)});
  p.push_back({std::nextafter(w, 0.0), uz(rng)});
  p.push_back({0.0, kZt});  // corners
  p.push_back({std::nextafter(w, 0.0), kZb});
  p.push_back({-0.25 * w, uz(rng)});  // taken modulo the width
  p.push_back({3.5 * w, uz(rng)});
  return p;
}

TEST(StripVoronoi, PointsOnAndNearTheLinesAndEnds) {
  for (int wi = 0; wi < 3; ++wi) {
    double worst = 0, worst_ref = 0;
    for (unsigned seed = 1; seed <= 4; ++seed) {
      for (int n : {0, 5, 50, 2000})
        worst = std::max(worst, coverage(edge_points(kWidths[wi], seed, n), kWidths[wi], kZb, kZt));
      const auto small = edge_points(kWidths[wi], seed, 40);
      const auto r = strip_voronoi_areas(small, kWidths[wi], kZb, kZt);
      worst_ref = std::max(worst_ref, reference_error(small, r, kWidths[wi], kZb, kZt));
    }
    EXPECT_LT(worst_ref, 1e-11);
    report((std::string("lines and ends, ") + kWidthNames[wi]).c_str(), worst);
    std::printf("[ worst    ] %-40s |area - reference| / strip %.3g\n", "", worst_ref);
  }
}

TEST(StripVoronoi, MatchesBruteForceReference) {
  double worst = 0;
  for (int wi = 0; wi < 3; ++wi)
    for (unsigned seed = 1; seed <= 6; ++seed) {
      for (int n : {1, 2, 3, 4, 7, 60}) {
        const auto pts = uniform(n, kWidths[wi], kZb, kZt, seed);
        const auto r = strip_voronoi_areas(pts, kWidths[wi], kZb, kZt);
        worst = std::max(worst, reference_error(pts, r, kWidths[wi], kZb, kZt));
      }
      const auto pts = clustered(250, kWidths[wi], kZb, kZt, seed);
      const auto r = strip_voronoi_areas(pts, kWidths[wi], kZb, kZt);
      worst = std::max(worst, reference_error(pts, r, kWidths[wi], kZb, kZt));
    }
  EXPECT_LT(worst, 1e-11);
  std::printf("[ worst    ] %-40s %.3g\n", "|area - brute force| / strip", worst);
}

// Dense in the middle, empty near the ends: the first copy margin is too small and must grow.
TEST(StripVoronoi, GrowsTheCopyMarginWhenTheEndsAreEmpty) {
  const double w = kWidths[0];
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> us(0.4 * w, 0.6 * w), uz(kZb, kZt);
  std::vector<StripPoint> pts(800);
  for (auto& p : pts) p = {us(rng), uz(rng)};
  pts.push_back({0.01 * w, 0.0});
  const auto r = strip_voronoi_areas(pts, w, kZb, kZt);
  EXPECT_LT(r.coverage_error, kTol);
  EXPECT_LT(reference_error(pts, r, w, kZb, kZt), 1e-11);
}

TEST(StripVoronoi, NarrowAndFlatStrips) {
  double worst = 0, worst_ref = 0;
  for (auto [w, zb, zt] : {std::array{1e-4, kZb, kZt}, std::array{1e-7, 0.0, 1.0},
                           std::array{0.3, 0.0, 1e-5}, std::array{1.0, 0.0, 1e-8}})
    for (int n : {1, 2, 3, 30, 400}) {
      const auto pts = uniform(n, w, zb, zt, unsigned(n));
      const auto r = strip_voronoi_areas(pts, w, zb, zt);
      EXPECT_LT(r.coverage_error, kTol) << w << " x " << zt - zb << ", n = " << n;
      worst = std::max(worst, r.coverage_error);
      if (n <= 30) worst_ref = std::max(worst_ref, reference_error(pts, r, w, zb, zt));
    }
  EXPECT_LT(worst_ref, 1e-11);
  report("narrow and flat strips", worst);
}

TEST(StripVoronoi, OnePointIsTheWholeStrip) {
  for (double w : kWidths)
    for (StripPoint p : {StripPoint{0.3 * w, 0.02}, StripPoint{0.0, kZt}, StripPoint{0.0, kZb},
                         StripPoint{std::nextafter(w, 0.0), kZt - 1e-12}}) {
      const auto r = strip_voronoi_areas({p}, w, kZb, kZt);
      ASSERT_EQ(r.area.size(), 1u);
      EXPECT_NEAR(r.area[0], w * (kZt - kZb), 1e-14 * w * (kZt - kZb));
    }
}

TEST(StripVoronoi, TwoPointsHalfAPeriodApartHalveTheStrip) {
  for (double w : kWidths)
    for (double z : {kZb, 0.03, kZt})
      for (double s0 : {0.0, 0.1 * w, 0.49 * w}) {
        const auto r = strip_voronoi_areas({{s0, z}, {s0 + w / 2, z}}, w, kZb, kZt);
        const double half = 0.5 * w * (kZt - kZb);
        EXPECT_NEAR(r.area[0], half, 1e-14 * half);
        EXPECT_NEAR(r.area[1], half, 1e-14 * half);
      }
}

TEST(StripVoronoi, SquareLatticeCellsAreTheLatticeCell) {
  for (double w : kWidths)
    for (auto [nx, nz] : {std::pair{4, 10}, std::pair{13, 7}, std::pair{1, 5}, std::pair{40, 80}}) {
      const double a = w / nx, b = (kZt - kZb) / nz;
      std::vector<StripPoint> pts;
      for (int i = 0; i < nx; ++i)
        for (int j = 0; j < nz; ++j) pts.push_back({(i + 0.5) * a, kZb + (j + 0.5) * b});
      const auto r = strip_voronoi_areas(pts, w, kZb, kZt);
      for (double area : r.area) EXPECT_NEAR(area, a * b, 1e-12 * a * b);
      EXPECT_LT(r.coverage_error, 1e-13);

      // The same lattice with its end rows on the platen lines: those cells are half cells.
      pts.clear();
      const double b1 = (kZt - kZb) / nz;
      for (int i = 0; i < nx; ++i)
        for (int j = 0; j <= nz; ++j) pts.push_back({i * a, j == nz ? kZt : kZb + j * b1});
      const auto r1 = strip_voronoi_areas(pts, w, kZb, kZt);
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const bool edge = pts[k].z == kZb || pts[k].z == kZt;
        const double want = (edge ? 0.5 : 1.0) * a * b1;
        EXPECT_NEAR(r1.area[k], want, 1e-11 * want);
      }
    }
}

// All points on one height: vertical bands, each of half the gaps to its two neighbours.
TEST(StripVoronoi, CollinearAtOneHeight) {
  for (double w : kWidths)
    for (double z : {kZb, 0.017, kZt}) {
      auto pts = uniform(25, w, kZb, kZt, 5);
      for (auto& p : pts) p.z = z;
      const auto r = strip_voronoi_areas(pts, w, kZb, kZt);
      std::vector<double> s;
      for (const auto& p : pts) s.push_back(p.s);
      std::sort(s.begin(), s.end());
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const auto it = std::lower_bound(s.begin(), s.end(), pts[k].s);
        const std::size_t i = std::size_t(it - s.begin()), n = s.size();
        const double left = i == 0 ? s[0] - (s[n - 1] - w) : s[i] - s[i - 1];
        const double right = i + 1 == n ? s[0] + w - s[i] : s[i + 1] - s[i];
        EXPECT_NEAR(r.area[k], 0.5 * (left + right) * (kZt - kZb), 1e-12 * w * (kZt - kZb));
      }
    }
}

// All points on one vertical line: horizontal bands cut halfway between neighbours.
TEST(StripVoronoi, CollinearAtOneArcLength) {
  for (double w : kWidths)
    for (double s : {0.0, 0.4 * w, std::nextafter(w, 0.0)}) {
      auto pts = uniform(25, w, kZb, kZt, 9);
      for (auto& p : pts) p.s = s;
      pts[0].z = kZb;
      pts[1].z = kZt;
      const auto r = strip_voronoi_areas(pts, w, kZb, kZt);
      std::vector<double> z;
      for (const auto& p : pts) z.push_back(p.z);
      std::sort(z.begin(), z.end());
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const std::size_t i =
            std::size_t(std::lower_bound(z.begin(), z.end(), pts[k].z) - z.begin());
        const double lo = i == 0 ? kZb : 0.5 * (z[i - 1] + z[i]);
        const double hi = i + 1 == z.size() ? kZt : 0.5 * (z[i] + z[i + 1]);
        EXPECT_NEAR(r.area[k], w * (hi - lo), 1e-12 * w * (kZt - kZb));
      }
    }
}

TEST(StripVoronoi, InvariantUnderShiftAlongTheArc) {
  for (double w : kWidths)
    for (const auto& pts : {uniform(500, w, kZb, kZt, 11), clustered(400, w, kZb, kZt, 12),
                            hex_lattice(w, kZb, kZt, 0.005, 0.0, 1)}) {
      const auto r0 = strip_voronoi_areas(pts, w, kZb, kZt);
      for (double shift : {0.37 * w, w - 1e-9, 5.0 * w, -0.5 * w}) {
        SCOPED_TRACE(std::to_string(pts.size()) + " points, shift " + std::to_string(shift / w));
        auto moved = pts;
        for (auto& p : moved) p.s = std::fmod(p.s + shift, w);
        const auto r1 = strip_voronoi_areas(moved, w, kZb, kZt);
        for (std::size_t k = 0; k < pts.size(); ++k)
          EXPECT_NEAR(r1.area[k], r0.area[k], 1e-12 * w * (kZt - kZb));
      }
    }
}

TEST(StripVoronoi, InvariantUnderInputOrder) {
  for (double w : kWidths)
    for (auto pts : {uniform(700, w, kZb, kZt, 21), hex_lattice(w, kZb, kZt, 0.006, 0.0, 1)}) {
      const auto r0 = strip_voronoi_areas(pts, w, kZb, kZt);
      std::vector<std::size_t> perm(pts.size());
      for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = k;
      std::shuffle(perm.begin(), perm.end(), std::mt19937_64(4));
      std::vector<StripPoint> shuffled;
      for (std::size_t k : perm) shuffled.push_back(pts[k]);
      const auto r1 = strip_voronoi_areas(shuffled, w, kZb, kZt);
      for (std::size_t k = 0; k < perm.size(); ++k)
        EXPECT_NEAR(r1.area[k], r0.area[perm[k]], 1e-12 * w * (kZt - kZb));
    }
}

TEST(StripVoronoi, RejectsInvalidInput) {
  const double w = kWidths[0], nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<StripPoint> ok = {{0.01, 0.0}};
  EXPECT_THROW(strip_voronoi_areas({}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas(ok, 0.0, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas(ok, -w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas(ok, nan, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas(ok, inf, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas(ok, w, kZt, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas(ok, w, kZt, kZb), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas(ok, w, nan, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{0.01, kZt + 1e-12}}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{0.01, kZb - 1e-12}}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{0.01, nan}}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{nan, 0.0}}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{inf, 0.0}}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{0.01, 0.0}, {0.01, 0.0}}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{0.0, 0.0}, {w, 0.0}}, w, kZb, kZt), std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{0.25, 0.0}, {0.5, 0.0}, {2.25, 0.0}}, 1.0, kZb, kZt),
               std::invalid_argument);
  EXPECT_THROW(strip_voronoi_areas({{-w / 2, 0.0}, {w / 2, 0.0}}, w, kZb, kZt),
               std::invalid_argument);
  EXPECT_NO_THROW(strip_voronoi_areas({{0.0, kZt}, {0.0, kZb}}, w, kZb, kZt));
}
