// The per-step hot loops: sphere–sphere pair kernel, the gather, walls, integration.
// Each runs inside one of the two parallel regions that Simulation::step opens (a fork/join
// costs several microseconds on these cores, a barrier about one). Each thread works on its
// share of the spheres (dem/partition.hpp) and on the pairs, wall candidates and ghosts of
// those spheres; a barrier is placed only where a loop reads what other threads wrote.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dem/contact_law.hpp"
#include "dem/partition.hpp"
#include "dem/simulation.hpp"

namespace dem {

// The per-sphere arrays the contact loops read (both loops are `omp simd`, which already
// promises the compiler that iterations do not alias).
struct SphereArrays {
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *rad, *im;
  const std::uint32_t* mat;
  explicit SphereArrays(const ParticleStore& p)
      : x(p.x.data()),
        y(p.y.data()),
        z(p.z.data()),
        vx(p.vx.data()),
        vy(p.vy.data()),
        vz(p.vz.data()),
        wx(p.wx.data()),
        wy(p.wy.data()),
        wz(p.wz.data()),
        rad(p.radius.data()),
        im(p.inv_mass.data()),
        mat(p.material.data()) {}
};

// The pair loop. Multi: the coefficients are gathered per pair from the SoA table
// (row-major by material pair); otherwise every sphere is of material `one`
// (Simulation::sphere_material()), and the coefficients of the row one x one are loop
// invariants, kept in scalars: no gathers (AVX2 has no masked gather, which GCC needs for
// a coefficient read only on one side of a select, so the gathering loop ran scalar there).
//
// The loop runs in blocks of kPairBlock pairs. After each block's vector loop, a scalar pass
// sums the i side of the block's pairs per sphere, in pair order from zero (the order the
// gather used to read them from the pair arrays: the same bits), and leaves each sphere's
// i-side force and torque in p.fx..p.tz, where the gather adds the j side, the ghosts and
// the walls. So the i-side torque never goes to memory (it lives in a block-sized buffer),
// and the gather reads only the j side's pairs: 72 bytes less traffic per pair and 24 bytes
// less storage (docs/performance.md, "15 December 2026, third session").
constexpr std::ptrdiff_t kPairBlock = 512;

// Uniform: every sphere has the radius and inverse mass of `u` (Simulation::UniformSpheres),
// so R*, m* and the radii are loop constants, computed by the same expressions (the same
// bits as reading them per pair), and the loop reads no radius or mass.
//
// Returns the largest squared pair force of the loop (the fused step's bound, fusion_safe()).
template <bool F, bool R, bool D, bool Multi, bool Uniform>
double pair_loop(ParticleStore& p, PairList& pl, double dt, const CoefTable& t, std::int32_t one,
                 const UniformSpheres& u, bool prefetch_far, bool add_reactions, bool keep_all,
                 std::ptrdiff_t own_a, std::ptrdiff_t own_b) {
  const SphereArrays a(p);
  const double u_r = u.radius, u_sum = u_r + u_r, u_r_star = u_r * u_r / (u_r + u_r);
  const double u_ims = u.inv_mass + u.inv_mass, u_m_star = u_ims > 0.0 ? 1.0 / u_ims : 0.0;
  const std::int32_t* __restrict pi = pl.i.data();
  // j's kinematics are read at j_read (j or its thread-halo copy: the same values).
  const std::int32_t* __restrict pj = pl.j_read.empty() ? pl.j.data() : pl.j_read.data();
  double* __restrict sx = pl.sx.data();
  double* __restrict sy = pl.sy.data();
  double* __restrict sz = pl.sz.data();
  double* __restrict fx = pl.fx.data();
  double* __restrict fy = pl.fy.data();
  double* __restrict fz = pl.fz.data();
  alignas(64) double tix[kPairBlock], tiy[kPairBlock], tiz[kPairBlock];  // block-relative
  alignas(64) double tbx[kPairBlock], tby[kPairBlock], tbz[kPairBlock];  // torque on j
  alignas(64) double fbx[kPairBlock], fby[kPairBlock], fbz[kPairBlock];  // force on i
  double* __restrict tjx = pl.tjx.data();
  double* __restrict tjy = pl.tjy.data();
  double* __restrict tjz = pl.tjz.data();
  double* __restrict pfx = p.fx.data();
  double* __restrict pfy = p.fy.data();
  double* __restrict pfz = p.fz.data();
  double* __restrict ptx = p.tx.data();
  double* __restrict pty = p.ty.data();
  double* __restrict ptz = p.tz.data();
  const std::uint32_t nmat = t.nmat;
  const double* __restrict ckn = t.kn.data();
  const double* __restrict ckt = t.kt.data();
  const double* __restrict ccn = t.cn.data();
  const double* __restrict cct = t.ct.data();
  const double* __restrict cmu = t.mu.data();
  const std::size_t row = Multi ? 0 : std::size_t(one) * (nmat + 1);  // one x one
  const double kn0 = t.kn[row], kt0 = t.kt[row], cn0 = t.cn[row], ct0 = t.ct[row], mu0 = t.mu[row];

  // The i rows of the spheres [own_a, own_b), a part of the calling thread's share
  // (partition.hpp): the kinematics it reads were written by its own core.
  const std::int32_t* __restrict ib = pl.i_begin.data();
  const std::ptrdiff_t k_begin = ib[own_a], k_end = ib[own_b];
  // The i-side sums in progress: sphere q, whose block [ib[q], ib[q + 1]) is summed up to k.
  std::ptrdiff_t q = own_a;
  double s_f[3] = {0, 0, 0}, s_t[3] = {0, 0, 0};
  auto finish = [&] {  // q's i side is complete: store it and start q + 1
    pfx[q] = s_f[0], pfy[q] = s_f[1], pfz[q] = s_f[2];
    ptx[q] = s_t[0], pty[q] = s_t[1], ptz[q] = s_t[2];
    s_f[0] = s_f[1] = s_f[2] = s_t[0] = s_t[1] = s_t[2] = 0.0;
    ++q;
  };
  double f2_max = 0.0;
  for (std::ptrdiff_t k0 = k_begin; k0 < k_end; k0 += kPairBlock) {
    const std::ptrdiff_t k1 = std::min(k0 + kPairBlock, k_end);
    double f2_block = 0.0;
#pragma omp simd reduction(max : f2_block)
    for (std::ptrdiff_t k = k0; k < k1; ++k) {
      const std::int32_t i = pi[k], j = pj[k];
      const double dx = a.x[i] - a.x[j], dy = a.y[i] - a.y[j], dz = a.z[i] - a.z[j];
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double inv_r = 1.0 / r;
      const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
      double ri = u_r, rj = u_r, delta = u_sum - r, r_star = u_r_star, m_star = u_m_star;
      if constexpr (!Uniform) {
        ri = a.rad[i], rj = a.rad[j];
        delta = ri + rj - r;
        r_star = ri * rj / (ri + rj);
        const double ims = a.im[i] + a.im[j];
        m_star = ims > 0.0 ? 1.0 / ims : 0.0;
      }
      const double arm_i = ri - 0.5 * delta, arm_j = rj - 0.5 * delta;
      double wrx = 0, wry = 0, wrz = 0;
      if constexpr (R) {
        wrx = arm_i * a.wx[i] + arm_j * a.wx[j];
        wry = arm_i * a.wy[i] + arm_j * a.wy[j];
        wrz = arm_i * a.wz[i] + arm_j * a.wz[j];
      }
      ContactCoef c{kn0, kt0, cn0, ct0, mu0};
      if constexpr (Multi) {
        const std::uint32_t m = a.mat[i] * nmat + a.mat[j];
        c = ContactCoef{ckn[m], ckt[m], ccn[m], cct[m], cmu[m]};
      }
      double s0 = 0, s1 = 0, s2 = 0;
      if constexpr (F) {
        s0 = sx[k];
        s1 = sy[k];
        s2 = sz[k];
      }
      const ContactForce f = hertz_mindlin<F, R, D>(nx, ny, nz, delta, a.vx[i] - a.vx[j],
                                                    a.vy[i] - a.vy[j], a.vz[i] - a.vz[j], wrx, wry,
                                                    wrz, r_star, m_star, c, dt, s0, s1, s2);
      fbx[k - k0] = f.fx;
      fby[k - k0] = f.fy;
      fbz[k - k0] = f.fz;
      const double f2 = f.fx * f.fx + f.fy * f.fy + f.fz * f.fz;
      f2_block = f2 > f2_block ? f2 : f2_block;
      if constexpr (F) {
        sx[k] = s0;
        sy[k] = s1;
        sz[k] = s2;
      }
      if constexpr (F && R) {
        // torque_i = (-arm_i n) x F_t, torque_j = (arm_j n) x (-F_t)
        const double cx = ny * f.ftz - nz * f.fty;
        const double cy = nz * f.ftx - nx * f.ftz;
        const double cz = nx * f.fty - ny * f.ftx;
        tix[k - k0] = -arm_i * cx;
        tiy[k - k0] = -arm_i * cy;
        tiz[k - k0] = -arm_i * cz;
        tbx[k - k0] = -arm_j * cx;
        tby[k - k0] = -arm_j * cy;
        tbz[k - k0] = -arm_j * cz;
      }
    }
    f2_max = std::max(f2_max, f2_block);
    // Large scenes: the next block's far j (more than kFar spheres from i along the curve,
    // a few per cent of the pairs, most of them out of the caches) are prefetched, nine lines
    // each, and when this loop adds j's reaction, its six force and torque lines for writing
    // (docs/performance.md, 22 December 2026, second session). In small scenes everything is
    // in the caches and the scan would only cost.
    if (prefetch_far) {
      constexpr std::int32_t kFar = 2048;
      const std::ptrdiff_t n1 = std::min(k1 + kPairBlock, k_end);
      for (std::ptrdiff_t k = k1; k < n1; ++k) {
        const std::int32_t i = pi[k], j = pj[k];
        if (std::abs(j - i) < kFar) continue;
        for (const double* v : {a.x, a.y, a.z, a.vx, a.vy, a.vz, a.wx, a.wy, a.wz})
          __builtin_prefetch(v + j);
        if (add_reactions && j < i)
          for (double* v : {pfx, pfy, pfz, ptx, pty, ptz}) __builtin_prefetch(v + j, 1);
      }
    }
    // The block's i sides, sphere by sphere (a sphere's pairs may span blocks).
    for (std::ptrdiff_t k = k0; k < k1;) {
      while (ib[q + 1] <= k) finish();
      const std::ptrdiff_t k_stop = std::min<std::ptrdiff_t>(ib[q + 1], k1);
      for (; k < k_stop; ++k) {
        s_f[0] += fbx[k - k0];
        s_f[1] += fby[k - k0];
        s_f[2] += fbz[k - k0];
        if constexpr (F && R) {
          s_t[0] += tix[k - k0];
          s_t[1] += tiy[k - k0];
          s_t[2] += tiz[k - k0];
        }
      }
    }
    // The reactions on j, in pair order: in large scenes (add_reactions) added here when j
    // is an earlier sphere of this thread (whose i side is stored by now: every sphere before
    // the block's last i is finished above), otherwise left to the gather (PairList::j_index,
    // build_j_side), which reads the pair's force and j-torque. A crossing j is read at its halo
    // copy, an index past every sphere's. The other pairs' forces are stored only with keep_all.
    for (std::ptrdiff_t k = k0; k < k1; ++k) {
      const std::int32_t j = pj[k];
      const double gx = fbx[k - k0], gy = fby[k - k0], gz = fbz[k - k0];
      if (add_reactions && j < pi[k]) {
        pfx[j] -= gx;
        pfy[j] -= gy;
        pfz[j] -= gz;
        if constexpr (F && R) {
          ptx[j] += tbx[k - k0];
          pty[j] += tby[k - k0];
          ptz[j] += tbz[k - k0];
        }
        if (!keep_all) continue;
      } else if constexpr (F && R) {
        tjx[k] = tbx[k - k0];
        tjy[k] = tby[k - k0];
        tjz[k] = tbz[k - k0];
      }
      fx[k] = gx;
      fy[k] = gy;
      fz[k] = gz;
    }
  }
  while (q < own_b) finish();  // the last sphere with pairs, and those after it without
  return f2_max;
}

template <bool F, bool R, bool D>
double pair_kernel_impl(Simulation& s, std::ptrdiff_t a, std::ptrdiff_t b) {
  auto run = [&]<bool Multi, bool Uniform>() {
    return pair_loop<F, R, D, Multi, Uniform>(s.p_, s.pairs_, s.params.dt, s.coef_table_,
                                              s.sphere_material_, s.uniform_, s.prefetch_far_,
                                              s.add_reactions_, s.results_read_, a, b);
  };
  const bool multi = s.sphere_material_ < 0, uniform = s.uniform_.on;
  if (multi)
    return uniform ? run.template operator()<true, true>() : run.template operator()<true, false>();
  return uniform ? run.template operator()<false, true>() : run.template operator()<false, false>();
}

// The candidates of one wall: the wall's geometry is loop invariant, so the loop vectorises
// like the pair loop; so are its coefficients when every sphere is of material `one`
// (Multi false, as in the pair loop). Returns the largest squared contact force.
template <bool F, bool R, bool D, bool Multi>
double wall_loop(const ParticleStore& p, WallContactList& wc, const PlanarWall& w,
                 std::int32_t begin, std::int32_t end, const CoefTable& t, std::int32_t one,
                 double dt) {
  const double px = w.point.x(), py = w.point.y(), pz = w.point.z();
  const double nx = w.normal.x(), ny = w.normal.y(), nz = w.normal.z();
  const double ux = w.u_axis.x(), uy = w.u_axis.y(), uz = w.u_axis.z();
  const double qx = w.v_axis.x(), qy = w.v_axis.y(), qz = w.v_axis.z();
  const double wvx = w.velocity.x(), wvy = w.velocity.y(), wvz = w.velocity.z();
  const double u_min = w.u_min, u_max = w.u_max, v_min = w.v_min, v_max = w.v_max;
  const std::uint32_t nmat = t.nmat, wmat = w.material;
  const SphereArrays a(p);
  const std::int32_t* __restrict part = wc.particle.data();
  double* __restrict sx = wc.sx.data();
  double* __restrict sy = wc.sy.data();
  double* __restrict sz = wc.sz.data();
  double* __restrict fx = wc.fx.data();
  double* __restrict fy = wc.fy.data();
  double* __restrict fz = wc.fz.data();
  double* __restrict tx = wc.tx.data();
  double* __restrict ty = wc.ty.data();
  double* __restrict tz = wc.tz.data();
  const double* __restrict ckn = t.kn.data();
  const double* __restrict ckt = t.kt.data();
  const double* __restrict ccn = t.cn.data();
  const double* __restrict cct = t.ct.data();
  const double* __restrict cmu = t.mu.data();
  const std::size_t row = Multi ? 0 : std::size_t(one) * nmat + wmat;  // one x the wall's
  const double kn0 = t.kn[row], kt0 = t.kt[row], cn0 = t.cn[row], ct0 = t.ct[row], mu0 = t.mu[row];
  double f2_max = 0.0;
#pragma omp simd reduction(max : f2_max)
  for (std::ptrdiff_t c = begin; c < end; ++c) {
    const std::int32_t i = part[c];
    const double ex = a.x[i] - px, ey = a.y[i] - py, ez = a.z[i] - pz;
    const double dist = ex * nx + ey * ny + ez * nz;
    // The extent test always runs (an unbounded wall's limits are infinite): a branch on
    // `bounded` here kept GCC from vectorising the loop for AVX2.
    const double u = ex * ux + ey * uy + ez * uz;
    const double v = ex * qx + ey * qy + ez * qz;
    const bool inside = u >= u_min && u <= u_max && v >= v_min && v <= v_max;
    const double delta = inside ? a.rad[i] - dist : -1.0;
    const double arm = a.rad[i] - 0.5 * delta;
    double wrx = 0, wry = 0, wrz = 0;
    if constexpr (R) {
      wrx = arm * a.wx[i];
      wry = arm * a.wy[i];
      wrz = arm * a.wz[i];
    }
    const double m_star = a.im[i] > 0.0 ? 1.0 / a.im[i] : 0.0;
    ContactCoef cf{kn0, kt0, cn0, ct0, mu0};
    if constexpr (Multi) {
      const std::uint32_t m = a.mat[i] * nmat + wmat;
      cf = ContactCoef{ckn[m], ckt[m], ccn[m], cct[m], cmu[m]};
    }
    double s0 = sx[c], s1 = sy[c], s2 = sz[c];
    const ContactForce f =
        hertz_mindlin<F, R, D>(nx, ny, nz, delta, a.vx[i] - wvx, a.vy[i] - wvy, a.vz[i] - wvz, wrx,
                               wry, wrz, a.rad[i], m_star, cf, dt, s0, s1, s2);
    sx[c] = s0;
    sy[c] = s1;
    sz[c] = s2;
    fx[c] = f.fx;
    fy[c] = f.fy;
    fz[c] = f.fz;
    const double f2 = f.fx * f.fx + f.fy * f.fy + f.fz * f.fz;
    f2_max = f2 > f2_max ? f2 : f2_max;
    if constexpr (F && R) {
      tx[c] = -arm * (ny * f.ftz - nz * f.fty);
      ty[c] = -arm * (nz * f.ftx - nx * f.ftz);
      tz[c] = -arm * (nx * f.fty - ny * f.ftx);
    }
  }
  return f2_max;
}

template <bool F, bool R, bool D>
double wall_kernel_impl(Simulation& s) {
  WallContactList& wc = s.wall_contacts_;
  const std::int32_t one = s.sphere_material_;
  // Each thread takes the candidates whose sphere it owns (candidates are sorted by sphere):
  // the kinematics it reads were written by its own core.
  const auto [own_a, own_b] = s.partition_.mine(std::ptrdiff_t(s.p_.n_real));
  const std::int32_t* part = wc.particle.data();
  double f2_max = 0.0;
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const auto& wall = s.walls[w];
    const std::int32_t* first =
        std::lower_bound(part + wc.wall_begin[w], part + wc.wall_begin[w + 1], own_a);
    const std::int32_t* last = std::lower_bound(first, part + wc.wall_begin[w + 1], own_b);
    const std::int32_t b = std::int32_t(first - part), e = std::int32_t(last - part);
    f2_max = std::max(
        f2_max,
        one < 0 ? wall_loop<F, R, D, true>(s.p_, wc, wall, b, e, s.coef_table_, one, s.params.dt)
                : wall_loop<F, R, D, false>(s.p_, wc, wall, b, e, s.coef_table_, one, s.params.dt));
  }
  return f2_max;
}

