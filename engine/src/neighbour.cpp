// Neighbour rebuild: wrap through the periodic images, reorder along a space-filling curve,
// ghosts, cell-linked lists, the Verlet pair list, and the history merge by stable key.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "dem/partition.hpp"
#include "dem/simulation.hpp"

namespace dem {

namespace {

struct OldContact {
  ContactKey key;
  double sx, sy, sz;
};

struct CellGrid {
  double lo[3], h;
  int dim[3];
  std::vector<std::int32_t> start;  // size ncell + 1
  std::vector<std::int32_t> items;  // particle indices, by cell then index

  int coord(double v, int d) const {
    int c = static_cast<int>(std::floor((v - lo[d]) / h));
    return std::clamp(c, 0, dim[d] - 1);
  }
  std::size_t cells() const { return std::size_t(dim[0]) * dim[1] * dim[2]; }
};

// Cells of side >= the largest interaction distance; capped so that a stray particle far
// away cannot make the grid huge.
CellGrid make_grid(const ParticleStore& p, double cutoff, std::size_t count) {
  CellGrid g{};
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t q = 0; q < count; ++q) {
    const double c[3] = {p.x[q], p.y[q], p.z[q]};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
  }
  if (count == 0)
    for (int d = 0; d < 3; ++d) lo[d] = hi[d] = 0.0;
  g.h = cutoff > 0.0 ? cutoff : 1.0;
  const double max_cells = 8.0 * double(count) + 1000.0;
  for (;;) {
    double total = 1.0;
    for (int d = 0; d < 3; ++d) {
      g.dim[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / g.h)) + 1);
      total *= g.dim[d];
    }
    if (total <= max_cells) break;
    g.h *= 1.25;
  }
  for (int d = 0; d < 3; ++d) g.lo[d] = lo[d];
  const std::size_t nc = g.cells();
  std::vector<std::int32_t> cell_of(count);
  g.start.assign(nc + 1, 0);
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t c =
        (std::size_t(g.coord(p.z[q], 2)) * g.dim[1] + g.coord(p.y[q], 1)) * g.dim[0] +
        g.coord(p.x[q], 0);
    cell_of[q] = static_cast<std::int32_t>(c);
    ++g.start[c + 1];
  }
  for (std::size_t c = 0; c < nc; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(count);
  std::vector<std::int32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t q = 0; q < count; ++q) g.items[fill[cell_of[q]]++] = std::int32_t(q);
  return g;
}

// Interleaves the low 10 bits of three integers (Morton / Z-order).
std::uint32_t spread10(std::uint32_t v) {
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

}  // namespace

bool Simulation::key_first(std::int32_t i, std::int32_t j) const {
  const bool axis_i = p_.flags[i] & kOnAxis, axis_j = p_.flags[j] & kOnAxis;
  if (axis_i != axis_j) return axis_i;
  return p_.id[i] < p_.id[j];
}

// A pair whose second sphere must not feel the reaction:
// - a sphere and its own image half way round (2k = n): the one contact of the full
//   cylinder is already counted on the i side;
// - a sphere on the axis and an image of a neighbour: the neighbour feels the axis sphere
//   once, through the pair with its real self.
bool Simulation::j_feels(std::int32_t i, std::int32_t j) const {
  const std::size_t nr = p_.n_real;
  if (std::size_t(j) < nr) return true;
  if (p_.flags[i] & kOnAxis) return false;
  const std::int32_t k = p_.ghost_image[j - nr];
  return !(p_.ghost_owner[j - nr] == i && 2 * k == ghosts_->images().n);
}

