#include "dem/particles.hpp"

#include <cassert>

namespace dem {

namespace {
template <class A>
void permute_array(A& a, const std::vector<std::int32_t>& perm, std::size_t n) {
  A out(a.size());
  for (std::size_t k = 0; k < n; ++k) out[k] = a[perm[k]];
  for (std::size_t k = n; k < a.size(); ++k) out[k] = a[k];
  a.swap(out);
}

template <class F>
void for_each_full_array(ParticleStore& p, F&& f) {
  f(p.x), f(p.y), f(p.z), f(p.vx), f(p.vy), f(p.vz), f(p.wx), f(p.wy), f(p.wz);
  f(p.fx), f(p.fy), f(p.fz), f(p.tx), f(p.ty), f(p.tz);
  f(p.radius), f(p.inv_mass), f(p.inv_inertia), f(p.material), f(p.id), f(p.flags);
}
template <class F>
void for_each_real_array(ParticleStore& p, F&& f) {
  f(p.rotx), f(p.roty), f(p.rotz), f(p.x0), f(p.y0), f(p.z0);
}
}  // namespace

void ParticleStore::resize_real(std::size_t n) {
  n_real = n;
  n_ghost = 0;
  n_halo = 0;
  halo_source.clear();
  for_each_full_array(*this, [n](auto& a) { a.resize(n); });
  for_each_real_array(*this, [n](auto& a) { a.resize(n); });
  ghost_owner.clear();
  ghost_image.clear();
}

void ParticleStore::resize_ghosts(std::size_t ng) {
  n_ghost = ng;
  n_halo = 0;
  halo_source.clear();
  const std::size_t t = n_real + ng;
  for_each_full_array(*this, [t](auto& a) { a.resize(t); });
  ghost_owner.resize(ng);
  ghost_image.resize(ng);
}

void ParticleStore::keep_ghosts(const std::vector<char>& keep) {
  assert(keep.size() == n_ghost);
  std::size_t to = 0;
  for (std::size_t g = 0; g < n_ghost; ++g) {
    if (!keep[g]) continue;
    if (to != g) {
      for_each_full_array(*this, [&](auto& a) { a[n_real + to] = a[n_real + g]; });
      ghost_owner[to] = ghost_owner[g];
      ghost_image[to] = ghost_image[g];
    }
    ++to;
  }
  resize_ghosts(to);
}

void ParticleStore::permute(const std::vector<std::int32_t>& perm) {
  assert(perm.size() == n_real);
  drop_halo();
  for_each_full_array(*this, [&](auto& a) { permute_array(a, perm, n_real); });
  for_each_real_array(*this, [&](auto& a) { permute_array(a, perm, n_real); });
}

void ParticleStore::set_halo(const std::vector<std::int32_t>& sources) {
  drop_halo();
  const std::size_t t = total(), nh = sources.size();
  for_each_full_array(*this, [&](auto& a) {
    a.reserve(t + nh);  // exactly: resize alone may double the capacity
    a.resize(t + nh);
    for (std::size_t h = 0; h < nh; ++h) a[t + h] = a[sources[h]];
  });
  halo_source.assign(sources.begin(), sources.end());
  n_halo = nh;
}

void ParticleStore::drop_halo() {
  if (n_halo == 0) return;
  const std::size_t t = total();
  for_each_full_array(*this, [t](auto& a) { a.resize(t); });
  halo_source.clear();
  n_halo = 0;
}

}  // namespace dem
