#include "dem/specimen/packing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dem::specimen {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Deterministic on every platform: 53 random bits scaled to [0, 1).
struct Rng {
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  std::uint64_t next() {  // splitmix64
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

double wedge_angle(const Domain& d) {
  return kTwoPi / d.sectors;
}
int image_count(const Domain& d) {
  return d.periodic() ? d.sectors : 1;
}

// Distances from the two radial planes of a walled wedge (positive inside).
double plane_a(const Vec3& c) {
  return c.y();
}
double plane_b(const Domain& d, const Vec3& c) {
  const double t = wedge_angle(d);
  return c.x() * std::sin(t) - c.y() * std::cos(t);
}

Vec3 rotate(const Vec3& v, double c, double s) {
  return Vec3(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
}

// Back into the wedge 0 <= phi < theta by a whole number of sector rotations.
Vec3 wrap(const Domain& d, const Vec3& v) {
  if (!d.periodic()) return v;
  const double t = wedge_angle(d);
  double phi = std::atan2(v.y(), v.x());
  if (phi < 0) phi += kTwoPi;
  const double k = std::floor(phi / t);
  if (k == 0.0) return v;
  return rotate(v, std::cos(-k * t), std::sin(-k * t));
}

// Largest scale s at which sphere (c, r) lies inside the domain's surface, and the point
// pushed inside at scale s.
double surface_scale(const Domain& d, const Vec3& c, double r) {
  const double rho = std::hypot(c.x(), c.y());
  const double s = std::min({(d.radius - rho) / r, c.z() / r, (d.height - c.z()) / r});
  if (!d.radial_walls) return s;
  return std::min({s, plane_a(c) / r, plane_b(d, c) / r});
}

Vec3 push_inside(const Domain& d, Vec3 c, double rs) {
  const double rho = std::hypot(c.x(), c.y());
  const double lim = std::max(0.0, d.radius - rs);
  if (rho > lim) {
    c.x() *= lim / rho;
    c.y() *= lim / rho;
  }
  c.z() = std::clamp(c.z(), std::min(rs, 0.5 * d.height), std::max(d.height - rs, 0.5 * d.height));
  if (d.radial_walls) {
    if (plane_a(c) < rs) c.y() = rs;
    const double t = wedge_angle(d), gap = plane_b(d, c);
    if (gap < rs) {  // along the inward normal (sin t, -cos t) of the second plane
      c.x() += (rs - gap) * std::sin(t);
      c.y() -= (rs - gap) * std::cos(t);
    }
  }
  return c;
}

// A uniform grid over the cylinder's bounding box holding every image of every sphere.
struct Grid {
  double h = 0, x0 = 0, y0 = 0;
  int nx = 0, ny = 0, nz = 0;
  std::vector<int> head, next;  // linked cells over image points
  std::vector<Vec3> pts;        // image points: index = sphere * images + image
  int cell(double v, double o, int n) const { return std::clamp(int((v - o) / h), 0, n - 1); }
  void build(const Domain& d, const std::vector<Vec3>& c, double cutoff) {
    const int ni = image_count(d);
    h = std::max(cutoff, 1e-12);
    x0 = y0 = -d.radius;
    nx = ny = std::max(1, int(2 * d.radius / h));
    nz = std::max(1, int(d.height / h));
    head.assign(std::size_t(nx) * ny * nz, -1);
    pts.resize(c.size() * ni);
    next.resize(pts.size());
    const double t = wedge_angle(d);
    for (std::size_t i = 0; i < c.size(); ++i)
      for (int k = 0; k < ni; ++k) {
        const std::size_t q = i * ni + k;
        pts[q] = k == 0 ? c[i] : rotate(c[i], std::cos(k * t), std::sin(k * t));
        const std::size_t b = index(pts[q]);
        next[q] = head[b];
        head[b] = int(q);
      }
  }
  std::size_t index(const Vec3& p) const {
    return (std::size_t(cell(p.z(), 0.0, nz)) * ny + cell(p.y(), y0, ny)) * nx +
           cell(p.x(), x0, nx);
  }
  // Calls f(q) for every image point in the 27 cells around p.
  template <class F>
  void around(const Vec3& p, F&& f) const {
    const int cx = cell(p.x(), x0, nx), cy = cell(p.y(), y0, ny), cz = cell(p.z(), 0.0, nz);
    for (int k = std::max(0, cz - 1); k <= std::min(nz - 1, cz + 1); ++k)
      for (int j = std::max(0, cy - 1); j <= std::min(ny - 1, cy + 1); ++j)
        for (int i = std::max(0, cx - 1); i <= std::min(nx - 1, cx + 1); ++i)
          for (int q = head[(std::size_t(k) * ny + j) * nx + i]; q >= 0; q = next[q]) f(q);
  }
};

}  // namespace

double Domain::volume() const {
  return std::numbers::pi * radius * radius * height / (sectors >= 3 ? sectors : 1);
}

std::vector<double> size_mix(std::size_t count, const std::vector<double>& sizes,
                             const std::vector<double>& fractions, std::uint64_t seed) {
  if (sizes.empty() || sizes.size() != fractions.size())
    throw std::invalid_argument("size mix: one fraction per size");
  double total = 0;
  for (double f : fractions) {
    if (!(f >= 0)) throw std::invalid_argument("size mix: fractions must be >= 0");
    total += f;
  }
  if (!(total > 0)) throw std::invalid_argument("size mix: fractions must not all be zero");
  std::vector<double> r;
  r.reserve(count);
  double acc = 0;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    acc += fractions[k];
    const auto upto = std::size_t(std::llround(double(count) * acc / total));
    while (r.size() < upto) r.push_back(sizes[k]);
  }
  Rng rng(seed ^ 0x5bd1e995u);
  for (std::size_t i = r.size(); i > 1; --i) std::swap(r[i - 1], r[rng.next() % i]);
  return r;
}

Packing jodrey_tory(const PackingParams& p) {
  const Domain& d = p.domain;
  if (!(d.radius > 0 && d.height > 0) || (d.sectors != 1 && d.sectors < 3))
    throw std::invalid_argument("packing: need radius > 0, height > 0, sectors 1 or >= 3");
  if (d.radial_walls && d.sectors < 3)
    throw std::invalid_argument("packing: radial walls need a wedge (sectors >= 3)");
  const std::size_t n = p.radii.size();
  Packing out;
  if (n == 0) return out;
  double rmax = 0, vol = 0;
  for (double r : p.radii) {
    if (!(r > 0)) throw std::invalid_argument("packing: radii must be positive");
    rmax = std::max(rmax, r);
    vol += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  // Stop once the inner scale passes `target`; the outer one stays a gap above it, so
  // that moving the last overlapping pairs apart clears the target with room to spare.
  const double target = p.scale * (1.0 + p.gap);
  const double floor_out = p.scale * (1.0 + 2.0 * p.gap);
  const double t = wedge_angle(d);
  const int ni = image_count(d);

  Rng rng(p.seed);
  std::vector<Vec3> c(n);
  for (auto& x : c) {
    const double rho = d.radius * std::sqrt(rng.uniform());
    const double phi = (d.sectors >= 3 ? t : kTwoPi) * rng.uniform();
    const double z = d.height * rng.uniform();
    x = Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
  }
  // The outer scale starts where the spheres would fill the domain.
  double s_out = std::max(floor_out, std::cbrt(d.volume() / vol));
  double s_in = 0;
  std::vector<Vec3> move(n);
  Grid grid;
  int sweep = 0;
  for (; sweep < p.max_sweeps; ++sweep) {
    grid.build(d, c, 2.0 * s_out * rmax);
    s_in = s_out;
    std::fill(move.begin(), move.end(), Vec3::Zero());
    for (std::size_t i = 0; i < n; ++i) {
      s_in = std::min(s_in, surface_scale(d, c[i], p.radii[i]));
      grid.around(c[i], [&](int q) {
        const std::size_t j = std::size_t(q) / ni;
        if (std::size_t(q) == i * ni) return;  // itself, not an image
        const Vec3 dv = c[i] - grid.pts[q];
        const double sum = p.radii[i] + p.radii[j];
        const double dist = dv.norm();
        if (dist >= s_out * sum) return;
        s_in = std::min(s_in, dist / sum);
        // Half the overlap each, along the line of centres (a random direction if the
        // centres coincide).
        Vec3 u = dist > 0 ? Vec3(dv / dist) : Vec3(1, 0, 0);
        move[i] += 0.5 * (s_out * sum - dist) * u;
      });
    }
    if (s_in >= target) break;
    for (std::size_t i = 0; i < n; ++i)
      c[i] = push_inside(d, wrap(d, c[i] + move[i]), s_out * p.radii[i]);
    s_out = std::max(floor_out, s_out - p.contraction * (s_out - s_in));
  }
  if (s_in < target)
    throw std::runtime_error("packing: scale " + std::to_string(p.scale) + " not reached in " +
                             std::to_string(p.max_sweeps) + " sweeps (inner scale " +
                             std::to_string(s_in) + "): ask a lower packing fraction");
  out.centres = std::move(c);
  out.radii.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.radii[i] = p.scale * p.radii[i];
  out.sweeps = sweep;
  out.inner_scale = s_in;
  return out;
}

double smallest_gap(const Domain& d, const std::vector<Vec3>& c, const std::vector<double>& r) {
  double g = std::numeric_limits<double>::infinity();
  const int ni = image_count(d);
  const double t = wedge_angle(d);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double rho = std::hypot(c[i].x(), c[i].y());
    g = std::min({g, d.radius - rho - r[i], c[i].z() - r[i], d.height - c[i].z() - r[i]});
    if (d.periodic()) {
      double phi = std::atan2(c[i].y(), c[i].x());
      if (phi < -1e-12 || phi >= t + 1e-12) g = std::min(g, -1.0);  // outside the wedge
    }
    if (d.radial_walls) g = std::min({g, plane_a(c[i]) - r[i], plane_b(d, c[i]) - r[i]});
    for (std::size_t j = 0; j < c.size(); ++j)
      for (int k = 0; k < ni; ++k) {
        if (j == i && k == 0) continue;
        const Vec3 cj = k == 0 ? c[j] : rotate(c[j], std::cos(k * t), std::sin(k * t));
        g = std::min(g, (c[i] - cj).norm() - r[i] - r[j]);
      }
  }
  return g;
}

}  // namespace dem::specimen
