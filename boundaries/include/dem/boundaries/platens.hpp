// Platens: the top and bottom planar walls of the triaxial specimen (SPEC.md §2).
// - strain control: the wall moves towards the specimen at v = rate * H0 * share, so the
//   engineering axial strain grows at exactly `rate` (share = 1/2 when both platens move).
// - ServoPlaten: stress control for consolidation. Each step the wall velocity is
//   v = gain * (F_target - F) / (K dt), clamped to |v| <= max_velocity, where F is the
//   normal force the spheres exert on the wall and K the sum of the tangent normal
//   stiffnesses dF/d(delta) = 2 E* sqrt(R* delta) of its contacts: with gain < 1 the force
//   error shrinks by the factor (1 - gain) per step while the packing follows. The wall
//   follows that velocity through a first-order filter of the same gain.
#pragma once
#include <cstddef>

#include "dem/simulation.hpp"

namespace dem::boundaries {

/// Strain control: sets the wall's velocity; returns the speed [m/s].
/// rate: axial strain rate [1/s] (compression positive); h0: reference height [m].
double set_platen_strain_rate(Simulation& sim, std::size_t wall, double rate, double h0,
                              double share);

class ServoPlaten : public StepHook {
 public:
  ServoPlaten(std::size_t wall, double stress, double area, double gain, double max_velocity);
  void after_step(Simulation& sim) override;
  /// Normal force the spheres exert on the wall (compression positive).
  static double normal_force(const Simulation& sim, std::size_t wall);
  double target_force() const { return stress_ * area_; }
  /// The area the stress acts on (the specimen's current cross-section) [m^2].
  void set_area(double area) { area_ = area; }
  void set_stress(double stress) { stress_ = stress; }
  double stress() const { return stress_; }
  const char* state_name() const override { return "servo"; }
  void save_state(cereal::BinaryOutputArchive& ar) const override;
  void load_state(cereal::BinaryInputArchive& ar) override;

 private:
  std::size_t wall_;
  double stress_, area_, gain_, max_velocity_;
  double velocity_ = 0.0;  // along the normal, towards the specimen
  template <class A>
  void state(A& ar);
};

/// The two rigid radial walls that bound a wedge of angle 2 pi / sectors (the paper's
/// alternative to periodic boundaries): bounded half-planes through the z axis.
void add_radial_walls(Simulation& sim, int sectors, std::uint32_t material);

}  // namespace dem::boundaries
