#include "dem/images.hpp"

#include <numbers>
#include <stdexcept>

namespace dem {

ImageGroup ImageGroup::cyclic_z(int n) {
  if (n < 1) throw std::invalid_argument("image group order must be >= 1");
  ImageGroup g;
  g.n = n;
  g.rotation.resize(n);
  for (int k = 0; k < n; ++k) g.rotation[k] = rotation_z(2.0 * std::numbers::pi * k / n);
  return g;
}

}  // namespace dem
