// The Hertz–Mindlin contact law, written once as an inline scalar function and used by
// the sphere–sphere pair loop and the sphere–wall loop. Branch-free, so the loops that
// call it vectorise: a pair that does not touch has delta <= 0, which makes a = 0 and so
// every force and stiffness zero, and its tangential spring is reset.
//
//   Normal (Hertz):     F_n = 4/3 E* sqrt(R*) delta^(3/2) - gamma_n v_n, clamped >= 0
//   Tangential (Mindlin no-slip, history): k_t = 8 G* sqrt(R* delta); the spring s is the
//     accumulated tangential displacement, kept in the current tangent plane (projected and
//     rescaled to its length each step, as LAMMPS' "mindlin"), F_t = -k_t s - gamma_t v_t;
//   Coulomb: when |k_t s| > mu F_n the contact slides: the spring is truncated so that
//     |k_t s| = mu F_n and F_t = -k_t s (no damping while sliding); when it sticks,
//     F_t = -k_t s - gamma_t v_t, capped at mu F_n.
//   Damping: see restitution.hpp.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/material.hpp"

namespace dem {

/// Which physics a kernel instance carries (DESIGN.md "One kernel per scene").
struct KernelFeatures {
  bool friction = true;  // tangential spring and Coulomb cap
  bool rotation = true;  // spins enter the slip velocity; torques are produced
  bool damping = true;   // viscous normal and tangential damping
  friend bool operator==(const KernelFeatures&, const KernelFeatures&) = default;
};

/// Whether every real sphere has one radius and one inverse mass (a monodisperse scene of
/// one material, nothing fixed): the pair loop then takes them as constants. Found at every
/// neighbour build and restart (radii change only through a rebuild: Simulation::scale_radii).
struct UniformSpheres {
  bool on = false;
  double radius = 0.0, inv_mass = 0.0;
};

/// Kernel constants of one material pair (copied from PairCoefficients).
struct ContactCoef {
  double kn, kt, cn, ct, mu;
};

/// The kernel constants of every material pair as a struct of arrays (row-major by pair).
struct CoefTable {
  std::uint32_t nmat = 0;
  std::vector<double> kn, kt, cn, ct, mu;
};

/// Result of one contact evaluation: force on body i (j receives the opposite) and the
/// tangential part, whose moment gives the torques.
struct ContactForce {
  double fx, fy, fz;     // total force on i
  double ftx, fty, ftz;  // tangential part of it
};

/// Evaluates one contact.
/// n: unit normal from j to i; delta: overlap (<= 0: not touching);
/// vr: v_i - v_j; wr: arm_i w_i + arm_j w_j (only read with rotation);
/// s: tangential spring, updated in place.
template <bool Friction, bool Rotation, bool Damping>
inline ContactForce hertz_mindlin(double nx, double ny, double nz, double delta, double vrx,
                                  double vry, double vrz, double wrx, double wry, double wrz,
                                  double r_star, double m_star, const ContactCoef& c, double dt,
                                  double& sx, double& sy, double& sz) {
  const bool touching = delta > 0.0;
  const double d = touching ? delta : 0.0;
  const double a = std::sqrt(r_star * d);  // contact radius
  const double vn = vrx * nx + vry * ny + vrz * nz;
  double fn = c.kn * a * d;
  double sqrt_ma = 0.0;
  if constexpr (Damping) {
    sqrt_ma = std::sqrt(m_star * a);
    fn -= c.cn * sqrt_ma * vn;
  }
  fn = fn > 0.0 ? fn : 0.0;
  ContactForce out{fn * nx, fn * ny, fn * nz, 0.0, 0.0, 0.0};
  if constexpr (Friction) {
    // Relative velocity of the contact points, tangential part.
    double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
    if constexpr (Rotation) {
      // v_t -= (arm_i w_i + arm_j w_j) x n
      vtx -= wry * nz - wrz * ny;
      vty -= wrz * nx - wrx * nz;
      vtz -= wrx * ny - wry * nx;
    }
    // Keep the spring in the tangent plane, with its length (frame rotation).
    const double sn = sx * nx + sy * ny + sz * nz;
    const double s2 = sx * sx + sy * sy + sz * sz;
    double px = sx - sn * nx, py = sy - sn * ny, pz = sz - sn * nz;
    const double p2 = px * px + py * py + pz * pz;
    const double rescale = p2 > 0.0 ? std::sqrt(s2 / p2) : 1.0;
    px = px * rescale + vtx * dt;
    py = py * rescale + vty * dt;
    pz = pz * rescale + vtz * dt;
    // Coulomb on the spring force: when it exceeds mu F_n the contact slides, the spring is
    // truncated onto the cap (s scaled with the force) and no damping acts (as LIGGGHTS).
    // Truncating with the damping included instead (LAMMPS) lets a large early damping
    // force leave the spring pointing along the slip, and friction then drives the slip.
    const double kt = c.kt * a;
    double ftx = -kt * px, fty = -kt * py, ftz = -kt * pz;
    const double fs2 = ftx * ftx + fty * fty + ftz * ftz;
    const double fcrit = c.mu * fn;
    const bool slide = fs2 > fcrit * fcrit;
    if constexpr (Damping) {
      // Sticking: spring plus damping, the total still capped at mu F_n.
      const double gt = slide ? 0.0 : c.ct * sqrt_ma;
      ftx -= gt * vtx;
      fty -= gt * vty;
      ftz -= gt * vtz;
    }
    // One cap for both cases, so one square root and one division per contact: sliding,
    // gt = 0 has left the spring force as it was (x - 0 v = x) and the factor is the
    // spring's truncation mu F_n / |k_t s|; sticking, it caps spring plus damping. (The same
    // bits as truncating the spring first and capping the sticking force after.)
    const double ft2 = Damping && !slide ? ftx * ftx + fty * fty + ftz * ftz : fs2;
    const double cap = ft2 > fcrit * fcrit ? fcrit / std::sqrt(ft2) : 1.0;
    ftx *= cap;
    fty *= cap;
    ftz *= cap;
    const double sc = slide ? cap : 1.0;
    // The spring, truncated on the cap when sliding; reset when the contact is open.
    sx = touching ? px * sc : 0.0;
    sy = touching ? py * sc : 0.0;
    sz = touching ? pz * sc : 0.0;
    out.fx += ftx;
    out.fy += fty;
    out.fz += ftz;
    out.ftx = ftx;
    out.fty = fty;
    out.ftz = ftz;
  }
  return out;
}

/// Elastic energy stored in a contact: 2/5 F_n,el delta (Hertz) + 1/2 k_t |s|^2.
inline double contact_elastic_energy(double delta, double r_star, const ContactCoef& c, double sx,
                                     double sy, double sz) {
  if (delta <= 0.0) return 0.0;
  const double a = std::sqrt(r_star * delta);
  return 0.4 * c.kn * a * delta * delta + 0.5 * c.kt * a * (sx * sx + sy * sy + sz * sz);
}

}  // namespace dem
