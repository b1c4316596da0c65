// The contact law in isolation, against Hertz–Mindlin formulas, and the restitution map.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact_law.hpp"
#include "dem/restitution.hpp"

using namespace dem;

namespace {
ContactCoef coef(double e_star, double g_star, double eta, double mu) {
  return ContactCoef{4.0 / 3.0 * e_star, 8.0 * g_star, eta * std::sqrt(2.0 * e_star),
                     eta * std::sqrt(8.0 * g_star), mu};
}
}  // namespace

TEST(ContactLaw, HertzNormalForceAndZeroWhenApart) {
  const double E = 1e10, R = 0.005, d = 1e-5;
  const ContactCoef c = coef(E, 0.4 * E, 0.0, 0.3);
  double sx = 0, sy = 0, sz = 0;
  auto f =
      hertz_mindlin<true, true, true>(0, 0, 1, d, 0, 0, 0, 0, 0, 0, R, 1.0, c, 1e-6, sx, sy, sz);
  EXPECT_NEAR(f.fz, 4.0 / 3.0 * E * std::sqrt(R) * std::pow(d, 1.5), 1e-9 * f.fz);
  EXPECT_EQ(f.fx, 0.0);
  sx = 1e-6;  // an open contact resets its spring and exerts nothing
  f = hertz_mindlin<true, true, true>(0, 0, 1, -1e-6, 1, 0, -1, 0, 0, 0, R, 1.0, c, 1e-6, sx, sy,
                                      sz);
  EXPECT_EQ(f.fz, 0.0);
  EXPECT_EQ(sx, 0.0);
}

TEST(ContactLaw, MindlinStiffnessThenCoulombCap) {
  const double E = 1e10, G = 4e9, R = 0.005, d = 1e-5, dt = 1e-7, mu = 0.3;
  const ContactCoef c = coef(E, G, 0.0, mu);
  double sx = 0, sy = 0, sz = 0;
  // Slide tangentially at constant speed: F_t = -8 G* a s until it reaches mu F_n.
  const double fn = 4.0 / 3.0 * E * std::sqrt(R) * std::pow(d, 1.5);
  const double kt = 8.0 * G * std::sqrt(R * d);
  for (int k = 1; k <= 2000; ++k) {
    auto f = hertz_mindlin<true, false, false>(0, 0, 1, d, 1e-3, 0, 0, 0, 0, 0, R, 1.0, c, dt, sx,
                                               sy, sz);
    const double elastic = kt * k * 1e-3 * dt;
    if (elastic < mu * fn) {
      EXPECT_NEAR(f.fx, -elastic, 1e-9 * elastic);
    } else {
      EXPECT_NEAR(f.fx, -mu * fn, 1e-12 * fn);
      EXPECT_NEAR(sx, mu * fn / kt, 1e-12 * sx);  // spring truncated on the cap
    }
  }
}

TEST(ContactLaw, SpringStaysInTangentPlaneWithItsLength) {
  const ContactCoef c = coef(1e10, 4e9, 0.0, 10.0);
  double sx = 1e-7, sy = 0, sz = 0;
  const double a = 0.01;  // normal tilted by a small angle in x-z
  hertz_mindlin<true, false, false>(std::sin(a), 0, std::cos(a), 1e-5, 0, 0, 0, 0, 0, 0, 0.005, 1,
                                    c, 1e-7, sx, sy, sz);
  EXPECT_NEAR(sx * std::sin(a) + sz * std::cos(a), 0.0, 1e-22);
  EXPECT_NEAR(std::sqrt(sx * sx + sz * sz), 1e-7, 1e-20);
}

TEST(Restitution, MapIsMonotoneAndInverts) {
  double prev = 1.0;
  for (double eta = 0.05; eta < 3.0; eta += 0.25) {
    const double e = restitution_from_damping_ratio(eta);
    EXPECT_LT(e, prev);
    prev = e;
  }
  for (double e : {0.2, 0.4, 0.5, 0.6, 0.8, 0.98}) {
    const double eta = damping_ratio_from_restitution(e);
    EXPECT_NEAR(restitution_from_damping_ratio(eta), e, 1e-9);
  }
  EXPECT_EQ(damping_ratio_from_restitution(1.0), 0.0);
  EXPECT_THROW(damping_ratio_from_restitution(0.0), std::invalid_argument);
  EXPECT_THROW(damping_ratio_from_restitution(1.5), std::invalid_argument);
}
