// The stress-controlled flexible membrane (Cui, O'Sullivan & O'Neill 2007, "Implementation
// of stress-controlled cylindrical membrane", Figs 2 and 3; SPEC.md §3).
//
// Selection (Fig. 2): the membrane zone is the outer annulus one particle diameter thick,
// measured inwards from the outermost sphere surface, per band of height d (so that a
// bulging specimen keeps its membrane); a sphere in the zone is a membrane sphere unless it
// touches a sphere further out, i.e. one of its contact normals points radially outwards
// (within `outward_angle` of the outward radial direction).
// Areas (Fig. 3): the membrane sphere centres are unrolled onto S' (arc length R_c phi on the
// cylinder of radius R_c, the mean radius of their centres, and z) and each gets the area of
// its Voronoi cell, clipped exactly to the strip between the platens (voronoi_areas.hpp);
// between rigid radial walls the cells are clipped at the wedge ends too (the strip of twice
// the width with the points mirrored about one end is periodic and symmetric, so its cells
// end exactly on both end lines).
// Forces: every step each membrane sphere receives pressure * area, radially inwards,
// through its centre.
// Updates: the set and the areas are recomputed when a sphere has moved more than
// `displacement_limit` since the last update, or when the internal radial stress (less the
// walls' friction share: carried_stress) differs from the pressure by more than
// `stress_tolerance` (relative), checked every `check_interval` steps.
#pragma once
#include <cstdint>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "dem/simulation.hpp"

namespace dem::membrane {

struct MembraneParams {
  double pressure = 0.0;                      // confining pressure [Pa]
  double zone_thickness = 0.0;                // [m]; 0: one diameter of the largest sphere
  double outward_angle_deg = 45.0;            // a contact normal within this of outward excludes
  bool patch_envelope = true;                 // zone: envelope per patch, or per height band
  double displacement_limit = 0.0;            // [m]; 0: a tenth of the smallest radius
  double stress_tolerance = 0.05;             // relative |sigma_r - p| / p
  std::uint64_t check_interval = 100;         // steps between internal-stress checks
  int sectors = 1;                            // wedge of 2 pi / sectors (1: full cylinder)
  bool radial_walls = false;                  // the wedge ends are rigid walls, not periodic
  std::size_t bottom_wall = 0, top_wall = 1;  // the platens bounding the strip in z
};

/// What an update found (also written to membrane.csv and timeseries.csv).
struct MembraneUpdate {
  std::uint64_t step = 0;
  std::size_t spheres = 0;
  double radius = 0.0;          // R_c of the unrolled surface [m]
  double coverage_error = 0.0;  // |sum of cell areas - area of S'| / area of S'
  double carried_stress = 0.0;  // Membrane::carried_stress before the update [Pa]
  std::string trigger;          // "start", "displacement", "stress" or "consolidation"
};

/// The surface a selection works on: the angle phi of every sphere lies in [0, theta), and
/// periodic says whether phi = 0 and phi = theta are the same place (a periodic wedge or the
/// full cylinder) or rigid radial walls.
struct SelectionSector {
  double theta = 2.0 * std::numbers::pi;
  bool periodic = true;
  bool patch_envelope = true;  // false: one patch per height band, the whole circumference
};

/// Pure selection rule, for tests and tools: the membrane spheres. rho, phi, z: each sphere
/// centre's cylindrical coordinates; r: radius; has_outer_neighbour[k]: sphere k has a contact
/// whose normal points radially outwards (within the angle). A sphere is a membrane sphere
/// when it has no such contact and its outer edge rho + r lies within zone_thickness of the
/// outer envelope around it: the largest rho + r over its patch of the surface and the
/// patches next to it, each about zone_thickness high and (sector.patch_envelope) as wide,
/// or (otherwise) the whole circumference wide: the height bands of the first rule.
std::vector<bool> select_membrane(const std::vector<double>& rho, const std::vector<double>& phi,
                                  const std::vector<double>& z, const std::vector<double>& r,
                                  const std::vector<bool>& has_outer_neighbour,
                                  double zone_thickness, const SelectionSector& sector);

class Membrane : public ForceContributor {
 public:
  explicit Membrane(const MembraneParams& p);

  void add_forces(Simulation& sim) override;
  void add_forces_shared(Simulation& sim) override;
  Phase phase() const override { return Phase::Membrane; }
  const char* state_name() const override { return "membrane"; }
  void save_state(cereal::BinaryOutputArchive& ar) const override;
  void load_state(cereal::BinaryInputArchive& ar) override;

