#include "partition.hpp"

#include <omp.h>

#include <algorithm>

namespace dem {

std::pair<std::ptrdiff_t, std::ptrdiff_t> share_of(std::ptrdiff_t n, int thread, int team) {
  const std::ptrdiff_t t = thread, T = team;
  const std::ptrdiff_t q = n / T, r = n % T;
  const std::ptrdiff_t begin = t * q + std::min(t, r);
  return {begin, begin + q + (t < r ? 1 : 0)};
}

std::pair<std::ptrdiff_t, std::ptrdiff_t> static_share(std::ptrdiff_t n) {
  return share_of(n, omp_get_thread_num(), omp_get_num_threads());
}

int share_holder(std::ptrdiff_t q, std::ptrdiff_t n, int team) {
  // The first r = n % T threads hold q0 + 1 items, the others q0.
  const std::ptrdiff_t T = team, q0 = n / T, r = n % T;
  const std::ptrdiff_t big = r * (q0 + 1);
  return int(q < big ? q / (q0 + 1) : r + (q - big) / q0);
}

}  // namespace dem
