#include "dem/timer.hpp"

namespace dem {

std::string_view phase_name(Phase p) {
  switch (p) {
    case Phase::Neighbour:
      return "neighbour search";
    case Phase::Contact:
      return "contact forces";
    case Phase::Gather:
      return "force gather";
    case Phase::Walls:
      return "walls";
    case Phase::Periodic:
      return "periodic wedge";
    case Phase::Membrane:
      return "membrane";
    case Phase::Integrate:
      return "integration";
    case Phase::Fused:
      return "fused kick, drift and contact";
    case Phase::Control:
      return "controllers";
    case Phase::Output:
      return "output";
    case Phase::Wait:
      return "barrier waits";
    case Phase::Count:
      break;
  }
  return "?";
}

double PhaseTimers::total() const {
  double s = 0;
  for (double v : t_) s += v;
  return s;
}

}  // namespace dem
