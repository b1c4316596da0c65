#include "dem/restitution.hpp"

#include <cmath>
#include <stdexcept>

namespace dem {

namespace {
// Right-hand side of x'' = -max(0, x^(3/2) + sqrt(3/2) eta x^(1/4) x') for x >= 0.
inline double accel(double x, double v, double eta) {
  if (x <= 0.0) return 0.0;
  const double q = std::sqrt(std::sqrt(x));
  const double f = x * std::sqrt(x) + std::sqrt(1.5) * eta * q * v;
  return f > 0.0 ? -f : 0.0;
}
}  // namespace

double restitution_from_damping_ratio(double eta) {
  if (eta <= 0.0) return 1.0;
  // Classical RK4 on the dimensionless impact; the contact lasts about 3.2 time units.
  // The step is refined near the start, where x^(1/4) is steep.
  double x = 0.0, v = 1.0, t = 0.0;
  const double h_max = 2e-4;
  for (int it = 0; it < 10000000; ++it) {
    const double h = t < 0.01 ? 1e-6 : h_max;
    const double k1x = v, k1v = accel(x, v, eta);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v, eta);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v, eta);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v, eta);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    t += h;
    if (xn <= 0.0 && t > 0.01) return -vn > 0.0 ? -vn : 0.0;
    // Once the force has vanished on the way out the sphere flies free: v is final.
    if (vn < 0.0 && accel(xn, vn, eta) == 0.0) return -vn;
    x = xn;
    v = vn;
  }
  throw std::runtime_error("restitution_from_damping_ratio: impact did not end");
}

double damping_ratio_from_restitution(double e) {
  if (!(e > 0.0 && e <= 1.0))
    throw std::invalid_argument("coefficient of restitution must be in (0, 1], got " +
                                std::to_string(e));
  if (e == 1.0) return 0.0;
  // e(eta) falls monotonically from 1; bracket then bisect.
  double lo = 0.0, hi = 1.0;
  while (restitution_from_damping_ratio(hi) > e) {
    hi *= 2.0;
    if (hi > 1e6) throw std::invalid_argument("restitution too small to reach");
  }
  for (int i = 0; i < 60 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (restitution_from_damping_ratio(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace dem
