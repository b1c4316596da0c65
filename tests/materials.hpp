// Materials for programmatic scenes, shared by the tests and the benchmarks (no gtest here).
#pragma once
#include <limits>
#include <string>

#include "dem/simulation.hpp"

namespace dem::test {

inline std::uint32_t add_material(Simulation& s, const std::string& name, double E, double nu,
                                  double rho) {
  Material m;
  m.name = name;
  m.youngs_modulus = E;
  m.poisson_ratio = nu;
  m.shear_modulus = E / (2 * (1 + nu));
  m.density = rho;
  return s.materials.add(m);
}

inline std::uint32_t add_rigid(Simulation& s, const std::string& name) {
  Material m;
  m.name = name;
  m.youngs_modulus = m.shear_modulus = std::numeric_limits<double>::infinity();
  return s.materials.add(m);
}

}  // namespace dem::test