void Simulation::build_j_side(const std::vector<std::int32_t>& writer) {
  const std::size_t nr = p_.n_real, nt = p_.total(), np = pairs_.size();
  const std::int32_t *pi = pairs_.i.data(), *pj = pairs_.j.data();
  // Listed: the pairs whose reaction the pair loop does not add itself (kernels.cpp): a
  // ghost's, a sphere's from an earlier sphere (on the axis), or from another thread's; all
  // of them when it adds none (add_reactions_).
  auto listed = [&](std::size_t k) {
    const std::int32_t i = pi[k], j = pj[k];
    if (!j_feels(i, j)) return false;
    return !add_reactions_ || std::size_t(j) >= nr || j > i || writer[j] != writer[i];
  };
  pairs_.j_begin.assign(nt + 1, 0);
  for (std::size_t k = 0; k < np; ++k)
    if (listed(k)) ++pairs_.j_begin[pj[k] + 1];
  for (std::size_t q = 0; q < nt; ++q) pairs_.j_begin[q + 1] += pairs_.j_begin[q];
  pairs_.j_index.resize(pairs_.j_begin[nt]);
  // Each sphere's order (pair_list.hpp): the later spheres' pairs in pair order, then the
  // earlier ones' (a ghost's: all in pair order).
  std::vector<std::int32_t> fill(pairs_.j_begin.begin(), pairs_.j_begin.end() - 1);
  for (int later = 1; later >= 0; --later)
    for (std::size_t k = 0; k < np; ++k)
      if ((pi[k] > pj[k]) == bool(later) && listed(k))
        pairs_.j_index[fill[pj[k]]++] = std::int32_t(k);
}

bool Simulation::need_rebuild(double max_disp2, bool ahead) const {
  if (rebuild_requested_) return true;
  const double half = 0.5 * params.skin;
  if (max_disp2 > half * half) return true;
  double wall_moved = 0.0;
  for (const auto& w : walls)  // ahead: as advance() will move it (the same expression)
    wall_moved = std::max(wall_moved, ahead ? w.moved_since_build + params.dt * w.velocity.norm()
                                            : w.moved_since_build);
  return wall_moved > 0.0 && std::sqrt(max_disp2) + wall_moved > params.skin;
}

