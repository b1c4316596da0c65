#include "dem/membrane/membrane.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "dem/membrane/voronoi_areas.hpp"
#include "dem/state_io.hpp"

namespace dem::membrane {

std::vector<bool> select_membrane(const std::vector<double>& rho, const std::vector<double>& phi,
                                  const std::vector<double>& z, const std::vector<double>& r,
                                  const std::vector<bool>& has_outer_neighbour,
                                  double zone_thickness, const SelectionSector& sector) {
  const std::size_t n = rho.size();
  std::vector<bool> out(n, false);
  if (n == 0) return out;
  const double d = zone_thickness;
  // The outer envelope per patch of the surface, d high and about d wide (or the whole
  // circumference wide), with its neighbour patches, so that the zone follows a bulging or
  // necking specimen, and with patches one that is not quite round, smoothly. (An envelope
  // per height band over the whole circumference puts the zone's inner edge, in the full
  // cylinder, through the outer layer on the flatter sides: spheres there fall in and out of
  // the membrane as they move, and the membrane pumps energy into them; docs/validation.md,
  // "The full cylinder".)
  const double zmin = *std::min_element(z.begin(), z.end());
  double edge = 0.0;
  for (std::size_t q = 0; q < n; ++q) edge = std::max(edge, rho[q] + r[q]);
  const auto band = [&](double zz) { return static_cast<long>(std::floor((zz - zmin) / d)); };
  long nb = 0;
  for (std::size_t q = 0; q < n; ++q) nb = std::max(nb, band(z[q]) + 1);
  const long ns = sector.patch_envelope
                      ? std::max(1L, static_cast<long>(std::floor(sector.theta * edge / d)))
                      : 1;
  const auto slice = [&](double ph) {
    return std::clamp(static_cast<long>(std::floor(ph / sector.theta * double(ns))), 0L, ns - 1);
  };
  std::vector<double> env(std::size_t(nb * ns), 0.0);
  const auto at = [&](long b, long s) -> double& { return env[std::size_t(b * ns + s)]; };
  for (std::size_t q = 0; q < n; ++q) {
    double& e = at(band(z[q]), slice(phi[q]));
    e = std::max(e, rho[q] + r[q]);
  }
  for (std::size_t q = 0; q < n; ++q) {
    const long b = band(z[q]), s = slice(phi[q]);
    double e = 0.0;
    for (long db = -1; db <= 1; ++db) {
      if (b + db < 0 || b + db >= nb) continue;
      for (long ds = -1; ds <= 1; ++ds) {
        long t = s + ds;
        if (t < 0 || t >= ns) {
          if (!sector.periodic) continue;
          t = (t + ns) % ns;
        }
        e = std::max(e, at(b + db, t));
      }
    }
    out[q] = rho[q] + r[q] >= e - d && !has_outer_neighbour[q];
  }
  return out;
}

Membrane::Membrane(const MembraneParams& p) : p_(p) {
  if (!(p_.pressure > 0.0)) throw std::invalid_argument("membrane pressure must be positive");
  if (p_.sectors < 1) throw std::invalid_argument("membrane sectors must be >= 1");
}

namespace {
double wedge_angle(int sectors) {
  return 2.0 * std::numbers::pi / sectors;
}

// The angle of (x, y) about the axis, in [0, 2 pi).
double polar_angle(double x, double y) {
  const double phi = std::atan2(y, x);
  return phi < 0.0 ? phi + 2.0 * std::numbers::pi : phi;
}

// The cells on S': periodic along s, or, between rigid radial walls, clipped at s = 0 and
// s = width by solving the periodic strip of twice the width with the mirror images
// 2 width - s (their cells are the mirror images of the real ones).
VoronoiResult cells_on_strip(const std::vector<StripPoint>& pts, double width, double zb, double zt,
                             bool walls, bool with_cells) {
  if (!walls) return strip_voronoi_areas(pts, width, zb, zt, with_cells);
  std::vector<StripPoint> both(pts);
  for (const StripPoint& p : pts) both.push_back({2.0 * width - p.s, p.z});
  VoronoiResult v = strip_voronoi_areas(both, 2.0 * width, zb, zt, with_cells);
  v.area.resize(pts.size());
  if (with_cells) v.cells.resize(pts.size());
  v.total = 0.0;
  for (double a : v.area) v.total += a;
  v.coverage_error = std::abs(v.total - width * (zt - zb)) / (width * (zt - zb));
  return v;
}
}  // namespace

void Membrane::remap_after_rebuild(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const std::size_t nr = p.n_real;
  std::vector<std::pair<std::uint64_t, std::int32_t>> at(nr);
  for (std::size_t q = 0; q < nr; ++q) at[q] = {p.id[q], std::int32_t(q)};
  std::sort(at.begin(), at.end());
  auto index = [&](std::uint64_t id) {
    auto it = std::lower_bound(at.begin(), at.end(), std::make_pair(id, std::int32_t(-1)));
    return it != at.end() && it->first == id ? it->second : -1;
  };
  for (std::size_t m = 0; m < members_.size(); ++m) members_[m] = index(member_id_[m]);
  // Reference positions follow their spheres; a sphere that wrapped through the periodic
  // planes has its reference rotated with it, so the wrap is not counted as displacement.
  std::vector<double> rx(nr, 0.0), ry(nr, 0.0), rz(nr, 0.0);
  const GhostSource* gs = sim.ghost_source();
  for (std::size_t k = 0; k < ref_id_.size(); ++k) {
    const std::int32_t q = index(ref_id_[k]);
    if (q < 0) continue;
    Vec3 ref(ref_x_[k], ref_y_[k], ref_z_[k]);
    if (gs) {
      const Vec3 now(p.x[q], p.y[q], p.z[q]);
      Vec3 best = ref;
      for (const Mat3& r : gs->images().rotation)
        if ((r * ref - now).squaredNorm() < (best - now).squaredNorm()) best = r * ref;
      ref = best;
    }
    rx[q] = ref.x(), ry[q] = ref.y(), rz[q] = ref.z();
  }
  ref_x_.swap(rx), ref_y_.swap(ry), ref_z_.swap(rz);
  ref_id_.assign(p.id.begin(), p.id.begin() + nr);
  seen_rebuilds_ = sim.counters().rebuilds;
}

double Membrane::horizontal_stress(const Simulation& sim, const Mat3& sum) const {
  const double h = sim.walls[p_.top_wall].point.z() - sim.walls[p_.bottom_wall].point.z();
  const double volume = 0.5 * wedge_angle(p_.sectors) * radius_ * radius_ * h;
  if (!(volume > 0.0)) return 0.0;
  // The mean horizontal normal stress (sigma_xx + sigma_yy)/2 of the Love–Weber average:
  // in equilibrium it equals the boundary's moment, the membrane's p sum(rho A)/(R_c sum A),
  // i.e. p, whatever the split between radial and hoop stress inside the specimen, plus the
  // walls' (-wall_moment): a frictional platen holds back the radial expansion of an
  // unloaded specimen (+1.2 to +6.6% on radial_stress at rest, docs/validation.md, stop 20).
  // Sphere–wall contacts count too: rigid radial walls carry part of the horizontal stress
  // (platen contacts add nothing to xx and yy of wall_virial).
  return 0.5 * (sum(0, 0) + sum(1, 1)) / volume;
}

double Membrane::radial_stress(const Simulation& sim) const {
  return horizontal_stress(sim, sim.contact_virial() + sim.wall_virial());
}

double Membrane::carried_stress(const Simulation& sim) const {
  return horizontal_stress(sim, sim.contact_virial() + sim.wall_virial() + sim.wall_moment());
}

void Membrane::update(Simulation& sim, const std::string& trigger) {
  const ParticleStore& p = sim.particles();
  const std::size_t nr = p.n_real;
  MembraneUpdate u;
  u.step = sim.counters().step;
  u.trigger = trigger;
  u.carried_stress = radius_ > 0.0 ? carried_stress(sim) : 0.0;

  double r_max = 0.0, r_min = INFINITY;
  for (std::size_t q = 0; q < nr; ++q) {
    r_max = std::max(r_max, p.radius[q]);
    r_min = std::min(r_min, p.radius[q]);
  }
  const double d = p_.zone_thickness > 0.0 ? p_.zone_thickness : 2.0 * r_max;
  if (p_.displacement_limit <= 0.0) p_.displacement_limit = 0.1 * r_min;

  // Spheres with a contact whose normal points radially outwards (a neighbour further out).
  const double cos_out = std::cos(p_.outward_angle_deg * std::numbers::pi / 180.0);
  std::vector<bool> outer(nr, false);
  const PairList& pl = sim.pairs();
  auto radial_unit = [&](std::size_t q) {
    const double rho = std::hypot(p.x[q], p.y[q]);
    return rho > 0.0 ? Vec3(p.x[q] / rho, p.y[q] / rho, 0.0) : Vec3(0, 0, 0);
  };
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const std::int32_t i = pl.i[k], j = pl.j[k];
    const Vec3 lij = Vec3(p.x[j], p.y[j], p.z[j]) - Vec3(p.x[i], p.y[i], p.z[i]);
    const double dist = lij.norm();
    if (!(dist < p.radius[i] + p.radius[j])) continue;
    const Vec3 n = lij / dist;  // from i to j
    if (n.dot(radial_unit(i)) > cos_out) outer[i] = true;
    // j (or, for a ghost, its owner: the radial direction turns with the image).
    const std::size_t owner = std::size_t(j) < nr ? std::size_t(j) : p.ghost_owner[j - nr];
    if ((-n).dot(radial_unit(std::size_t(j))) > cos_out) outer[owner] = true;
  }
  std::vector<double> rho(nr), phi(nr), z(nr), r(nr);
  const SelectionSector sector{wedge_angle(p_.sectors), !p_.radial_walls, p_.patch_envelope};
  for (std::size_t q = 0; q < nr; ++q) {
    rho[q] = std::hypot(p.x[q], p.y[q]);
    phi[q] = std::fmod(polar_angle(p.x[q], p.y[q]), sector.theta);  // wedges wrap into it
    z[q] = p.z[q];
    r[q] = p.radius[q];
  }
  const std::vector<bool> in = select_membrane(rho, phi, z, r, outer, d, sector);
  members_.clear();
  double rsum = 0.0;
  for (std::size_t q = 0; q < nr; ++q)
    if (in[q]) {
      members_.push_back(std::int32_t(q));
      rsum += rho[q];
    }
  if (members_.empty()) throw std::runtime_error("membrane: no membrane sphere found");
  radius_ = rsum / double(members_.size());

