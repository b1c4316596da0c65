// The sphere–sphere pair list: Verlet neighbours within r_i + r_j + skin, each pair once,
// with its tangential spring (contact history) and its force of the last step.
//
// Orientation: two real spheres are listed from the one of higher index (j < i), unless one
// is on the axis of a periodic wedge, which comes first; a real sphere and a ghost from the
// real sphere of lower id (or, for a sphere and its own image, with the canonical image).
// Pairs are sorted by i, then j. The history key is oriented by id instead (neighbour.cpp),
// so that a contact keeps its spring, with its sign, through reordering and rebuilds.
//
// Sum order, the same for any thread count and split: a sphere's force is its own pairs'
// (i side) in pair order, then the reactions of the pairs of later spheres in pair order,
// then those of earlier spheres (a sphere on the axis) in pair order; then its ghosts'
// totals (each its pairs in pair order), then its wall contacts in wall order. The pair loop
// adds the reactions on earlier spheres of its own thread itself; j_index lists the others
// for the gather (Simulation::build_j_side).
#pragma once
#include <cstdint>

#include "dem/aligned.hpp"

namespace dem {

struct PairList {
  Array<std::int32_t> i, j;  // particle indices; j >= n_real is a ghost
  // Where the pair loop reads j's kinematics: j, or j's thread-halo copy when another thread
  // writes j (ParticleStore::halo_source). Empty with one thread: the loop reads at j.
  Array<std::int32_t> j_read;
  Array<double> sx, sy, sz;  // tangential spring (accumulated tangential displacement)
  // Force on i: every pair's after any step but those inside Simulation::run that nothing
  // reads; always the listed pairs' (j_index), which the gather reads.
  Array<double> fx, fy, fz;
  Array<double> tjx, tjy, tjz;  // torque on j, of the listed pairs only

  Array<std::int32_t> i_begin;  // pairs [i_begin[p], i_begin[p+1]) have i == p (real p)
  // j_index[j_begin[p] .. j_begin[p+1]) lists the pairs with j == p whose reaction the
  // gather adds (not state: made with the thread split, Simulation::build_j_side).
  Array<std::int32_t> j_begin;
  Array<std::int32_t> j_index;

  // Thread halo, the force side (Simulation::build_thread_halo): the force and j-torque of a
  // pair whose j another thread gathers are copied, after the pair loop, to a contiguous tail
  // of fx, fy, fz, tjx, tjy, tjz at [size(), size() + n_export), and the gather reads them there
  // (j_gather: j_index with those entries moved to the tail). Empty with one thread.
  Array<std::int32_t> export_source;  // tail slot e copies pair export_source[e]
  Array<std::int32_t> j_gather;
  std::size_t n_export = 0;

  std::size_t size() const { return i.size(); }
  void resize(std::size_t n);
  /// Makes the force tail (zeroed) for the pairs `sources`, and j_gather; after
  /// drop_thread_halo (the rebuild's build_thread_halo calls both).
  void set_export(const std::vector<std::int32_t>& sources);
  /// Drops the force tail and the halo's read indices (j_read, j_gather).
  void drop_thread_halo();
};

/// Sphere–wall contact candidates of all walls: the particles within reach of a wall at the
/// last rebuild, grouped by wall, with their springs and the force and torque of the last
/// step on the particle. The gather adds them per particle in wall order (p_begin/p_index).
struct WallContactList {
  Array<std::int32_t> particle, wall;
  Array<double> sx, sy, sz;              // tangential spring
  Array<double> fx, fy, fz;              // force on the particle
  Array<double> tx, ty, tz;              // torque on the particle
  std::vector<std::int32_t> wall_begin;  // entries of wall w: [wall_begin[w], wall_begin[w+1])
  Array<std::int32_t> p_begin, p_index;  // entries of real particle p, in wall order

  std::size_t size() const { return particle.size(); }
  void resize(std::size_t n);
};

/// A contact's key for history: stable ids and image.
struct ContactKey {
  std::uint64_t a, b;
  std::int32_t image;
  friend auto operator<=>(const ContactKey&, const ContactKey&) = default;
};

}  // namespace dem