void Simulation::rebuild() {
  ParticleStore& p = p_;
  const std::size_t nr = p.n_real;
  const double skin = params.skin;

  // 1. Wrap through the periodic images.
  std::vector<std::int32_t> moved(nr, 0);
  if (ghosts_) ghosts_->wrap(p, moved);
  const ImageGroup* img = ghosts_ ? &ghosts_->images() : nullptr;
  auto rotate = [&](int k, double& a, double& b, double& c) {
    if (!img || k == 0) return;
    const Mat3& r = img->rotation[k];
    const double u = r(0, 0) * a + r(0, 1) * b + r(0, 2) * c;
    const double v = r(1, 0) * a + r(1, 1) * b + r(1, 2) * c;
    const double w = r(2, 0) * a + r(2, 1) * b + r(2, 2) * c;
    a = u, b = v, c = w;
  };

  // 2. The history to keep, keyed by stable ids and image (after the wrap).
  std::vector<OldContact> old;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (pairs_.sx[k] == 0.0 && pairs_.sy[k] == 0.0 && pairs_.sz[k] == 0.0) continue;
    std::int32_t i = pairs_.i[k], o = pairs_.j[k], im = 0;
    double sign = 1.0;
    if (std::size_t(o) >= nr) {
      im = p.ghost_image[o - nr];
      o = p.ghost_owner[o - nr];
    } else if (!key_first(i, o)) {
      std::swap(i, o);  // the key's orientation: the spring seen from the other sphere
      sign = -1.0;
    }
    if (img) im = img->compose(im, moved[i] - moved[o]);
    OldContact c{
        {p.id[i], p.id[o], im}, sign * pairs_.sx[k], sign * pairs_.sy[k], sign * pairs_.sz[k]};
    rotate(moved[i], c.sx, c.sy, c.sz);
    old.push_back(c);
  }
  std::sort(old.begin(), old.end(),
            [](const OldContact& a, const OldContact& b) { return a.key < b.key; });
  std::vector<OldContact> old_wall;
  {
    const WallContactList& wc = wall_contacts_;
    for (std::size_t c = 0; c < wc.size(); ++c) {
      if (wc.sx[c] == 0.0 && wc.sy[c] == 0.0 && wc.sz[c] == 0.0) continue;
      const std::int32_t i = wc.particle[c];
      OldContact oc{{p.id[i], 0, wc.wall[c]}, wc.sx[c], wc.sy[c], wc.sz[c]};
      rotate(moved[i], oc.sx, oc.sy, oc.sz);
      old_wall.push_back(oc);
    }
    std::sort(old_wall.begin(), old_wall.end(),
              [](const OldContact& x, const OldContact& y) { return x.key < y.key; });
  }

  double r_max = 0.0;
  for (std::size_t q = 0; q < nr; ++q) r_max = std::max(r_max, p.radius[q]);
  const double cutoff = 2.0 * r_max + skin;

  // 3. Reorder the real particles along a Z-order curve, every reorder_every rebuilds.
  if (params.reorder_every > 0 && counters_.rebuilds % params.reorder_every == 0 && nr > 1) {
    CellGrid g = make_grid(p, cutoff, nr);
    std::vector<std::pair<std::uint32_t, std::int32_t>> key(nr);
    for (std::size_t q = 0; q < nr; ++q) {
      const std::uint32_t cx = g.coord(p.x[q], 0), cy = g.coord(p.y[q], 1), cz = g.coord(p.z[q], 2);
      key[q] = {spread10(cx) | (spread10(cy) << 1) | (spread10(cz) << 2), std::int32_t(q)};
    }
    std::sort(key.begin(), key.end());
    std::vector<std::int32_t> perm(nr);
    for (std::size_t q = 0; q < nr; ++q) perm[q] = key[q].second;
    p.permute(perm);
  }

  // 4. Ghosts: rotated copies within the interaction range of the domain.
  if (ghosts_) {
    std::vector<std::pair<std::int32_t, std::int32_t>> list;
    ghosts_->list_ghosts(p, cutoff, list);
    p.resize_ghosts(list.size());
    for (std::size_t g = 0; g < list.size(); ++g) {
      const std::int32_t o = list[g].first;
      if (g > 0 && o < list[g - 1].first)
        throw std::logic_error("GhostSource::list_ghosts: ghosts not listed by owner");
      const std::size_t q = nr + g;
      p.ghost_owner[g] = o;
      p.ghost_image[g] = list[g].second;
      p.radius[q] = p.radius[o];
      p.inv_mass[q] = p.inv_mass[o];
      p.inv_inertia[q] = p.inv_inertia[o];
      p.material[q] = p.material[o];
      p.id[q] = p.id[o];
      p.flags[q] = p.flags[o];
    }
    index_ghosts_by_owner();
#pragma omp parallel num_threads(team_size())
    refresh_ghosts();
  } else {
    p.resize_ghosts(0);
    index_ghosts_by_owner();
  }
  std::size_t nt = p.total();  // lowered in 5b

  // 5. Cell-linked lists over real particles and ghosts; pairs found from the real side.
  CellGrid g = make_grid(p, cutoff, nt);
  auto accept = [&](std::int32_t i, std::int32_t j) {
    if (std::size_t(j) < nr) {  // the sphere on the axis, else the later one (pair_list.hpp)
      const bool axis_i = p.flags[i] & kOnAxis, axis_j = p.flags[j] & kOnAxis;
      return axis_i != axis_j ? axis_i : i > j;
    }
    const std::int32_t o = p.ghost_owner[j - nr];
    if (o == i) return img->canonical_self(p.ghost_image[j - nr]);
    return key_first(i, o);  // a ghost: oriented as the history key
  };
  auto for_each_neighbour = [&](std::int32_t i, auto&& fn) {
    const int cx = g.coord(p.x[i], 0), cy = g.coord(p.y[i], 1), cz = g.coord(p.z[i], 2);
    for (int az = std::max(0, cz - 1); az <= std::min(g.dim[2] - 1, cz + 1); ++az)
      for (int ay = std::max(0, cy - 1); ay <= std::min(g.dim[1] - 1, cy + 1); ++ay)
        for (int ax = std::max(0, cx - 1); ax <= std::min(g.dim[0] - 1, cx + 1); ++ax) {
          const std::size_t c = (std::size_t(az) * g.dim[1] + ay) * g.dim[0] + ax;
          for (std::int32_t m = g.start[c]; m < g.start[c + 1]; ++m) {
            const std::int32_t j = g.items[m];
            if (j == i || !accept(i, j)) continue;
            const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
            const double rc = p.radius[i] + p.radius[j] + skin;
            if (dx * dx + dy * dy + dz * dz < rc * rc) fn(j);
          }
        }
  };
  pairs_.i_begin.assign(nr + 1, 0);
