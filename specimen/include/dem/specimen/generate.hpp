// `dem generate`: a specimen at a target void ratio (Cui, O'Sullivan & O'Neill 2007,
// "Validation of the test environment"; SPEC.md §4).
//
// 1. Placement: N spheres of the size mix, drawn at a reduced scale, in the nominal wedge or
//    cylinder by the Jodrey–Tory algorithm (packing.hpp): a random dense assembly of
//    non-contacting spheres. N is given, or follows from the target void ratio over the
//    nominal volume.
// 2. Radius expansion under pressure: the DEM specimen between a fixed bottom platen and a
//    servo-controlled top platen, inside the Voronoi membrane, both at the generation
//    pressure (the paper's 3000 kPa); the radii grow to their nominal size over
//    `growth_steps`, then the specimen comes to rest (platen stress and the membrane's
//    internal radial stress within 2% of the pressure, void ratio steady).
// 3. The void ratio reached depends on the interparticle friction during expansion (low
//    friction packs densely; ../shared/research/validation.md §5.2): the expansion is
//    repeated from the same placement with the friction adjusted (bracketing, then
//    regula falsi) until the void ratio is within the tolerance of the target. The paper
//    controlled the void ratio and let the stress be a result; so does this.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "dem/specimen/packing.hpp"
#include "dem/vec3.hpp"

namespace dem::specimen {

struct GenerateSpec {
  std::string file;  // the spec file (for messages)
  Domain domain;     // nominal geometry
  std::vector<double> sizes{0.0025}, fractions{1.0};
  std::size_t count = 0;  // 0: from the void ratio over the nominal volume
  double void_ratio = 0.615, tolerance = 0.003;
  std::uint64_t seed = 1;
  double placement_fraction = 0.5;  // solid fraction of the nominal volume at placement
  // Sphere material.
  double shear_modulus = 7.9e10, poisson_ratio = 0.28, density = 7800.0, density_scale = 1.0;
  // Expansion.
  double pressure = 3.0e6;  // membrane and top platen [Pa]
  double friction = 0.1;    // first trial
  double friction_min = 0.0, friction_max = 1.0;
  double restitution = 0.5, local_damping = 0.3, dt_rayleigh_fraction = 0.3;
  bool patch_envelope = true;  // the membrane's zone rule ([generation].envelope)
  std::uint64_t growth_steps = 20000, max_steps = 200000;
  int max_trials = 12;
  int threads = 0;
};

struct Trial {
  double friction = 0.0, void_ratio = 0.0;
  std::uint64_t steps = 0;
  bool settled = false;
};

struct GenerateResult {
  std::vector<Vec3> centres;
  std::vector<double> radii;
  double void_ratio = 0.0, coordination = 0.0, mean_stress = 0.0, radial_stress = 0.0,
         platen_stress = 0.0;
  double radius = 0.0, height = 0.0;  // envelope radius and platen gap reached [m]
  double friction = 0.0;              // of the accepted trial
  std::vector<Trial> trials;
  double placement_seconds = 0.0, expansion_seconds = 0.0;
  int placement_sweeps = 0;
  bool reached = false;  // |e - target| <= tolerance
};

/// Reads a generation spec (TOML, docs/specimen-generation.md); errors name file, key, line.
GenerateSpec read_generate_spec(const std::string& path);

/// Generates; `log` (may be null) gets one line per trial. Throws std::runtime_error when
/// the target cannot be bracketed within the friction range.
GenerateResult generate(const GenerateSpec& spec, std::FILE* log);

/// The particle file scenes read (x y z r), with a header of '#' lines giving the spec, the
/// geometry and the state reached. Written to a temporary file and renamed.
void write_specimen(const std::string& path, const GenerateSpec& spec, const GenerateResult& r);

}  // namespace dem::specimen
