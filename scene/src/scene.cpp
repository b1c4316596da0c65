#include "dem/scene/scene.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "dem/boundaries/periodic_wedge.hpp"
#include "dem/boundaries/platens.hpp"
#include "dem/membrane/membrane.hpp"
#include "dem/scene/particle_file.hpp"
#include "dem/scene/toml_reader.hpp"
#include "dem/scene/triaxial.hpp"

namespace dem::scene {

namespace fs = std::filesystem;

namespace {

std::string fmt_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

void read_materials(const TableReader& top, Simulation& sim) {
  const auto mats = top.tables("material");
  if (mats.empty()) top.fail("material", "at least one [[material]] is required");
  for (const auto& t : mats) {
    Material m;
    m.name = t.string("name");
    t.require(!m.name.empty(), "name", "must not be empty");
    t.require(!sim.materials.has(m.name), "name", "material '" + m.name + "' is defined twice");
    const bool rigid = t.boolean_or("rigid", false);
    m.density = t.number_or("density", rigid ? 0.0 : -1.0);
    if (!rigid) t.require(m.density > 0.0, "density", "must be positive");
    m.density_scale = t.number_or("density_scale", 1.0);
    t.require(m.density_scale > 0.0, "density_scale", "must be positive");
    if (rigid) {
      m.youngs_modulus = m.shear_modulus = std::numeric_limits<double>::infinity();
      m.poisson_ratio = t.number_or("poisson_ratio", 0.0);
      t.require(!t.has("youngs_modulus") && !t.has("shear_modulus"), "rigid",
                "a rigid material takes no elastic modulus");
    } else {
      m.poisson_ratio = t.number("poisson_ratio");
      t.require(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5, "poisson_ratio",
                "must be in (-1, 0.5)");
      const bool has_e = t.has("youngs_modulus"), has_g = t.has("shear_modulus");
      if (has_e == has_g)
        t.fail(has_e ? "shear_modulus" : "",
               "give exactly one of youngs_modulus and shear_modulus (the other follows from "
               "poisson_ratio)");
      if (has_e) {
        m.youngs_modulus = t.number("youngs_modulus");
        t.require(m.youngs_modulus > 0.0, "youngs_modulus", "must be positive");
        m.shear_modulus = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
      } else {
        m.shear_modulus = t.number("shear_modulus");
        t.require(m.shear_modulus > 0.0, "shear_modulus", "must be positive");
        m.youngs_modulus = 2.0 * m.shear_modulus * (1.0 + m.poisson_ratio);
      }
    }
    t.finish();
    sim.materials.add(m);
  }
}

void read_contact(const TableReader& top, Simulation& sim) {
  double friction = 0.0, restitution = 1.0;
  if (top.has("contact")) {
    const TableReader c = top.table("contact");
    const std::string model = c.string_or("model", "hertz-mindlin");
    c.require(model == "hertz-mindlin", "model", "only \"hertz-mindlin\" is available");
    friction = c.number_or("friction", 0.0);
    c.require(friction >= 0.0, "friction", "must be >= 0");
    restitution = c.number_or("restitution", 1.0);
    c.require(restitution > 0.0 && restitution <= 1.0, "restitution", "must be in (0, 1]");
    for (const auto& p : c.tables("pair")) {
      const auto names = p.strings("materials");
      p.require(names.size() == 2, "materials", "expected two material names");
      std::uint32_t a = 0, b = 0;
      for (int k = 0; k < 2; ++k) {
        p.require(sim.materials.has(names[k]), "materials", "unknown material '" + names[k] + "'");
        (k == 0 ? a : b) = sim.materials.index_of(names[k]);
      }
      const double f = p.number_or("friction", friction);
      p.require(f >= 0.0, "friction", "must be >= 0");
      const double e = p.number_or("restitution", restitution);
      p.require(e > 0.0 && e <= 1.0, "restitution", "must be in (0, 1]");
      p.finish();
      sim.materials.set_pair(a, b, f, e);
    }
    c.finish();
  }
  sim.materials.set_default(friction, restitution);
}

void read_particles(const TableReader& top, const fs::path& dir, Simulation& sim) {
  const TableReader t = top.table("particles");
  const std::string mname = t.string("material");
  t.require(sim.materials.has(mname), "material", "unknown material '" + mname + "'");
  const std::uint32_t mat = sim.materials.index_of(mname);
  t.require(!sim.materials[mat].rigid(), "material", "particles cannot be of a rigid material");
  std::vector<ParticleRecord> recs;
  if (t.has("file") == t.has("list"))
    t.fail(t.has("file") ? "list" : "", "give exactly one of 'file' and 'list'");
  if (t.has("file")) {
    fs::path f = t.string("file");
    if (f.is_relative()) f = dir / f;
    try {
      recs = read_particle_file(f.lexically_normal().string());
    } catch (const InputError& e) {
      t.fail("file", e.what());
    }
  } else {
    for (const std::vector<double>& v : t.number_rows("list")) {
      if (v.size() != 4 && v.size() != 7 && v.size() != 10)
        t.fail("list", "each particle is [x, y, z, r] (+ [vx, vy, vz] (+ [wx, wy, wz]))");
      if (!(v[3] > 0.0)) t.fail("list", "radius must be positive");
      ParticleRecord r{Vec3(v[0], v[1], v[2]), v[3]};
      if (v.size() >= 7) r.velocity = Vec3(v[4], v[5], v[6]);
      if (v.size() == 10) r.spin = Vec3(v[7], v[8], v[9]);
      recs.push_back(r);
    }
  }
  const std::int64_t first_id = t.integer_or("first_id", 0);
  t.require(first_id >= 0, "first_id", "must be >= 0");
  t.finish();
  for (std::size_t k = 0; k < recs.size(); ++k)
    sim.add_particle(std::uint64_t(first_id) + k, recs[k].position, recs[k].radius, mat,
                     recs[k].velocity, recs[k].spin);
}

void read_walls(const TableReader& top, Simulation& sim) {
  for (const auto& t : top.tables("wall")) {
    PlanarWall w;
    w.name = t.string_or("name", "wall" + std::to_string(sim.walls.size()));
    for (const auto& o : sim.walls)
      t.require(o.name != w.name, "name", "wall '" + w.name + "' is defined twice");
    w.normal = t.vec3("normal");
    t.require(w.normal.norm() > 0.0, "normal", "must not be zero");
    w.normal.normalize();
    // touch: place the plane against the outermost sphere along -normal (a platen on a
    // generated specimen), instead of giving the point.
    if (t.has("touch")) {
      t.require(!t.has("point"), "touch", "give either point or touch, not both");
      t.require(t.boolean_or("touch", false), "touch", "must be true when given");
      const ParticleStore& p = sim.particles();
      t.require(p.size() > 0, "touch", "needs the particles, which come first");
      double lo = INFINITY;
      for (std::size_t q = 0; q < p.size(); ++q)
        lo = std::min(lo, Vec3(p.x[q], p.y[q], p.z[q]).dot(w.normal) - p.radius[q]);
      w.point = lo * w.normal;
    } else {
      w.point = t.vec3("point");
    }
    const std::string mname = t.string("material");
    t.require(sim.materials.has(mname), "material", "unknown material '" + mname + "'");
    w.material = sim.materials.index_of(mname);
    w.velocity = t.vec3_or("velocity", Vec3::Zero());
    if (t.has("u_axis")) w.u_axis = t.vec3("u_axis");
    if (t.has("u_range")) {
      const auto r = t.numbers("u_range");
      t.require(r.size() == 2 && r[0] < r[1], "u_range", "expected [min, max] with min < max");
      w.u_min = r[0], w.u_max = r[1];
    }
    if (t.has("v_range")) {
      const auto r = t.numbers("v_range");
      t.require(r.size() == 2 && r[0] < r[1], "v_range", "expected [min, max] with min < max");
      w.v_min = r[0], w.v_max = r[1];
    }
    t.finish();
    w.normalise();
    const std::string where = t.has("touch") ? "touch" : "point";
    // Walls that enclose nothing: two opposite unbounded planes facing away from each other.
    for (const auto& o : sim.walls) {
      if (w.bounded() || o.bounded() || w.normal.dot(o.normal) > -1.0 + 1e-9) continue;
      const double gap = (w.point - o.point).dot(o.normal);
      t.require(gap > 0.0, where,
                "walls '" + o.name + "' and '" + w.name + "' face away from each other (gap " +
                    fmt_number(gap) + " m): they enclose nothing");
    }
    // Out of the domain: a sphere centre on the back side of the wall.
    const ParticleStore& p = sim.particles();
    for (std::size_t q = 0; q < p.size(); ++q) {
      const Vec3 rel = Vec3(p.x[q], p.y[q], p.z[q]) - w.point;
      const double d = rel.dot(w.normal);
      if (d >= 0.0) continue;
      const double u = rel.dot(w.u_axis), v = rel.dot(w.v_axis);
      if (u < w.u_min || u > w.u_max || v < w.v_min || v > w.v_max) continue;
      t.fail(where, "sphere " + std::to_string(p.id[q]) + " (particle " + std::to_string(q + 1) +
                        " of the [particles]) has its centre " + fmt_number(-d) +
                        " m behind wall '" + w.name +
                        "': the particles must lie on the side its normal points to");
    }
    sim.walls.push_back(w);
  }
}

// [periodic]: circumferential periodic wedge; [radial_walls]: its rigid alternative.
void read_wedge(const TableReader& top, Simulation& sim) {
  if (top.has("periodic") && top.has("radial_walls"))
    top.fail("radial_walls", "a scene has either [periodic] or [radial_walls], not both");
  if (top.has("periodic")) {
    const TableReader t = top.table("periodic");
    const std::int64_t n = t.integer("sectors");
    t.require(n >= 3, "sectors",
              "must be >= 3 (the wedge is 360/sectors degrees); leave "
              "[periodic] out for the full cylinder");
    const double tol = t.number_or("axis_tolerance", 1e-9);
    t.require(tol >= 0.0, "axis_tolerance", "must be >= 0");
    t.finish();
    auto wedge = std::make_unique<boundaries::PeriodicWedge>(int(n));
    wedge->mark_axis_spheres(sim.particles(), tol);
    sim.set_ghost_source(std::move(wedge));
  }
  if (top.has("radial_walls")) {
    const TableReader t = top.table("radial_walls");
    const std::int64_t n = t.integer("sectors");
    t.require(n >= 3, "sectors", "must be >= 3");
    const std::string mname = t.string("material");
    t.require(sim.materials.has(mname), "material", "unknown material '" + mname + "'");
    t.finish();
    boundaries::add_radial_walls(sim, int(n), sim.materials.index_of(mname));
  }
}

std::size_t wall_index(const TableReader& t, const Simulation& sim, const std::string& key) {
  const std::string name = t.string(key);
  for (std::size_t w = 0; w < sim.walls.size(); ++w)
    if (sim.walls[w].name == name) return w;
  t.fail(key, "no [[wall]] named '" + name + "'");
}

std::size_t wall_index_or(const TableReader& t, const Simulation& sim, const std::string& key,
                          const std::string& fallback) {
  const std::string name = t.string_or(key, fallback);
  for (std::size_t w = 0; w < sim.walls.size(); ++w)
    if (sim.walls[w].name == name) return w;
  t.fail(key, "no [[wall]] named '" + name + "' (the membrane spans the platens)");
}

// [[platen]]: strain or stress (servo) control of a named wall.
void read_platens(const TableReader& top, Simulation& sim) {
  const auto platens = top.tables("platen");
  std::size_t strain_count = 0;
  for (const auto& t : platens)
    if (t.peek_string("mode") == "strain") ++strain_count;
  for (const auto& t : platens) {
    const std::size_t w = wall_index(t, sim, "wall");
    const std::string mode = t.string("mode");
    if (mode == "strain") {
      const double rate = t.number("axial_strain_rate");
      t.require(rate != 0.0, "axial_strain_rate", "must not be zero");
      const double h0 = t.number("reference_height");
      t.require(h0 > 0.0, "reference_height", "must be positive");
      t.finish();
      boundaries::set_platen_strain_rate(sim, w, rate, h0, 1.0 / double(strain_count));
    } else if (mode == "servo") {
      const double stress = t.number("stress");
      t.require(stress > 0.0, "stress", "must be positive (compression)");
      const double area = t.number("area");
      t.require(area > 0.0, "area", "must be positive");
      const double gain = t.number_or("gain", 0.1);
      t.require(gain > 0.0 && gain <= 1.0, "gain", "must be in (0, 1]");
      const double vmax = t.number("max_velocity");
      t.require(vmax > 0.0, "max_velocity", "must be positive");
      t.finish();
      sim.add_step_hook(std::make_shared<boundaries::ServoPlaten>(w, stress, area, gain, vmax));
    } else {
      t.fail("mode", "expected \"strain\" or \"servo\", got \"" + mode + "\"");
    }
  }
}

// [membrane]: the stress-controlled flexible membrane.
void read_membrane(const TableReader& top, Scene& sc) {
  if (!top.has("membrane")) return;
  Simulation& sim = sc.sim;
  const TableReader t = top.table("membrane");
  membrane::MembraneParams p;
  p.pressure = t.number("pressure");
  t.require(p.pressure > 0.0, "pressure", "must be positive (the confining pressure, Pa)");
  p.zone_thickness = t.number_or("zone_thickness", 0.0);
  t.require(p.zone_thickness >= 0.0, "zone_thickness", "must be >= 0 (0: one diameter)");
  p.outward_angle_deg = t.number_or("outward_angle_deg", 45.0);
  t.require(p.outward_angle_deg > 0.0 && p.outward_angle_deg < 90.0, "outward_angle_deg",
            "must be in (0, 90)");
  p.patch_envelope = t.choice_or("envelope", "patch", {"band", "patch"}) == "patch";
  p.displacement_limit = t.number_or("displacement_limit", 0.0);
  t.require(p.displacement_limit >= 0.0, "displacement_limit", "must be >= 0");
  p.stress_tolerance = t.number_or("stress_tolerance", 0.05);
  t.require(p.stress_tolerance > 0.0, "stress_tolerance", "must be positive");
  const std::int64_t check = t.integer_or("check_interval", 100);
  t.require(check >= 0, "check_interval", "must be >= 0");
  p.check_interval = std::uint64_t(check);
  p.bottom_wall = wall_index_or(t, sim, "bottom_wall", "bottom");
  p.top_wall = wall_index_or(t, sim, "top_wall", "top");
  t.finish();
  if (const GhostSource* g = sim.ghost_source()) p.sectors = g->images().n;
  if (top.has("radial_walls")) {
    p.sectors = int(top.table("radial_walls").integer("sectors"));
    p.radial_walls = true;
  }
  sc.membrane = std::make_shared<membrane::Membrane>(p);
  sim.add_force_contributor(sc.membrane);
}

// [triaxial]: consolidation then shearing (triaxial.hpp, docs/scene-format.md).
void read_triaxial(const TableReader& top, Scene& sc) {
  if (!top.has("triaxial")) return;
  const TableReader t = top.table("triaxial");
  if (!sc.membrane) t.fail("", "a triaxial test needs the [membrane] (it gives sigma3)");
  if (top.has("platen"))
    top.fail("platen", "a [triaxial] scene controls its platens itself; remove [[platen]]");
  const Simulation& sim = sc.sim;
  TriaxialParams p;
  p.bottom_wall = wall_index_or(t, sim, "bottom_wall", "bottom");
  p.top_wall = wall_index_or(t, sim, "top_wall", "top");
  const auto which = [](const TableReader& r) {
    const std::string s = r.string_or("platens", "top");
    r.require(s == "top" || s == "both", "platens", "expected \"top\" or \"both\"");
    return s == "both";
  };
  if (t.has("consolidation")) {
    const TableReader c = t.table("consolidation");
    p.consolidate_both = which(c);
    p.servo_gain = c.number_or("gain", p.servo_gain);
    c.require(p.servo_gain > 0 && p.servo_gain <= 1, "gain", "must be in (0, 1]");
    p.servo_max_velocity = c.number_or("max_velocity", p.servo_max_velocity);
    c.require(p.servo_max_velocity > 0, "max_velocity", "must be positive [m/s]");
    p.tolerance = c.number_or("tolerance", p.tolerance);
    c.require(p.tolerance > 0, "tolerance", "must be positive");
    const std::int64_t m = c.integer_or("max_steps", std::int64_t(p.consolidation_max_steps));
    c.require(m > 0, "max_steps", "must be positive");
    p.consolidation_max_steps = std::uint64_t(m);
    const std::int64_t ci = c.integer_or("check_interval", std::int64_t(p.check_interval));
    c.require(ci > 0, "check_interval", "must be positive");
    p.check_interval = std::uint64_t(ci);
    if (c.has("ramp_from") || c.has("ramp_steps")) {
      p.ramp_from = c.number("ramp_from");
      c.require(p.ramp_from > 0, "ramp_from", "must be positive [Pa]");
      const std::int64_t rs = c.integer("ramp_steps");
      c.require(rs > 0 && std::uint64_t(rs) < p.consolidation_max_steps, "ramp_steps",
                "must be positive and below max_steps");
      p.ramp_steps = std::uint64_t(rs);
    }
    c.finish();
  }
  const TableReader s = t.table("shear");
  p.shear_both = which(s);
  if (s.has("axial_strain_rate") == s.has("inertial_number"))
    s.fail(s.has("axial_strain_rate") ? "inertial_number" : "",
           "give exactly one of axial_strain_rate [1/s] and inertial_number");
  p.axial_strain_rate = s.number_or("axial_strain_rate", 0.0);
  p.inertial_number = s.number_or("inertial_number", 0.0);
  s.require(p.axial_strain_rate > 0 || p.inertial_number > 0,
            s.has("axial_strain_rate") ? "axial_strain_rate" : "inertial_number",
            "must be positive");
  p.axial_strain = s.number_or("axial_strain", p.axial_strain);
  s.require(p.axial_strain > 0 && p.axial_strain < 0.5, "axial_strain", "must be in (0, 0.5)");
  const std::int64_t mi = s.integer_or("macro_interval", std::int64_t(p.macro_interval));
  s.require(mi > 0, "macro_interval", "must be positive (steps between macro.csv rows)");
  p.macro_interval = std::uint64_t(mi);
  if (s.has("dump_strains")) {
    p.dump_strains = s.numbers("dump_strains");
    for (std::size_t k = 0; k < p.dump_strains.size(); ++k)
      s.require(p.dump_strains[k] > 0 && (k == 0 || p.dump_strains[k] > p.dump_strains[k - 1]),
                "dump_strains", "expected increasing positive axial strains");
  }
  s.finish();
  t.finish();
  sc.triaxial = std::make_shared<Triaxial>(p, sc.membrane);
  sc.sim.add_step_hook(sc.triaxial);
}

}  // namespace

std::unique_ptr<Scene> load_scene(const std::string& path) {
  const TomlDocument doc(path);
  const TableReader top = doc.root();
  auto sc = std::make_unique<Scene>();
  sc->file = path;
  const fs::path dir = fs::path(path).parent_path();
  if (top.has("scene")) {
    const TableReader s = top.table("scene");
    sc->name = s.string_or("name", "");
    sc->description = s.string_or("description", "");
    s.finish();
  }
  if (sc->name.empty()) sc->name = fs::path(path).stem().string();
  Simulation& sim = sc->sim;

  read_materials(top, sim);
  read_contact(top, sim);
  read_particles(top, dir, sim);
  read_walls(top, sim);
  read_wedge(top, sim);
  read_platens(top, sim);
  read_membrane(top, *sc);
  read_triaxial(top, *sc);

  const TableReader s = top.table("simulation");
  if (sc->triaxial) {
    // The stages end the run; steps caps it (default: no cap beyond the stages' own).
    const std::int64_t steps = s.integer_or("steps", 0);
    s.require(steps >= 0, "steps", "must be >= 0 (0: until the triaxial stages end)");
    sc->steps = std::uint64_t(steps);
  } else {
    const std::int64_t steps = s.integer("steps");
    s.require(steps >= 0, "steps", "must be >= 0");
    sc->steps = std::uint64_t(steps);
  }
  if (s.has("dt") == s.has("dt_rayleigh_fraction"))
    s.fail(s.has("dt") ? "dt_rayleigh_fraction" : "",
           "give exactly one of dt [s] and dt_rayleigh_fraction");
  if (s.has("dt")) {
    sim.params.dt = s.number("dt");
    s.require(sim.params.dt > 0.0, "dt", "the time step must be positive");
  } else {
    sc->dt_rayleigh_fraction = s.number("dt_rayleigh_fraction");
    s.require(sc->dt_rayleigh_fraction > 0.0 && sc->dt_rayleigh_fraction <= 1.0,
              "dt_rayleigh_fraction", "must be in (0, 1]");
    sim.params.dt = sc->dt_rayleigh_fraction * sim.rayleigh_time_step();
  }
  double r_max = 0.0;
  for (std::size_t q = 0; q < sim.particles().size(); ++q)
    r_max = std::max(r_max, sim.particles().radius[q]);
  sim.params.skin = s.number_or("skin", 0.2 * r_max);
  s.require(sim.params.skin > 0.0, "skin", "must be positive");
  const std::int64_t reorder = s.integer_or("reorder_every", 1);
  s.require(reorder >= 0, "reorder_every", "must be >= 0");
  sim.params.reorder_every = int(reorder);
  sim.params.gravity = s.vec3_or("gravity", Vec3::Zero());
  sim.params.local_damping = s.number_or("local_damping", 0.0);
  s.require(sim.params.local_damping >= 0.0 && sim.params.local_damping < 1.0, "local_damping",
            "must be in [0, 1)");
  sim.params.global_damping = s.number_or("global_damping", 0.0);
  s.require(sim.params.global_damping >= 0.0, "global_damping", "must be >= 0");
  const bool rotation_given = s.has("accumulate_rotation");
  const bool rotation = s.boolean_or("accumulate_rotation", true);
  s.finish();

  if (top.has("stability")) {
    const TableReader t = top.table("stability");
    StabilityLimits& l = sc->stability;
    l.max_overlap_fraction = t.number_or("max_overlap_fraction", l.max_overlap_fraction);
    t.require(l.max_overlap_fraction > 0.0, "max_overlap_fraction", "must be positive");
    l.energy_growth = t.number_or("energy_growth", l.energy_growth);
    t.require(l.energy_growth > 1.0, "energy_growth", "must be > 1");
    l.domain_margin = t.number_or("domain_margin", l.domain_margin);
    t.require(l.domain_margin >= 0.0, "domain_margin", "must be >= 0");
    const std::int64_t ci = t.integer_or("check_interval", std::int64_t(l.check_interval));
    t.require(ci >= 0, "check_interval", "must be >= 0");
    l.check_interval = std::uint64_t(ci);
    t.finish();
  }
  if (top.has("output")) {
    const TableReader o = top.table("output");
    const std::int64_t ts = o.integer_or("timeseries_interval", 0);
    o.require(ts >= 0, "timeseries_interval", "must be >= 0");
    const std::int64_t di = o.integer_or("dump_interval", 0);
    o.require(di >= 0, "dump_interval", "must be >= 0");
    sc->output.timeseries_interval = std::uint64_t(ts);
    sc->output.dump_interval = std::uint64_t(di);
    sc->output.progress_seconds = o.number_or("progress_seconds", 5.0);
    o.require(sc->output.progress_seconds > 0.0, "progress_seconds", "must be positive");
    const std::int64_t ci = o.integer_or("checkpoint_interval", 0);
    o.require(ci >= 0, "checkpoint_interval", "must be >= 0");
    sc->output.checkpoint_interval = std::uint64_t(ci);
    sc->output.checkpoint_seconds = o.number_or("checkpoint_seconds", 300.0);
    o.require(sc->output.checkpoint_seconds >= 0.0, "checkpoint_seconds", "must be >= 0");
    o.finish();
  }
  // The accumulated rotation is read only by the dumps: integrated when the scene writes
  // them, unless [simulation].accumulate_rotation says otherwise (but never off with dumps).
  const bool dumps = sc->output.dump_interval > 0;
  if (rotation_given && !rotation && dumps)
    s.fail("accumulate_rotation",
           "must be true when the scene writes dumps ([output].dump_interval): they record it");
  sim.params.accumulate_rotation = rotation_given ? rotation : dumps;
  top.finish();
  return sc;
}

}  // namespace dem::scene
