// Rigid planar walls (platens, radial walls): a plane with a material, an optional
// rectangular bound, a prescribed velocity, and the force and torque it receives.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "dem/aligned.hpp"
#include "dem/vec3.hpp"

namespace dem {

struct PlanarWall {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  std::string name;
  Vec3 point{0, 0, 0};   // a point of the plane; torques are taken about it
  Vec3 normal{0, 0, 1};  // unit normal towards the particles' side
  Vec3 velocity{0, 0, 0};
  std::uint32_t material = 0;
  // Optional bounds: the contact counts only where the sphere centre's projection has
  // u in [u_min, u_max] and v in [v_min, v_max] (u, v: in-plane unit axes).
  Vec3 u_axis{1, 0, 0}, v_axis{0, 1, 0};
  double u_min = -std::numeric_limits<double>::infinity();
  double u_max = std::numeric_limits<double>::infinity();
  double v_min = -std::numeric_limits<double>::infinity();
  double v_max = std::numeric_limits<double>::infinity();

  // Outputs of the last step (reaction: the force the particles exert on the wall).
  Vec3 force{0, 0, 0}, torque{0, 0, 0};
  std::size_t contacts = 0;

  double moved_since_build = 0.0;  // path length since the last neighbour rebuild

  bool bounded() const { return u_min > -kInf || u_max < kInf || v_min > -kInf || v_max < kInf; }
  /// Completes u_axis/v_axis orthogonal to the normal (if they are not) and normalises.
  void normalise();
};

}  // namespace dem