  // Unroll onto S' and take the Voronoi cells (Fig. 3).
  const double theta = wedge_angle(p_.sectors);
  const double zb = sim.walls[p_.bottom_wall].point.z(), zt = sim.walls[p_.top_wall].point.z();
  const double width = theta * radius_;
  std::vector<StripPoint> pts;
  pts.reserve(members_.size());
  for (const std::int32_t q : members_) {
    pts.push_back(
        {std::fmod(radius_ * polar_angle(p.x[q], p.y[q]), width), std::clamp(p.z[q], zb, zt)});
  }
  const VoronoiResult v = cells_on_strip(pts, width, zb, zt, p_.radial_walls, false);
  area_ = v.area;
  member_id_.resize(members_.size());
  for (std::size_t m = 0; m < members_.size(); ++m) member_id_[m] = p.id[members_[m]];
  lateral_area_ = width * (zt - zb);

  ref_x_.assign(p.x.begin(), p.x.begin() + nr);
  ref_y_.assign(p.y.begin(), p.y.begin() + nr);
  ref_z_.assign(p.z.begin(), p.z.begin() + nr);
  ref_id_.assign(p.id.begin(), p.id.begin() + nr);
  seen_rebuilds_ = sim.counters().rebuilds;

  u.spheres = members_.size();
  u.radius = radius_;
  u.coverage_error = v.coverage_error;
  if (trigger == "start") u.carried_stress = carried_stress(sim);
  last_ = u;
  history_.push_back(u);
  ++updates_;
}

