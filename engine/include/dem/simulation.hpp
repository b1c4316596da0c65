// The simulation: particle store, materials, walls, pair list and the time step.
//
// One step (velocity Verlet, DESIGN.md "Steps of one time step"):
//   half kick + drift -> walls move -> rebuild if needed (wrap, reorder, ghosts, cells,
//   pairs, history merge) or refresh ghosts -> pair kernel -> gather -> ghost forces back to
//   owners -> walls -> force contributors (membrane, ...) -> half kick -> step hooks
//   (controllers) -> outputs (the caller's).
#pragma once
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/images.hpp"
#include "dem/material.hpp"
#include "dem/pair_list.hpp"
#include "dem/particles.hpp"
#include "dem/partition.hpp"
#include "dem/timer.hpp"
#include "dem/vec3.hpp"
#include "dem/wall.hpp"

namespace cereal {
class BinaryOutputArchive;
class BinaryInputArchive;
}  // namespace cereal

namespace dem {

class Simulation;

/// Checkpoint state of a scene part (state_io.hpp). A part whose behaviour depends on
/// anything it changes while running must override both, or a restart is not exact.
class Stateful {
 public:
  virtual ~Stateful() = default;
  /// A short name, checked on restart: the checkpoint's parts must match the scene's.
  virtual const char* state_name() const { return "stateless"; }
  virtual void save_state(cereal::BinaryOutputArchive&) const {}
  virtual void load_state(cereal::BinaryInputArchive&) {}
};

/// A part of a scene that adds forces every step after the walls (the membrane, ...).
class ForceContributor : public Stateful {
 public:
  /// Serial part (checks, updates): one thread runs it while the others wait.
  virtual void add_forces(Simulation& sim) = 0;
  /// Then every thread of the force region runs this, for loops shared out with an orphaned
  /// `#pragma omp for nowait` or over the thread's share of the spheres; the engine puts a
  /// barrier after it. The same bits for any thread count.
  virtual void add_forces_shared(Simulation& /*sim*/) {}
  virtual Phase phase() const { return Phase::Membrane; }
};

/// A part of a scene that acts after each step (platen controllers, servos).
class StepHook : public Stateful {
 public:
  virtual void after_step(Simulation& sim) = 0;
};

struct SimulationParams {
  double dt = 0.0;              // time step [s]
  double skin = 0.0;            // Verlet skin [m]
  Vec3 gravity{0, 0, 0};        // [m/s^2]; zero unless the scene asks
  int reorder_every = 1;        // reorder along a space-filling curve every N rebuilds (0: never)
  double local_damping = 0.0;   // Cundall's non-viscous local damping coefficient (0: off)
  double global_damping = 0.0;  // viscous global damping rate [1/s] (0: off)
  // Threads are used only with at least this many spheres each: for a small scene the
  // fork and barrier costs exceed the work (results are the same either way).
  int min_particles_per_thread = 1000;
  // The pair loop with one radius and mass as constants when every sphere has them (the same
  // results; false forces the per-pair reads, for tests).
  bool uniform_spheres_kernel = true;
  // The contact loops with the coefficients as constants when every sphere is of one
  // material (the same results; false forces the per-contact table reads, for tests).
  bool one_material_kernel = true;
  // From this many spheres (with ghosts) on, the pair loop prefetches the kinematics of the j
  // that are far from i along the space-filling curve, a block ahead (measured faster at 64k
  // and 256k spheres, slower at 4k and 16k, where the arrays are in the caches;
  // docs/performance.md). A hint only: the results are the same.
  std::size_t prefetch_from_spheres = 32768;
  // From this many spheres (with ghosts) on, the pair loop adds the reaction on an earlier
  // sphere of its thread itself; below, the gather adds every reaction (the same order, so
  // the same bits). Measured: at 256k spheres the pair loop's adding saves 17-27% of the
  // step (the pair forces and j-torques stay out of memory; 18 December 2026, fifth
  // session); since the fused step it is ahead at 4k too (9% at 1 thread, 3% at 2) and in
  // two of three pairs of default triaxial runs (4% on average; docs/performance.md,
  // 22 December 2026), so it is always on by default. The gather-only path stays for tests.
  std::size_t add_reactions_from_spheres = 0;
  // The split of the spheres among the threads, set with the thread halo (at each neighbour
  // rebuild, and between rebuilds when a thread's time is 2% above the mean over 200 steps):
  // with balance_threads, each thread's share moves half the way to its measured speed in
  // the pair and wall loops, so that a thread on a slower or busier core gets fewer spheres;
  // otherwise equal. thread_weights, when it has one weight per thread of the team, fixes
  // the shares instead (tests, benchmarks). The results are the same for any split.
  bool balance_threads = true;
  std::vector<double> thread_weights;
  // The fused step (Simulation::run, one thread, no ghosts and no force contributor): the
  // kick and drift and the pair loop in one pass over blocks of this many spheres, on the
  // steps that cannot need a neighbour rebuild (Simulation::fusion_safe); 0: never. The
  // same bits either way (docs/performance.md, 22 December 2026).
  std::ptrdiff_t fused_block = 1024;
  // The skin check: with bound_displacement, the kick measures every sphere's displacement
  // since the rebuild only once a bound on the largest one (the last measured value plus
  // dt times each step's largest speed) could be past need_rebuild's limit; until then it
  // reads no x0, y0, z0. The same rebuilds, so the same bits; false measures every step
  // (tests). Simulation::advance.
  bool bound_displacement = true;
  // The accumulated rotation (ParticleStore::rotx, roty, rotz) is integrated only when
  // this is set; nothing in the dynamics reads it, only the dumps (a scene without dumps
  // turns it off: scene.cpp).
  bool accumulate_rotation = true;
};

/// The kick-and-drift pass's maxima over its spheres: the squared displacement since the
/// last rebuild (zero when the pass does not measure it: SimulationParams::bound_displacement)
/// and the squared speed after the kick.
struct Kicked {
  double d2, v2;
};

struct RunCounters {
  std::uint64_t step = 0;
  double time = 0.0;
  std::uint64_t rebuilds = 0;
  std::uint64_t last_rebuild_step = 0;
};

class Simulation {
 public:
  Simulation();
  ~Simulation();

