#include "dem/stability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dem {

namespace {
std::string where(const Simulation& sim) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "step %llu (t = %.6g s)",
                static_cast<unsigned long long>(sim.counters().step), sim.counters().time);
  return buf;
}
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}
}  // namespace

StabilityGuard::StabilityGuard(const Simulation& sim, const StabilityLimits& limits)
    : lim_(limits) {
  const ParticleStore& p = sim.particles();
  lo_ = Vec3::Constant(INFINITY);
  hi_ = Vec3::Constant(-INFINITY);
  for (std::size_t q = 0; q < p.n_real; ++q) {
    const Vec3 x(p.x[q], p.y[q], p.z[q]);
    lo_ = lo_.cwiseMin(x - Vec3::Constant(p.radius[q]));
    hi_ = hi_.cwiseMax(x + Vec3::Constant(p.radius[q]));
  }
  for (const auto& w : sim.walls)
    if (w.bounded() || w.velocity.norm() == 0.0) {
      lo_ = lo_.cwiseMin(w.point);
      hi_ = hi_.cwiseMax(w.point);
    }
  const double margin = lim_.domain_margin > 0.0 ? lim_.domain_margin : (hi_ - lo_).maxCoeff();
  lo_ -= Vec3::Constant(margin);
  hi_ += Vec3::Constant(margin);
  // Energy may grow only from a source: gravity, a moving wall, a force contributor.
  has_source_ = sim.params.gravity.norm() > 0.0 || sim.has_force_contributors();
  for (const auto& w : sim.walls) has_source_ |= w.velocity.norm() > 0.0;
  energy_budget_ =
      sim.kinetic_energy_translational() + sim.kinetic_energy_rotational() + sim.elastic_energy();
}

// One branch-free pass over the state: false when any check may fail, and the detailed
// loops of StabilityGuard::check (which name the sphere) must look. Vectorised reductions,
// no square root: a run spends 100 times less here than in those loops.
bool StabilityGuard::all_clear(const Simulation& sim) const {
  const ParticleStore& p = sim.particles();
  const std::ptrdiff_t nr = std::ptrdiff_t(p.n_real);
  // a * 0 is 0 for a finite a and NaN for an infinite or NaN one (a sum that overflows only
  // sends the check to the detailed loops, which find nothing).
  double nan_probe = 0.0;
  double lo_x = INFINITY, lo_y = INFINITY, lo_z = INFINITY;
  double hi_x = -INFINITY, hi_y = -INFINITY, hi_z = -INFINITY;
#pragma omp simd reduction(+ : nan_probe) reduction(min : lo_x, lo_y, lo_z) \
    reduction(max : hi_x, hi_y, hi_z)
  for (std::ptrdiff_t q = 0; q < nr; ++q) {
    nan_probe += (p.x[q] + p.y[q] + p.z[q]) * 0.0 + (p.vx[q] + p.vy[q] + p.vz[q]) * 0.0 +
                 (p.wx[q] + p.wy[q] + p.wz[q]) * 0.0 + (p.fx[q] + p.fy[q] + p.fz[q]) * 0.0;
    lo_x = std::min(lo_x, p.x[q]), lo_y = std::min(lo_y, p.y[q]), lo_z = std::min(lo_z, p.z[q]);
    hi_x = std::max(hi_x, p.x[q]), hi_y = std::max(hi_y, p.y[q]), hi_z = std::max(hi_z, p.z[q]);
  }
  if (nan_probe != 0.0) return false;  // NaN compares unequal
  if (nr > 0 && (lo_x < lo_.x() || lo_y < lo_.y() || lo_z < lo_.z() || hi_x > hi_.x() ||
                 hi_y > hi_.y() || hi_z > hi_.z()))
    return false;
  // Overlaps: d > f rmin  <=>  |x_i - x_j| < r_i + r_j - f rmin (squared when that is > 0).
  const PairList& pl = sim.pairs();
  const double f = lim_.max_overlap_fraction;
  int deep = 0;
#pragma omp simd reduction(| : deep)
  for (std::ptrdiff_t k = 0; k < std::ptrdiff_t(pl.size()); ++k) {
    const std::int32_t i = pl.i[k], j = pl.j[k];
    const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
    const double reach = p.radius[i] + p.radius[j] - f * std::min(p.radius[i], p.radius[j]);
    // (A relative margin of 1e-9 keeps the test on the safe side of the detailed one's
    // rounding: a pair at the limit is looked at there.)
    deep |= int(reach > 0.0 && dx * dx + dy * dy + dz * dz < reach * reach * (1.0 + 1e-9));
  }
  if (deep) return false;
  for (const auto& w : sim.walls) {
    const double px = w.point.x(), py = w.point.y(), pz = w.point.z();
    const double nx = w.normal.x(), ny = w.normal.y(), nz = w.normal.z();
    const double ux = w.u_axis.x(), uy = w.u_axis.y(), uz = w.u_axis.z();
    const double vx = w.v_axis.x(), vy = w.v_axis.y(), vz = w.v_axis.z();
    const bool bounded = w.bounded();
    int in = 0;
#pragma omp simd reduction(| : in)
    for (std::ptrdiff_t q = 0; q < nr; ++q) {
      const double ex = p.x[q] - px, ey = p.y[q] - py, ez = p.z[q] - pz;
      const double dist = ex * nx + ey * ny + ez * nz;
      const double margin = 1e-9 * p.radius[q];
      bool hit = dist < p.radius[q] * (1.0 - f) + margin && dist > -p.radius[q] - margin;
      if (bounded) {  // within the wall's extent, with the same margin
        const double u = ex * ux + ey * uy + ez * uz, v = ex * vx + ey * vy + ez * vz;
        hit = hit && u >= w.u_min - margin && u <= w.u_max + margin && v >= w.v_min - margin &&
              v <= w.v_max + margin;
      }
      in |= int(hit);
    }
    if (in) return false;
  }
  return true;
}

