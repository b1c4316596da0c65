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

}  // namespace dem