#pragma omp parallel for num_threads(team_size()) schedule(dynamic, 256)
  for (std::ptrdiff_t i = 0; i < std::ptrdiff_t(nr); ++i) {
    std::int32_t count = 0;
    for_each_neighbour(std::int32_t(i), [&](std::int32_t) { ++count; });
    pairs_.i_begin[i + 1] = count;
  }
  for (std::size_t q = 0; q < nr; ++q) pairs_.i_begin[q + 1] += pairs_.i_begin[q];
  const std::size_t np = pairs_.i_begin[nr];
  pairs_.resize(np);
#pragma omp parallel for num_threads(team_size()) schedule(dynamic, 256)
  for (std::ptrdiff_t i = 0; i < std::ptrdiff_t(nr); ++i) {
    std::int32_t at = pairs_.i_begin[i];
    for_each_neighbour(std::int32_t(i), [&](std::int32_t j) {
      pairs_.i[at] = std::int32_t(i);
      pairs_.j[at++] = j;
    });
    std::sort(pairs_.j.begin() + pairs_.i_begin[i], pairs_.j.begin() + pairs_.i_begin[i + 1]);
  }

  // 5b. Drop the ghosts that are in no pair: within the cutoff of the domain, but with no real
  // sphere within r_i + r_j + skin on the side that keeps the pair (each crossing contact is
  // kept once, from the sphere of lower id). They cannot touch before the next rebuild, so
  // nothing needs their kinematics or returns their forces. Ghosts stay listed by owner.
  if (p.n_ghost > 0) {
    std::vector<char> used(p.n_ghost, 0);
    for (std::size_t k = 0; k < np; ++k)
      if (std::size_t(pairs_.j[k]) >= nr) used[pairs_.j[k] - nr] = 1;
    std::vector<std::int32_t> new_index(p.n_ghost, -1);
    std::int32_t kept = 0;
    for (std::size_t g = 0; g < p.n_ghost; ++g)
      if (used[g]) new_index[g] = kept++;
    if (std::size_t(kept) < p.n_ghost) {
      // A monotone map: each sphere's pairs stay sorted by j.
      for (std::size_t k = 0; k < np; ++k)
        if (std::size_t(pairs_.j[k]) >= nr)
          pairs_.j[k] = std::int32_t(nr) + new_index[pairs_.j[k] - nr];
      p.keep_ghosts(used);
      index_ghosts_by_owner();
      nt = p.total();
    }
  }

  // 6. History merge by key: one sorted table, a binary search per new pair.