bool Membrane::displaced_beyond_limit(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const double limit = p_.displacement_limit;
  // |x - ref| <= |x - x0| + |x0 - ref|, x0 being the positions at the last neighbour
  // rebuild: the engine bounds max |x - x0| every step (its skin check), and max |x0 - ref|
  // changes only at a rebuild or an update. The exact (serial) pass over all spheres is
  // needed only when this bound reaches the limit; the answer is the same either way.
  const std::pair<std::uint64_t, std::uint64_t> key{seen_rebuilds_, updates_};
  if (offset_key_ != key) {
    double m = 0.0;
    for (std::size_t q = 0; q < p.n_real; ++q) {
      const double dx = p.x0[q] - ref_x_[q], dy = p.y0[q] - ref_y_[q], dz = p.z0[q] - ref_z_[q];
      m = std::max(m, dx * dx + dy * dy + dz * dz);
    }
    ref_offset_ = std::sqrt(m);
    offset_key_ = key;
  }
  const double bound = sim.displacement_bound_since_rebuild() + ref_offset_;
  if (bound < limit * (1.0 - 1e-9)) return false;
  double worst = 0.0;
  for (std::size_t q = 0; q < p.n_real; ++q) {
    const double dx = p.x[q] - ref_x_[q], dy = p.y[q] - ref_y_[q], dz = p.z[q] - ref_z_[q];
    worst = std::max(worst, dx * dx + dy * dy + dz * dz);
  }
  return worst > limit * limit;
}

void Membrane::add_forces(Simulation& sim) {
  if (updates_ == 0) {
    update(sim, "start");
  } else {
    if (sim.counters().rebuilds != seen_rebuilds_) remap_after_rebuild(sim);
    if (displaced_beyond_limit(sim)) {
      update(sim, "displacement");
    } else if (p_.check_interval > 0 && sim.counters().step % p_.check_interval == 0) {
      const double s = carried_stress(sim);
      if (std::abs(s - p_.pressure) > p_.stress_tolerance * p_.pressure) update(sim, "stress");
    }
  }
}