  // ---- set-up -------------------------------------------------------------------------
  MaterialTable materials;
  SimulationParams params;
  std::vector<PlanarWall> walls;

  /// Adds a particle; returns its index (before any reordering).
  std::size_t add_particle(std::uint64_t id, const Vec3& pos, double radius, std::uint32_t material,
                           const Vec3& vel = Vec3::Zero(), const Vec3& spin = Vec3::Zero());
  void set_ghost_source(std::unique_ptr<GhostSource> src);
  const GhostSource* ghost_source() const { return ghosts_.get(); }
  void add_force_contributor(std::shared_ptr<ForceContributor> c);
  void add_step_hook(std::shared_ptr<StepHook> h);
  bool has_force_contributors() const { return !contributors_.empty(); }

  /// Computes masses, chooses the kernel, builds the neighbour list and the first forces.
  /// Must be called once after set-up and before step().
  void initialise();
  bool initialised() const { return initialised_; }

  /// Rayleigh time step: min over particles of pi r sqrt(rho/G)/(0.1631 nu + 0.8766),
  /// with the scaled density. Valid before initialise().
  double rayleigh_time_step() const;
  /// Hertz contact duration 2.87 (m*^2/(R* E*^2 v))^(1/5) of two of the smallest
  /// particles of the stiffest material, at impact speed v.
  double hertz_contact_duration(double v) const;

  // ---- stepping -----------------------------------------------------------------------
  void step();
  /// `steps` steps; the same results as as many step() calls, but without step hooks each
  /// closing half kick but the last is fused into the next step's kick and drift.
  void run(std::uint64_t steps);
  /// Forces a neighbour rebuild at the next step.
  void request_rebuild() { rebuild_requested_ = true; }
  /// Multiplies every radius by `factor` (radius expansion during specimen generation),
  /// with masses and inertias following, and rebuilds the neighbour list at the next step.
  /// Contact springs are kept: Mindlin's stiffness follows the new overlap by itself.
  void scale_radii(double factor);
  /// The phases of a step on their own, for benchmarks and tests.
  void rebuild();
  void compute_forces();
  /// One phase on its own in a parallel region (benchmarks).
  void run_phase(Phase p);