namespace {
template <bool F, bool R, bool D>
struct KernelTable {
  static double pairs(Simulation& s, std::ptrdiff_t a, std::ptrdiff_t b) {
    return pair_kernel_impl<F, R, D>(s, a, b);
  }
  static double wall(Simulation& s) { return wall_kernel_impl<F, R, D>(s); }
};
}  // namespace

void Simulation::choose_kernel() {
  const KernelFeatures f = features_;
  // The scene picks one instance once (DESIGN.md "One kernel per scene").
  const int key = (f.friction ? 4 : 0) | (f.rotation ? 2 : 0) | (f.damping ? 1 : 0);
  switch (key) {
#define DEM_KERNEL_CASE(K, F, R, D)              \
  case K:                                        \
    pair_kernel_ = &KernelTable<F, R, D>::pairs; \
    wall_kernel_ = &KernelTable<F, R, D>::wall;  \
    break;
    DEM_KERNEL_CASE(0, false, false, false)
    DEM_KERNEL_CASE(1, false, false, true)
    DEM_KERNEL_CASE(2, false, true, false)
    DEM_KERNEL_CASE(3, false, true, true)
    DEM_KERNEL_CASE(4, true, false, false)
    DEM_KERNEL_CASE(5, true, false, true)
    DEM_KERNEL_CASE(6, true, true, false)
    DEM_KERNEL_CASE(7, true, true, true)
#undef DEM_KERNEL_CASE
  }
}