void Membrane::set_pressure(double pressure) {
  if (!(pressure > 0.0)) throw std::invalid_argument("membrane: pressure must be positive");
  p_.pressure = pressure;
}

double Membrane::total_force(const Simulation& sim) const {
  // What add_forces_shared applies (a sphere on the axis has no radial direction, no force).
  const ParticleStore& p = sim.particles();
  double total = 0.0;
  for (std::size_t m = 0; m < members_.size(); ++m) {
    const std::int32_t q = members_[m];
    if (p.x[q] != 0.0 || p.y[q] != 0.0) total += p_.pressure * area_[m];
  }
  return total;
}

void Membrane::add_forces_shared(Simulation& sim) {
  // Pressure times cell area, radially inwards through the centre (Fig. 3).
  ParticleStore& p = sim.particles();
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(members_.size());
#pragma omp for schedule(static) nowait
  for (std::ptrdiff_t m = 0; m < n; ++m) {
    const std::int32_t q = members_[m];
    const double rho = std::hypot(p.x[q], p.y[q]);
    if (!(rho > 0.0)) continue;
    const double f = p_.pressure * area_[m];
    p.fx[q] -= f * p.x[q] / rho;
    p.fy[q] -= f * p.y[q] / rho;
  }
}

namespace {
// theta/2 times the cell-area-weighted mean of (rho + out * r)^2 over the members.
double weighted_area(const ParticleStore& p, const std::vector<std::int32_t>& members,
                     const std::vector<double>& area, double theta, double out) {
  double sum = 0.0, weight = 0.0;
  for (std::size_t m = 0; m < members.size(); ++m) {
    const std::int32_t q = members[m];
    if (q < 0) continue;
    const double e = std::hypot(p.x[q], p.y[q]) + out * p.radius[q];
    sum += area[m] * e * e;
    weight += area[m];
  }
  return weight > 0.0 ? 0.5 * theta * sum / weight : 0.0;
}
}  // namespace

double Membrane::envelope_area(const Simulation& sim) const {
  return weighted_area(sim.particles(), members_, area_, wedge_angle(p_.sectors), 1.0);
}

double Membrane::surface_area(const Simulation& sim) const {
  return weighted_area(sim.particles(), members_, area_, wedge_angle(p_.sectors), 0.0);
}

std::vector<std::uint64_t> Membrane::member_ids(const Simulation&) const {
  return member_id_;
}

void Membrane::write_cells(const Simulation& sim, const std::string& path) const {
  const ParticleStore& p = sim.particles();
  const double theta = wedge_angle(p_.sectors), width = theta * radius_;
  const double zb = sim.walls[p_.bottom_wall].point.z(), zt = sim.walls[p_.top_wall].point.z();
  std::vector<StripPoint> pts;
  for (const std::int32_t q : members_) {
    pts.push_back(
        {std::fmod(radius_ * polar_angle(p.x[q], p.y[q]), width), std::clamp(p.z[q], zb, zt)});
  }
  if (pts.empty()) return;
  const VoronoiResult v = cells_on_strip(pts, width, zb, zt, p_.radial_walls, true);
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write");
  std::fprintf(f, "# step %llu, R_c %.10e m, width %.10e m, z %.10e .. %.10e m, pressure %.6e Pa\n",
               (unsigned long long)sim.counters().step, radius_, width, zb, zt, p_.pressure);
  std::fprintf(f, "id,s_m,z_m,area_m2,force_N,vertex,vertex_s_m,vertex_z_m\n");
  for (std::size_t m = 0; m < pts.size(); ++m)
    for (std::size_t k = 0; k < v.cells[m].size(); ++k)
      std::fprintf(f, "%llu,%.10e,%.10e,%.10e,%.10e,%zu,%.10e,%.10e\n",
                   (unsigned long long)p.id[members_[m]], pts[m].s, pts[m].z, v.area[m],
                   p_.pressure * v.area[m], k, v.cells[m][k].s, v.cells[m][k].z);
  std::fclose(f);
}

template <class A>
void serialize(A& ar, MembraneUpdate& u) {
  ar(u.step, u.spheres, u.radius, u.coverage_error, u.carried_stress, u.trigger);
}

template <class A>
void Membrane::state(A& ar) {
  ar(p_.pressure, members_, area_, member_id_, ref_x_, ref_y_, ref_z_, ref_id_);
  ar(seen_rebuilds_, updates_, lateral_area_, radius_, last_, history_);
}
DEM_STATE_FUNCTIONS(Membrane)

}  // namespace dem::membrane
