// Phase timers for the end-of-run timing breakdown.
#pragma once
#include <array>
#include <chrono>
#include <string_view>

namespace dem {

enum class Phase : int {
  Neighbour,  // cells, pair list, history merge, reorder, ghosts
  Contact,    // sphere–sphere pair kernel
  Gather,     // per-particle sums of pair forces
  Walls,      // planar walls
  Periodic,   // ghost refresh and force return across the periodic wedge
  Membrane,   // membrane forces and updates
  Integrate,  // velocity Verlet
  Fused,      // the fused step's kick, drift and pair kernel in one pass (Simulation::run)
  Control,    // platen controllers
  Output,     // time series, dumps, checks
  Wait,       // the master thread waiting at a barrier for the others (load imbalance)
  Count
};

std::string_view phase_name(Phase p);

class PhaseTimers {
 public:
  using clock = std::chrono::steady_clock;
  void add(Phase p, double seconds) { t_[static_cast<int>(p)] += seconds; }
  double get(Phase p) const { return t_[static_cast<int>(p)]; }
  double total() const;
  void reset() { t_.fill(0.0); }

 private:
  std::array<double, static_cast<int>(Phase::Count)> t_{};
};

/// Adds the time of a scope to a phase.
class ScopedPhase {
 public:
  ScopedPhase(PhaseTimers& t, Phase p) : t_(t), p_(p), start_(PhaseTimers::clock::now()) {}
  ~ScopedPhase() {
    t_.add(p_, std::chrono::duration<double>(PhaseTimers::clock::now() - start_).count());
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseTimers& t_;
  Phase p_;
  PhaseTimers::clock::time_point start_;
};

}  // namespace dem