  // ---- state ----------------------------------------------------------------------------
  /// The fraction of the spheres each thread works on (params.balance_threads).
  std::vector<double> thread_split() const { return partition_.fractions(); }
  ParticleStore& particles() { return p_; }
  const ParticleStore& particles() const { return p_; }
  const PairList& pairs() const { return pairs_; }
  const WallContactList& wall_contacts() const { return wall_contacts_; }
  const RunCounters& counters() const { return counters_; }
  /// At least the largest displacement of a sphere since the last neighbour rebuild, as of the
  /// last drift (0 right after a rebuild): the value the kicks measured, or the skin check's
  /// bound on it (SimulationParams::bound_displacement). Exact only while they measure;
  /// measure_displacement2() is the exact value.
  double displacement_bound_since_rebuild() const { return std::sqrt(max_disp2_); }
  /// The largest squared displacement since the last rebuild, measured: a pass over the real
  /// spheres with the kick's expression.
  double measure_displacement2() const;
  PhaseTimers& timers() { return timers_; }
  const PhaseTimers& timers() const { return timers_; }
  KernelFeatures features() const { return features_; }
  /// Whether the pair loop runs with one radius and mass as constants (since the last rebuild).
  const UniformSpheres& uniform_spheres() const { return uniform_; }
  /// The one material of every sphere (the contact loops then read their coefficients as
  /// constants), or -1 when they differ.
  std::int32_t sphere_material() const { return sphere_material_; }
  /// Whether the pair loop prefetches its far j (SimulationParams::prefetch_from_spheres).
  bool prefetches_far() const { return prefetch_far_; }
  /// Whether the pair loop adds reactions itself (SimulationParams::add_reactions_from_spheres).
  bool pair_loop_adds_reactions() const { return add_reactions_; }
  /// The steps run as fused steps (SimulationParams::fused_block) since the start.
  std::uint64_t fused_steps() const { return fused_steps_; }
  /// The steps whose skin check used the displacement bound, not a measurement
  /// (SimulationParams::bound_displacement), since the start.
  std::uint64_t bounded_steps() const { return bounded_steps_; }
  /// Overrides the kernel chosen from the scene (for tests and benchmarks).
  void force_features(const KernelFeatures& f);

  // ---- checkpoints (state_io.hpp, docs/reliability.md) ---------------------------------
  /// Writes everything the next steps depend on: the particle store with its ghosts, the
  /// pair and wall-contact lists in their order (with springs and last forces), the walls,
  /// the counters, the parameters that controllers change, then each force contributor
  /// and step hook in order. Materials and kernel choice come from the scene.
  void save_state(cereal::BinaryOutputArchive& ar) const;
  /// Reads what save_state wrote over an initialised simulation of the same scene; throws
  /// std::runtime_error naming what does not match (particle count, walls, parts).
  void load_state(cereal::BinaryInputArchive& ar);

  // ---- measurements (not in the hot path) ---------------------------------------------
  double kinetic_energy_translational() const;
  double kinetic_energy_rotational() const;
  double elastic_energy() const;  // sphere–sphere and sphere–wall contacts
  /// Touching sphere–sphere contacts per wedge, weighted as pair_weight() says.
  double contact_count() const;
  /// How much of a pair belongs to this domain: 1, except in a periodic wedge of n sectors
  /// 1/2 for a sphere and its own image half way round (one contact per two copies of the
  /// full cylinder) and 1/n for a pair with a sphere on the axis (shared by n wedges).
  double pair_weight(std::size_t k) const;
  /// 1, or 1/n for a sphere on the axis of an n-sector wedge (shared by n wedges).
  double particle_weight(std::size_t q) const;
  /// Sum over touching sphere–sphere contacts of f (x) l (force on i, branch l = x_i - x_j),
  /// so that sigma = this / V is the Love–Weber stress, compression positive.
  Mat3 contact_virial() const;
  /// The same over the touching sphere–wall contacts, with the branch from the contact point
  /// on the wall to the sphere's centre: the part of the Love–Weber sum a wall-bounded volume
  /// adds at its walls (platens give only the z column, radial walls the horizontal ones).
  Mat3 wall_virial() const;
  /// Sum over the touching sphere–wall contacts of f (x) x_c, x_c the contact point on the
  /// wall (weighted as wall_virial): the walls' moment about the origin. With the two above,
  /// contact_virial + wall_virial + wall_moment = sum over spheres of (contact force) (x) x,
  /// exactly; in equilibrium that is minus the moment of every other force (a membrane's).
  /// Its horizontal trace is the walls' friction alone when the walls pass through the z axis
  /// or are horizontal (the normal force of such a wall has no horizontal moment about it).
  Mat3 wall_moment() const;
  /// Sum over the wall's touching contacts of dF_n/d(delta) = 2 E* sqrt(R* delta).
  double wall_normal_stiffness(std::size_t wall) const;
  /// Volume that the walls enclose when six walls form an axis-aligned box; 0 otherwise.
  double wall_enclosed_volume() const;
  /// Bytes held by the engine's per-particle and per-contact arrays (capacities): the
  /// particle store with ghosts, the pair and wall-contact lists with their indexes, the
  /// ghost lists. The performance issue's memory figure (bench/scaling_sizes.sh).
  std::size_t memory_bytes() const;
  /// Whether real i comes first in the history key of a pair of real i and j (pair_list.hpp):
  /// the sphere on the axis, otherwise the lower id. The dumps write contacts in this order.
  bool key_first(std::int32_t i, std::int32_t j) const;
  /// Pair index range of real particle p in the i-side CSR.
  std::size_t index_of_id(std::uint64_t id) const;  // linear search; tests and tools only

