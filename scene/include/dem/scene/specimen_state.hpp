// The state of a cylindrical (or wedge) specimen between two platens inside the membrane:
// the quantities of SPEC.md §5 that generation, consolidation and shearing report.
//
// Two cross-sections, both from the membrane spheres (cell-area-weighted over them):
// - the envelope A_env = theta/2 <(rho + r)^2>, the outer surface the membrane wraps (what a
//   laboratory measures): the void ratio is e = A_env H / V_s - 1, V_s the spheres' volume (a
//   sphere on the axis of an n-sector wedge counts 1/n), H the platen gap;
// - the loaded surface A = theta/2 <rho^2>, the cylinder S' through the membrane spheres'
//   centres on which the membrane's pressure acts (Fig. 3): stresses are forces over this
//   area, so that sigma3 is the membrane pressure exactly (the lateral force across a
//   diametral plane is p 2 R_c H, spread over the section's width 2 R_c) and sigma1 =
//   F_platen / A refers to the same specimen boundary. Coordination: 2 x sphere-sphere contacts per
// sphere (Simulation::pair_weight / particle_weight).
#pragma once
#include <cstddef>

#include "dem/membrane/membrane.hpp"
#include "dem/simulation.hpp"

namespace dem::scene {

struct SpecimenState {
  double height = 0.0;         // platen gap [m]
  double area = 0.0;           // cross-section of the loaded surface S' [m^2]
  double envelope_area = 0.0;  // cross-section of the outer envelope [m^2]
  double volume = 0.0;         // envelope_area * height [m^3]
  double solid_volume = 0.0;   // [m^3]
  double void_ratio = 0.0;
  double coordination = 0.0;
  double top_force = 0.0, bottom_force = 0.0;  // normal forces on the platens, compression + [N]
  double radial_stress = 0.0;                  // the membrane's internal radial stress [Pa]
  double carried_stress = 0.0;                 // its part the membrane carries [Pa]
  double mean_stress = 0.0;                    // tr(sum f (x) l) / (3 V) [Pa]
  double envelope_radius(double theta) const;  // sqrt(2 A_env / theta) [m]
};

SpecimenState measure_specimen(const Simulation& sim, const membrane::Membrane& m,
                               std::size_t bottom_wall, std::size_t top_wall);

/// Sum of sphere volumes, a sphere on a wedge's axis counting 1/n.
double solid_volume(const Simulation& sim);

}  // namespace dem::scene
