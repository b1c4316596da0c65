#include "dem/scene/triaxial.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dem/state_io.hpp"

namespace dem::scene {

namespace {
double deg(double sin_phi) {
  return std::asin(std::clamp(sin_phi, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}
}  // namespace

Triaxial::Triaxial(const TriaxialParams& p, std::shared_ptr<membrane::Membrane> m)
    : p_(p), mem_(std::move(m)) {
  if (!mem_) throw std::invalid_argument("triaxial: needs the membrane");
  s3_ = mem_->params().pressure;
  if ((p_.ramp_steps > 0) != (p_.ramp_from > 0.0))
    throw std::invalid_argument("triaxial: a ramp needs both ramp_from > 0 and ramp_steps > 0");
  const double p0 = consolidation_pressure(0);
  mem_->set_pressure(p0);
  // The area is set from the membrane envelope at the first check; 1 m^2 until then keeps
  // the servo gentle (it is stiffness-scaled, so the area only sets the target force).
  servo_top_ = std::make_shared<boundaries::ServoPlaten>(p_.top_wall, p0, 1.0, p_.servo_gain,
                                                         p_.servo_max_velocity);
  if (p_.consolidate_both)
    servo_bottom_ = std::make_shared<boundaries::ServoPlaten>(p_.bottom_wall, p0, 1.0,
                                                              p_.servo_gain, p_.servo_max_velocity);
}

SpecimenState Triaxial::measure(const Simulation& sim) const {
  return measure_specimen(sim, *mem_, p_.bottom_wall, p_.top_wall);
}

double Triaxial::consolidation_pressure(std::uint64_t k) const {
  if (p_.ramp_steps == 0 || k >= p_.ramp_steps) return s3_;
  return p_.ramp_from * std::pow(s3_ / p_.ramp_from, double(k) / double(p_.ramp_steps));
}

void Triaxial::after_step(Simulation& sim) {
  const std::uint64_t step = sim.counters().step;
  if (stage_ == Stage::Consolidation) {
    if (!area_known_) {  // the servo's area: the specimen's cross-section as it stands
      const double a = mem_->surface_area(sim);
      if (a > 0) {
        servo_top_->set_area(a);
        if (servo_bottom_) servo_bottom_->set_area(a);
        area_known_ = true;
      }
    }
    const std::uint64_t k = step - stage_start_;
    const double pk = consolidation_pressure(k);  // for the next step
    if (p_.ramp_steps > 0 && k <= p_.ramp_steps) {
      mem_->set_pressure(pk);
      servo_top_->set_stress(pk);
      if (servo_bottom_) servo_bottom_->set_stress(pk);
    }
    servo_top_->after_step(sim);
    if (servo_bottom_) servo_bottom_->after_step(sim);
    if (k % p_.check_interval != 0) return;
    const SpecimenState s = measure(sim);
    servo_top_->set_area(s.area);
    if (servo_bottom_) servo_bottom_->set_area(s.area);
    // Errors against the pressure of the moment (sigma3 once the ramp is over). The radial
    // one is the membrane's share of the horizontal stress (Membrane::carried_stress): the
    // friction of the platens holds back the unloaded specimen's expansion, which locks in
    // 1.2-6.6% more radial stress that no membrane update removes; with radial_stress the
    // frictional scenes never came to rest by this test although their kinetic energy was
    // 5.8e-8 J (docs/validation.md, stop 20).
    worst_error_ =
        std::max({std::abs(s.top_force / s.area - pk), std::abs(s.bottom_force / s.area - pk),
                  std::abs(s.carried_stress - pk)}) /
        pk;
    const bool ok = k >= p_.ramp_steps && worst_error_ < p_.tolerance;
    steady_ = ok ? steady_ + 1 : 0;
    // The membrane lets its radial stress drift by its own stress_tolerance (2% in the
    // scenes of scenes/triaxial/) before it recomputes its cells, while this stage asks for
    // p_.tolerance (1%): between the two the consolidation stalled, e.g. 130,500 steps at
    // 1.1% in the default quadrant under the patch rule (docs/validation.md, stop 20). So at a
    // check that finds the radial stress off by more than the stage's tolerance, the stage has the
    // membrane update. (After the ramp: during it the radial stress lags the falling pressure by
    // design.)
    if (k >= p_.ramp_steps && std::abs(s.carried_stress - pk) >= p_.tolerance * pk &&
        p_.tolerance < mem_->params().stress_tolerance)
      mem_->update(sim, "consolidation");
    const bool out_of_steps = step - stage_start_ >= p_.consolidation_max_steps;
    if (steady_ >= 2 || out_of_steps) {
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "consolidation %s after %llu steps: platens %.4g / %.4g Pa, radial %.4g Pa "
                    "(membrane's share %.4g Pa) at sigma3 = %.4g Pa; void ratio %.4f, "
                    "coordination %.3f\n",
                    out_of_steps && steady_ < 2 ? "NOT at rest (max_steps reached)" : "done",
                    (unsigned long long)(step - stage_start_), s.top_force / s.area,
                    s.bottom_force / s.area, s.radial_stress, s.carried_stress, s3_, s.void_ratio,
                    s.coordination);
      log_ += buf;
      if (out_of_steps && steady_ < 2)
        log_ += "warning: shearing starts from a specimen that is not at rest\n";
      consolidation_steps_ = step - stage_start_;
      start_shear(sim);
    }
    return;
  }
  if (stage_ == Stage::Shear) {
    sum_top_ += boundaries::ServoPlaten::normal_force(sim, p_.top_wall);
    sum_bottom_ += boundaries::ServoPlaten::normal_force(sim, p_.bottom_wall);
    for (std::size_t w = 0; w < sim.walls.size(); ++w)
      if (w != p_.top_wall && w != p_.bottom_wall) sum_side_z_ += sim.walls[w].force.z();
    ++summed_;
    const double h = sim.walls[p_.top_wall].point.z() - sim.walls[p_.bottom_wall].point.z();
    strain_ = (h0_ - h) / h0_;
    while (next_dump_ < p_.dump_strains.size() && strain_ >= p_.dump_strains[next_dump_]) {
      ++next_dump_;
      dump_request_ = true;
    }
    if (strain_ >= p_.axial_strain) {
      sim.walls[p_.top_wall].velocity = Vec3::Zero();
      sim.walls[p_.bottom_wall].velocity = Vec3::Zero();
      stage_ = Stage::Done;
      char buf[200];
      std::snprintf(buf, sizeof buf, "shearing done: axial strain %.4f after %llu steps\n", strain_,
                    (unsigned long long)(step - stage_start_));
      log_ += buf;
    }
  }
}

void Triaxial::start_shear(Simulation& sim) {
  s0_ = measure(sim);
  n0_ = sim.particles().size();
  h0_ = s0_.height;
  const ParticleStore& p = sim.particles();
  double rsum = 0;
  for (std::size_t q = 0; q < p.n_real; ++q) rsum += p.radius[q];
  const double d = 2.0 * rsum / double(p.n_real);
  const double rho = sim.materials[p.material[0]].scaled_density();
  const double s3 = s3_;
  const double scale = d * std::sqrt(rho / s3);
  rate_ = p_.axial_strain_rate > 0 ? p_.axial_strain_rate : p_.inertial_number / scale;
  inertial_ = rate_ * scale;
  const double share = p_.shear_both ? 0.5 : 1.0;
  boundaries::set_platen_strain_rate(sim, p_.top_wall, rate_, h0_, share);
  if (p_.shear_both)
    boundaries::set_platen_strain_rate(sim, p_.bottom_wall, rate_, h0_, share);
  else
    sim.walls[p_.bottom_wall].velocity = Vec3::Zero();
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "shearing: %s at axial strain rate %.4g 1/s to %.3g; inertial number I = %.3g "
                "(d = %.4g m, rho = %.4g kg/m^3, sigma3 = %.4g Pa); H0 = %.6g m, A0 = %.6g m^2, "
                "e0 = %.4f\n",
                p_.shear_both ? "both platens" : "top platen", rate_, p_.axial_strain, inertial_, d,
                rho, s3, h0_, s0_.area, s0_.void_ratio);
  log_ += buf;
  if (inertial_ > 1e-3)
    log_ +=
        "warning: inertial number above 1e-3: the test is not quasi-static; lower the strain "
        "rate (or the density scale)\n";
  stage_ = Stage::Shear;
  stage_start_ = sim.counters().step;
}

double Triaxial::progress(const Simulation& sim) const {
  switch (stage_) {
    case Stage::Consolidation:
      return ramping(sim) ? double(sim.counters().step - stage_start_) / double(p_.ramp_steps)
                          : 0.0;
    case Stage::Shear:
      return std::clamp(strain_ / p_.axial_strain, 0.0, 1.0);
    default:
      return 1.0;
  }
}

std::string Triaxial::status() const {
  char buf[160];
  if (stage_ == Stage::Consolidation && mem_->params().pressure != s3_)
    std::snprintf(buf, sizeof buf, "consolidation, pressure ramp at %.3g Pa (to %.3g Pa)",
                  mem_->params().pressure, s3_);
  else if (stage_ == Stage::Consolidation)
    std::snprintf(buf, sizeof buf, "consolidation, stresses within %.1f%% of sigma3 (goal %.1f%%)",
                  100 * worst_error_, 100 * p_.tolerance);
  else
    std::snprintf(buf, sizeof buf, "shear, axial strain %.2f%% of %.3g%%", 100 * strain_,
                  100 * p_.axial_strain);
  return buf;
}

bool Triaxial::row_due(const Simulation& sim) const {
  if (stage_ == Stage::Consolidation) return false;
  const std::uint64_t k = sim.counters().step - stage_start_;
  return (stage_ == Stage::Shear && k % p_.macro_interval == 0) || stage_ == Stage::Done;
}

MacroRow Triaxial::row(const Simulation& sim) {
  SpecimenState s = measure(sim);
  if (summed_ > 0) {
    s.top_force = sum_top_ / double(summed_);
    s.bottom_force = sum_bottom_ / double(summed_);
  }
  const double side_z = summed_ > 0 ? sum_side_z_ / double(summed_) : 0.0;
  sum_top_ = sum_bottom_ = sum_side_z_ = 0;
  summed_ = 0;
  MacroRow r;
  r.step = sim.counters().step;
  r.time = sim.counters().time;
  r.axial_strain = (h0_ - s.height) / h0_;
  r.sigma3 = s3_;
  r.sigma1 = s.bottom_force / s0_.area;
  r.sigma1_area = s.bottom_force / s.area;
  r.ratio = (r.sigma1 - r.sigma3) / (r.sigma1 + r.sigma3);
  r.ratio_area = (r.sigma1_area - r.sigma3) / (r.sigma1_area + r.sigma3);
  r.volumetric_strain = (s.volume - s0_.volume) / s0_.volume;
  r.void_ratio = s.void_ratio;
  r.coordination = s.coordination;
  r.top_force = s.top_force;
  r.bottom_force = s.bottom_force;
  r.area = s.area;
  r.envelope_area = s.envelope_area;
  r.height = s.height;
  r.radial_stress = s.radial_stress;
  r.carried_stress = s.carried_stress;
  r.inertial_number = inertial_;
  r.side_force_z = side_z;
  return r;
}

void Triaxial::write_header(std::FILE* f) {
  std::fprintf(f,
               "step,time_s,axial_strain,sigma1_Pa,sigma1_area_corrected_Pa,sigma3_Pa,"
               "stress_ratio,stress_ratio_area_corrected,volumetric_strain,void_ratio,"
               "coordination,top_force_N,bottom_force_N,area_m2,envelope_area_m2,height_m,"
               "radial_stress_Pa,inertial_number,side_force_z_N,carried_stress_Pa\n");
}

void Triaxial::write_row(std::FILE* f, const MacroRow& r) {
  std::fprintf(
      f,
      "%llu,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.6f,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,"
      "%.4e,%.8e,%.8e\n",
      (unsigned long long)r.step, r.time, r.axial_strain, r.sigma1, r.sigma1_area, r.sigma3,
      r.ratio, r.ratio_area, r.volumetric_strain, r.void_ratio, r.coordination, r.top_force,
      r.bottom_force, r.area, r.envelope_area, r.height, r.radial_stress, r.inertial_number,
      r.side_force_z, r.carried_stress);
}

void Triaxial::record(const MacroRow& r) {
  if (r.ratio > peak_) peak_ = r.ratio, peak_strain_ = r.axial_strain;
  if (r.ratio_area > peak_area_) peak_area_ = r.ratio_area, peak_area_strain_ = r.axial_strain;
  if (r.axial_strain > 0.005) {
    const double mean = 0.5 * (r.top_force + r.bottom_force);
    if (mean > 0)
      balance_ = std::max(balance_, std::abs(r.top_force - r.bottom_force + r.side_force_z) / mean);
  }
}

std::string Triaxial::take_log() {
  std::string s;
  s.swap(log_);
  return s;
}

void Triaxial::write_summary(std::FILE* f) const {
  std::fprintf(f, "  \"phi_peak_deg\": %.4f,\n", deg(peak_));
  std::fprintf(f, "  \"phi_peak_axial_strain\": %.6f,\n", peak_strain_);
  std::fprintf(f, "  \"phi_peak_area_corrected_deg\": %.4f,\n", deg(peak_area_));
  std::fprintf(f, "  \"phi_peak_area_corrected_axial_strain\": %.6f,\n", peak_area_strain_);
  std::fprintf(f, "  \"initial_particles\": %zu,\n", n0_);
  std::fprintf(f, "  \"initial_void_ratio\": %.6f,\n", s0_.void_ratio);
  std::fprintf(f, "  \"initial_coordination\": %.6f,\n", s0_.coordination);
  std::fprintf(f, "  \"initial_height_m\": %.8e,\n", h0_);
  std::fprintf(f, "  \"initial_area_m2\": %.8e,\n", s0_.area);
  std::fprintf(f, "  \"initial_envelope_area_m2\": %.8e,\n", s0_.envelope_area);
  std::fprintf(f, "  \"confining_pressure_pa\": %.6e,\n", s3_);
  std::fprintf(f, "  \"axial_strain_rate_per_s\": %.6e,\n", rate_);
  std::fprintf(f, "  \"inertial_number\": %.6e,\n", inertial_);
  std::fprintf(f, "  \"consolidation_steps\": %llu,\n", (unsigned long long)consolidation_steps_);
  std::fprintf(f, "  \"final_axial_strain\": %.6f,\n", strain_);
  std::fprintf(f, "  \"platen_force_imbalance_max\": %.6f,\n", balance_);
}

template <class A>
void serialize(A& ar, SpecimenState& s) {
  ar(s.height, s.area, s.envelope_area, s.volume, s.solid_volume, s.void_ratio, s.coordination);
  ar(s.top_force, s.bottom_force, s.radial_stress, s.carried_stress, s.mean_stress);
}

template <class A>
void Triaxial::state(A& ar) {
  ar(stage_, stage_start_, consolidation_steps_, steady_, worst_error_, s0_, n0_, h0_, rate_);
  ar(inertial_, strain_, area_known_, peak_, peak_strain_, peak_area_, peak_area_strain_);
  ar(balance_, sum_top_, sum_bottom_, sum_side_z_, summed_, log_, next_dump_, dump_request_);
  part_state(ar, *servo_top_);
  if (servo_bottom_) part_state(ar, *servo_bottom_);
}
DEM_STATE_FUNCTIONS(Triaxial)

}  // namespace dem::scene
