// The state of the host's two vCPUs, for reading a sitting's thread figures (the performance
// issue, target 2; docs/performance.md, "24 December 2026: what the second thread loses"):
// on this cloud machine the same code has run 92-102% and 87-89% efficient from 1 to 2
// threads on different days, and what changed between them was how fast a cache line
// written by one vCPU reaches the other. Prints a markdown table:
// - the round trip of one cache line between two threads pinned to cpu 0 and cpu 1;
// - an empty OpenMP parallel region (fork and join) and a barrier at 2 threads;
// - a floating-point loop on both vCPUs at once, against one alone (1.00: nothing shared).
//   bench/host_check [round_trips]      (default 1e6; a tenth as many OpenMP regions and barriers)
#include <omp.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// One line, bounced: thread A writes an odd value and waits for the next even one, thread B
// the other way round. Returns the mean round trip in ns.
double round_trip_ns(long n) {
  alignas(64) static std::atomic<long> flag{0};
  flag.store(0);
  std::thread b([n] {
    pin(1);
    for (long i = 0; i < n; ++i) {
      while (flag.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      flag.store(2 * i + 2, std::memory_order_release);
    }
  });
  pin(0);
  const auto t0 = clock_type::now();
  for (long i = 0; i < n; ++i) {
    flag.store(2 * i + 1, std::memory_order_release);
    while (flag.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const double s = seconds_since(t0);
  b.join();
  return 1e9 * s / double(n);
}

// Seconds for a fixed amount of vectorisable floating-point work, on the calling thread.
double fp_loop_seconds() {
  alignas(64) double a[128];
  for (int k = 0; k < 128; ++k) a[k] = 1.0 + k * 1e-9;
  const auto t0 = clock_type::now();
  for (long i = 0; i < 50000000L; ++i)
#pragma omp simd
    for (int k = 0; k < 128; ++k) a[k] = a[k] * 0.9999999 + 1e-7;
  const double s = seconds_since(t0);
  double sum = 0.0;
  for (double v : a) sum += v;
  if (sum == 0.0) std::puts("");  // keeps the loop
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 1000000L;
  if (n <= 0 || std::thread::hardware_concurrency() < 2) {
    std::fprintf(stderr, "host_check: needs two CPUs and a positive round-trip count\n");
    return 2;
  }
  const long reps = std::max(1L, n / 10);
  auto t0 = clock_type::now();
  for (long r = 0; r < reps; ++r) {
#pragma omp parallel num_threads(2)
    { std::atomic_signal_fence(std::memory_order_seq_cst); }
  }
  const double fork_us = 1e6 * seconds_since(t0) / double(reps);
  double barrier_us = 0.0;
#pragma omp parallel num_threads(2)
  {
#pragma omp barrier
    const auto b0 = clock_type::now();
    for (long r = 0; r < reps; ++r) {
#pragma omp barrier
    }
#pragma omp master
    barrier_us = 1e6 * seconds_since(b0) / double(reps);
  }

  // After the OpenMP figures: the pinned main thread's mask would be inherited by the team's
  // threads made after it (both on cpu 0, each barrier then waits for a time slice).
  double rt = 1e300;
  for (int r = 0; r < 3; ++r) rt = std::min(rt, round_trip_ns(n));
  pin(0);
  const double alone = fp_loop_seconds();
  double both[2] = {0.0, 0.0};
#pragma omp parallel num_threads(2)
  {
    const int t = omp_get_thread_num();
    pin(t);
    both[t] = fp_loop_seconds();
  }
  const double shared = std::max(both[0], both[1]) / alone;

  std::printf("| host check | value |\n|---|---|\n");
  std::printf("| cache line round trip between cpu 0 and cpu 1 | %.0f ns |\n", rt);
  std::printf("| OpenMP parallel region (fork and join), 2 threads | %.1f us |\n", fork_us);
  std::printf("| OpenMP barrier, 2 threads | %.1f us |\n", barrier_us);
  std::printf("| floating-point loop on both cpus at once / on one alone | %.2f |\n", shared);
  return 0;
}
