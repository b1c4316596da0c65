// Every kernel instance chosen for a scene gives the same results as the general kernel
// (friction, rotation, damping all on) on the scenes it serves: bit for bit.
#include <gtest/gtest.h>

#include <cstring>

#include "dem/simulation.hpp"
#include "test_support.hpp"

using namespace dem;

namespace {

std::vector<double> run(double mu, double e, bool force_general, KernelFeatures* chosen) {
  Simulation s;
  const auto m = dem::test::add_material(s, "soft", 5e7, 0.3, 2500);
  s.materials.set_default(mu, e);
  dem::test::add_random_cloud(s, m, 8, 8, 8, 0.002, 0.003, 0.3, 21, 0.99);
  dem::test::add_box_walls(s, m, Vec3(8, 8, 8) * 2 * 0.003 * 0.99);
  s.walls.back().velocity = Vec3(0, 0, -0.02);
  s.params.dt = 2e-6;
  s.params.skin = 3e-4;
  if (force_general) s.force_features(KernelFeatures{true, true, true});
  s.initialise();
  if (chosen) *chosen = s.features();
  s.run(800);
  auto out = dem::test::state_bits(s.particles());
  for (const auto& w : s.walls)
    for (int d = 0; d < 3; ++d) out.push_back(w.force[d]);
  return out;
}

}  // namespace

TEST(KernelVariants, EachSpecialisationMatchesTheGeneralKernel) {
  struct Case {
    double mu, e;
    KernelFeatures expect;
  };
  for (const Case& c : {Case{0.0, 1.0, {false, false, false}}, Case{0.0, 0.5, {false, false, true}},
                        Case{0.3, 1.0, {true, true, false}}, Case{0.3, 0.5, {true, true, true}}}) {
    KernelFeatures chosen;
    const auto special = run(c.mu, c.e, false, &chosen);
    EXPECT_TRUE(chosen == c.expect) << "mu " << c.mu << " e " << c.e;
    const auto general = run(c.mu, c.e, true, nullptr);
    ASSERT_EQ(special.size(), general.size());
    EXPECT_EQ(std::memcmp(special.data(), general.data(), special.size() * sizeof(double)), 0)
        << "mu " << c.mu << " e " << c.e;
  }
}