 private:
  void compute_masses();
  /// wall_virial (about_origin false) or wall_moment (true).
  Mat3 wall_force_sum(bool about_origin) const;
  void choose_kernel();
  /// Whether j feels the reaction of pair (i, j) (a ghost may not: neighbour.cpp).
  bool j_feels(std::int32_t i, std::int32_t j) const;
  /// PairList::j_begin, j_index: the reactions that the pair loop leaves to the gather, for
  /// the thread `writer[q]` that writes each sphere and ghost q (build_thread_halo).
  void build_j_side(const std::vector<std::int32_t>& writer);
  /// ghost_begin_ from the ghosts' owners (ghosts are listed by owner).
  void index_ghosts_by_owner();
  /// The ghosts of the calling thread's share of the spheres follow their owners; no barrier.
  void refresh_ghosts();
  /// The thread halo for the current team (ParticleStore::halo_source, PairList::j_read):
  /// after a neighbour build, a restart, or a change of team size. Serial.
  void build_thread_halo();
  /// build_thread_halo if the team size changed since the halo was made.
  void ensure_thread_halo();
  /// The calling thread copies the kinematics of the spheres and ghosts it writes into their
  /// halo slots; no barrier (the pair loop that reads them comes after one).
  void refresh_halo();
  /// The calling thread copies the forces of its crossing pairs to the pair lists' tail for
  /// the other thread's gather; no barrier (the gather comes after one).
  void export_forces();
  void pair_forces();    // the calling thread's share
  void gather_forces();  // the calling thread's share, ghosts first
  void wall_forces();
  void wall_totals();
  // Inside a parallel region (orphaned worksharing loops):
  void half_kick();  // the calling thread's share, no barrier
  /// Half kick and drift of the calling thread's share, no barrier; leaves the thread's
  /// largest squared displacement since the rebuild and speed in thread_max_.
  void kick_drift();
  Kicked kick_drift_range(std::ptrdiff_t a, std::ptrdiff_t b);
  /// kick_drift() and pair_forces() in one pass, block by block (the fused step).
  void fused_step_pass();
  /// Whether this step's kick and drift certainly leave every sphere within half the skin of
  /// its position at the rebuild (and the walls within need_rebuild's limit), from the last
  /// step's maxima (thread_max_): then no rebuild can come between the drift and the pair
  /// loop, and the two may be fused.
  bool fusion_safe() const;
  /// The bounds fusion_safe uses that change only with the lists: the most pairs and wall
  /// candidates of one sphere, the largest inverse mass (each rebuild and restart).
  void measure_fusion_bounds();
  /// One step; with may_fuse (run(), after a step of the same call), fused when
  /// fusion_safe() and the scene allows (SimulationParams::fused_block). With `close` false, its
  /// closing half kick is left to the next step's kick_drift (kick_pending_), so that the state is
  /// settled only after a closing step.
  void advance(bool close, bool may_fuse = false);
  void forces_in_region();
  void mark_phase(Phase p);  // master: adds the time since the last mark to phase p
  void sync();               // a barrier; the master's wait at it is charged to Phase::Wait
  int team_size() const;
  /// With `ahead`, as the walls will be after this step's motion.
  bool need_rebuild(double max_disp2, bool ahead = false) const;
  template <class A>
  void core_state(A& ar);

