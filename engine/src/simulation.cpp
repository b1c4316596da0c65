#include "dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <numbers>
#include <stdexcept>

namespace dem {

void PairList::resize(std::size_t n) {
  drop_thread_halo();
  for (auto* a : {&i, &j}) a->resize(n);
  for (auto* a : {&sx, &sy, &sz, &fx, &fy, &fz, &tjx, &tjy, &tjz}) a->assign(n, 0.0);
}

void PairList::set_export(const std::vector<std::int32_t>& sources) {
  const std::size_t n = size();
  for (auto* a : {&fx, &fy, &fz, &tjx, &tjy, &tjz}) {
    a->reserve(n + sources.size());  // exactly: resize alone may double the capacity
    a->resize(n + sources.size(), 0.0);
  }
  export_source.assign(sources.begin(), sources.end());
  n_export = sources.size();
  std::vector<std::int32_t> slot(n, -1);
  for (std::size_t e = sources.size(); e-- > 0;) slot[sources[e]] = std::int32_t(e);
  j_gather.resize(j_index.size());
  for (std::size_t m = 0; m < j_index.size(); ++m) {
    const std::int32_t k = j_index[m];
    j_gather[m] = slot[k] >= 0 ? std::int32_t(n) + slot[k] : k;
  }
}

void PairList::drop_thread_halo() {
  const std::size_t n = size();
  for (auto* a : {&fx, &fy, &fz, &tjx, &tjy, &tjz}) a->resize(n);
  export_source.clear();
  j_gather.clear();
  j_read.clear();
  n_export = 0;
}

void WallContactList::resize(std::size_t n) {
  for (auto* a : {&particle, &wall}) a->resize(n);
  for (auto* a : {&sx, &sy, &sz, &fx, &fy, &fz, &tx, &ty, &tz}) a->assign(n, 0.0);
}

Simulation::Simulation() = default;
Simulation::~Simulation() = default;

std::size_t Simulation::add_particle(std::uint64_t id, const Vec3& pos, double radius,
                                     std::uint32_t material, const Vec3& vel, const Vec3& spin) {
  if (initialised_) throw std::logic_error("add_particle after initialise()");
  const std::size_t q = p_.n_real;
  p_.resize_real(q + 1);
  p_.x[q] = pos.x(), p_.y[q] = pos.y(), p_.z[q] = pos.z();
  p_.vx[q] = vel.x(), p_.vy[q] = vel.y(), p_.vz[q] = vel.z();
  p_.wx[q] = spin.x(), p_.wy[q] = spin.y(), p_.wz[q] = spin.z();
  p_.fx[q] = p_.fy[q] = p_.fz[q] = p_.tx[q] = p_.ty[q] = p_.tz[q] = 0.0;
  p_.rotx[q] = p_.roty[q] = p_.rotz[q] = 0.0;
  p_.x0[q] = pos.x(), p_.y0[q] = pos.y(), p_.z0[q] = pos.z();
  p_.radius[q] = radius;
  p_.material[q] = material;
  p_.id[q] = id;
  p_.flags[q] = 0;
  p_.inv_mass[q] = p_.inv_inertia[q] = 0.0;
  return q;
}

void Simulation::set_ghost_source(std::unique_ptr<GhostSource> src) {
  ghosts_ = std::move(src);
}
void Simulation::add_force_contributor(std::shared_ptr<ForceContributor> c) {
  contributors_.push_back(std::move(c));
}
void Simulation::add_step_hook(std::shared_ptr<StepHook> h) {
  hooks_.push_back(std::move(h));
}

void Simulation::force_features(const KernelFeatures& f) {
  features_ = f;
  features_forced_ = true;
  if (initialised_) choose_kernel();
}

void Simulation::compute_masses() {
  for (std::size_t q = 0; q < p_.n_real; ++q) {
    const Material& m = materials[p_.material[q]];
    const double r = p_.radius[q];
    const double mass = m.scaled_density() * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    p_.inv_mass[q] = mass > 0.0 ? 1.0 / mass : 0.0;
    p_.inv_inertia[q] = mass > 0.0 ? 1.0 / (0.4 * mass * r * r) : 0.0;
  }
}

void Simulation::scale_radii(double factor) {
  if (!(factor > 0.0)) throw std::invalid_argument("scale_radii: factor must be positive");
  for (std::size_t q = 0; q < p_.n_real; ++q) p_.radius[q] *= factor;
  if (initialised_) compute_masses();
  rebuild_requested_ = true;
}

void Simulation::initialise() {
  if (initialised_) return;
  if (!(params.dt > 0.0)) throw std::invalid_argument("time step must be positive");
  if (!(params.skin >= 0.0)) throw std::invalid_argument("skin must be >= 0");
  materials.finalize();
  for (std::size_t q = 0; q < p_.n_real; ++q)
    if (p_.material[q] >= materials.size())
      throw std::invalid_argument("particle with an unknown material index");
  for (auto& w : walls) {
    w.normalise();
    if (w.material >= materials.size())
      throw std::invalid_argument("wall '" + w.name + "' has an unknown material");
  }
  compute_masses();
  coef_.resize(materials.pairs().size());
  for (std::size_t k = 0; k < coef_.size(); ++k) {
    const PairCoefficients& c = materials.pairs()[k];
    coef_[k] = ContactCoef{c.kn, c.kt, c.cn, c.ct, c.friction};
  }
  coef_table_.nmat = static_cast<std::uint32_t>(materials.size());
  for (auto* v :
       {&coef_table_.kn, &coef_table_.kt, &coef_table_.cn, &coef_table_.ct, &coef_table_.mu})
    v->clear();
  for (const ContactCoef& c : coef_) {
    coef_table_.kn.push_back(c.kn);
    coef_table_.kt.push_back(c.kt);
    coef_table_.cn.push_back(c.cn);
    coef_table_.ct.push_back(c.ct);
    coef_table_.mu.push_back(c.mu);
  }
  if (!features_forced_) {
    features_.friction = materials.any_friction();
    features_.damping = materials.any_damping();
    // Without friction no torque arises, so spins cannot change: skip rotation.
    features_.rotation = features_.friction;
  }
  choose_kernel();
  rebuild();
  compute_forces();
  initialised_ = true;
}

double Simulation::rayleigh_time_step() const {
  double dt = INFINITY;
  for (std::size_t q = 0; q < p_.n_real; ++q) {
    const Material& m = materials[p_.material[q]];
    if (m.rigid() || !(m.shear_modulus > 0.0)) continue;
    const double t = std::numbers::pi * p_.radius[q] *
                     std::sqrt(m.scaled_density() / m.shear_modulus) /
                     (0.1631 * m.poisson_ratio + 0.8766);
    dt = std::min(dt, t);
  }
  return dt;
}

double Simulation::hertz_contact_duration(double v) const {
  if (p_.n_real == 0 || !(v > 0.0)) return INFINITY;
  std::size_t qmin = 0;
  for (std::size_t q = 1; q < p_.n_real; ++q)
    if (p_.radius[q] < p_.radius[qmin]) qmin = q;
  const Material& m = materials[p_.material[qmin]];
  // E* of two spheres of this material (as MaterialTable::finalize computes it).
  const double e_star = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
  const double r = p_.radius[qmin];
  const double mass = m.scaled_density() * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double m_star = 0.5 * mass, r_star = 0.5 * r;
  return 2.87 * std::pow(m_star * m_star / (r_star * e_star * e_star * v), 0.2);
}

void Simulation::mark_phase(Phase ph) {
#pragma omp master
  {
    const auto now = PhaseTimers::clock::now();
    timers_.add(ph, std::chrono::duration<double>(now - mark_).count());
    mark_ = now;
  }
}

int Simulation::team_size() const {
  const std::size_t per = std::size_t(std::max(1, params.min_particles_per_thread));
  const int want = int(std::max<std::size_t>(1, p_.n_real / per));
  return std::min(want, omp_get_max_threads());
}

double Simulation::largest(Stat s) const {
  double m = 0.0;
  for (std::size_t t = 0; t < thread_max_.size(); t += kPad) m = std::max(m, thread_max_[t + s]);
  return m;
}

void Simulation::sync() {
#pragma omp barrier
  mark_phase(Phase::Wait);
}

void Simulation::forces_in_region() {
  // The pair and wall loops write per contact and read only kinematics: no barrier between
  // them. The wall totals and the gather read every thread's contacts: one barrier before.
  // Each thread's time in the loops, its wait at the barrier left out, for split_spheres.
  const bool timed = halo_team_ > 1 && params.balance_threads;
  // From the region's start on the master, so that a thread that starts late counts it.
  const double t0 = region_start_;
  if (!pairs_done_) pair_forces();  // the fused step computed them
  export_forces();
  mark_phase(Phase::Contact);
  if (!walls.empty()) {
    wall_forces();
    mark_phase(Phase::Walls);
  }
  const double t1 = timed ? omp_get_wtime() : 0.0;
  sync();
  if (!walls.empty() && results_read_) {
    wall_totals();  // one thread per wall, no barrier: only the step hooks read the totals
    mark_phase(Phase::Walls);
  }
  gather_forces();  // marks the periodic force return; no barrier
  mark_phase(Phase::Gather);
  if (timed) {
    thread_busy_[std::size_t(omp_get_thread_num()) * kPad] += t1 - t0;
#pragma omp master
    ++busy_steps_;
  }
}

void Simulation::ensure_thread_halo() {
  if (halo_team_ != team_size()) build_thread_halo();
  const std::size_t slots = std::size_t(team_size()) * kPad;
  if (thread_max_.size() != slots) thread_max_.assign(slots, 0.0);
}

void Simulation::run_phase(Phase ph) {
  ensure_thread_halo();
#pragma omp parallel num_threads(team_size())
  {
    switch (ph) {
      case Phase::Contact:
        refresh_halo();
#pragma omp barrier
        pair_forces();
        export_forces();
        break;
      case Phase::Walls:
        wall_forces();
        break;
      case Phase::Gather:
        gather_forces();
        break;
      case Phase::Integrate:
        half_kick();
        break;
      default:
        break;
    }
  }
}

void Simulation::compute_forces() {
  ensure_thread_halo();
  mark_ = PhaseTimers::clock::now();
  region_start_ = omp_get_wtime();
#pragma omp parallel num_threads(team_size())
  {
    refresh_halo();  // the kinematics may have changed since the last step
#pragma omp barrier
    forces_in_region();
  }
  for (auto& c : contributors_) {
    ScopedPhase sp(timers_, c->phase());
    c->add_forces(*this);
#pragma omp parallel num_threads(team_size())
    c->add_forces_shared(*this);
  }
}

void Simulation::step() {
  advance(true);
}

void Simulation::advance(bool close, bool may_fuse) {
  if (!initialised_) initialise();
  ensure_thread_halo();
  // The fused step: one thread, nothing between the drift and the forces that needs every
  // sphere moved first (ghosts, a halo, force contributors), and no rebuild possible.
  pairs_done_ = may_fuse && params.fused_block > 0 && team_size() == 1 && p_.n_ghost == 0 &&
                contributors_.empty() && fusion_safe();
  std::fill(thread_max_.begin(), thread_max_.end(), 0.0);
  mark_ = PhaseTimers::clock::now();
#pragma omp parallel num_threads(team_size())
  {
    if (pairs_done_) {
      fused_step_pass();
      mark_phase(Phase::Fused);
    } else {
      // Each thread moves its share of the spheres and then their ghosts, with no barrier
      // in between; the closing barrier of this region is the one the pair loop needs. (A
      // rebuild below lists and refreshes the ghosts anew.)
      kick_drift();  // with the step before's closing half kick when it was deferred
      mark_phase(Phase::Integrate);
      if (p_.n_ghost > 0) {
        refresh_ghosts();
        mark_phase(Phase::Periodic);
      }
      // After the ghosts: a halo slot may copy a ghost. (A rebuild below makes a new halo.)
      refresh_halo();
      mark_phase(Phase::Contact);
    }
  }
  mark_phase(Phase::Wait);  // the closing barrier
  kick_pending_ = false;
  fused_steps_ += pairs_done_;
  for (auto& w : walls) {
    w.point += params.dt * w.velocity;
    w.moved_since_build += params.dt * w.velocity.norm();
  }
  // The skin check. While the kicks do not measure the displacements (bound_displacement),
  // the largest one is bounded by the last bound plus this drift's dt |v|max (and a margin
  // for the rounding); once that bound could call for a rebuild, the displacements are
  // measured, and from then on by every kick until the rebuild. A rebuild comes due exactly
  // when the measured value calls for it, as with the measurement every step.
  if (displacement_measured_) {
    max_disp2_ = largest(kDisp2);
  } else {
    const double d =
        (std::sqrt(max_disp2_) + params.dt * std::sqrt(largest(kSpeed2))) * (1.0 + 1e-12) +
        displacement_margin_;
    max_disp2_ = d * d;
    if (!std::isfinite(d) || need_rebuild(max_disp2_)) {
      max_disp2_ = measure_displacement2();
      displacement_measured_ = true;
    } else {
      ++bounded_steps_;
    }
  }
  const bool rebuilt = need_rebuild(max_disp2_);
  if (rebuilt && pairs_done_) {
    pairs_done_ = false;
    throw std::logic_error("fused step: a rebuild came due that fusion_safe() ruled out");
  }
  if (rebuilt) {
    ScopedPhase sp(timers_, Phase::Neighbour);
    rebuild();
  } else if (split_due()) {
    ScopedPhase sp(timers_, Phase::Neighbour);
    build_thread_halo();  // a new split of the spheres, and the halo and schedule for it
  }
  // One parallel region for the forces, the force contributors (run by the master thread
  // while the others wait: they are serial code) and the closing half kick.
  std::exception_ptr failure;
  mark_ = PhaseTimers::clock::now();
  region_start_ = omp_get_wtime();
#pragma omp parallel num_threads(team_size())
  {
    // The gather and the half kick work on the same share of the spheres: no barrier between
    // them unless force contributors run in between.
    forces_in_region();
    if (!contributors_.empty()) {
      sync();
#pragma omp master
      {
        try {
          for (auto& c : contributors_) {
            ScopedPhase sp(timers_, c->phase());
            c->add_forces(*this);
          }
        } catch (...) {
          failure = std::current_exception();  // rethrown outside the parallel region
        }
        mark_ = PhaseTimers::clock::now();
      }
#pragma omp barrier
      if (!failure) {
        for (auto& c : contributors_) {
          c->add_forces_shared(*this);
          mark_phase(c->phase());
          sync();
        }
      }
    }
    if (!failure && close) {
      half_kick();
      mark_phase(Phase::Integrate);
    }
  }
  mark_phase(Phase::Wait);  // the closing barrier
  pairs_done_ = false;
  if (failure) std::rethrow_exception(failure);
  kick_pending_ = !close;
  ++counters_.step;
  counters_.time += params.dt;
  if (!hooks_.empty()) {
    ScopedPhase sp(timers_, Phase::Control);
    for (auto& h : hooks_) h->after_step(*this);
  }
}

void Simulation::run(std::uint64_t steps) {
  // Without step hooks nothing looks at the state between these steps, so each step's
  // closing half kick is deferred into the next step's opening kick and drift (one pass over
  // the sphere arrays fewer per step; the same bits), and only the last one is done in place.
  // Nor does anything read the pair forces but the step's own gather, unless a force
  // contributor does (the membrane's radial stress: contact_virial), or the walls' totals:
  // the pair loop stores only the forces the gather reads, and the walls' totals are summed
  // only in the last step (results_read_).
  const bool defer = hooks_.empty();
  const bool keep = !defer || !contributors_.empty();
  struct Restore {  // the steps after run store every result, also after a step threw
    bool& flag;
    ~Restore() { flag = true; }
  } restore{results_read_};
  // From its second step on (the maxima of fusion_safe are this call's), a step may be fused.
  for (std::uint64_t s = 0; s < steps; ++s) {
    results_read_ = keep || s + 1 == steps;
    advance(!defer || s + 1 == steps, defer && s > 0);
  }
}

double Simulation::particle_weight(std::size_t q) const {
  return (p_.flags[q] & kOnAxis) && ghosts_ ? 1.0 / ghosts_->images().n : 1.0;
}

double Simulation::pair_weight(std::size_t k) const {
  const std::int32_t i = pairs_.i[k], j = pairs_.j[k];
  if (!ghosts_) return 1.0;
  const int n = ghosts_->images().n;
  if ((p_.flags[i] & kOnAxis) || (p_.flags[j] & kOnAxis)) return 1.0 / n;
  if (std::size_t(j) < p_.n_real) return 1.0;
  const std::size_t g = j - p_.n_real;
  return p_.ghost_owner[g] == i && 2 * p_.ghost_image[g] == n ? 0.5 : 1.0;
}

double Simulation::kinetic_energy_translational() const {
  double e = 0.0;
  for (std::size_t q = 0; q < p_.n_real; ++q) {
    if (p_.inv_mass[q] <= 0.0) continue;
    e += particle_weight(q) * 0.5 / p_.inv_mass[q] *
         (p_.vx[q] * p_.vx[q] + p_.vy[q] * p_.vy[q] + p_.vz[q] * p_.vz[q]);
  }
  return e;
}

double Simulation::kinetic_energy_rotational() const {
  double e = 0.0;
  for (std::size_t q = 0; q < p_.n_real; ++q) {
    if (p_.inv_inertia[q] <= 0.0) continue;
    e += particle_weight(q) * 0.5 / p_.inv_inertia[q] *
         (p_.wx[q] * p_.wx[q] + p_.wy[q] * p_.wy[q] + p_.wz[q] * p_.wz[q]);
  }
  return e;
}

double Simulation::elastic_energy() const {
  const std::uint32_t nm = static_cast<std::uint32_t>(materials.size());
  double e = 0.0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::int32_t i = pairs_.i[k], j = pairs_.j[k];
    const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], dz = p_.z[i] - p_.z[j];
    const double ri = p_.radius[i], rj = p_.radius[j];
    const double delta = ri + rj - std::sqrt(dx * dx + dy * dy + dz * dz);
    e += pair_weight(k) * contact_elastic_energy(delta, ri * rj / (ri + rj),
                                                 coef_[p_.material[i] * nm + p_.material[j]],
                                                 pairs_.sx[k], pairs_.sy[k], pairs_.sz[k]);
  }
  const WallContactList& wc = wall_contacts_;
  for (std::size_t c = 0; c < wc.size(); ++c) {
    if (wc.fx[c] == 0.0 && wc.fy[c] == 0.0 && wc.fz[c] == 0.0) continue;
    const std::int32_t i = wc.particle[c];
    const PlanarWall& w = walls[wc.wall[c]];
    const double dist = (Vec3(p_.x[i], p_.y[i], p_.z[i]) - w.point).dot(w.normal);
    e += particle_weight(i) * contact_elastic_energy(p_.radius[i] - dist, p_.radius[i],
                                                     coef_[p_.material[i] * nm + w.material],
                                                     wc.sx[c], wc.sy[c], wc.sz[c]);
  }
  return e;
}

