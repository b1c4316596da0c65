// The static partition of the per-sphere loops, shared by every hot loop of a step: a thread
// works on the spheres [a, b) of its share, and on the pairs, wall candidates and ghosts of
// those spheres, so that a loop reading what the previous loop wrote for the same spheres
// needs no barrier between them.
#pragma once
#include <cstddef>
#include <utility>

namespace dem {

/// The calling thread's share [a, b) of n items: as `omp for schedule(static)` without a
/// chunk, the first n % T threads get one more. Outside a parallel region: [0, n).
std::pair<std::ptrdiff_t, std::ptrdiff_t> static_share(std::ptrdiff_t n);

/// Share [a, b) of thread t in a team of T (the same split as static_share).
std::pair<std::ptrdiff_t, std::ptrdiff_t> share_of(std::ptrdiff_t n, int t, int T);

}  // namespace dem
