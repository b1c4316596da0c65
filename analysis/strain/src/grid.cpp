// Grids of evaluation points in a region.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dem/analysis/region.hpp"
#include "dem/analysis/strain.hpp"

namespace dem::analysis::strain {

GridSpec parse_grid(const std::string& s) {
  GridSpec g;
  if (s == "particles") {
    g.at_particles = true;
    return g;
  }
  const auto bad = [&] {
    return std::invalid_argument("--grid '" + s +
                                 "': expected a number of points (1000), a spacing with a unit "
                                 "or a decimal point (2.5mm, 0.0025) or 'particles'");
  };
  if (s.empty()) throw bad();
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    throw bad();
  }
  const std::string unit = s.substr(used);
  const std::string number = s.substr(0, used);
  const bool integer = number.find_first_of(".eE") == std::string::npos;
  if (!(v > 0.0) || !std::isfinite(v)) throw bad();
  if (unit.empty() && integer) {
    if (v > 1e8) throw bad();
    g.target = std::size_t(v);
    return g;
  }
  if (unit == "mm")
    g.spacing = v * 1e-3;
  else if (unit == "m" || unit.empty())
    g.spacing = v;
  else
    throw bad();
  return g;
}

namespace {

struct Box {
  Vec3 lo, hi;
};

Box region_box(const Region& r) {
  const double inf = std::numeric_limits<double>::infinity();
  switch (r.shape()) {
    case Shape::cylinder:
      return {Vec3(-r.r_out(), -r.r_out(), r.z0()), Vec3(r.r_out(), r.r_out(), r.z1())};
    case Shape::box:
      return {r.lo(), r.hi()};
    case Shape::sphere:
      return {r.centre() - Vec3::Constant(r.radius()), r.centre() + Vec3::Constant(r.radius())};
    case Shape::slab: {
      // Bounded along a coordinate axis when the normal is one.
      Box b{Vec3::Constant(-inf), Vec3::Constant(inf)};
      const Vec3& n = r.normal();
      for (int k = 0; k < 3; ++k)
        if (std::abs(std::abs(n[k]) - 1.0) < 1e-12) {
          const double a = r.d0() / n[k], c = r.d1() / n[k];
          b.lo[k] = std::min(a, c), b.hi[k] = std::max(a, c);
        }
      return b;
    }
  }
  return {Vec3::Constant(-inf), Vec3::Constant(inf)};
}

std::vector<Vec3> lattice(const Region& region, const Box& b, double s, double wedge) {
  std::vector<Vec3> pts;
  std::array<int, 3> n;
  Vec3 step;
  for (int k = 0; k < 3; ++k) {
    const double ext = b.hi[k] - b.lo[k];
    n[k] = std::max(1, int(std::lround(ext / s)));
    step[k] = ext / n[k];
  }
  if (double(n[0]) * n[1] * n[2] > 5e7)
    throw std::invalid_argument("the grid spacing is too small for the region");
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const Vec3 p = b.lo + Vec3((i + 0.5) * step[0], (j + 0.5) * step[1], (k + 0.5) * step[2]);
        if (in_sector(p, wedge) && region.contains(p)) pts.push_back(p);
      }
  return pts;
}

std::vector<Vec3> rings(const Region& region, double rho0, double rho1, double phi0, double phi1,
                        double z0, double z1, double s, double wedge) {
  std::vector<Vec3> pts;
  const int nr = std::max(1, int(std::lround((rho1 - rho0) / s)));
  const int nz = std::max(1, int(std::lround((z1 - z0) / s)));
  const double dr = (rho1 - rho0) / nr, dz = (z1 - z0) / nz;
  double count = 0.0;
  for (int i = 0; i < nr; ++i) {
    const double rho = rho0 + (i + 0.5) * dr;
    count += std::max(1.0, std::round(rho * (phi1 - phi0) / s)) * nz;
  }
  if (count > 5e7) throw std::invalid_argument("the grid spacing is too small for the region");
  for (int k = 0; k < nz; ++k) {
    const double z = z0 + (k + 0.5) * dz;
    for (int i = 0; i < nr; ++i) {
      const double rho = rho0 + (i + 0.5) * dr;
      const int nphi = std::max(1, int(std::lround(rho * (phi1 - phi0) / s)));
      const double dphi = (phi1 - phi0) / nphi;
      for (int j = 0; j < nphi; ++j) {
        const double phi = phi0 + (j + 0.5) * dphi;
        const Vec3 p(rho * std::cos(phi), rho * std::sin(phi), z);
        if (in_sector(p, wedge, 1e-12 * rho) && region.contains(p)) pts.push_back(p);
      }
    }
  }
  return pts;
}

}  // namespace