double Simulation::contact_count() const {
  double n = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::int32_t i = pairs_.i[k], j = pairs_.j[k];
    const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], dz = p_.z[i] - p_.z[j];
    const double rs = p_.radius[i] + p_.radius[j];
    if (dx * dx + dy * dy + dz * dz < rs * rs) n += pair_weight(k);
  }
  return n;
}

Mat3 Simulation::contact_virial() const {
  Mat3 s = Mat3::Zero();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::int32_t i = pairs_.i[k], j = pairs_.j[k];
    const Vec3 l(p_.x[i] - p_.x[j], p_.y[i] - p_.y[j], p_.z[i] - p_.z[j]);
    const double rs = p_.radius[i] + p_.radius[j];
    if (l.squaredNorm() >= rs * rs) continue;
    s += pair_weight(k) * Vec3(pairs_.fx[k], pairs_.fy[k], pairs_.fz[k]) * l.transpose();
  }
  return s;
}

Mat3 Simulation::wall_force_sum(bool about_origin) const {
  Mat3 s = Mat3::Zero();
  const WallContactList& wc = wall_contacts_;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const PlanarWall& wl = walls[w];
    for (std::int32_t c = wc.wall_begin[w]; c < wc.wall_begin[w + 1]; ++c) {
      const std::int32_t i = wc.particle[c];
      const Vec3 x(p_.x[i], p_.y[i], p_.z[i]);
      const double dist = (x - wl.point).dot(wl.normal);
      if (!(dist < p_.radius[i])) continue;
      // The branch from the contact point to the centre, or the contact point itself.
      const Vec3 arm = about_origin ? Vec3(x - dist * wl.normal) : Vec3(dist * wl.normal);
      s += particle_weight(std::size_t(i)) * Vec3(wc.fx[c], wc.fy[c], wc.fz[c]) * arm.transpose();
    }
  }
  return s;
}