#pragma omp parallel for num_threads(team_size()) schedule(static)
  for (std::ptrdiff_t k = 0; k < std::ptrdiff_t(np); ++k) {
    const std::int32_t i = pairs_.i[k], j = pairs_.j[k];
    const bool ghost = std::size_t(j) >= nr, flip = !ghost && !key_first(i, j);
    ContactKey key{p.id[flip ? j : i], p.id[flip ? i : j], ghost ? p.ghost_image[j - nr] : 0};
    auto it = std::lower_bound(old.begin(), old.end(), key,
                               [](const OldContact& a, const ContactKey& b) { return a.key < b; });
    const bool hit = it != old.end() && it->key == key;
    const double sign = flip ? -1.0 : 1.0;
    pairs_.sx[k] = hit ? sign * it->sx : 0.0;
    pairs_.sy[k] = hit ? sign * it->sy : 0.0;
    pairs_.sz[k] = hit ? sign * it->sz : 0.0;
  }

  // 7. Wall candidates (grouped by wall) and their history, keyed by (id, wall).
  {
    WallContactList& wc = wall_contacts_;
    std::vector<std::int32_t> cand_p, cand_w;
    wc.wall_begin.assign(walls.size() + 1, 0);
    for (std::size_t w = 0; w < walls.size(); ++w) {
      PlanarWall& wl = walls[w];
      const bool bounded = wl.bounded();
      for (std::size_t q = 0; q < nr; ++q) {
        const Vec3 e = Vec3(p.x[q], p.y[q], p.z[q]) - wl.point;
        const double dist = e.dot(wl.normal);
        if (std::abs(dist) >= p.radius[q] + skin) continue;
        if (bounded) {
          const double u = e.dot(wl.u_axis), v = e.dot(wl.v_axis);
          if (u < wl.u_min - skin || u > wl.u_max + skin || v < wl.v_min - skin ||
              v > wl.v_max + skin)
            continue;
        }
        cand_p.push_back(std::int32_t(q));
        cand_w.push_back(std::int32_t(w));
      }
      wc.wall_begin[w + 1] = std::int32_t(cand_p.size());
      wl.moved_since_build = 0.0;
    }
    const std::size_t nc = cand_p.size();
    wc.resize(nc);
    for (std::size_t c = 0; c < nc; ++c) {
      wc.particle[c] = cand_p[c];
      wc.wall[c] = cand_w[c];
      const ContactKey key{p.id[cand_p[c]], 0, cand_w[c]};
      auto it =
          std::lower_bound(old_wall.begin(), old_wall.end(), key,
                           [](const OldContact& x, const ContactKey& y) { return x.key < y; });
      if (it != old_wall.end() && it->key == key) {
        wc.sx[c] = it->sx;
        wc.sy[c] = it->sy;
        wc.sz[c] = it->sz;
      }
    }
    // Per-particle index, in wall order, for the gather.
    wc.p_begin.assign(nr + 1, 0);
    for (std::size_t c = 0; c < nc; ++c) ++wc.p_begin[cand_p[c] + 1];
    for (std::size_t q = 0; q < nr; ++q) wc.p_begin[q + 1] += wc.p_begin[q];
    wc.p_index.resize(nc);
    std::vector<std::int32_t> fill(wc.p_begin.begin(), wc.p_begin.end() - 1);
    for (std::size_t c = 0; c < nc; ++c) wc.p_index[fill[cand_p[c]]++] = std::int32_t(c);
  }

  // 8. Reference positions for the skin check.
  double coord_max = 0.0;
  for (std::size_t q = 0; q < nr; ++q) {
    p.x0[q] = p.x[q];
    p.y0[q] = p.y[q];
    p.z0[q] = p.z[q];
    coord_max = std::max({coord_max, std::abs(p.x[q]), std::abs(p.y[q]), std::abs(p.z[q])});
  }
  max_disp2_ = 0.0;
  displacement_measured_ = !params.bound_displacement;
  // The skin check's bound (Simulation::advance) adds this a step for the drift's rounding,
  // at most half an ulp of each coordinate beyond dt |v|: sqrt(3)/2 ulp of the largest
  // coordinate a sphere can reach before the next rebuild (today's largest plus the skin).
  displacement_margin_ = 2.0 * std::numeric_limits<double>::epsilon() * (coord_max + skin);
  rebuild_requested_ = false;
  ++counters_.rebuilds;
  counters_.last_rebuild_step = counters_.step;

  // 9. The pair loop's variant, the fused step's bounds, and the thread halo of the new pairs.
  choose_pair_loop();
  measure_fusion_bounds();
  build_thread_halo();
}

bool Simulation::fusion_safe() const {
  // This step's two half kicks on the last step's force F (the closing one of the last step,
  // done or deferred, and this step's opening one) change a sphere's velocity by at most
  // dt/2 ((1 + ld)(|F| im + |g|) + gd |v|) each: Cundall's local damping adds at most
  // ld |F + m g| and global damping gd m |v| to the force (kick_range). And |F| is at most
  // the sphere's pair count times the largest pair force plus its wall candidates' count
  // times the largest wall force; no ghosts and no force contributor in a fused step.
  const double dt = params.dt, h = 0.5 * dt;
  const double ld = params.local_damping, gd = params.global_damping;
  const double f =
      touch_max_ * std::sqrt(largest(kPairF2)) + wall_touch_max_ * std::sqrt(largest(kWallF2));
  const double alpha = (1.0 + ld) * (f * inv_mass_max_ + params.gravity.norm());
  const double grow = 1.0 + h * gd, v = std::sqrt(largest(kSpeed2));
  const double u = (v * grow + h * alpha) * grow + h * alpha;
  // The drift then moves it by at most dt u; the margin covers the rounding. A state gone
  // non-finite is left to the unfused step (and the stability checks).
  const double d = (std::sqrt(max_disp2_) + dt * u) * (1.0 + 1e-9);
  return std::isfinite(d) && !need_rebuild(d * d, true);
}