void Simulation::pair_forces() {
  const auto [a, b] = partition_.mine(std::ptrdiff_t(p_.n_real));
  thread_max_[std::size_t(omp_get_thread_num()) * kPad + kPairF2] = pair_kernel_(*this, a, b);
}

void Simulation::wall_forces() {
  thread_max_[std::size_t(omp_get_thread_num()) * kPad + kWallF2] = wall_kernel_(*this);
}

void Simulation::wall_totals() {
  // Each wall sums its own entries in order: the same totals whatever the thread count.
  const WallContactList& wc = wall_contacts_;
  const std::ptrdiff_t nw = static_cast<std::ptrdiff_t>(walls.size());
#pragma omp for schedule(static) nowait
  for (std::ptrdiff_t w = 0; w < nw; ++w) {
    PlanarWall& wl = walls[w];
    Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
    std::size_t contacts = 0;
    for (std::int32_t c = wc.wall_begin[w]; c < wc.wall_begin[w + 1]; ++c) {
      const Vec3 f(wc.fx[c], wc.fy[c], wc.fz[c]);
      if (f.x() == 0.0 && f.y() == 0.0 && f.z() == 0.0) continue;
      const std::int32_t i = wc.particle[c];
      const Vec3 xi(p_.x[i], p_.y[i], p_.z[i]);
      const Vec3 cp = xi - (xi - wl.point).dot(wl.normal) * wl.normal;  // on the plane
      force -= f;
      torque -= (cp - wl.point).cross(f);
      ++contacts;
    }
    wl.force = force;
    wl.torque = torque;
    wl.contacts = contacts;
  }
}

