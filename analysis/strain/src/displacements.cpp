// Matching two frames by id, unwrapping through the periodic planes, the image cloud, and the
// strain measures derived from a displacement gradient.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

#include "dem/analysis/strain.hpp"

namespace dem::analysis::strain {

Snapshot snapshot(const dump::Frame& f, std::size_t frame_index) {
  Snapshot s;
  s.step = f.step;
  s.frame_index = frame_index;
  s.time = f.time;
  s.wedge_angle = f.wedge_angle;
  const std::size_t n = f.particles();
  s.id = f.id;
  s.x.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.x[i] = Vec3(f.x[i], f.y[i], f.z[i]);
  s.radius = f.radius;
  return s;
}

int sectors_of(double wedge_angle) {
  if (wedge_angle == 0.0) return 0;
  const double two_pi = 2.0 * std::numbers::pi;
  if (!(wedge_angle > 0.0) || !(wedge_angle < two_pi))
    throw std::invalid_argument("wedge angle " + std::to_string(wedge_angle) +
                                " rad is not 2 pi / n");
  const long n = std::lround(two_pi / wedge_angle);
  if (n < 3 || std::abs(double(n) * wedge_angle - two_pi) > 1e-9 * two_pi)
    throw std::invalid_argument("wedge angle " + std::to_string(wedge_angle) +
                                " rad is not 2 pi / n for an integer n >= 3");
  return int(n);
}

Mat3 sector_rotation(double wedge_angle, int k) {
  const double a = wedge_angle * k;
  const double c = std::cos(a), s = std::sin(a);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

double distance_to_sector(double x, double y, double wedge_angle) {
  const double c = std::cos(wedge_angle), s = std::sin(wedge_angle);
  if ((x == 0.0 && y == 0.0) || (y >= 0.0 && c * y - s * x <= 0.0)) return 0.0;
  // Distance to a bounding half-plane through the axis with direction (dc, ds).
  auto half_plane = [&](double dc, double ds) {
    const double t = x * dc + y * ds;
    return t >= 0.0 ? std::abs(x * ds - y * dc) : std::hypot(x, y);
  };
  return std::min(half_plane(1.0, 0.0), half_plane(c, s));
}

bool in_sector(const Vec3& p, double wedge_angle, double tol) {
  if (wedge_angle == 0.0) return true;
  return distance_to_sector(p.x(), p.y(), wedge_angle) <= tol;
}

double Displacements::mean_diameter() const {
  if (radius.empty()) return 0.0;
  return 2.0 * std::accumulate(radius.begin(), radius.end(), 0.0) / double(radius.size());
}

double Displacements::max_diameter() const {
  double m = 0.0;
  for (double r : radius) m = std::max(m, 2.0 * r);
  return m;
}

namespace {

std::vector<std::size_t> order_by_id(const std::vector<std::uint64_t>& id, const char* which) {
  std::vector<std::size_t> order(id.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (id[order[k]] == id[order[k - 1]])
      throw std::invalid_argument(std::string("particle id ") + std::to_string(id[order[k]]) +
                                  " appears twice in the " + which + " frame");
  return order;
}

}  // namespace

Displacements match(const Snapshot& from, const Snapshot& to) {
  if (from.wedge_angle != to.wedge_angle)
    throw std::invalid_argument("the frames have different wedge angles (" +
                                std::to_string(from.wedge_angle) + " and " +
                                std::to_string(to.wedge_angle) + " rad)");
  Displacements d;
  d.wedge_angle = from.wedge_angle;
  d.sectors = sectors_of(from.wedge_angle);
  d.step_from = from.step;
  d.step_to = to.step;
  order_by_id(from.id, "first");
  const std::vector<std::size_t> to_order = order_by_id(to.id, "second");
  std::vector<Mat3> rot;
  for (int k = 0; k < d.sectors; ++k) rot.push_back(sector_rotation(d.wedge_angle, k));

  std::size_t matched = 0;
  for (std::size_t i = 0; i < from.id.size(); ++i) {
    const auto it = std::lower_bound(to_order.begin(), to_order.end(), from.id[i],
                                     [&](std::size_t j, std::uint64_t v) { return to.id[j] < v; });
    if (it == to_order.end() || to.id[*it] != from.id[i]) {
      ++d.only_in_from;
      continue;
    }
    ++matched;
    const Vec3& X = from.x[i];
    Vec3 x = to.x[*it];
    // Unwrap: the image of the later position nearest to the earlier one.
    if (d.sectors > 0) {
      int best = 0;
      double best_d2 = (x - X).squaredNorm();
      for (int k = 1; k < d.sectors; ++k) {
        const double d2 = (rot[k] * x - X).squaredNorm();
        if (d2 < best_d2) best = k, best_d2 = d2;
      }
      // The images differ in x and y only: compare horizontal distances.
      const Vec3 chosen = rot[best] * x;
      const double best_h2 = (chosen - X).head<2>().squaredNorm();
      const double r2 = from.radius[i] * from.radius[i];
      for (int k = 0; k < d.sectors; ++k) {
        if (k == best) continue;
        const Vec3 other = rot[k] * x;
        if ((other - X).head<2>().squaredNorm() < 4.0 * best_h2 &&
            (other - chosen).squaredNorm() > r2) {
          ++d.ambiguous;
          break;
        }
      }
      if (best != 0) {
        x = rot[best] * x;
        ++d.unwrapped;
      }
    }
    d.id.push_back(from.id[i]);
    d.X.push_back(X);
    d.u.push_back(x - X);
    d.radius.push_back(from.radius[i]);
  }
  d.only_in_to = to.id.size() - matched;
  return d;
}

Displacements match(const dump::Frame& from, const dump::Frame& to) {
  return match(snapshot(from), snapshot(to));
}

Cloud make_cloud(const Displacements& d, double band) {
  Cloud c;
  const std::size_t n = d.X.size();
  c.X = d.X;
  c.u = d.u;
  c.owner.resize(n);
  std::iota(c.owner.begin(), c.owner.end(), std::uint32_t{0});
  c.image.assign(n, 0);
  c.real = n;
  if (d.sectors == 0) return c;
  double scale = 0.0;
  for (const Vec3& X : d.X) scale = std::max(scale, X.cwiseAbs().maxCoeff());
  const double on_axis = 1e-12 * std::max(scale, 1e-300);
  for (int k = 1; k < d.sectors; ++k) {
    const Mat3 r = sector_rotation(d.wedge_angle, k);
    for (std::size_t i = 0; i < n; ++i) {
      if (std::hypot(d.X[i].x(), d.X[i].y()) <= on_axis) continue;  // its images are itself
      const Vec3 Xr = r * d.X[i];
      if (distance_to_sector(Xr.x(), Xr.y(), d.wedge_angle) >= band) continue;
      c.X.push_back(Xr);
      c.u.push_back(r * d.u[i]);
      c.owner.push_back(std::uint32_t(i));
      c.image.push_back(k);
    }
  }
  return c;
}

const char* to_string(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::too_few_neighbours:
      return "too_few_neighbours";
    case Status::ill_conditioned:
      return "ill_conditioned";
    case Status::too_few_tetrahedra:
      return "too_few_tetrahedra";
    case Status::not_computed:
      return "not_computed";
  }
  return "?";
}

Mat3 small_strain(const Mat3& G) {
  return 0.5 * (G + G.transpose());
}

Mat3 green_lagrange(const Mat3& G) {
  // (F^T F - I) / 2 = (G + G^T + G^T G) / 2: no cancellation against I for small G.
  return 0.5 * (G + G.transpose() + G.transpose() * G);
}

Cylindrical cylindrical(const Mat3& S, const Vec3& at) {
  const double rho = std::hypot(at.x(), at.y());
  const double phi = rho > 0.0 ? std::atan2(at.y(), at.x()) : 0.0;
  const Vec3 er(std::cos(phi), std::sin(phi), 0.0), ef(-std::sin(phi), std::cos(phi), 0.0),
      ez(0.0, 0.0, 1.0);
  Cylindrical c;
  c.rad = er.dot(S * er);
  c.circ = ef.dot(S * ef);
  c.z = S(2, 2);
  c.vol = S.trace();
  c.gamma_z_rad = 2.0 * er.dot(S * ez);
  c.gamma_z_circ = 2.0 * ef.dot(S * ez);
  c.gamma_rad_circ = 2.0 * er.dot(S * ef);
  return c;
}

Measures measures(const Mat3& G, const Vec3& at) {
  Measures m;
  m.eps = small_strain(G);
  m.E = green_lagrange(G);
  m.cyl_eps = cylindrical(m.eps, at);
  m.cyl_E = cylindrical(m.E, at);
  m.J_minus_1 = (Mat3::Identity() + G).determinant() - 1.0;
  return m;
}

}  // namespace dem::analysis::strain