  ParticleStore p_;
  bool kick_pending_ = false;  // the last step's closing half kick is deferred (run())
  // Something reads this step's contact results: every pair's force (PairList::fx, fy, fz),
  // which the pair loop then stores, and the walls' totals (PlanarWall::force, torque,
  // contacts), then summed; false only inside run(), for the steps whose results nothing reads.
  bool results_read_ = true;
  bool pairs_done_ = false;  // this step is fused: its pair forces are computed (advance)
  PairList pairs_;
  WallContactList wall_contacts_;
  std::unique_ptr<GhostSource> ghosts_;
  std::vector<std::shared_ptr<ForceContributor>> contributors_;
  std::vector<std::shared_ptr<StepHook>> hooks_;
  RunCounters counters_;
  PhaseTimers timers_;
  KernelFeatures features_;
  bool features_forced_ = false;
  bool initialised_ = false;
  bool rebuild_requested_ = false;
  // The largest squared displacement since the rebuild as the skin check knows it: measured
  // by the kicks while displacement_measured_, otherwise an upper bound (advance()).
  double max_disp2_ = 0.0;
  bool displacement_measured_ = true;
  // What a bound step adds for the rounding of the drift: a few ulps of the largest
  // coordinate (set at each rebuild).
  double displacement_margin_ = 0.0;
  static constexpr int kPad = 8;  // one cache line per thread
  // Per thread, at [t * kPad + stat]: this step's largest squared displacement since the
  // rebuild, speed after the kick, pair force and wall-contact force (the skin check and
  // fusion_safe's bound).
  enum Stat : int { kDisp2, kSpeed2, kPairF2, kWallF2 };
  std::vector<double> thread_max_;
  double largest(Stat s) const;  // over the threads
  int touch_max_ = 0;            // measure_fusion_bounds()
  int wall_touch_max_ = 0;
  double inv_mass_max_ = 0.0;
  std::uint64_t fused_steps_ = 0;
  std::uint64_t bounded_steps_ = 0;
  // The spheres' split among the threads (partition.hpp), and each thread's time in the
  // force pass's loops (not at its barrier) over busy_steps_ steps since the last split.
  Partition partition_;
  std::vector<double> thread_busy_;
  std::uint64_t busy_steps_ = 0;
  double region_start_ = 0.0;    // omp_get_wtime() as the force pass's region starts
  void split_spheres(int team);  // sets partition_ for a team (build_thread_halo)
  static constexpr std::uint64_t kBalanceSteps = 200;  // steps measured before a new split
  bool split_due() const;  // the threads' times in the force pass call for a new split
  PhaseTimers::clock::time_point mark_;
  std::vector<ContactCoef> coef_;      // per material pair, row-major
  CoefTable coef_table_;               // the same as a struct of arrays, for the pair loop
  UniformSpheres uniform_;             // one radius and mass: the pair loop's constants
  std::int32_t sphere_material_ = -1;  // every sphere's one material, or -1: the loops' rows
  bool prefetch_far_ = false;          // the prefetches of large scenes (pair loop)
  bool add_reactions_ = false;         // the pair loop adds reactions (build_j_side)
  void choose_pair_loop();  // uniform_, sphere_material_, prefetch_far_: each rebuild, restart
  // The ghosts of real p, listed by owner: indices n_real + [ghost_begin_[p], ghost_begin_[p+1]).
  std::vector<std::int32_t> ghost_begin_;
  // The halo slots that thread t refreshes: [halo_begin_[t], halo_begin_[t+1]), for a team of
  // halo_team_ threads (1: no halo).
  std::vector<std::int32_t> halo_begin_;
  int halo_team_ = 1;
  // The force-tail slots that thread t fills: [export_begin_[t], export_begin_[t+1]).
  std::vector<std::int32_t> export_begin_;
  // The pair loop over the i rows of the spheres [a, b).
  // Both kernels return their largest squared contact force.
  using PairKernel = double (*)(Simulation&, std::ptrdiff_t, std::ptrdiff_t);
  PairKernel pair_kernel_ = nullptr;
  template <bool F, bool R, bool D>
  friend double pair_kernel_impl(Simulation&, std::ptrdiff_t, std::ptrdiff_t);
  template <bool F, bool R, bool D>
  friend double wall_kernel_impl(Simulation&);
  using WallKernel = double (*)(Simulation&);
  WallKernel wall_kernel_ = nullptr;
};

}  // namespace dem
