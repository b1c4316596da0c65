#include "dem/boundaries/platens.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dem/state_io.hpp"

namespace dem::boundaries {

double set_platen_strain_rate(Simulation& sim, std::size_t wall, double rate, double h0,
                              double share) {
  if (wall >= sim.walls.size()) throw std::out_of_range("platen: no such wall");
  const double speed = rate * h0 * share;
  // Towards the specimen: along the wall's normal.
  sim.walls[wall].velocity = speed * sim.walls[wall].normal;
  return speed;
}

ServoPlaten::ServoPlaten(std::size_t wall, double stress, double area, double gain,
                         double max_velocity)
    : wall_(wall), stress_(stress), area_(area), gain_(gain), max_velocity_(max_velocity) {
  if (!(area > 0.0) || !(gain > 0.0 && gain <= 1.0) || !(max_velocity > 0.0))
    throw std::invalid_argument("servo platen: need area > 0, 0 < gain <= 1, max_velocity > 0");
}

double ServoPlaten::normal_force(const Simulation& sim, std::size_t wall) {
  const PlanarWall& w = sim.walls[wall];
  return -w.force.dot(w.normal);
}

void ServoPlaten::after_step(Simulation& sim) {
  PlanarWall& w = sim.walls[wall_];
  const double stiffness = sim.wall_normal_stiffness(wall_);
  const double error = stress_ * area_ - normal_force(sim, wall_);
  double v = stiffness > 0.0 ? gain_ * error / (stiffness * sim.params.dt)
                             : std::copysign(max_velocity_, error);
  v = std::clamp(v, -max_velocity_, max_velocity_);
  // The measured force includes contact damping, which answers a change of the platen's
  // velocity at once; following the demanded velocity gradually keeps the servo from
  // chattering on that echo.
  velocity_ += gain_ * (v - velocity_);
  w.velocity = velocity_ * w.normal;
}

void add_radial_walls(Simulation& sim, int sectors, std::uint32_t material) {
  if (sectors < 3) throw std::invalid_argument("radial walls need sectors >= 3");
  const double t = 2.0 * std::numbers::pi / sectors;
  const Mat3 r = rotation_z(t);
  const Vec3 b = r * Vec3(1, 0, 0);  // direction of the second plane
  PlanarWall a_wall;
  a_wall.name = "radial_0";
  a_wall.point = Vec3::Zero();
  a_wall.normal = Vec3(0, 1, 0);
  a_wall.u_axis = Vec3(1, 0, 0);
  a_wall.u_min = 0.0;
  a_wall.material = material;
  PlanarWall b_wall = a_wall;
  b_wall.name = "radial_1";
  b_wall.normal = Vec3(b.y(), -b.x(), 0);  // into the wedge
  b_wall.u_axis = b;
  for (PlanarWall* w : {&a_wall, &b_wall}) {
    w->normalise();
    sim.walls.push_back(*w);
  }
}

template <class A>
void ServoPlaten::state(A& ar) {
  ar(stress_, area_, velocity_);
}
DEM_STATE_FUNCTIONS(ServoPlaten)

}  // namespace dem::boundaries