void Simulation::measure_fusion_bounds() {
  const std::size_t nr = p_.n_real;
  std::vector<std::int32_t> touches(p_.total(), 0);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    ++touches[pairs_.i[k]];
    ++touches[pairs_.j[k]];
  }
  touch_max_ = 0;
  wall_touch_max_ = 0;
  inv_mass_max_ = 0.0;
  const auto& wb = wall_contacts_.p_begin;
  for (std::size_t q = 0; q < nr; ++q) {
    touch_max_ = std::max(touch_max_, int(touches[q]));
    if (q + 1 < wb.size()) wall_touch_max_ = std::max(wall_touch_max_, int(wb[q + 1] - wb[q]));
    inv_mass_max_ = std::max(inv_mass_max_, p_.inv_mass[q]);
  }
}

void Simulation::choose_pair_loop() {
  const ParticleStore& p = p_;
  prefetch_far_ = p.total() >= params.prefetch_from_spheres;
  add_reactions_ = p.total() >= params.add_reactions_from_spheres;
  sphere_material_ = -1;
  if (p.n_real > 0 && params.one_material_kernel) {
    const std::uint32_t m = p.material[0];
    bool one = true;
    for (std::size_t q = 1; q < p.n_real && one; ++q) one = p.material[q] == m;
    if (one) sphere_material_ = std::int32_t(m);
  }
  uniform_ = UniformSpheres{};
  if (p.n_real == 0 || !params.uniform_spheres_kernel) return;
  const double r = p.radius[0], im = p.inv_mass[0];
  for (std::size_t q = 1; q < p.n_real; ++q)
    if (p.radius[q] != r || p.inv_mass[q] != im) return;
  uniform_ = UniformSpheres{true, r, im};
}

void Simulation::build_thread_halo() {
  ParticleStore& p = p_;
  p.drop_halo();
  pairs_.drop_thread_halo();
  const int team = team_size();
  split_spheres(team);
  const std::ptrdiff_t nr = std::ptrdiff_t(p.n_real), nt = std::ptrdiff_t(p.total());
  // The thread that writes each sphere's kinematics and gathers its forces (a ghost's: its
  // owner's thread). A pair is computed by the thread of its first sphere.
  std::vector<std::int32_t> writer(static_cast<std::size_t>(nt));
  for (int t = 0; t < team; ++t) {
    const auto [a, b] = partition_.of(nr, t, team);
    std::fill(writer.begin() + a, writer.begin() + b, t);
  }
  for (std::ptrdiff_t q = nr; q < nt; ++q) writer[q] = writer[p.ghost_owner[q - nr]];
  build_j_side(writer);
  halo_team_ = team;
  halo_begin_.assign(std::size_t(team) + 1, 0);
  export_begin_.assign(std::size_t(team) + 1, 0);
  if (team == 1) return;
  const std::size_t np = pairs_.size();
  auto crossing = [&](std::size_t k) { return writer[pairs_.j[k]] != writer[pairs_.i[k]]; };
  // Appends the items of group t, then pads the group to a whole number of cache lines of
  // doubles by repeating its last item (so that no line has two writers).
  auto pad = [](std::vector<std::int32_t>& v, std::int32_t group_begin) {
    while (v.size() % 8 && std::int32_t(v.size()) > group_begin) v.push_back(v.back());
  };

  // Kinematics in: a copy of each sphere that a pair of another thread reads, grouped by the
  // thread that writes the sphere and, within a group, in the order the pair loops first read
  // them (pairs in order: each thread's pairs are its spheres' rows), so that a pair loop
  // streams another core's lines; the writing thread's refresh reads its own spheres out
  // of order instead, from its own caches.
  std::vector<std::vector<std::int32_t>> read_by(static_cast<std::size_t>(team));
  std::vector<char> listed(static_cast<std::size_t>(nt), 0);
  for (std::size_t k = 0; k < np; ++k) {
    const std::int32_t j = pairs_.j[k];
    if (!crossing(k) || listed[j]) continue;
    listed[j] = 1;
    read_by[std::size_t(writer[j])].push_back(j);
  }
  std::vector<std::int32_t> slot(static_cast<std::size_t>(nt), -1);
  std::vector<std::int32_t> sources;
  for (int t = 0; t < team; ++t) {
    halo_begin_[t] = std::int32_t(sources.size());
    for (const std::int32_t q : read_by[std::size_t(t)]) {
      slot[q] = std::int32_t(sources.size());
      sources.push_back(q);
    }
    pad(sources, halo_begin_[t]);
  }
  halo_begin_[team] = std::int32_t(sources.size());
  pairs_.j_read.resize(np);
  for (std::size_t k = 0; k < np; ++k) {
    const std::int32_t j = pairs_.j[k];
    pairs_.j_read[k] = crossing(k) ? std::int32_t(nt) + slot[j] : j;
  }
  p.set_halo(sources);

  // Forces out: a copy of each crossing pair's force and j-torque for the j side's gather,
  // grouped by the thread that computes the pair (the thread of i). Within a group the copies
  // are in the order the gathering threads read them (gather_forces: each thread's ghosts,
  // then its spheres, each sphere's reactions in j_index order), so that the gather streams
  // another core's lines instead of jumping among them; the computing thread's copy then
  // reads its own pairs out of order, from its own caches. (A crossing pair that no gather
  // reads, left out of the j-side index, comes last.) Copies only: the same sums, bits.
  std::vector<std::vector<std::int32_t>> group(static_cast<std::size_t>(team));
  std::vector<char> placed(np, 0);
  auto take = [&](std::ptrdiff_t q) {  // q's reactions that cross, in its gather's order
    for (std::int32_t m = pairs_.j_begin[q]; m < pairs_.j_begin[q + 1]; ++m) {
      const std::int32_t k = pairs_.j_index[m];
      if (!crossing(std::size_t(k)) || placed[k]) continue;
      placed[k] = 1;
      group[std::size_t(writer[pairs_.i[k]])].push_back(k);
    }
  };
  for (int u = 0; u < team; ++u) {
    const auto [a, b] = partition_.of(nr, u, team);
    for (std::ptrdiff_t q = nr + ghost_begin_[a]; q < nr + ghost_begin_[b]; ++q) take(q);
    for (std::ptrdiff_t q = a; q < b; ++q) take(q);
  }
  for (std::size_t k = 0; k < np; ++k)
    if (crossing(k) && !placed[k])
      group[std::size_t(writer[pairs_.i[k]])].push_back(std::int32_t(k));
  std::vector<std::int32_t> exports;
  for (int t = 0; t < team; ++t) {
    export_begin_[t] = std::int32_t(exports.size());
    exports.insert(exports.end(), group[std::size_t(t)].begin(), group[std::size_t(t)].end());
    pad(exports, export_begin_[t]);
  }
  export_begin_[team] = std::int32_t(exports.size());
  pairs_.set_export(exports);
}