// The reactions the pair loop left (PairList::j_index: a ghost's, a sphere's from an earlier
// sphere on the axis, or from another thread's), the ghosts' totals and the walls, added to
// the sums the pair loop stored, for the calling thread's share of the spheres: first their
// ghosts' totals, then the spheres. Each sphere's sum is in the order of pair_list.hpp.
void Simulation::gather_forces() {
  const auto [a, b] = partition_.mine(std::ptrdiff_t(p_.n_real));
  const std::ptrdiff_t nr = static_cast<std::ptrdiff_t>(p_.n_real);
  const PairList& pl = pairs_;
  const bool torques = features_.friction && features_.rotation;
  // A crossing pair's reaction is read from its copy in the force tail (j_gather).
  const std::int32_t* j_at = pl.j_gather.empty() ? pl.j_index.data() : pl.j_gather.data();
  const std::int32_t* jb = pl.j_begin.data();
  auto j_side = [&](std::ptrdiff_t q, double* f, double* t) {
    for (std::int32_t m = jb[q]; m < jb[q + 1]; ++m) {
      const std::int32_t k = j_at[m];
      f[0] -= pl.fx[k];
      f[1] -= pl.fy[k];
      f[2] -= pl.fz[k];
      if (torques) {
        t[0] += pl.tjx[k];
        t[1] += pl.tjy[k];
        t[2] += pl.tjz[k];
      }
    }
  };
  // The ghosts are listed by owner: those of [a, b) are one range.
  const std::ptrdiff_t g0 = nr + ghost_begin_[a], g1 = nr + ghost_begin_[b];
  if (g1 > g0) {
    const ImageGroup& g = ghosts_->images();
    // Ghost totals, rotated back into the owner's frame: R(-k) f.
    for (std::ptrdiff_t q = g0; q < g1; ++q) {
      double f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
      j_side(q, f, t);
      const Mat3& rb = g.rotation[g.inverse(p_.ghost_image[q - nr])];
      p_.fx[q] = rb(0, 0) * f[0] + rb(0, 1) * f[1] + rb(0, 2) * f[2];
      p_.fy[q] = rb(1, 0) * f[0] + rb(1, 1) * f[1] + rb(1, 2) * f[2];
      p_.fz[q] = rb(2, 0) * f[0] + rb(2, 1) * f[1] + rb(2, 2) * f[2];
      p_.tx[q] = rb(0, 0) * t[0] + rb(0, 1) * t[1] + rb(0, 2) * t[2];
      p_.ty[q] = rb(1, 0) * t[0] + rb(1, 1) * t[1] + rb(1, 2) * t[2];
      p_.tz[q] = rb(2, 0) * t[0] + rb(2, 1) * t[1] + rb(2, 2) * t[2];
    }
    mark_phase(Phase::Periodic);
  }
  const WallContactList& wc = wall_contacts_;
  const std::int32_t* gb = ghost_begin_.data();
  const std::int32_t* wb = wc.p_begin.data();
  for (std::ptrdiff_t q = a; q < b; ++q) {
    // Most spheres have nothing left to add: their sums are final as the pair loop left them.
    if (jb[q] == jb[q + 1] && gb[q] == gb[q + 1] && wb[q] == wb[q + 1]) continue;
    double f[3] = {p_.fx[q], p_.fy[q], p_.fz[q]}, t[3] = {p_.tx[q], p_.ty[q], p_.tz[q]};
    j_side(q, f, t);
    for (std::ptrdiff_t gq = nr + gb[q]; gq < nr + gb[q + 1]; ++gq) {
      f[0] += p_.fx[gq];
      f[1] += p_.fy[gq];
      f[2] += p_.fz[gq];
      t[0] += p_.tx[gq];
      t[1] += p_.ty[gq];
      t[2] += p_.tz[gq];
    }
    for (std::int32_t u = wb[q]; u < wb[q + 1]; ++u) {
      const std::int32_t c = wc.p_index[u];
      f[0] += wc.fx[c];
      f[1] += wc.fy[c];
      f[2] += wc.fz[c];
      t[0] += wc.tx[c];
      t[1] += wc.ty[c];
      t[2] += wc.tz[c];
    }
    p_.fx[q] = f[0];
    p_.fy[q] = f[1];
    p_.fz[q] = f[2];
    p_.tx[q] = t[0];
    p_.ty[q] = t[1];
    p_.tz[q] = t[2];
  }
}

