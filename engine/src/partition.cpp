#include "dem/partition.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dem {

namespace {

std::pair<std::ptrdiff_t, std::ptrdiff_t> equal_share(std::ptrdiff_t n, int thread, int team) {
  const std::ptrdiff_t t = thread, T = team;
  const std::ptrdiff_t q = n / T, r = n % T;
  const std::ptrdiff_t begin = t * q + std::min(t, r);
  return {begin, begin + q + (t < r ? 1 : 0)};
}

}  // namespace

void Partition::set(std::ptrdiff_t n, const std::vector<double>& weights) {
  const std::ptrdiff_t T = std::ptrdiff_t(weights.size());
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  begin_.assign(std::size_t(T) + 1, 0);
  double acc = 0.0;
  for (std::ptrdiff_t t = 1; t < T; ++t) {
    acc += weights[std::size_t(t - 1)];
    // Rounded boundaries, kept in order and leaving a sphere to each later thread.
    const std::ptrdiff_t b = std::ptrdiff_t(std::llround(double(n) * acc / total));
    begin_[std::size_t(t)] = std::clamp(b, begin_[std::size_t(t - 1)] + (n >= T ? 1 : 0),
                                        std::max<std::ptrdiff_t>(0, n - (n >= T ? T - t : 0)));
  }
  begin_[std::size_t(T)] = n;
  n_ = n;
}

std::pair<std::ptrdiff_t, std::ptrdiff_t> Partition::of(std::ptrdiff_t n, int t, int T) const {
  if (n != n_ || std::size_t(T) + 1 != begin_.size()) return equal_share(n, t, T);
  return {begin_[std::size_t(t)], begin_[std::size_t(t) + 1]};
}

std::pair<std::ptrdiff_t, std::ptrdiff_t> Partition::mine(std::ptrdiff_t n) const {
  return of(n, omp_get_thread_num(), omp_get_num_threads());
}

std::vector<double> Partition::fractions() const {
  std::vector<double> f;
  if (n_ <= 0) return f;
  for (std::size_t t = 0; t + 1 < begin_.size(); ++t)
    f.push_back(double(begin_[t + 1] - begin_[t]) / double(n_));
  return f;
}

std::vector<double> balanced_weights(const std::vector<double>& count,
                                     const std::vector<double>& busy, double gain) {
  const std::size_t T = count.size();
  const double n = std::accumulate(count.begin(), count.end(), 0.0);
  std::vector<double> now(T), rate(T);
  for (std::size_t t = 0; t < T; ++t) now[t] = n > 0 ? count[t] / n : 1.0 / double(T);
  for (std::size_t t = 0; t < T; ++t) {
    if (!(busy[t] > 0) || !(count[t] > 0)) return now;
    rate[t] = count[t] / busy[t];
  }
  const double rates = std::accumulate(rate.begin(), rate.end(), 0.0);
  std::vector<double> w(T);
  for (std::size_t t = 0; t < T; ++t)
    w[t] = std::max(0.25 / double(T), now[t] + gain * (rate[t] / rates - now[t]));
  return w;
}

}  // namespace dem
