// The partition of the per-sphere loops, shared by every hot loop of a step: a thread works
// on the spheres [a, b) of its share, and on the pairs, wall candidates and ghosts of those
// spheres, so that a loop reading what the previous loop wrote for the same spheres needs no
// barrier between them. The results do not depend on where the shares end (every sphere's
// sums run in a fixed order), so the split may follow the threads' measured speed.
#pragma once
#include <cstddef>
#include <utility>
#include <vector>

namespace dem {

/// The split of n spheres among a team, set with the thread halo (build_thread_halo).
/// Equal unless set otherwise; for another n or team than it was set for (outside a
/// parallel region, or a loop run before the rebuild that follows a change), the equal split
/// of `omp for schedule(static)` without a chunk (the first n % T threads get one more).
class Partition {
 public:
  /// Shares in proportion to `weights` (one per thread, > 0), at least one sphere each
  /// when n allows.
  void set(std::ptrdiff_t n, const std::vector<double>& weights);
  /// Share of thread t in a team of T.
  std::pair<std::ptrdiff_t, std::ptrdiff_t> of(std::ptrdiff_t n, int t, int T) const;
  /// The calling thread's share in its parallel region ([0, n) outside one).
  std::pair<std::ptrdiff_t, std::ptrdiff_t> mine(std::ptrdiff_t n) const;
  /// The fraction of the spheres each thread of the team has (empty: the equal split).
  std::vector<double> fractions() const;

 private:
  std::ptrdiff_t n_ = -1;
  std::vector<std::ptrdiff_t> begin_;  // team + 1 entries
};

/// The weights that would balance a team whose thread t did `count[t]` spheres in
/// `busy[t]` seconds: each thread's measured rate (spheres per second), moved from the
/// current split by `gain` (0..1) of the way, and no share below a quarter of the equal one.
/// Returns the current fractions when a time is not positive.
std::vector<double> balanced_weights(const std::vector<double>& count,
                                     const std::vector<double>& busy, double gain);

}  // namespace dem