// A sphere's squared displacement since the rebuild: the one expression of the kick's
// measurement and of Simulation::measure_displacement2 (the same bits either way).
inline double displacement2(double x, double y, double z, double x0, double y0, double z0) {
  const double dx = x - x0, dy = y - y0, dz = z - z0;
  return dx * dx + dy * dy + dz * dz;
}

// The half kick of the spheres [a, b): v += h (f/m + g), w += h t/I, with Cundall's local
// damping and global damping applied to f and t first; with Drift, then x += dt v (and with
// Rot, rot += dt w), returning the largest squared speed after the kick and, with Measure,
// the largest squared displacement since the last rebuild (Kicked; zero otherwise). Without
// Measure the pass reads no x0, y0, z0 and without Rot it neither reads nor writes the
// accumulated rotation: 72 bytes a sphere less, 5.7 ns a sphere-step at 256k spheres
// (docs/performance.md, 22 December 2026, third session; Simulation::advance bounds the
// displacement instead). With
// Close, the closing half kick of the step before (deferred by Simulation::run) comes first:
// velocity Verlet's two half kicks on the same force, one after the other, in one pass
// over the arrays instead of two (the same operations in the same order: the same bits).
// Vectorised (`omp simd` over restrict pointers): the same operations in the same order as
// a scalar loop, so the same bits.
template <bool Damp, bool Drift, bool Close, bool Measure, bool Rot>
Kicked kick_range(ParticleStore& p, const SimulationParams& params, std::ptrdiff_t a,
                  std::ptrdiff_t b) {
  const double h = 0.5 * params.dt, dt = params.dt;
  const double gx = params.gravity.x(), gy = params.gravity.y(), gz = params.gravity.z();
  const double ld = params.local_damping, gd = params.global_damping;
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict wx = p.wx.data();
  double* __restrict wy = p.wy.data();
  double* __restrict wz = p.wz.data();
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  double* __restrict rx = p.rotx.data();
  double* __restrict ry = p.roty.data();
  double* __restrict rz = p.rotz.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict fz = p.fz.data();
  const double* __restrict tx = p.tx.data();
  const double* __restrict ty = p.ty.data();
  const double* __restrict tz = p.tz.data();
  const double* __restrict x0 = p.x0.data();
  const double* __restrict y0 = p.y0.data();
  const double* __restrict z0 = p.z0.data();
  const double* __restrict inv_m = p.inv_mass.data();
  const double* __restrict inv_i = p.inv_inertia.data();
  const std::uint8_t* __restrict flags = p.flags.data();
  // Cundall's local damping opposes the velocity with a fraction of the unbalanced force,
  // gravity included (with the contact force alone, a sphere resting under gravity would
  // chatter at ld |f| dt / m: tests/test_long_run.cpp found it); global damping is a drag
  // proportional to mass and velocity.
  auto damped = [&](double f, double m_g, double v, double m) {
    const double net = f + m_g;
    return f - (ld * std::abs(net) * double((v > 0) - (v < 0)) + gd * m * v);
  };
  double max_d2 = 0.0, max_v2 = 0.0;
#pragma omp simd reduction(max : max_d2, max_v2)
  for (std::ptrdiff_t q = a; q < b; ++q) {
    const double im = inv_m[q], ii = inv_i[q];
    const bool moves = im > 0.0, on_axis = flags[q] & kOnAxis;
    double u0 = vx[q], u1 = vy[q], u2 = vz[q], s0 = wx[q], s1 = wy[q], s2 = wz[q];
    // The half kicks of (u, s) by this step's force and torque: with Close, the step
    // before's closing one, then this step's opening one. (A loop, not a lambda over the
    // loop's locals: that version's pass took twice as long at 4k, docs/performance.md.)
    for (int pass = Close ? 0 : 1; pass < 2; ++pass) {
      double f0 = fx[q], f1 = fy[q], f2 = fz[q];
      double t0 = tx[q], t1 = ty[q], t2 = tz[q];
      if constexpr (Damp) {
        const double m = im > 0.0 ? 1.0 / im : 0.0;
        const double iner = ii > 0.0 ? 1.0 / ii : 0.0;
        f0 = damped(f0, m * gx, u0, m);
        f1 = damped(f1, m * gy, u1, m);
        f2 = damped(f2, m * gz, u2, m);
        t0 = damped(t0, 0.0, s0, iner);
        t1 = damped(t1, 0.0, s1, iner);
        t2 = damped(t2, 0.0, s2, iner);
      }
      u0 = moves ? u0 + h * (f0 * im + gx) : u0;
      u1 = moves ? u1 + h * (f1 * im + gy) : u1;
      u2 = moves ? u2 + h * (f2 * im + gz) : u2;
      u0 = on_axis ? 0.0 : u0;
      u1 = on_axis ? 0.0 : u1;
      s0 = s0 + h * t0 * ii;
      s1 = s1 + h * t1 * ii;
      s2 = s2 + h * t2 * ii;
    }
    vx[q] = u0;
    vy[q] = u1;
    vz[q] = u2;
    wx[q] = s0;
    wy[q] = s1;
    wz[q] = s2;
    if constexpr (Drift) {
      const double xn = x[q] + dt * u0, yn = y[q] + dt * u1, zn = z[q] + dt * u2;
      x[q] = xn;
      y[q] = yn;
      z[q] = zn;
      if constexpr (Rot) {
        rx[q] += dt * s0;
        ry[q] += dt * s1;
        rz[q] += dt * s2;
      }
      if constexpr (Measure) {
        const double d2 = displacement2(xn, yn, zn, x0[q], y0[q], z0[q]);
        max_d2 = d2 > max_d2 ? d2 : max_d2;
      }
      const double v2 = u0 * u0 + u1 * u1 + u2 * u2;
      max_v2 = v2 > max_v2 ? v2 : max_v2;
    }
  }
  return Kicked{max_d2, max_v2};
}