Grid make_grid(const Region& region, const GridSpec& spec, const Displacements& d) {
  Grid g;
  if (d.X.empty()) throw std::invalid_argument("no particles");
  if (spec.at_particles) {
    for (const Vec3& X : d.X)
      if (region.contains(X)) g.points.push_back(X);
    if (g.points.empty())
      throw std::invalid_argument("no particle centre is in the region " + region.spec());
    return g;
  }
  Box pb{d.X[0], d.X[0]};
  double rho_max = 0.0;
  for (const Vec3& X : d.X) {
    pb.lo = pb.lo.cwiseMin(X), pb.hi = pb.hi.cwiseMax(X);
    rho_max = std::max(rho_max, std::hypot(X.x(), X.y()));
  }
  const Box rb = region_box(region);
  Box b{pb.lo.cwiseMax(rb.lo), pb.hi.cwiseMin(rb.hi)};
  if (d.wedge_angle > 0.0) {  // the sector's bounding box in x and y
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
    for (double a :
         {0.0, 0.5 * std::numbers::pi, std::numbers::pi, 1.5 * std::numbers::pi, d.wedge_angle})
      if (a <= d.wedge_angle) {
        const Vec3 e(rho_max * std::cos(a), rho_max * std::sin(a), 0.0);
        lo = lo.cwiseMin(e), hi = hi.cwiseMax(e);
      }
    for (int k = 0; k < 2; ++k)
      b.lo[k] = std::max(b.lo[k], lo[k]), b.hi[k] = std::min(b.hi[k], hi[k]);
  }
  for (int k = 0; k < 3; ++k)
    if (!(b.hi[k] >= b.lo[k]))
      throw std::invalid_argument("the region " + region.spec() +
                                  " does not overlap the particles");

  const double wedge = d.wedge_angle;
  g.polar = region.shape() == Shape::cylinder;
  double rho0 = 0, rho1 = 0, phi0 = 0, phi1 = 0;
  if (g.polar) {
    rho0 = region.r_in();
    rho1 = std::min(region.r_out(), rho_max);
    phi0 = region.phi0_deg() * std::numbers::pi / 180.0;
    phi1 = region.phi1_deg() * std::numbers::pi / 180.0;
    if (wedge > 0.0) phi0 = std::max(phi0, 0.0), phi1 = std::min(phi1, wedge);
    if (!(rho1 > rho0) || !(phi1 > phi0))
      throw std::invalid_argument("the region " + region.spec() +
                                  " does not overlap the particles");
  }
  auto generate = [&](double s) {
    return g.polar ? rings(region, rho0, rho1, phi0, phi1, b.lo.z(), b.hi.z(), s, wedge)
                   : lattice(region, b, s, wedge);
  };
  if (spec.spacing > 0.0) {
    g.spacing = spec.spacing;
    g.points = generate(spec.spacing);
  } else {
    // The spacing that gives about `target` points: start from the box, then correct by the
    // cube root of the ratio a few times and keep the closest.
    const Vec3 ext = (b.hi - b.lo).cwiseMax(Vec3::Constant(1e-12 * (pb.hi - pb.lo).norm()));
    double vol = ext.prod();
    if (g.polar) vol = 0.5 * (phi1 - phi0) * (rho1 * rho1 - rho0 * rho0) * ext.z();
    const double target = double(std::max<std::size_t>(spec.target, 1));
    double s = std::cbrt(vol / target);
    double best_err = std::numeric_limits<double>::infinity();
    for (int it = 0; it < 12; ++it) {
      std::vector<Vec3> pts = generate(s);
      const double n = double(std::max<std::size_t>(pts.size(), 1));
      const double err = std::abs(std::log(n / target));
      if (err < best_err) best_err = err, g.points = std::move(pts), g.spacing = s;
      if (err < 0.02) break;
      s *= std::cbrt(n / target);
    }
    // The count jumps with the rounding of the lattice sizes: scan around the best spacing.
    if (best_err > 0.02) {
      const double s0 = g.spacing;
      for (int k = -40; k <= 40; ++k) {
        const double sk = s0 * std::pow(1.01, k);
        std::vector<Vec3> pts = generate(sk);
        const double err =
            std::abs(std::log(double(std::max<std::size_t>(pts.size(), 1)) / target));
        if (err < best_err) best_err = err, g.points = std::move(pts), g.spacing = sk;
      }
    }
  }
  if (g.points.empty())
    throw std::invalid_argument("no grid point is in the region " + region.spec() +
                                " (a smaller spacing?)");
  return g;
}

}  // namespace dem::analysis::strain
