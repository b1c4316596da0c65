#include "dem/boundaries/periodic_wedge.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dem::boundaries {

PeriodicWedge::PeriodicWedge(int n) {
  if (n < 3)
    throw std::invalid_argument("a periodic wedge needs n >= 3 sectors (got " + std::to_string(n) +
                                "); n = 1 is the full cylinder");
  images_ = ImageGroup::cyclic_z(n);
  cos_t_ = images_.rotation[1](0, 0);
  sin_t_ = images_.rotation[1](1, 0);
}

double PeriodicWedge::angle() const {
  return 2.0 * std::numbers::pi / images_.n;
}

namespace {
// Inside the wedge [0, theta): on or left of the plane at angle 0, strictly right of the
// plane at theta (cross products, no trigonometry; theta < pi).
bool inside(double x, double y, double c, double s) {
  if (x == 0.0 && y == 0.0) return true;
  return y >= 0.0 && (c * y - s * x) < 0.0;
}
}  // namespace

int PeriodicWedge::image_into_wedge(double x, double y) const {
  const int n = images_.n;
  if (inside(x, y, cos_t_, sin_t_)) return 0;
  double phi = std::atan2(y, x);
  if (phi < 0) phi += 2.0 * std::numbers::pi;
  const int sector = static_cast<int>(std::floor(phi / angle())) % n;
  // Rotating by -sector brings it home; check and correct for round-off at the planes.
  for (int d : {0, 1, -1}) {
    const int k = images_.compose(-sector, d);
    const Mat3& r = images_.rotation[k];
    const double u = r(0, 0) * x + r(0, 1) * y, v = r(1, 0) * x + r(1, 1) * y;
    if (inside(u, v, cos_t_, sin_t_)) return k;
  }
  return images_.compose(-sector, 0);
}

void PeriodicWedge::wrap(ParticleStore& p, std::vector<std::int32_t>& moved_by) {
  auto rot = [](const Mat3& r, double& a, double& b, double& c) {
    const double u = r(0, 0) * a + r(0, 1) * b + r(0, 2) * c;
    const double v = r(1, 0) * a + r(1, 1) * b + r(1, 2) * c;
    const double w = r(2, 0) * a + r(2, 1) * b + r(2, 2) * c;
    a = u, b = v, c = w;
  };
  for (std::size_t q = 0; q < p.n_real; ++q) {
    const int k = image_into_wedge(p.x[q], p.y[q]);
    moved_by[q] = k;
    if (k == 0) continue;
    // Eq. (1): position, velocity, spin and the rotation record turn with the sphere.
    const Mat3& r = images_.rotation[k];
    rot(r, p.x[q], p.y[q], p.z[q]);
    rot(r, p.vx[q], p.vy[q], p.vz[q]);
    rot(r, p.wx[q], p.wy[q], p.wz[q]);
    rot(r, p.rotx[q], p.roty[q], p.rotz[q]);
  }
}

double PeriodicWedge::distance_to_wedge(double x, double y) const {
  if (inside(x, y, cos_t_, sin_t_)) return 0.0;
  // Distance to a bounding half-plane through the axis with direction (c, s).
  auto half_plane = [&](double c, double s) {
    const double t = x * c + y * s;
    return t >= 0.0 ? std::abs(x * s - y * c) : std::hypot(x, y);
  };
  return std::min(half_plane(1.0, 0.0), half_plane(cos_t_, sin_t_));
}

void PeriodicWedge::list_ghosts(const ParticleStore& p, double range,
                                std::vector<std::pair<std::int32_t, std::int32_t>>& out) const {
  for (std::size_t q = 0; q < p.n_real; ++q) {
    if (p.flags[q] & kOnAxis) continue;  // its images are itself
    for (int k = 1; k < images_.n; ++k) {
      const Mat3& r = images_.rotation[k];
      const double u = r(0, 0) * p.x[q] + r(0, 1) * p.y[q];
      const double v = r(1, 0) * p.x[q] + r(1, 1) * p.y[q];
      if (distance_to_wedge(u, v) < range) out.emplace_back(std::int32_t(q), k);
    }
  }
}

std::size_t PeriodicWedge::mark_axis_spheres(ParticleStore& p, double tolerance) const {
  std::size_t n = 0;
  for (std::size_t q = 0; q < p.n_real; ++q) {
    if (std::hypot(p.x[q], p.y[q]) > tolerance) continue;
    p.flags[q] |= kOnAxis;
    p.x[q] = p.y[q] = 0.0;
    p.vx[q] = p.vy[q] = 0.0;
    ++n;
  }
  return n;
}

}  // namespace dem::boundaries