Mat3 Simulation::wall_virial() const {
  return wall_force_sum(false);
}

Mat3 Simulation::wall_moment() const {
  return wall_force_sum(true);
}

double Simulation::wall_normal_stiffness(std::size_t wall) const {
  const WallContactList& wc = wall_contacts_;
  const PlanarWall& w = walls[wall];
  double k = 0.0;
  for (std::int32_t c = wc.wall_begin[wall]; c < wc.wall_begin[wall + 1]; ++c) {
    const std::int32_t i = wc.particle[c];
    const double dist = (Vec3(p_.x[i], p_.y[i], p_.z[i]) - w.point).dot(w.normal);
    const double delta = p_.radius[i] - dist;
    if (delta <= 0.0) continue;
    const double e_star = materials.pair(p_.material[i], w.material).e_star;
    k += 2.0 * e_star * std::sqrt(p_.radius[i] * delta);
  }
  return k;
}

double Simulation::wall_enclosed_volume() const {
  // Six walls whose normals are +-x, +-y, +-z: the box between them.
  double lo[3] = {NAN, NAN, NAN}, hi[3] = {NAN, NAN, NAN};
  int found = 0;
  for (const auto& w : walls) {
    for (int d = 0; d < 3; ++d) {
      Vec3 e = Vec3::Zero();
      e[d] = 1.0;
      if (w.normal.isApprox(e, 1e-12) && std::isnan(lo[d])) lo[d] = w.point[d], ++found;
      if (w.normal.isApprox(-e, 1e-12) && std::isnan(hi[d])) hi[d] = w.point[d], ++found;
    }
  }
  if (found != 6) return 0.0;
  double v = 1.0;
  for (int d = 0; d < 3; ++d) v *= std::max(0.0, hi[d] - lo[d]);
  return v;
}

std::size_t Simulation::index_of_id(std::uint64_t id) const {
  for (std::size_t q = 0; q < p_.n_real; ++q)
    if (p_.id[q] == id) return q;
  throw std::out_of_range("no particle with id " + std::to_string(id));
}

}  // namespace dem
