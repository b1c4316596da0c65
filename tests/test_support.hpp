// Helpers shared by the engine tests: materials and small programmatic scenes.
#pragma once
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <numbers>
#include <random>

#include "dem/simulation.hpp"
#include "materials.hpp"

namespace dem::test {

inline PlanarWall floor_wall(std::uint32_t material, double z = 0.0) {
  PlanarWall w;
  w.name = "floor";
  w.point = Vec3(0, 0, z);
  w.normal = Vec3(0, 0, 1);
  w.material = material;
  return w;
}

/// A random polydisperse cloud in a box, radii in [rmin, rmax], overlaps allowed to be
/// small: particles are placed on a jittered lattice of spacing 2 rmax.
inline void add_random_cloud(Simulation& s, std::uint32_t mat, int nx, int ny, int nz, double rmin,
                             double rmax, double vscale, unsigned seed, double spacing = 1.02) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uint64_t id = 0;
  const double a = 2.0 * rmax * spacing;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double r = rmin + (rmax - rmin) * u(rng);
        const double jit = std::max(0.0, 0.5 * (a - 2 * r));
        Vec3 x((i + 0.5) * a + jit * (2 * u(rng) - 1), (j + 0.5) * a + jit * (2 * u(rng) - 1),
               (k + 0.5) * a + jit * (2 * u(rng) - 1));
        Vec3 v(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
        Vec3 w(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
        s.add_particle(id++ * 7 + 3, x, r, mat, vscale * v, (vscale / rmax) * w);
      }
}

/// Six walls around the box [0, L]^3.
inline void add_box_walls(Simulation& s, std::uint32_t mat, const Vec3& L) {
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      PlanarWall w;
      w.name = std::string("w") + char('x' + d) + (side ? "+" : "-");
      w.point = Vec3::Zero();
      w.point[d] = side ? L[d] : 0.0;
      w.normal = Vec3::Zero();
      w.normal[d] = side ? -1.0 : 1.0;
      w.material = mat;
      s.walls.push_back(w);
    }
}

struct Sphere {
  Vec3 x, v, w;
  double r;
};

// Spheres in the wedge of n sectors (slight overlaps with each other and with images allowed,
// so contacts exist from the start), optionally one on the axis; and a rigid-body spin about z.
inline std::vector<Sphere> wedge_spheres(int n, int count, unsigned seed, bool on_axis, double spin,
                                         double min_gap = 0.97, double R = 0.02, double H = 0.03) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double theta = 2 * std::numbers::pi / n;
  std::vector<Sphere> out;
  auto fits = [&](const Vec3& x, double r) {
    for (const auto& s : out)
      for (int k = 0; k < n; ++k) {
        const Vec3 y = rotation_z(k * theta) * s.x;
        if ((x - y).norm() < min_gap * (r + s.r)) return false;
      }
    return true;
  };
  if (on_axis) out.push_back({Vec3(0, 0, 0.01), Vec3(0, 0, -0.01), Vec3(0, 0, 0.3), 0.0022});
  for (int tries = 0; int(out.size()) < count && tries < 200000; ++tries) {
    const double r = 0.0015 + 0.001 * u(rng);
    const double rho = R * std::sqrt(u(rng)), phi = theta * u(rng);
    const Vec3 x(rho * std::cos(phi), rho * std::sin(phi), r + (H - 2 * r) * u(rng));
    if (!fits(x, r)) continue;
    const Vec3 v =
        0.02 * Vec3(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1) + spin * Vec3(-x.y(), x.x(), 0);
    out.push_back({x, v, 5.0 * Vec3(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1), r});
  }
  return out;
}

/// The state a determinism test compares: real-sphere positions, velocities and spins.
inline std::vector<double> state_bits(const ParticleStore& p) {
  std::vector<double> out;
  for (const auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz})
    out.insert(out.end(), a->begin(), a->begin() + p.n_real);
  return out;
}

/// Runs `run` (which returns the state to compare) at 1 thread and at each of `threads`,
/// and expects the same bits every time.
template <class Run>
void expect_same_bits_across_threads(Run run, std::initializer_list<int> threads = {2, 4}) {
  auto at = [&](int t) {
    omp_set_num_threads(t);
    auto out = run();
    omp_set_num_threads(omp_get_num_procs());
    return out;
  };
  const std::vector<double> one = at(1);
  for (int t : threads) {
    const std::vector<double> other = at(t);
    ASSERT_EQ(one.size(), other.size()) << t << " threads";
    EXPECT_EQ(std::memcmp(one.data(), other.data(), one.size() * sizeof(double)), 0)
        << t << " threads";
  }
}

}  // namespace dem::test
