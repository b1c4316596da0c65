// The triaxial test (Cui, O'Sullivan & O'Neill 2007, "Validation of the test environment";
// SPEC.md §5): isotropic consolidation to the confining pressure, then shearing at a
// constant axial strain rate to a target axial strain, with macro.csv and the peak angle of
// shearing resistance.
//
// Consolidation: the membrane holds the confining pressure sigma3 on the lateral surface;
// the top platen (or both) is servo-controlled to sigma3 over the specimen's current
// cross-section. With a ramp (ramp_from, ramp_steps) both start at ramp_from, the pressure
// the specimen was generated under, and go to sigma3 geometrically over ramp_steps, so that
// the specimen is unloaded quasi-statically instead of at once (docs/triaxial.md). It ends
// when, after the ramp, the platen stress and the membrane's internal radial stress are
// within `tolerance` of sigma3 at two successive checks (or at max_steps, with a warning).
// Shearing: the top platen (or both, each at half the speed) moves at v = rate * H0 (* 1/2);
// the axial strain is (H0 - H)/H0, H0 the platen gap when shearing starts.
// Measured per row (docs/triaxial.md):
//   sigma1 = F_bottom / A0 (original area) and F_bottom / A (current area), A the
//   cross-section of the surface S' the membrane loads (specimen_state.hpp), F_bottom the
//   bottom platen force averaged over the output interval; sigma3 = the membrane pressure;
//   stress ratio
//   (sigma1 - sigma3)/(sigma1 + sigma3) = sin(phi'); volumetric strain (V - V0)/V0 with
//   V = A H, dilation positive as in the paper's Fig. 17; void ratio; coordination number;
//   both platen forces; inertial number I = rate d sqrt(rho/sigma3) (d mean diameter, rho the
//   scaled density).
#pragma once
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dem/boundaries/platens.hpp"
#include "dem/membrane/membrane.hpp"
#include "dem/scene/specimen_state.hpp"
#include "dem/simulation.hpp"

namespace dem::scene {

struct TriaxialParams {
  std::size_t bottom_wall = 0, top_wall = 1;
  // Consolidation.
  bool consolidate_both = false;
  double servo_gain = 0.05, servo_max_velocity = 0.1;
  double tolerance = 0.01;
  std::uint64_t consolidation_max_steps = 200000, check_interval = 500;
  double ramp_from = 0.0;        // [Pa]; 0: the membrane and servo at sigma3 from the start
  std::uint64_t ramp_steps = 0;  // steps from ramp_from to sigma3 (geometric)
  // Shearing.
  bool shear_both = false;
  double axial_strain_rate = 0.0;  // [1/s]; 0: from inertial_number
  double inertial_number = 0.0;
  double axial_strain = 0.15;
  std::uint64_t macro_interval = 500;
  std::vector<double> dump_strains;  // extra dump frames when shearing passes these strains
};

struct MacroRow {
  std::uint64_t step = 0;
  double time = 0, axial_strain = 0, sigma1 = 0, sigma1_area = 0, sigma3 = 0, ratio = 0,
         ratio_area = 0, volumetric_strain = 0, void_ratio = 0, coordination = 0, top_force = 0,
         bottom_force = 0, area = 0, envelope_area = 0, height = 0, radial_stress = 0,
         inertial_number = 0;
  // z force the spheres exert on the walls other than the platens (the rigid radial walls;
  // 0 with periodic boundaries), mean over the interval [N]. In equilibrium
  // top_force - bottom_force + side_force_z = 0: the membrane's forces are horizontal.
  double side_force_z = 0;
  double carried_stress = 0;  // Membrane::carried_stress: radial_stress less the walls' friction
};

class Triaxial : public StepHook {
 public:
  enum class Stage { Consolidation, Shear, Done };
  Triaxial(const TriaxialParams& p, std::shared_ptr<membrane::Membrane> m);

  void after_step(Simulation& sim) override;
  const char* state_name() const override { return "triaxial"; }
  void save_state(cereal::BinaryOutputArchive& ar) const override;
  void load_state(cereal::BinaryInputArchive& ar) override;
  Stage stage() const { return stage_; }
  bool done() const { return stage_ == Stage::Done; }
  /// Fraction done: of the pressure ramp while it lasts (ramping()), then 0 for the rest of
  /// consolidation (it ends when the specimen is at rest: no ETA), of the strain in shear.
  double progress(const Simulation& sim) const;
  /// Consolidation's pressure ramp is in progress (progress() is then the ramp's).
  bool ramping(const Simulation& sim) const {
    return stage_ == Stage::Consolidation && sim.counters().step - stage_start_ < p_.ramp_steps;
  }
  std::string status() const;
  /// A macro.csv row is due at this step (shearing only).
  bool row_due(const Simulation& sim) const;
  /// The row at this step; restarts the interval means of the platen forces.
  MacroRow row(const Simulation& sim);
  static void write_header(std::FILE* f);
  static void write_row(std::FILE* f, const MacroRow& r);
  /// Tracks the peaks; called with every row written.
  void record(const MacroRow& r);
  /// True once each time shearing passes one of `dump_strains` (the runner writes a frame).
  bool take_dump_request() {
    const bool r = dump_request_;
    dump_request_ = false;
    return r;
  }
  /// Lines for the run log (stage changes, warnings) since the last call.
  std::string take_log();
  /// Adds the triaxial keys to summary.json (each line ends with ",\n").
  void write_summary(std::FILE* f) const;

  const TriaxialParams& params() const { return p_; }
  /// The confining pressure sigma3 the test is run at (the membrane's pressure once any
  /// consolidation ramp is over).
  double confining_pressure() const { return s3_; }
  /// The membrane's and the servo's pressure after `k` steps of consolidation: ramp_from
  /// (sigma3 / ramp_from)^(k / ramp_steps), sigma3 exactly from k = ramp_steps on.
  double consolidation_pressure(std::uint64_t k) const;
  double inertial_number() const { return inertial_; }
  double axial_strain_rate() const { return rate_; }
  const SpecimenState& initial() const { return s0_; }
  /// The specimen now: its volume inside the membrane's envelope, stresses, void ratio.
  SpecimenState measure(const Simulation& sim) const;

 private:
  void start_shear(Simulation& sim);
  template <class A>
  void state(A& ar);
  TriaxialParams p_;
  std::shared_ptr<membrane::Membrane> mem_;
  double s3_ = 0.0;  // the confining pressure
  std::shared_ptr<boundaries::ServoPlaten> servo_top_, servo_bottom_;
  Stage stage_ = Stage::Consolidation;
  std::uint64_t stage_start_ = 0, consolidation_steps_ = 0;
  int steady_ = 0;
  double worst_error_ = 1.0;  // at the last consolidation check, relative to sigma3
  SpecimenState s0_;          // at the start of shearing
  std::size_t n0_ = 0;
  double h0_ = 0, rate_ = 0, inertial_ = 0, strain_ = 0;
  bool area_known_ = false;
  double peak_ = -1, peak_strain_ = 0, peak_area_ = -1, peak_area_strain_ = 0;
  // Largest |F_top - F_bottom + F_side_z| / mean platen force beyond 0.5% axial strain: the
  // net vertical force on the specimen (the platens' difference with periodic boundaries).
  double balance_ = 0;
  // Platen forces summed over the steps since the last row (means over the interval).
  double sum_top_ = 0, sum_bottom_ = 0, sum_side_z_ = 0;
  std::uint64_t summed_ = 0;
  std::string log_;
  std::size_t next_dump_ = 0;
  bool dump_request_ = false;
};

}  // namespace dem::scene
