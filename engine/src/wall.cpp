#include "dem/wall.hpp"

#include <cmath>
#include <stdexcept>

namespace dem {

void PlanarWall::normalise() {
  const double nn = normal.norm();
  if (!(nn > 0.0)) throw std::invalid_argument("wall '" + name + "': normal is zero");
  normal /= nn;
  u_axis -= u_axis.dot(normal) * normal;
  if (u_axis.norm() < 1e-12) {
    // Pick any in-plane axis.
    u_axis = std::abs(normal.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    u_axis -= u_axis.dot(normal) * normal;
  }
  u_axis.normalize();
  v_axis = normal.cross(u_axis);
}

}  // namespace dem