template <bool Drift, bool Close, bool Measure, bool Rot>
Kicked kick_spheres(ParticleStore& p, const SimulationParams& params, std::ptrdiff_t a,
                    std::ptrdiff_t b) {
  return params.local_damping > 0.0 || params.global_damping > 0.0
             ? kick_range<true, Drift, Close, Measure, Rot>(p, params, a, b)
             : kick_range<false, Drift, Close, Measure, Rot>(p, params, a, b);
}

void Simulation::half_kick() {
  const auto [a, b] = partition_.mine(std::ptrdiff_t(p_.n_real));
  kick_spheres<false, false, false, false>(p_, params, a, b);
}

Kicked Simulation::kick_drift_range(std::ptrdiff_t a, std::ptrdiff_t b) {
  // With a closing half kick pending (Simulation::run), it goes first, in the same pass.
  auto kick = [&]<bool Close>() {
    const bool measure = displacement_measured_, rot = params.accumulate_rotation;
    if (measure)
      return rot ? kick_spheres<true, Close, true, true>(p_, params, a, b)
                 : kick_spheres<true, Close, true, false>(p_, params, a, b);
    return rot ? kick_spheres<true, Close, false, true>(p_, params, a, b)
               : kick_spheres<true, Close, false, false>(p_, params, a, b);
  };
  return kick_pending_ ? kick.template operator()<true>() : kick.template operator()<false>();
}