bool Simulation::split_due() const {
  if (!params.balance_threads || !params.thread_weights.empty() || halo_team_ < 2 ||
      busy_steps_ < kBalanceSteps)
    return false;
  // Rebalanced between rebuilds only when a thread's time in the force pass is 2% above the
  // mean: a new split rebuilds the thread halo (at 4k spheres, 0.1 ns per sphere-step more
  // neighbour time in all, docs/performance.md).
  double sum = 0.0, top = 0.0;
  for (int t = 0; t < halo_team_; ++t) {
    const double b = thread_busy_[std::size_t(t) * kPad];
    sum += b;
    top = std::max(top, b);
  }
  return top > 1.02 * sum / halo_team_;
}

void Simulation::split_spheres(int team) {
  const std::ptrdiff_t nr = std::ptrdiff_t(p_.n_real);
  std::vector<double> w(std::size_t(team), 1.0);
  if (params.thread_weights.size() == std::size_t(team)) {
    w = params.thread_weights;
  } else if (params.balance_threads && team > 1 && halo_team_ == team && busy_steps_ >= 10) {
    // The shares the threads had since the last split, and their time in the force pass.
    const std::size_t nt = std::size_t(team);
    std::vector<double> count(nt), busy(nt);
    for (int t = 0; t < team; ++t) {
      const auto [a, b] = partition_.of(nr, t, team);
      count[std::size_t(t)] = double(b - a);
      busy[std::size_t(t)] = thread_busy_[std::size_t(t) * kPad];
    }
    w = balanced_weights(count, busy, 0.5);
  } else if (halo_team_ == team) {
    const auto f = partition_.fractions();  // keep the split (few steps measured)
    if (f.size() == std::size_t(team)) w = f;
  }
  partition_.set(nr, w);
  thread_busy_.assign(std::size_t(team) * kPad, 0.0);
  busy_steps_ = 0;
}

