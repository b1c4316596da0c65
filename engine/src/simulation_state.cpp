// Simulation::save_state / load_state: the engine's part of a checkpoint (state_io.hpp).
// The list below is everything a step reads that an earlier step wrote; a restart from it
// continues bit for bit (tests/cli/test_restart.sh compares the dumps byte for byte).
#include <stdexcept>
#include <string>

#include "dem/simulation.hpp"
#include "dem/state_io.hpp"

namespace dem {

namespace {

template <class A>
void particle_state(A& ar, ParticleStore& p) {
  ar(p.n_real, p.n_ghost);
  ar(p.x, p.y, p.z, p.vx, p.vy, p.vz, p.wx, p.wy, p.wz, p.fx, p.fy, p.fz, p.tx, p.ty, p.tz);
  ar(p.radius, p.inv_mass, p.inv_inertia, p.material, p.id, p.flags);
  ar(p.rotx, p.roty, p.rotz, p.x0, p.y0, p.z0, p.ghost_owner, p.ghost_image);
}

template <class A>
void pair_state(A& ar, PairList& l) {
  // The j-torques and the j-side index are not state: the split of the spheres among the
  // threads decides which pairs they hold (Simulation::build_j_side), and they are made again.
  ar(l.i, l.j, l.sx, l.sy, l.sz, l.fx, l.fy, l.fz);
  ar(l.i_begin);
}

template <class A>
void wall_contact_state(A& ar, WallContactList& l) {
  ar(l.particle, l.wall, l.sx, l.sy, l.sz, l.fx, l.fy, l.fz, l.tx, l.ty, l.tz);
  ar(l.wall_begin, l.p_begin, l.p_index);
}

template <class A>
void wall_state(A& ar, PlanarWall& w) {
  ar(w.point, w.normal, w.velocity, w.u_axis, w.v_axis);
  ar(w.u_min, w.u_max, w.v_min, w.v_max, w.force, w.torque, w.contacts, w.moved_since_build);
}

[[noreturn]] void mismatch(const std::string& what, std::size_t here, std::size_t there) {
  throw std::runtime_error("checkpoint does not match the scene: " + what + " " +
                           std::to_string(there) + " in the checkpoint, " + std::to_string(here) +
                           " in the scene");
}

// The names of the parts, in order, so that a checkpoint of another scene is refused.
template <class Parts>
std::string part_names(const Parts& parts) {
  std::string s;
  for (const auto& c : parts) s += std::string(c->state_name()) + ";";
  return s;
}

// Adds the bytes of every array that `state` would visit (a sizing archive).
struct ByteCounter {
  std::size_t bytes = 0;
  template <class T, class Alloc>
  void add(const std::vector<T, Alloc>& v) {
    bytes += v.capacity() * sizeof(T);
  }
  template <class... T>
  void operator()(const T&... v) {
    (add_any(v), ...);
  }
  template <class T>
  void add_any(const T& v) {
    if constexpr (requires { v.capacity(); }) add(v);
  }
};

}  // namespace

std::size_t Simulation::memory_bytes() const {
  ByteCounter c;
  auto& self = const_cast<Simulation&>(*this);  // the state functions only read here
  particle_state(c, self.p_);
  pair_state(c, self.pairs_);
  wall_contact_state(c, self.wall_contacts_);
  c(ghost_begin_);
  c(pairs_.tjx, pairs_.tjy, pairs_.tjz, pairs_.j_begin, pairs_.j_index);
  c(p_.halo_source);
  c(pairs_.j_read);
  c(pairs_.j_gather);
  c(pairs_.export_source);
  return c.bytes;
}

template <class A>
void Simulation::core_state(A& ar) {
  particle_state(ar, p_);
  pair_state(ar, pairs_);
  wall_contact_state(ar, wall_contacts_);
  for (PlanarWall& w : walls) wall_state(ar, w);
  ar(params.dt, params.skin, params.gravity, params.local_damping, params.global_damping);
  ar(counters_.step, counters_.time, counters_.rebuilds, counters_.last_rebuild_step);
  ar(rebuild_requested_, max_disp2_, displacement_measured_, displacement_margin_, ghost_begin_);
}

void Simulation::save_state(cereal::BinaryOutputArchive& ar) const {
  if (!initialised_) throw std::logic_error("save_state before initialise()");
  ar(std::uint64_t(p_.n_real), std::uint64_t(walls.size()), part_names(contributors_),
     part_names(hooks_));
  // The thread halo is not state: it is left out, so that checkpoints do not depend on the
  // thread count, and made again.
  auto* self = const_cast<Simulation*>(this);  // core_state only reads when saving
  self->p_.drop_halo();
  self->pairs_.drop_thread_halo();
  self->core_state(ar);
  ar(params.accumulate_rotation);
  self->build_thread_halo();
  for (const auto& c : contributors_) c->save_state(ar);
  for (const auto& h : hooks_) h->save_state(ar);
}

void Simulation::load_state(cereal::BinaryInputArchive& ar) {
  if (!initialised_) throw std::logic_error("load_state before initialise()");
  std::uint64_t n = 0, nw = 0;
  std::string contributors, hooks;
  ar(n, nw, contributors, hooks);
  if (n != p_.n_real) mismatch("particles:", p_.n_real, n);
  if (nw != walls.size()) mismatch("walls:", walls.size(), nw);
  if (contributors != part_names(contributors_))
    throw std::runtime_error("checkpoint does not match the scene: force contributors '" +
                             contributors + "' in the checkpoint, '" + part_names(contributors_) +
                             "' in the scene");
  if (hooks != part_names(hooks_))
    throw std::runtime_error("checkpoint does not match the scene: step hooks '" + hooks +
                             "' in the checkpoint, '" + part_names(hooks_) + "' in the scene");
  core_state(ar);
  bool rotation = true;
  ar(rotation);
  if (!rotation && params.accumulate_rotation)
    throw std::runtime_error(
        "checkpoint does not match the scene: the rotation was not accumulated up to step " +
        std::to_string(counters_.step) +
        " (a scene without dumps), and this scene's dumps record it ([output].dump_interval)");
  choose_pair_loop();
  measure_fusion_bounds();
  build_thread_halo();
  for (auto& c : contributors_) c->load_state(ar);
  for (auto& h : hooks_) h->load_state(ar);
}

}  // namespace dem
