// The particle store: a struct of arrays (DESIGN.md "Data").
//
// Indices [0, n_real) are the particles this engine owns; [n_real, n_real + n_ghost) are
// ghosts: rotated copies of owned particles seen through a periodic image (boundaries/wedge)
// or, later, a halo from another rank. A ghost carries its owner's stable id. Ghosts are
// rebuilt with the neighbour list; their kinematics are refreshed from the owner every step.
#pragma once
#include <cstdint>

#include "dem/aligned.hpp"

namespace dem {

enum ParticleFlag : std::uint8_t {
  /// A sphere centred on the axis of a periodic wedge: it is its own image, cannot move in
  /// x-y (Cui et al. 2007, "Implementation of periodic boundaries"), has no ghosts, and is
  /// always the first sphere of its pairs so that it feels every image of its neighbours
  /// while each neighbour feels it once.
  kOnAxis = 1,
};

struct ParticleStore {
  // Kinematics (real + ghost).
  Array<double> x, y, z;
  Array<double> vx, vy, vz;
  Array<double> wx, wy, wz;  // spin (angular velocity)
  // Force and torque accumulators (real + ghost).
  Array<double> fx, fy, fz;
  Array<double> tx, ty, tz;
  // Properties (real + ghost).
  Array<double> radius;
  Array<double> inv_mass;     // 0 for a particle that does not move
  Array<double> inv_inertia;  // 0 for a particle that does not rotate
  Array<std::uint32_t> material;
  Array<std::uint64_t> id;    // stable id: names a particle in dumps, history and analysis
  Array<std::uint8_t> flags;  // ParticleFlag bits
  // Real particles only.
  Array<double> rotx, roty, rotz;  // accumulated rotation vector, integral of spin dt
  Array<double> x0, y0, z0;        // positions at the last neighbour build (skin check)
  // Ghost bookkeeping: ghost g (array index n_real + g) is owner ghost_owner[g] seen
  // through image ghost_image[g].
  Array<std::int32_t> ghost_owner;
  Array<std::int32_t> ghost_image;

  // Thread halo: copies, at [total(), total() + n_halo), of the spheres and ghosts that one
  // thread's pairs read while another thread writes them (Simulation::build_thread_halo).
  // The copies are contiguous, so a step moves a few cache lines between the cores instead of
  // one line per array and sphere. Not state: no checkpoint holds it, every resize drops it,
  // and it is built anew after a neighbour build or a restart.
  Array<std::int32_t> halo_source;  // halo slot h copies particle halo_source[h]

  std::size_t n_real = 0;
  std::size_t n_ghost = 0;
  std::size_t n_halo = 0;

  std::size_t size() const { return n_real; }
  std::size_t total() const { return n_real + n_ghost; }

  /// Resize the real part (drops ghosts).
  void resize_real(std::size_t n);
  /// Resize the ghost part; real entries are kept.
  void resize_ghosts(std::size_t ng);
  /// Keeps the ghosts g with keep[g], in their order, and drops the others.
  void keep_ghosts(const std::vector<char>& keep);
  /// Apply a permutation to the real particles: new index k holds old index perm[k].
  /// Drops the halo.
  void permute(const std::vector<std::int32_t>& perm);
  /// Makes the halo: slot h (index total() + h) a copy of every field of sources[h].
  void set_halo(const std::vector<std::int32_t>& sources);
  /// Drops the halo (the arrays keep their capacity).
  void drop_halo();
};

}  // namespace dem
