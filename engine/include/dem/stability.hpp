// Numerical-stability checks (the "fast and accurate" issue, §2): run at an interval, they
// stop a run that has gone wrong with a message that names the step, the time, the spheres
// and the quantity, and suggests the fix.
#pragma once
#include <stdexcept>
#include <string>

#include "dem/simulation.hpp"

namespace dem {

class StabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StabilityLimits {
  double max_overlap_fraction = 0.1;   // of the smaller radius
  double domain_margin = 0.0;          // [m] around the start's bounding box; 0: its size
  double energy_growth = 10.0;         // KE above this times the budget, with no source
  std::uint64_t check_interval = 100;  // steps; 0: never
};

class StabilityGuard {
 public:
  StabilityGuard(const Simulation& sim, const StabilityLimits& limits);
  /// Throws StabilityError when a check fails.
  void check(const Simulation& sim);
  const StabilityLimits& limits() const { return lim_; }
  /// Checkpoint state (state_io.hpp): the domain box and the energy budget.
  template <class A>
  void state(A& ar) {
    ar(lo_, hi_, energy_budget_, has_source_);
  }

 private:
  bool all_clear(const Simulation& sim) const;
  void check_energy(const Simulation& sim) const;
  StabilityLimits lim_;
  Vec3 lo_, hi_;
  double energy_budget_ = 0.0;
  bool has_source_ = false;
};

}  // namespace dem