double Simulation::measure_displacement2() const {
  const ParticleStore& p = p_;
  const std::ptrdiff_t n = std::ptrdiff_t(p.n_real);
  const double *x = p.x.data(), *y = p.y.data(), *z = p.z.data();
  const double *x0 = p.x0.data(), *y0 = p.y0.data(), *z0 = p.z0.data();
  double max_d2 = 0.0;
#pragma omp simd reduction(max : max_d2)
  for (std::ptrdiff_t q = 0; q < n; ++q) {
    const double d2 = displacement2(x[q], y[q], z[q], x0[q], y0[q], z0[q]);
    max_d2 = d2 > max_d2 ? d2 : max_d2;
  }
  return max_d2;
}

void Simulation::kick_drift() {
  // One pass over the calling thread's share: kick, then drift. No barrier: the loops after it
  // in the same region (the ghost refresh) read only this thread's spheres.
  // Per-thread maxima; the largest is exact whatever the partition.
  const auto [a, b] = partition_.mine(std::ptrdiff_t(p_.n_real));
  const Kicked k = kick_drift_range(a, b);
  double* m = &thread_max_[std::size_t(omp_get_thread_num()) * kPad];
  m[kDisp2] = k.d2;
  m[kSpeed2] = k.v2;
}

void Simulation::fused_step_pass() {
  // The calling thread's share in blocks of params.fused_block spheres: each block kicked and
  // drifted, then the pairs of its spheres computed while their kinematics and forces are in
  // the caches. Every j of a block's pairs is an earlier sphere (j < i, pair_list.hpp), moved
  // by then; the reactions go only to earlier spheres, never to a block not yet kicked. The
  // same operations in the same order as kick_drift() followed by pair_forces().
  const auto [a, b] = partition_.mine(std::ptrdiff_t(p_.n_real));
  const std::ptrdiff_t block = std::max<std::ptrdiff_t>(params.fused_block, 1);
  Kicked k{0.0, 0.0};
  double f2 = 0.0;
  for (std::ptrdiff_t b0 = a; b0 < b; b0 += block) {
    const std::ptrdiff_t b1 = std::min(b0 + block, b);
    const Kicked kb = kick_drift_range(b0, b1);
    k.d2 = std::max(k.d2, kb.d2);
    k.v2 = std::max(k.v2, kb.v2);
    f2 = std::max(f2, pair_kernel_(*this, b0, b1));
  }
  double* m = &thread_max_[std::size_t(omp_get_thread_num()) * kPad];
  m[kDisp2] = k.d2;
  m[kSpeed2] = k.v2;
  m[kPairF2] = f2;
}

}  // namespace dem
