// Specimen generation: Jodrey–Tory placement (no overlaps, the scale reached, determinism)
// and radius expansion to a target void ratio (specimen/generate.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/specimen/generate.hpp"
#include "dem/specimen/packing.hpp"

namespace dem::specimen {
namespace {

struct Case {
  const char* name;
  int sectors;
  bool walls;
  std::vector<double> sizes;
  double fraction;
};

class Placement : public ::testing::TestWithParam<Case> {};

TEST_P(Placement, NoOverlapAtTheAskedScale) {
  const Case c = GetParam();
  PackingParams p;
  p.domain = {c.sectors, 0.03, 0.04, c.walls};
  double mean = 0;
  for (double r : c.sizes) mean += 4.0 / 3.0 * std::numbers::pi * r * r * r / c.sizes.size();
  const auto n = std::size_t(0.62 * p.domain.volume() / mean);
  p.radii = size_mix(n, c.sizes, std::vector<double>(c.sizes.size(), 1.0), 5);
  double solid = 0;
  for (double r : p.radii) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  p.scale = std::cbrt(c.fraction * p.domain.volume() / solid);
  p.seed = 11;
  const Packing pk = jodrey_tory(p);
  ASSERT_EQ(pk.centres.size(), n);
  // Drawn at the asked scale the spheres touch nothing: the gap is at least the relative
  // gap asked times the smallest radius.
  const double rmin = *std::min_element(pk.radii.begin(), pk.radii.end());
  EXPECT_GT(smallest_gap(p.domain, pk.centres, pk.radii), 0.5 * p.gap * rmin);
  // The same seed gives the same packing; another seed another one.
  const Packing again = jodrey_tory(p);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(again.centres[i], pk.centres[i]);
  p.seed = 12;
  const Packing other = jodrey_tory(p);
  EXPECT_NE(other.centres[0], pk.centres[0]);
}

INSTANTIATE_TEST_SUITE_P(
    Domains, Placement,
    ::testing::Values(Case{"Quadrant", 4, false, {0.0025}, 0.55},
                      Case{"Wedge60Mix111", 6, false, {0.002, 0.0025, 0.003}, 0.55},
                      Case{"FullCylinder", 1, false, {0.0025}, 0.55},
                      Case{"StronglyPolydisperse", 4, false, {0.001, 0.003}, 0.5},
                      Case{"RadialWalls", 4, true, {0.0025}, 0.5}),
    [](const ::testing::TestParamInfo<Case>& i) {
      return std::string(i.param.name);
    });  // strongly polydisperse

TEST(Placement, ImpossibleScaleIsAClearError) {
  PackingParams p;
  p.domain = {4, 0.02, 0.03};
  p.radii.assign(200, 0.0025);
  p.scale = 2.0;  // far beyond a full domain
  p.max_sweeps = 300;
  EXPECT_THROW(jodrey_tory(p), std::runtime_error);
}

TEST(SizeMix, CountsByNumber) {
  const auto r = size_mix(300, {0.002, 0.0025, 0.003}, {1, 1, 1}, 1);
  ASSERT_EQ(r.size(), 300u);
  for (double s : {0.002, 0.0025, 0.003}) EXPECT_EQ(std::count(r.begin(), r.end(), s), 100);
  // Shuffled, not in blocks: the first third holds every size.
  for (double s : {0.002, 0.0025, 0.003}) EXPECT_GT(std::count(r.begin(), r.begin() + 100, s), 10);
}

GenerateSpec small_spec() {
  GenerateSpec s;
  s.file = "test";
  s.domain = {4, 0.02, 0.05};
  s.sizes = {0.0025};
  s.fractions = {1.0};
  s.void_ratio = 0.66;
  s.tolerance = 0.01;
  s.seed = 3;
  s.growth_steps = 5000;
  s.max_steps = 60000;
  return s;
}

TEST(Generate, ReachesTheTargetVoidRatioDeterministically) {
  const GenerateSpec s = small_spec();
  const GenerateResult a = generate(s, nullptr);
  EXPECT_TRUE(a.reached);
  EXPECT_NEAR(a.void_ratio, s.void_ratio, s.tolerance);
  EXPECT_GT(a.centres.size(), 100u);
  // At rest under the generation pressure.
  EXPECT_NEAR(a.radial_stress, s.pressure, 0.02 * s.pressure);
  EXPECT_NEAR(a.platen_stress, s.pressure, 0.02 * s.pressure);
  EXPECT_GT(a.coordination, 4.0);
  // Every radius is the nominal one; the void ratio is that of the envelope volume.
  for (double r : a.radii) EXPECT_EQ(r, 0.0025);
  double solid = 0;
  for (double r : a.radii) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double v = 0.25 * std::numbers::pi * a.radius * a.radius * a.height;
  EXPECT_NEAR(v / solid - 1.0, a.void_ratio, 1e-9);
  // Deterministic for a seed.
  const GenerateResult b = generate(s, nullptr);
  ASSERT_EQ(a.centres.size(), b.centres.size());
  for (std::size_t i = 0; i < a.centres.size(); ++i) ASSERT_EQ(a.centres[i], b.centres[i]);
}

TEST(Generate, UnreachableTargetIsAClearError) {
  GenerateSpec s = small_spec();
  s.void_ratio = 0.35;  // denser than any random packing
  s.friction = 0.0;
  s.friction_max = 0.1;
  s.max_trials = 2;
  try {
    generate(s, nullptr);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("denser than expansion reaches"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dem::specimen