void StabilityGuard::check(const Simulation& sim) {
  if (all_clear(sim)) {
    check_energy(sim);
    return;
  }
  const ParticleStore& p = sim.particles();
  // Non-finite values anywhere in the state.
  for (std::size_t q = 0; q < p.n_real; ++q) {
    const double v[] = {p.x[q],  p.y[q],  p.z[q],  p.vx[q], p.vy[q], p.vz[q],
                        p.wx[q], p.wy[q], p.wz[q], p.fx[q], p.fy[q], p.fz[q]};
    for (double a : v)
      if (!std::isfinite(a))
        throw StabilityError(where(sim) + ": sphere " + std::to_string(p.id[q]) +
                             " has a non-finite position, velocity, spin or force. Look for "
                             "an input that is NaN or infinite, or a time step above the "
                             "stability limit (try a smaller dt_rayleigh_fraction).");
  }
  // Overlaps larger than the limit.
  const PairList& pl = sim.pairs();
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const std::int32_t i = pl.i[k], j = pl.j[k];
    const double d =
        p.radius[i] + p.radius[j] - std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]);
    const double rmin = std::min(p.radius[i], p.radius[j]);
    if (d > lim_.max_overlap_fraction * rmin)
      throw StabilityError(where(sim) + ": spheres " + std::to_string(std::min(p.id[i], p.id[j])) +
                           " and " + std::to_string(std::max(p.id[i], p.id[j])) + " overlap by " +
                           num(d / rmin) + " of the smaller radius (limit " +
                           num(lim_.max_overlap_fraction) +
                           "). The time step may be too large for the impact speeds (try a "
                           "smaller dt_rayleigh_fraction), the spheres may start overlapping, "
                           "or something drives them together too fast.");
  }
  for (const auto& w : sim.walls) {
    for (std::size_t q = 0; q < p.n_real; ++q) {
      const Vec3 e = Vec3(p.x[q], p.y[q], p.z[q]) - w.point;
      const double dist = e.dot(w.normal);
      if (w.bounded()) {
        const double u = e.dot(w.u_axis), v = e.dot(w.v_axis);
        if (!(u >= w.u_min && u <= w.u_max && v >= w.v_min && v <= w.v_max)) continue;
      }
      if (dist < p.radius[q] * (1.0 - lim_.max_overlap_fraction) &&
          dist > -p.radius[q])  // deep inside the wall, not merely behind a bounded one
        throw StabilityError(where(sim) + ": sphere " + std::to_string(p.id[q]) +
                             " overlaps wall '" + w.name + "' by " +
                             num((p.radius[q] - dist) / p.radius[q]) + " of its radius (limit " +
                             num(lim_.max_overlap_fraction) +
                             "). The wall may move too fast for the packing, or the time step "
                             "is too large.");
    }
  }
  // Spheres that left the domain.
  for (std::size_t q = 0; q < p.n_real; ++q) {
    const Vec3 x(p.x[q], p.y[q], p.z[q]);
    if ((x.array() < lo_.array()).any() || (x.array() > hi_.array()).any())
      throw StabilityError(where(sim) + ": sphere " + std::to_string(p.id[q]) +
                           " left the domain at (" + num(x.x()) + ", " + num(x.y()) + ", " +
                           num(x.z()) +
                           ") m. A wall may have let it through, or the time step "
                           "is too large for its speed (try a smaller dt_rayleigh_fraction), "
                           "or nothing confines it.");
  }
  check_energy(sim);
}

void StabilityGuard::check_energy(const Simulation& sim) const {
  // Kinetic energy growing without a source.
  if (!has_source_ && energy_budget_ > 0.0) {
    const double ke = sim.kinetic_energy_translational() + sim.kinetic_energy_rotational();
    if (ke > lim_.energy_growth * energy_budget_)
      throw StabilityError(where(sim) + ": the kinetic energy " + num(ke) + " J is " +
                           num(ke / energy_budget_) +
                           " times the energy at the start, with no gravity, moving wall or "
                           "other source: the integration is unstable. Use a smaller time "
                           "step (dt_rayleigh_fraction).");
  }
}

}  // namespace dem
