// Small geometry helpers. Hot loops use raw arrays; Eigen serves set-up and analysis.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Rotation about the z axis by angle a. For multiples of 90 degrees the entries are
/// exact (0, +-1), so rotating by them introduces no round-off.
inline Mat3 rotation_z(double a) {
  double c = std::cos(a), s = std::sin(a);
  // Snap to exact values where the angle is a multiple of 90 degrees.
  if (std::abs(c) < 1e-15) c = 0.0;
  if (std::abs(s) < 1e-15) s = 0.0;
  if (std::abs(std::abs(c) - 1.0) < 1e-15) c = std::copysign(1.0, c);
  if (std::abs(std::abs(s) - 1.0) < 1e-15) s = std::copysign(1.0, s);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

}  // namespace dem