namespace {
// The thread halo's copy: slot e of [e0, e1), at index base + e of each array, takes the
// value at src[e].
template <std::size_t N>
void copy_to_slots(double* const (&arrays)[N], std::ptrdiff_t base, const std::int32_t* src,
                   std::ptrdiff_t e0, std::ptrdiff_t e1) {
  for (double* a : arrays) {
    double* __restrict v = a;
#pragma omp simd
    for (std::ptrdiff_t e = e0; e < e1; ++e) v[base + e] = v[src[e]];
  }
}
}  // namespace

void Simulation::export_forces() {
  if (pairs_.n_export == 0) return;
  const int t = omp_get_thread_num();
  double* const arrays[] = {pairs_.fx.data(),  pairs_.fy.data(),  pairs_.fz.data(),
                            pairs_.tjx.data(), pairs_.tjy.data(), pairs_.tjz.data()};
  copy_to_slots(arrays, std::ptrdiff_t(pairs_.size()), pairs_.export_source.data(),
                export_begin_[t], export_begin_[t + 1]);
}

void Simulation::refresh_halo() {
  if (p_.n_halo == 0) return;
  const int t = omp_get_thread_num();
  double* const arrays[] = {p_.x.data(),  p_.y.data(),  p_.z.data(),  p_.vx.data(), p_.vy.data(),
                            p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data()};
  copy_to_slots(arrays, std::ptrdiff_t(p_.total()), p_.halo_source.data(), halo_begin_[t],
                halo_begin_[t + 1]);
}

void Simulation::index_ghosts_by_owner() {
  const std::size_t nr = p_.n_real;
  ghost_begin_.assign(nr + 1, 0);
  for (std::size_t g = 0; g < p_.n_ghost; ++g) ++ghost_begin_[p_.ghost_owner[g] + 1];
  for (std::size_t q = 0; q < nr; ++q) ghost_begin_[q + 1] += ghost_begin_[q];
}

void Simulation::refresh_ghosts() {
  if (p_.n_ghost == 0) return;
  // The ghosts of the calling thread's share of the spheres: ghosts are listed by owner, so
  // they are one range. Vectorised: the rotations' entries are gathered per ghost from the
  // image table (Eigen's column-major 3 x 3 blocks, r(i, j) at 3 j + i).
  const auto [a, b] = partition_.mine(std::ptrdiff_t(p_.n_real));
  const std::ptrdiff_t nr = static_cast<std::ptrdiff_t>(p_.n_real);
  const double* __restrict rot = ghosts_->images().rotation.front().data();
  const std::int32_t* __restrict owner = p_.ghost_owner.data();
  const std::int32_t* __restrict image = p_.ghost_image.data();
  double* __restrict x = p_.x.data();
  double* __restrict y = p_.y.data();
  double* __restrict z = p_.z.data();
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict vz = p_.vz.data();
  double* __restrict wx = p_.wx.data();
  double* __restrict wy = p_.wy.data();
  double* __restrict wz = p_.wz.data();
  const std::ptrdiff_t g0 = ghost_begin_[a], g1 = ghost_begin_[b];
  // An image is a rotation about z (images.hpp, its other entries exact zeros and one): only
  // its x-y block is read, and z is copied. The full product only added those zeros, so the
  // values are the same (a coordinate that is exactly zero may differ in its sign).
#pragma omp simd
  for (std::ptrdiff_t g = g0; g < g1; ++g) {
    const std::ptrdiff_t q = nr + g, o = owner[g];
    const double* r = rot + 9 * image[g];
    const double r00 = r[0], r10 = r[1], r01 = r[3], r11 = r[4];
    const double ax = x[o], ay = y[o];
    x[q] = r00 * ax + r01 * ay;
    y[q] = r10 * ax + r11 * ay;
    z[q] = z[o];
    const double bx = vx[o], by = vy[o];
    vx[q] = r00 * bx + r01 * by;
    vy[q] = r10 * bx + r11 * by;
    vz[q] = vz[o];
    const double cx = wx[o], cy = wy[o];
    wx[q] = r00 * cx + r01 * cy;
    wy[q] = r10 * cx + r11 * cy;
    wz[q] = wz[o];
  }
}

}  // namespace dem
