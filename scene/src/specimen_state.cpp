#include "dem/scene/specimen_state.hpp"

#include <cmath>
#include <numbers>

#include "dem/boundaries/platens.hpp"
#include "dem/scene/outputs.hpp"

namespace dem::scene {

double SpecimenState::envelope_radius(double theta) const {
  return theta > 0.0 ? std::sqrt(2.0 * envelope_area / theta) : 0.0;
}

double solid_volume(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  double v = 0.0;
  for (std::size_t q = 0; q < p.n_real; ++q)
    v += sim.particle_weight(q) * p.radius[q] * p.radius[q] * p.radius[q];
  return 4.0 / 3.0 * std::numbers::pi * v;
}

SpecimenState measure_specimen(const Simulation& sim, const membrane::Membrane& m,
                               std::size_t bottom_wall, std::size_t top_wall) {
  SpecimenState s;
  const PlanarWall& b = sim.walls[bottom_wall];
  const PlanarWall& t = sim.walls[top_wall];
  s.height = t.point.z() - b.point.z();
  s.area = m.surface_area(sim);
  s.envelope_area = m.envelope_area(sim);
  s.volume = s.envelope_area * s.height;
  s.solid_volume = solid_volume(sim);
  s.void_ratio = s.solid_volume > 0.0 ? s.volume / s.solid_volume - 1.0 : 0.0;
  s.coordination = contacts_per_particle(sim);
  s.top_force = boundaries::ServoPlaten::normal_force(sim, top_wall);
  s.bottom_force = boundaries::ServoPlaten::normal_force(sim, bottom_wall);
  // One pass over the pairs for the three stresses (Membrane::radial_stress and
  // carried_stress would each make their own).
  const Mat3 v = sim.contact_virial() + sim.wall_virial();
  s.radial_stress = m.horizontal_stress(sim, v);
  s.carried_stress = m.horizontal_stress(sim, v + sim.wall_moment());
  s.mean_stress = s.volume > 0.0 ? v.trace() / (3.0 * s.volume) : 0.0;
  return s;
}

}  // namespace dem::scene
