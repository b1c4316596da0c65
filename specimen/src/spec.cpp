// The generation spec file (docs/specimen-generation.md).
#include <cmath>

#include "dem/scene/toml_reader.hpp"
#include "dem/specimen/generate.hpp"

namespace dem::specimen {

GenerateSpec read_generate_spec(const std::string& path) {
  using scene::TableReader;
  const scene::TomlDocument doc(path);
  const TableReader top = doc.root();
  GenerateSpec s;
  s.file = path;
  {
    const TableReader t = top.table("specimen");
    s.domain.sectors = int(t.integer_or("sectors", 4));
    t.require(s.domain.sectors == 1 || s.domain.sectors >= 3, "sectors",
              "must be 1 (the full cylinder) or >= 3 (a wedge of 360/sectors degrees)");
    const std::string b = t.string_or("boundary", "periodic");
    t.require(b == "periodic" || b == "radial_walls", "boundary",
              "expected \"periodic\" or \"radial_walls\"");
    s.domain.radial_walls = b == "radial_walls";
    t.require(!s.domain.radial_walls || s.domain.sectors >= 3, "boundary",
              "radial walls need a wedge (sectors >= 3)");
    s.domain.radius = t.number("radius");
    t.require(s.domain.radius > 0, "radius", "must be positive [m]");
    s.domain.height = t.number("height");
    t.require(s.domain.height > 0, "height", "must be positive [m]");
    s.void_ratio = t.number("void_ratio");
    t.require(s.void_ratio > 0.3 && s.void_ratio < 2.0, "void_ratio",
              "must be in (0.3, 2) (random sphere packings lie in about 0.55-0.9)");
    s.tolerance = t.number_or("tolerance", s.tolerance);
    t.require(s.tolerance > 0, "tolerance", "must be positive");
    const std::int64_t count = t.integer_or("count", 0);
    t.require(count >= 0, "count", "must be >= 0 (0: from the void ratio)");
    s.count = std::size_t(count);
    const std::int64_t seed = t.integer_or("seed", 1);
    t.require(seed >= 0, "seed", "must be >= 0");
    s.seed = std::uint64_t(seed);
    s.sizes = t.numbers("radii");
    t.require(!s.sizes.empty(), "radii", "give at least one sphere radius [m]");
    for (double r : s.sizes) t.require(r > 0, "radii", "radii must be positive");
    s.fractions =
        t.has("fractions") ? t.numbers("fractions") : std::vector<double>(s.sizes.size(), 1.0);
    t.require(s.fractions.size() == s.sizes.size(), "fractions",
              "one fraction (by number) per radius");
    double fsum = 0;
    for (double f : s.fractions) {
      t.require(f >= 0, "fractions", "must be >= 0");
      fsum += f;
    }
    t.require(fsum > 0, "fractions", "must not all be zero");
    t.finish();
  }
  {
    const TableReader t = top.table("material");
    s.shear_modulus = t.number("shear_modulus");
    t.require(s.shear_modulus > 0, "shear_modulus", "must be positive [Pa]");
    s.poisson_ratio = t.number("poisson_ratio");
    t.require(s.poisson_ratio > -1 && s.poisson_ratio < 0.5, "poisson_ratio",
              "must be in (-1, 0.5)");
    s.density = t.number("density");
    t.require(s.density > 0, "density", "must be positive [kg/m^3]");
    s.density_scale = t.number_or("density_scale", 1.0);
    t.require(s.density_scale > 0, "density_scale", "must be positive");
    t.finish();
  }
  if (top.has("generation")) {
    const TableReader t = top.table("generation");
    s.pressure = t.number_or("pressure", s.pressure);
    t.require(s.pressure > 0, "pressure", "must be positive [Pa]");
    s.placement_fraction = t.number_or("placement_fraction", s.placement_fraction);
    t.require(s.placement_fraction > 0.05 && s.placement_fraction <= 0.6, "placement_fraction",
              "must be in (0.05, 0.6] (non-contacting placement)");
    s.friction = t.number_or("friction", s.friction);
    if (t.has("friction_range")) {
      const auto r = t.numbers("friction_range");
      t.require(r.size() == 2 && r[0] >= 0 && r[0] < r[1], "friction_range",
                "expected [min, max] with 0 <= min < max");
      s.friction_min = r[0], s.friction_max = r[1];
    }
    t.require(s.friction >= s.friction_min && s.friction <= s.friction_max, "friction",
              "the first trial must lie in friction_range");
    s.restitution = t.number_or("restitution", s.restitution);
    t.require(s.restitution > 0 && s.restitution <= 1, "restitution", "must be in (0, 1]");
    s.local_damping = t.number_or("local_damping", s.local_damping);
    t.require(s.local_damping >= 0 && s.local_damping < 1, "local_damping", "must be in [0, 1)");
    s.dt_rayleigh_fraction = t.number_or("dt_rayleigh_fraction", s.dt_rayleigh_fraction);
    t.require(s.dt_rayleigh_fraction > 0 && s.dt_rayleigh_fraction <= 1, "dt_rayleigh_fraction",
              "must be in (0, 1]");
    s.patch_envelope = t.choice_or("envelope", "patch", {"band", "patch"}) == "patch";
    const std::int64_t g = t.integer_or("growth_steps", std::int64_t(s.growth_steps));
    t.require(g > 0, "growth_steps", "must be positive");
    s.growth_steps = std::uint64_t(g);
    const std::int64_t m = t.integer_or("max_steps", std::int64_t(s.max_steps));
    t.require(m > g, "max_steps", "must exceed growth_steps");
    s.max_steps = std::uint64_t(m);
    const std::int64_t tr = t.integer_or("max_trials", s.max_trials);
    t.require(tr >= 1, "max_trials", "must be >= 1");
    s.max_trials = int(tr);
    t.finish();
  }
  top.finish();
  return s;
}

}  // namespace dem::specimen
