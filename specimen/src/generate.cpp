#include "dem/specimen/generate.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "dem/boundaries/periodic_wedge.hpp"
#include "dem/boundaries/platens.hpp"
#include "dem/membrane/membrane.hpp"
#include "dem/scene/particle_file.hpp"
#include "dem/scene/specimen_state.hpp"
#include "dem/simulation.hpp"

namespace dem::specimen {

namespace {

using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t) {
  return std::chrono::duration<double>(clock::now() - t).count();
}

double sphere_volume(double r) {
  return 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

struct Expanded {
  Trial trial;
  std::vector<Vec3> centres;
  std::vector<double> radii;
  scene::SpecimenState state;
};

constexpr std::size_t kBottom = 0, kTop = 1;
constexpr std::uint64_t kGrowthEvery = 50;   // steps between radius increments
constexpr std::uint64_t kCheckEvery = 1000;  // steps between rest checks after growth
constexpr double kRestTolerance = 0.02;      // platen and radial stress against the pressure
constexpr double kSteadyVoidRatio = 2e-4;    // change of e between checks at rest

// One radius expansion from the placement with interparticle friction mu.
Expanded expand(const GenerateSpec& s, const Packing& pk, const std::vector<double>& nominal,
                double mu) {
  Simulation sim;
  Material sphere;
  sphere.name = "sphere";
  sphere.shear_modulus = s.shear_modulus;
  sphere.poisson_ratio = s.poisson_ratio;
  sphere.youngs_modulus = 2.0 * s.shear_modulus * (1.0 + s.poisson_ratio);
  sphere.density = s.density;
  sphere.density_scale = s.density_scale;
  const std::uint32_t ms = sim.materials.add(sphere);
  Material platen;
  platen.name = "platen";
  platen.youngs_modulus = platen.shear_modulus = std::numeric_limits<double>::infinity();
  const std::uint32_t mp = sim.materials.add(platen);
  sim.materials.set_default(mu, s.restitution);
  sim.materials.set_pair(ms, mp, 0.0, s.restitution);  // frictionless platens while forming

  const Domain& d = s.domain;
  for (std::size_t i = 0; i < pk.centres.size(); ++i)
    sim.add_particle(i, pk.centres[i], pk.radii[i], ms);
  PlanarWall bottom;
  bottom.name = "bottom";
  bottom.point = Vec3(0, 0, 0);
  bottom.normal = Vec3(0, 0, 1);
  bottom.material = mp;
  PlanarWall top = bottom;
  top.name = "top";
  top.point = Vec3(0, 0, d.height);
  top.normal = Vec3(0, 0, -1);
  sim.walls = {bottom, top};
  if (d.radial_walls) {
    boundaries::add_radial_walls(sim, d.sectors, mp);  // frictionless while forming
  } else if (d.sectors >= 3) {
    auto wedge = std::make_unique<boundaries::PeriodicWedge>(d.sectors);
    wedge->mark_axis_spheres(sim.particles(), 1e-9);
    sim.set_ghost_source(std::move(wedge));
  }
  membrane::MembraneParams mpar;
  mpar.pressure = s.pressure;
  mpar.sectors = d.sectors >= 3 ? d.sectors : 1;
  mpar.radial_walls = d.radial_walls;
  mpar.patch_envelope = s.patch_envelope;
  mpar.bottom_wall = kBottom;
  mpar.top_wall = kTop;
  auto mem = std::make_shared<membrane::Membrane>(mpar);
  sim.add_force_contributor(mem);
  const double theta = 2.0 * std::numbers::pi / mpar.sectors;
  auto servo = std::make_shared<boundaries::ServoPlaten>(
      kTop, s.pressure, 0.5 * theta * d.radius * d.radius, 0.05, 1.0);
  sim.add_step_hook(servo);

  double r_max = 0.0;
  for (double r : nominal) r_max = std::max(r_max, r);
  // The time step of the nominal sizes (the Rayleigh step scales with the radius).
  sim.params.dt = s.dt_rayleigh_fraction * sim.rayleigh_time_step() / pk.radii[0] * nominal[0];
  sim.params.skin = 0.2 * r_max;
  sim.params.local_damping = s.local_damping;
  sim.params.accumulate_rotation = false;  // the particle file it writes holds no rotation
  sim.initialise();

  const double start_scale = pk.radii[0] / nominal[0];
  const std::uint64_t increments = std::max<std::uint64_t>(1, s.growth_steps / kGrowthEvery);
  const double factor = std::pow(1.0 / start_scale, 1.0 / double(increments));
  std::uint64_t grown = 0;
  Expanded out;
  double last_e = std::numeric_limits<double>::quiet_NaN();
  int steady = 0;
  while (sim.counters().step < s.max_steps) {
    sim.step();
    const std::uint64_t st = sim.counters().step;
    if (grown < increments) {
      if (st % kGrowthEvery == 0) {
        ++grown;
        if (grown == increments) {  // land on the nominal radii exactly
          ParticleStore& p = sim.particles();
          double f = 1.0;
          for (std::size_t q = 0; q < p.n_real; ++q)
            if (p.id[q] == 0) f = nominal[0] / p.radius[q];
          sim.scale_radii(f);
          for (std::size_t q = 0; q < p.n_real; ++q) p.radius[q] = nominal[p.id[q]];
        } else {
          sim.scale_radii(factor);
        }
      }
      continue;
    }
    if (st % kCheckEvery) continue;
    const scene::SpecimenState ss = scene::measure_specimen(sim, *mem, kBottom, kTop);
    servo->set_area(ss.area);
    const double platen = ss.area > 0 ? ss.top_force / ss.area : 0.0;
    const bool at_rest = std::abs(platen - s.pressure) < kRestTolerance * s.pressure &&
                         std::abs(ss.radial_stress - s.pressure) < kRestTolerance * s.pressure &&
                         std::abs(ss.void_ratio - last_e) < kSteadyVoidRatio;
    steady = at_rest ? steady + 1 : 0;
    last_e = ss.void_ratio;
    out.state = ss;
    if (steady >= 2) {
      out.trial.settled = true;
      break;
    }
  }
  if (!out.trial.settled) out.state = scene::measure_specimen(sim, *mem, kBottom, kTop);
  out.trial.friction = mu;
  out.trial.void_ratio = out.state.void_ratio;
  out.trial.steps = sim.counters().step;
  const ParticleStore& p = sim.particles();
  out.centres.resize(p.n_real);
  out.radii.resize(p.n_real);
  for (std::size_t q = 0; q < p.n_real; ++q) {
    out.centres[p.id[q]] = Vec3(p.x[q], p.y[q], p.z[q]);
    out.radii[p.id[q]] = p.radius[q];
  }
  return out;
}

}  // namespace

GenerateResult generate(const GenerateSpec& s, std::FILE* log) {
  if (s.threads > 0) omp_set_num_threads(s.threads);
  const Domain& d = s.domain;
  if (!(d.radius > 0 && d.height > 0)) throw std::invalid_argument("generate: empty domain");
  // Count: the spheres that fill the nominal volume at the target void ratio.
  double mean_volume = 0.0, fsum = 0.0;
  for (std::size_t k = 0; k < s.sizes.size(); ++k) {
    mean_volume += s.fractions[k] * sphere_volume(s.sizes[k]);
    fsum += s.fractions[k];
  }
  mean_volume /= fsum;
  const std::size_t count =
      s.count > 0 ? s.count
                  : std::size_t(std::llround(d.volume() / (1.0 + s.void_ratio) / mean_volume));
  const std::vector<double> nominal = size_mix(count, s.sizes, s.fractions, s.seed);
  double solid = 0.0;
  for (double r : nominal) solid += sphere_volume(r);

  GenerateResult res;
  const auto t0 = clock::now();
  PackingParams pp;
  pp.domain = d;
  pp.radii = nominal;
  pp.seed = s.seed;
  pp.scale = std::min(1.0, std::cbrt(s.placement_fraction * d.volume() / solid));
  const Packing pk = jodrey_tory(pp);
  res.placement_seconds = seconds_since(t0);
  res.placement_sweeps = pk.sweeps;
  if (log)
    std::fprintf(log,
                 "placement: %zu spheres (Jodrey-Tory, %d sweeps, %.2f s) at %.4f x their size, "
                 "solid fraction %.3f of the nominal %.6g m^3\n",
                 count, pk.sweeps, res.placement_seconds, pp.scale,
                 solid * pp.scale * pp.scale * pp.scale / d.volume(), d.volume());
  if (log) std::fflush(log);

  const auto t1 = clock::now();
  Expanded best;
  bool have_best = false;
  auto run = [&](double mu) {
    const auto tt = clock::now();
    Expanded e = expand(s, pk, nominal, mu);
    res.trials.push_back(e.trial);
    if (log)
      std::fprintf(log,
                   "expansion trial %zu: friction %.4f -> void ratio %.4f (target %.4f +- %.4f), "
                   "%llu steps%s, %.1f s\n",
                   res.trials.size(), mu, e.trial.void_ratio, s.void_ratio, s.tolerance,
                   (unsigned long long)e.trial.steps, e.trial.settled ? "" : " (not at rest)",
                   seconds_since(tt));
    if (log) std::fflush(log);
    if (!have_best || std::abs(e.trial.void_ratio - s.void_ratio) <
                          std::abs(best.trial.void_ratio - s.void_ratio)) {
      best = std::move(e);
      have_best = true;
    }
    return res.trials.back().void_ratio - s.void_ratio;
  };
  auto done = [&]() { return std::abs(best.trial.void_ratio - s.void_ratio) <= s.tolerance; };

  // Bracket: the void ratio grows with the friction.
  double lo = s.friction, hi = s.friction;
  double flo = run(s.friction), fhi = flo;
  while (!done() && int(res.trials.size()) < s.max_trials) {
    if (flo > 0 && fhi > 0) {  // too loose everywhere so far: less friction
      if (lo <= s.friction_min) break;
      hi = lo, fhi = flo;
      lo = lo < 0.02 ? s.friction_min : std::max(s.friction_min, 0.5 * lo);
      flo = run(lo);
    } else if (flo < 0 && fhi < 0) {  // too dense: more friction
      if (hi >= s.friction_max) break;
      lo = hi, flo = fhi;
      hi = std::min(s.friction_max, std::max(2.0 * hi, hi + 0.05));
      fhi = run(hi);
    } else {
      break;
    }
  }
  // Regula falsi (Illinois) inside the bracket.
  int side = 0;
  while (!done() && flo < 0 && fhi > 0 && int(res.trials.size()) < s.max_trials) {
    const double mu = (lo * fhi - hi * flo) / (fhi - flo);
    const double fm = run(mu);
    if (fm < 0) {
      lo = mu, flo = fm;
      if (side == -1) fhi *= 0.5;
      side = -1;
    } else {
      hi = mu, fhi = fm;
      if (side == 1) flo *= 0.5;
      side = 1;
    }
  }
  res.expansion_seconds = seconds_since(t1);
  res.reached = done();
  if (!res.reached) {
    double emin = 1e9, emax = -1e9;
    for (const Trial& t : res.trials) {
      emin = std::min(emin, t.void_ratio);
      emax = std::max(emax, t.void_ratio);
    }
    if (s.void_ratio < emin && lo <= s.friction_min)
      throw std::runtime_error(
          s.file + ": void_ratio " + std::to_string(s.void_ratio) +
          " is denser than expansion reaches even at the lowest friction (e = " +
          std::to_string(emin) + "); lower friction_range or raise the target");
    if (s.void_ratio > emax && hi >= s.friction_max)
      throw std::runtime_error(s.file + ": void_ratio " + std::to_string(s.void_ratio) +
                               " is looser than expansion reaches at the highest friction (e = " +
                               std::to_string(emax) + "); raise friction_range");
  }
  res.centres = std::move(best.centres);
  res.radii = std::move(best.radii);
  res.friction = best.trial.friction;
  const scene::SpecimenState& st = best.state;
  res.void_ratio = st.void_ratio;
  res.coordination = st.coordination;
  res.mean_stress = st.mean_stress;
  res.radial_stress = st.radial_stress;
  res.platen_stress = st.area > 0 ? st.top_force / st.area : 0.0;
  res.radius = st.envelope_radius(2.0 * std::numbers::pi / (d.sectors >= 3 ? d.sectors : 1));
  res.height = st.height;
  return res;
}

void write_specimen(const std::string& path, const GenerateSpec& s, const GenerateResult& r) {
  std::vector<scene::ParticleRecord> recs(r.centres.size());
  for (std::size_t i = 0; i < recs.size(); ++i) recs[i] = {r.centres[i], r.radii[i]};
  char buf[512];
  std::vector<std::string> h;
  auto line = [&](const char* fmt, auto... a) {
    std::snprintf(buf, sizeof buf, fmt, a...);
    h.emplace_back(buf);
  };
  line("dem generate %s", s.file.c_str());
  line("sectors %d (%s)", s.domain.sectors,
       s.domain.radial_walls   ? "a wedge between rigid radial walls"
       : s.domain.sectors >= 3 ? "a wedge with circumferential periodic boundaries"
                               : "the full cylinder");
  line("count %zu", r.centres.size());
  line("nominal_radius_m %.6g nominal_height_m %.6g", s.domain.radius, s.domain.height);
  line("radius_m %.6g height_m %.6g (envelope of the membrane spheres; platen gap)", r.radius,
       r.height);
  line("void_ratio %.5f target %.5f tolerance %.5f%s", r.void_ratio, s.void_ratio, s.tolerance,
       r.reached ? "" : " NOT REACHED");
  line("coordination %.4f", r.coordination);
  line("mean_stress_pa %.6g radial_stress_pa %.6g platen_stress_pa %.6g", r.mean_stress,
       r.radial_stress, r.platen_stress);
  line("generation_pressure_pa %.6g friction %.5f trials %zu seed %llu", s.pressure, r.friction,
       r.trials.size(), (unsigned long long)s.seed);
  line("bottom platen at z = 0, top platen at z = height_m (touching)");
  scene::write_particle_file(path, recs, h);
}

}  // namespace dem::specimen