  /// Recomputes the membrane set and areas now.
  void update(Simulation& sim, const std::string& trigger);
  /// Internal radial stress: the mean horizontal normal stress (sigma_xx + sigma_yy)/2 of the
  /// Love–Weber average (1/V) sum f (x) l over the sphere–sphere and sphere–wall contacts
  /// (Simulation::contact_virial, wall_virial), V the wedge of
  /// radius R_c between the platens. (The radial component alone, with the radial direction
  /// at each contact, is lower by the hoop/radial anisotropy: 10% in tests/test_membrane.)
  double radial_stress(const Simulation& sim) const;
  /// The part of radial_stress that the membrane carries: radial_stress plus the horizontal
  /// trace of the walls' moment over 2V (Simulation::wall_moment), i.e. less the share of the
  /// platens' and radial walls' friction. It is (1/2V) times the horizontal trace of
  /// sum (contact force) (x) x over the spheres, so in equilibrium it is the membrane's own
  /// p sum(rho A)/(R_c sum A) = p whatever the walls' friction has locked in. The update
  /// trigger and the triaxial consolidation compare it with the pressure: the membrane cannot
  /// correct the friction's share, only its own.
  double carried_stress(const Simulation& sim) const;
  /// The mean horizontal normal stress (sigma_xx + sigma_yy)/2 of a Love–Weber sum over the
  /// volume radial_stress uses: radial_stress is this of contact_virial + wall_virial,
  /// carried_stress of that plus wall_moment (for a caller that has the sums already).
  double horizontal_stress(const Simulation& sim, const Mat3& sum) const;

  const MembraneParams& params() const { return p_; }
  /// Changes the pressure (the triaxial consolidation's ramp); the cells stay as they are.
  void set_pressure(double pressure);
  const MembraneUpdate& last_update() const { return last_; }
  std::uint64_t updates() const { return updates_; }
  std::size_t sphere_count() const { return members_.size(); }
  /// Ids and areas of the current membrane spheres (for dumps and plots).
  std::vector<std::uint64_t> member_ids(const Simulation& sim) const;
  const std::vector<double>& member_areas() const { return area_; }
  /// Cross-sectional area of the specimen from the membrane spheres: theta/2 times the
  /// cell-area-weighted mean of (rho + r)^2 over the membrane spheres, rho the distance of a
  /// centre from the axis and r its radius (the outer envelope the membrane wraps).
  double envelope_area(const Simulation& sim) const;
  /// Cross-sectional area of the surface the pressure acts on: theta/2 times the
  /// cell-area-weighted mean of rho^2 over the membrane spheres (their centres; S').
  double surface_area(const Simulation& sim) const;
  /// Total magnitude of the membrane forces on the spheres where they are now [N] (after a
  /// step: the forces that step applied).
  double total_force(const Simulation& sim) const;
  /// Lateral area of the unrolled surface S' at the last update [m^2].
  double lateral_area() const { return lateral_area_; }
  /// Writes the current membrane on S' as CSV: one row per cell vertex
  /// (id, s, z of the sphere, its area and force, vertex index, vertex s and z).
  void write_cells(const Simulation& sim, const std::string& path) const;
  /// Log of every update so far.
  const std::vector<MembraneUpdate>& history() const { return history_; }

 private:
  void remap_after_rebuild(const Simulation& sim);
  /// Has some sphere moved more than displacement_limit since the last update?
  bool displaced_beyond_limit(const Simulation& sim);
  template <class A>
  void state(A& ar);
  MembraneParams p_;
  std::vector<std::int32_t> members_;  // current indices of the membrane spheres
  std::vector<double> area_;           // their cell areas
  std::vector<std::uint64_t> member_id_;
  std::vector<double> ref_x_, ref_y_, ref_z_;  // positions at the last update, by index
  std::vector<std::uint64_t> ref_id_;
  std::uint64_t seen_rebuilds_ = ~std::uint64_t(0);
  std::uint64_t updates_ = 0;
  // max |x0 - ref| (x0: the engine's positions at its last rebuild), for the
  // (seen_rebuilds_, updates_) at which it was computed; derived, so not in the checkpoint.
  double ref_offset_ = 0.0;
  std::pair<std::uint64_t, std::uint64_t> offset_key_{~std::uint64_t(0), ~std::uint64_t(0)};
  double lateral_area_ = 0.0, radius_ = 0.0;
  MembraneUpdate last_;
  std::vector<MembraneUpdate> history_;
};

}  // namespace dem::membrane
