// Contact damping from a coefficient of restitution.
//
// Formulation (the Tsuji et al. 1992 form used by LIGGGHTS and LAMMPS "tsuji"):
//   F_n = k_n a delta - gamma_n v_n,   gamma_n = eta sqrt(m* S_n),  S_n = 2 E* sqrt(R* delta),
//   F_t = -k_t s - gamma_t v_t,        gamma_t = eta sqrt(m* S_t),  S_t = 8 G* sqrt(R* delta),
// with F_n clamped at zero (no attraction). In the units delta = L x, t = T tau with
// T = sqrt(m*/(K sqrt(L))), K = 4/3 E* sqrt(R*), the normal impact becomes
//   x'' = -max(0, x^(3/2) + sqrt(3/2) eta x^(1/4) x'),  x(0) = 0, x'(0) = 1,
// which contains no material, size or speed: the restitution e = -x'(end) depends on eta
// alone. The usual linear-spring formula eta = -2 sqrt(5/6) ln e / sqrt(ln^2 e + pi^2)
// is not exact for Hertz; we integrate this ODE and invert it numerically so that the
// engine reproduces the requested e (tests/test_impacts.cpp checks e = 0.2 ... 1.0).
#pragma once

namespace dem {

/// Restitution produced by the damping ratio eta (integrates the ODE above).
double restitution_from_damping_ratio(double eta);
/// The damping ratio eta that gives restitution e, for 0 < e <= 1 (e = 1 gives 0).
double damping_ratio_from_restitution(double e);

}  // namespace dem
