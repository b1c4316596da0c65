// time_vs_error: run time against error for the accuracy knobs (issue 8 §1).
//
//   time_vs_error [--out FILE.csv] [--cases impact,elastic,triaxial] [--scene TRIAXIAL.toml]
//                 [--work DIR]
//
// For each setting of a knob it measures the wall-clock time of the step loop (steady_clock,
// one thread) and the error against a reference, and writes one CSV row:
//   case,knob,value,run_seconds,error,error2,steps,note
// (bench/time_vs_error.sh runs it and plots the Pareto fronts, docs/time_vs_error.md).
//
// Cases:
//  impact    Chung & Ooi (2011) test 4: oblique impact of an Al-oxide sphere on a rigid plane
//            at 3.9 m/s, incidence 40..85 degrees (gross sliding), set up as in
//            tests/test_impacts.cpp (Test4ObliqueImpactGrossSliding) and
//            tools/validation/chung_ooi.cpp. Error: largest relative deviation over the angles
//            of the rebound spin (error) and of the tangential restitution (error2) from the
//            rigid-body gross-sliding limits. Knob: dt / Rayleigh step.
//  elastic   A dense frictionless packing without damping (steel spheres in a box of six
//            rigid walls, compressed to a mean overlap of 1e-3 of the radius, the rattlers
//            removed so that every sphere touches, then every radius made 5e-5 larger and the
//            packing released). Error: |E_end - E_0| / E_0 per 10^6 steps (error) and the
//            largest |E - E_0| / E_0 during the run (error2), E the kinetic (translational and
//            rotational) plus elastic energy, over a fixed simulated time.
//            Knobs: dt / Rayleigh step, skin / mean radius, reorder_every.
//  triaxial  The small triaxial scene (default tests/data/scenes/restart_triaxial.toml) run
//            through dem::scene::run_scene. Error: |phi'_peak - phi'_peak,ref| in degrees
//            (error) and the RMS difference of the stress-ratio curve (sigma1 - sigma3) /
//            (sigma1 + sigma3) on the reference's axial strains (error2), the reference being
//            the run at dt = 0.05 of the Rayleigh step; the largest platen force imbalance
//            (Triaxial's platen_force_imbalance_max) goes into the note.
//            Knobs: dt / Rayleigh step, membrane stress_tolerance, membrane
//            displacement_limit / smallest radius, density_scale (at the reference's axial
//            strain rate), skin / radius, reorder_every; and six runs from starts perturbed by
//            1e-6 of the radius, for the scatter of the specimen itself.
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/membrane/membrane.hpp"
#include "dem/scene/runner.hpp"
#include "dem/scene/scene.hpp"
#include "dem/scene/triaxial.hpp"
#include "dem/simulation.hpp"
#include "materials.hpp"  // tests/: dem::test::add_material, add_rigid

namespace {

namespace fs = std::filesystem;
using dem::Simulation;
using dem::Vec3;
using clk = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;
constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

// The dt fractions of the Rayleigh step swept in every case (issue 8 §1: 0.05 ... 0.5).
const std::vector<double> kDtFractions = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5};
// The shipped scenes' time step (scenes/triaxial/*.toml: dt_rayleigh_fraction = 0.3).
constexpr double kShippedDt = 0.3;
// Each elastic and triaxial setting runs this many times; the fastest loop time is kept
// (the machine is shared), and the runs must agree bit for bit.
constexpr int kRepeats = 3;

double seconds_since(clk::time_point t0) {
  return std::chrono::duration<double>(clk::now() - t0).count();
}

// Runs every job `rounds` times, round by round (so that a change in the other load on the
// machine affects every setting alike), and keeps for each job the result with the fastest
// loop (R::seconds); `same` checks that the repeated runs agree bit for bit.
template <class R>
std::vector<R> fastest_of(const std::vector<std::function<R()>>& jobs, int rounds,
                          const std::function<bool(const R&, const R&)>& same, const char* what) {
  std::vector<R> best(jobs.size());
  for (int k = 0; k < rounds; ++k)
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      R r = jobs[j]();
      if (k > 0 && !same(r, best[j]))
        throw std::runtime_error(std::string(what) + ": a repeated run differs");
      if (k == 0 || r.seconds < best[j].seconds) best[j] = std::move(r);
    }
  return best;
}

// ---- CSV --------------------------------------------------------------------------------

struct Row {
  std::string case_name, knob;
  double value = 0, run_seconds = 0, error = 0, error2 = kNone;
  std::uint64_t steps = 0;
  std::string note;
};

class Output {
 public:
  explicit Output(const std::string& path)
      : f_(path.empty() ? stdout : std::fopen(path.c_str(), "w")) {
    if (!f_) throw std::runtime_error("cannot write " + path);
    std::fprintf(f_, "case,knob,value,run_seconds,error,error2,steps,note\n");
    std::fflush(f_);
  }
  ~Output() {
    if (f_ && f_ != stdout) std::fclose(f_);
  }
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;
  void add(const Row& r) {
    std::string e2;
    if (!std::isnan(r.error2)) {
      char b[32];
      std::snprintf(b, sizeof b, "%.6e", r.error2);
      e2 = b;
    }
    std::string note = r.note;
    std::replace(note.begin(), note.end(), ',', ';');
    std::fprintf(f_, "%s,%s,%.6g,%.6e,%.6e,%s,%llu,%s\n", r.case_name.c_str(), r.knob.c_str(),
                 r.value, r.run_seconds, r.error, e2.c_str(), (unsigned long long)r.steps,
                 note.c_str());
    std::fflush(f_);
    std::fprintf(stderr, "%-8s %-22s %8.4g  %10.4g s  error %.3e  error2 %s  %llu steps  %s\n",
                 r.case_name.c_str(), r.knob.c_str(), r.value, r.run_seconds, r.error,
                 e2.empty() ? "-" : e2.c_str(), (unsigned long long)r.steps, note.c_str());
    total_seconds_ += r.run_seconds;
  }
  double total_seconds() const { return total_seconds_; }

 private:
  std::FILE* f_;
  double total_seconds_ = 0;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ---- Walls ------------------------------------------------------------------------------

dem::PlanarWall wall(const char* name, const Vec3& point, const Vec3& normal, std::uint32_t mat) {
  dem::PlanarWall w;
  w.name = name;
  w.point = point;
  w.normal = normal;
  w.material = mat;
  return w;
}

// ---- Case 1: Chung & Ooi (2011) test 4, oblique impact on a rigid plane ---------------------
//
// Inputs (Chung & Ooi 2011 via LIGGGHTS-PFM test04, YADE Test4, Kratos Materials4.json;
// ../shared/research/validation.md §1.2, test 4): Al oxide E = 3.8e11 Pa, nu = 0.23,
// rho = 4000 kg/m^3, R = 2.5 mm, speed 3.9 m/s, e = 0.98, mu = 0.092.
// Gross-sliding limits (LIGGGHTS-PFM test04, validation.md §1.3; valid where tan(theta) >=
// 3.5 mu (1 + e), theta >= 32.5 deg, as asserted in tests/test_impacts.cpp for 40..85 deg):
//   e_t,lim = 1 - mu (1 + e) / tan(theta),  omega'_lim = 2.5 mu (1 + e) v cos(theta) / R.
struct ImpactSweep {
  double seconds = 0;       // the step loop
  std::uint64_t steps = 0;  // until the last sphere has left the plane
  double spin_err = 0, et_err = 0;
  std::vector<double> spin, et;  // per angle
};

// The ten impacts run side by side in one simulation (spheres 10 R apart on the plane, each
// touching after five steps); the loop ends when every sphere has touched and left.
ImpactSweep oblique_impacts(double dt_fraction) {
  const double E = 3.8e11, nu = 0.23, rho = 4000, r = 0.0025, v = 3.9, e = 0.98, mu = 0.092;
  std::vector<double> angles;
  for (int deg = 40; deg <= 85; deg += 5) angles.push_back(deg * kPi / 180.0);
  const std::size_t n = angles.size();
  Simulation s;
  const std::uint32_t m = dem::test::add_material(s, "Al oxide", E, nu, rho);
  const std::uint32_t rigid = dem::test::add_rigid(s, "rigid");
  s.materials.set_default(mu, e);
  s.walls.push_back(wall("plane", Vec3::Zero(), Vec3(0, 0, 1), rigid));
  s.params.skin = 0.2 * r;
  for (std::size_t a = 0; a < n; ++a)
    s.add_particle(a + 1, Vec3(10.0 * r * double(a), 0, r), r, m,
                   Vec3(v * std::sin(angles[a]), 0, -v * std::cos(angles[a])));
  s.params.dt = dt_fraction * s.rayleigh_time_step();
  // Five steps of approach above the plane (tools/validation/chung_ooi.cpp).
  for (std::size_t a = 0; a < n; ++a)
    s.particles().z[a] = r + 5.0 * v * std::cos(angles[a]) * s.params.dt;
  s.initialise();
  const auto& p = s.particles();
  std::vector<int> state(n, 0);  // 0 before the touch, 1 in contact, 2 left
  std::size_t left = 0;
  ImpactSweep out;
  const auto t0 = clk::now();
  for (; left < n; ++out.steps) {
    if (out.steps == 100000000) throw std::runtime_error("impact: did not end");
    s.step();
    for (std::size_t q = 0; q < n; ++q) {
      const double d = r - p.z[q];
      if (!std::isfinite(d)) throw std::runtime_error("impact: non-finite position");
      if (state[q] == 0 && d > 0) state[q] = 1;
      if (state[q] == 1 && d <= 0) state[q] = 2, ++left;
    }
  }
  out.seconds = seconds_since(t0);
  out.spin.resize(n), out.et.resize(n);
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = p.id[q] - 1;
    const double th = angles[a];
    const double et = p.vx[q] / (v * std::sin(th));
    const double w = p.wy[q];  // sliding in +x under friction spins the sphere about +y
    const double et_lim = 1.0 - mu * (1 + e) / std::tan(th);
    const double w_lim = 2.5 * mu * (1 + e) * v * std::cos(th) / r;
    out.spin[a] = w, out.et[a] = et;
    out.spin_err = std::max(out.spin_err, std::abs(w - w_lim) / w_lim);
    out.et_err = std::max(out.et_err, std::abs(et - et_lim) / et_lim);
  }
  return out;
}

void impact_case(Output& csv) {
  // One sweep of ten impacts takes a fraction of a millisecond: 20 rounds, the fastest loop
  // kept. Most of the time of this case goes into the set-up (MaterialTable::finalize
  // inverts e -> damping ratio), which is not timed.
  const int rounds = 20;
  std::vector<std::function<ImpactSweep()>> jobs;
  for (double f : kDtFractions) jobs.push_back([f] { return oblique_impacts(f); });
  const auto res = fastest_of<ImpactSweep>(
      jobs, rounds, [](const ImpactSweep& a, const ImpactSweep& b) { return a.spin == b.spin; },
      "impact");
  const ImpactSweep& ref = res.front();  // the smallest dt fraction
  for (std::size_t k = 0; k < res.size(); ++k) {
    const ImpactSweep& r = res[k];
    double dspin = 0, det = 0;
    for (std::size_t a = 0; a < r.spin.size(); ++a) {
      dspin = std::max(dspin, std::abs(r.spin[a] - ref.spin[a]) / std::abs(ref.spin[a]));
      det = std::max(det, std::abs(r.et[a] - ref.et[a]) / std::abs(ref.et[a]));
    }
    const double f = kDtFractions[k];
    csv.add({"impact", "dt_rayleigh_fraction", f, r.seconds, r.spin_err, r.et_err, r.steps,
             "10 angles 40-85 deg side by side; fastest of " + std::to_string(rounds) +
                 "; vs dt 0.05: spin " + fmt("%.2e", dspin) + " e_t " + fmt("%.2e", det) +
                 (f == kShippedDt ? "; shipped default" : "")});
  }
}

// ---- Case 2: elastic frictionless dense packing ------------------------------------------
//
// Steel as in the shipped triaxial scenes (G = 79 GPa, nu = 0.28, 7800 kg/m^3; Cui et al.
// 2007 Table 1, scenes/triaxial/mono-periodic.toml), radii uniform in [0.9, 1.1] x 2.5 mm (the
// specimens' radius), friction 0 and restitution 1 (no damping), six rigid walls.

struct Packing {
  std::vector<Vec3> x;
  std::vector<double> r;
  double box = 0;  // the walls enclose [0, box]^3
  double touching = 0, mean_overlap = 0;
};

constexpr double kSteelG = 7.9e10, kSteelNu = 0.28, kSteelRho = 7800;
constexpr double kMeanRadius = 0.0025;
// The release: every radius this much larger than in the prepared packing (each contact's
// overlap grows by about 1e-4 of the radius, a tenth of the mean overlap), no damping. A
// packing jumped by 2e-4 instead unjams and flows: most of its energy becomes kinetic.
constexpr double kRelease = 1.00005;

void build_box(Simulation& s, const Packing& pk, double radius_factor) {
  const std::uint32_t m =
      dem::test::add_material(s, "steel", 2 * kSteelG * (1 + kSteelNu), kSteelNu, kSteelRho);
  const std::uint32_t rigid = dem::test::add_rigid(s, "rigid");
  s.materials.set_default(0.0, 1.0);
  const double L = pk.box;
  s.walls.push_back(wall("x-", Vec3(0, 0, 0), Vec3(1, 0, 0), rigid));
  s.walls.push_back(wall("x+", Vec3(L, 0, 0), Vec3(-1, 0, 0), rigid));
  s.walls.push_back(wall("y-", Vec3(0, 0, 0), Vec3(0, 1, 0), rigid));
  s.walls.push_back(wall("y+", Vec3(0, L, 0), Vec3(0, -1, 0), rigid));
  s.walls.push_back(wall("z-", Vec3(0, 0, 0), Vec3(0, 0, 1), rigid));
  s.walls.push_back(wall("z+", Vec3(0, 0, L), Vec3(0, 0, -1), rigid));
  for (std::size_t q = 0; q < pk.x.size(); ++q)
    s.add_particle(q + 1, pk.x[q], pk.r[q] * radius_factor, m);
}

// Fraction of spheres with at least one contact (sphere or wall) and the mean overlap of
// the touching sphere-sphere contacts relative to the mean radius.
// `has_out`, if given, receives the flag per sphere (by index).
void contact_stats(const Simulation& s, double& touching, double& mean_overlap,
                   std::vector<char>* has_out = nullptr) {
  const auto& p = s.particles();
  std::vector<char> has(p.n_real, 0);
  double sum = 0, rsum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < s.pairs().size(); ++k) {
    const int i = s.pairs().i[k], j = s.pairs().j[k];
    const double d =
        p.radius[i] + p.radius[j] -
        std::sqrt((p.x[i] - p.x[j]) * (p.x[i] - p.x[j]) + (p.y[i] - p.y[j]) * (p.y[i] - p.y[j]) +
                  (p.z[i] - p.z[j]) * (p.z[i] - p.z[j]));
    if (d > 0) has[i] = has[j] = 1, sum += d, ++n;
  }
  const auto& wc = s.wall_contacts();
  for (std::size_t c = 0; c < wc.size(); ++c) {
    const int i = wc.particle[c];
    const auto& w = s.walls[wc.wall[c]];
    if ((Vec3(p.x[i], p.y[i], p.z[i]) - w.point).dot(w.normal) < p.radius[i]) has[i] = 1;
  }
  for (std::size_t q = 0; q < p.n_real; ++q) rsum += p.radius[q];
  touching = double(std::count(has.begin(), has.end(), 1)) / double(p.n_real);
  mean_overlap = n ? (sum / double(n)) / (rsum / double(p.n_real)) : 0.0;
  if (has_out) *has_out = has;
}

// Jittered cubic lattice of 7^3 spheres, grown with Cundall's local damping until the
// relaxed mean overlap is 1e-3 of the radius (all but the rattlers of a frictionless jammed
// packing touch); the rattlers are removed and the rest scaled geometrically to a mean
// radius of 2.5 mm (a static Hertz packing without gravity stays in equilibrium under a
// uniform scaling: every force scales by the same factor).
Packing prepare_packing(std::uint64_t& prep_steps) {
  const int n = 7;
  std::mt19937_64 rng(20240807);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing pk;
  const double rmax = 1.1 * kMeanRadius, a = 2.05 * rmax;
  pk.box = n * a;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double r = kMeanRadius * (0.9 + 0.2 * u(rng));
        const double jit = 0.5 * (a - 2 * r);
        pk.x.emplace_back((i + 0.5) * a + jit * (2 * u(rng) - 1),
                          (j + 0.5) * a + jit * (2 * u(rng) - 1),
                          (k + 0.5) * a + jit * (2 * u(rng) - 1));
        pk.r.push_back(r);
      }
  Simulation s;
  build_box(s, pk, 1.0);
  s.params.dt = 0.3 * s.rayleigh_time_step();
  s.params.skin = 0.2 * kMeanRadius;
  s.params.local_damping = 0.7;
  s.initialise();
  double touching = 0, overlap = 0;
  // Relax until the kinetic energy is `ratio` of the elastic energy (or nothing touches), so
  // that the criteria are read on a packing at rest, not on transient overlaps.
  auto relax = [&](double ratio, int max_chunks) {
    for (int k = 0; k < max_chunks; ++k) {
      s.run(200);
      const double ke = s.kinetic_energy_translational(), ee = s.elastic_energy();
      if (ee == 0.0 || ke < ratio * ee) break;
    }
    contact_stats(s, touching, overlap);
  };
  // Grow fast while loose, then in steps of 0.05% with a relaxation after each, until the
  // relaxed mean overlap is 1e-3 of the radius ("compressed slightly").
  for (int it = 0; it < 2000; ++it) {
    if (touching < 0.5) {
      s.scale_radii(1.001);
      s.run(50);
      contact_stats(s, touching, overlap);
    } else {
      s.scale_radii(1.0005);
      relax(1e-4, 100);
      if (overlap >= 1e-3) break;
    }
  }
  relax(1e-8, 500);
  prep_steps = s.counters().step;
  // The rattlers (no contact at all) are left out, so that every sphere of the packing
  // touches; the rest, by stable id, scaled to the mean radius.
  std::vector<char> has;
  contact_stats(s, touching, overlap, &has);
  const auto& p = s.particles();
  std::vector<std::size_t> keep;
  double rsum = 0;
  for (std::size_t q = 0; q < p.n_real; ++q)
    if (has[q]) keep.push_back(q), rsum += p.radius[q];
  std::sort(keep.begin(), keep.end(),
            [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  const double scale = kMeanRadius / (rsum / double(keep.size()));
  Packing out;
  for (std::size_t q : keep) {
    out.x.push_back(scale * Vec3(p.x[q], p.y[q], p.z[q]));
    out.r.push_back(scale * p.radius[q]);
  }
  out.box = scale * pk.box;
  out.touching = touching;
  out.mean_overlap = overlap;
  return out;
}

struct ElasticRun {
  double seconds = 0, drift = 0, max_dev = 0, e0 = 0, ke_mean = 0;  // ke_mean: over the samples
  std::uint64_t steps = 0, rebuilds = 0;
  double pairs_per_sphere = 0;
};

// The release: radii kRelease x the prepared ones (a sudden extra compression) and no damping;
// run for `sim_time` seconds, the energy sampled 200 times outside the timed loop.
ElasticRun elastic_run(const Packing& pk, double dt_fraction, double skin_fraction, int reorder,
                       double sim_time) {
  Simulation s;
  build_box(s, pk, kRelease);
  s.params.dt = dt_fraction * s.rayleigh_time_step();
  s.params.skin = skin_fraction * kMeanRadius;
  s.params.reorder_every = reorder;
  s.initialise();
  auto energy = [&] {
    return s.kinetic_energy_translational() + s.kinetic_energy_rotational() + s.elastic_energy();
  };
  ElasticRun r;
  r.e0 = energy();
  r.steps = std::uint64_t(std::llround(sim_time / s.params.dt));
  const std::uint64_t samples = 200;
  std::uint64_t done = 0;
  double pairs = 0;
  for (std::uint64_t k = 1; k <= samples; ++k) {
    const std::uint64_t to = r.steps * k / samples;
    const auto t0 = clk::now();
    s.run(to - done);
    r.seconds += seconds_since(t0);
    done = to;
    r.max_dev = std::max(r.max_dev, std::abs(energy() - r.e0) / r.e0);
    pairs += double(s.pairs().size());
    r.ke_mean +=
        (s.kinetic_energy_translational() + s.kinetic_energy_rotational()) / double(samples);
  }
  r.drift = std::abs(energy() - r.e0) / r.e0 * 1e6 / double(r.steps);
  r.rebuilds = s.counters().rebuilds;
  r.pairs_per_sphere = pairs / double(samples) / double(s.particles().size());
  return r;
}

void elastic_case(Output& csv) {
  std::uint64_t prep_steps = 0;
  const auto t0 = clk::now();
  const Packing pk = prepare_packing(prep_steps);
  std::fprintf(stderr,
               "elastic: packing prepared in %llu steps (%.1f s): %.1f%% of the spheres touch, "
               "mean overlap %.2e of the radius; %zu spheres kept\n",
               (unsigned long long)prep_steps, seconds_since(t0), 100 * pk.touching,
               pk.mean_overlap, pk.x.size());
  Simulation probe;
  build_box(probe, pk, kRelease);
  // The fixed simulated time: 60,000 steps at 0.05 of the Rayleigh step.
  const double sim_time = 60000 * 0.05 * probe.rayleigh_time_step();
  const double skin0 = 0.2;  // the shipped 0.0005 m over the 2.5 mm radius
  struct Setting {
    const char* knob;
    double value, f, skin;
    int reorder;
  };
  std::vector<Setting> set;
  for (double f : kDtFractions) set.push_back({"dt_rayleigh_fraction", f, f, skin0, 1});
  for (double skin : {0.05, 0.1, 0.2, 0.4})
    set.push_back({"skin_over_radius", skin, kShippedDt, skin, 1});
  for (int reorder : {0, 1, 10})
    set.push_back({"reorder_every", double(reorder), kShippedDt, skin0, reorder});
  std::vector<std::function<ElasticRun()>> jobs;
  for (const Setting& c : set)
    jobs.push_back(
        [&pk, c, sim_time] { return elastic_run(pk, c.f, c.skin, c.reorder, sim_time); });
  const auto res = fastest_of<ElasticRun>(
      jobs, kRepeats, [](const ElasticRun& a, const ElasticRun& b) { return a.drift == b.drift; },
      "elastic");
  for (std::size_t k = 0; k < set.size(); ++k) {
    const Setting& c = set[k];
    const ElasticRun& r = res[k];
    // The shipped setting appears once per knob; it is marked on the time-step row.
    const bool shipped = c.f == kShippedDt && c.skin == skin0 && c.reorder == 1;
    const bool dt_row = std::string(c.knob) == "dt_rayleigh_fraction";
    csv.add({"elastic", c.knob, c.value, r.seconds, r.drift, r.max_dev, r.steps,
             "dt " + fmt("%.2f", c.f) + " skin " + fmt("%.2f", c.skin) + " reorder " +
                 std::to_string(c.reorder) + "; " + std::to_string(r.rebuilds) + " rebuilds; " +
                 fmt("%.2f", r.pairs_per_sphere) + " pairs/sphere; E0 " + fmt("%.4e", r.e0) +
                 " J; mean KE/E0 " + fmt("%.1e", r.ke_mean / r.e0) +
                 (shipped ? dt_row ? "; shipped default" : "; the shipped setting again" : "")});
  }
}

// ---- Case 3: the small triaxial test --------------------------------------------------------

// A scene file as lines, with keys set or removed per [section] (or per [[array]] entry
// whose body contains a given line). Only the simple "key = value" lines of our scenes.
class SceneText {
 public:
  explicit SceneText(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    for (std::string l; std::getline(in, l);) lines_.push_back(l);
  }
  void set(const std::string& header, const std::string& key, const std::string& value,
           const std::string& entry = "") {
    const std::size_t h = find_header(header, entry);
    const std::size_t k = find_key(h, key);
    if (k != npos)
      lines_[k] = key + " = " + value;
    else
      lines_.insert(lines_.begin() + long(h) + 1, key + " = " + value);
  }
  void erase(const std::string& header, const std::string& key) {
    const std::size_t k = find_key(find_header(header, ""), key);
    if (k != npos) lines_.erase(lines_.begin() + long(k));
  }
  /// The value text of a key ("" if absent).
  std::string get(const std::string& header, const std::string& key) const {
    const std::size_t k = find_key(find_header(header, ""), key);
    if (k == npos) return "";
    const std::string& l = lines_[k];
    return trim(l.substr(l.find('=') + 1));
  }
  void write(const std::string& path) const {
    std::ofstream out(path);
    for (const auto& l : lines_) out << l << "\n";
    if (!out) throw std::runtime_error("cannot write " + path);
  }

 private:
  static constexpr std::size_t npos = std::string::npos;
  static std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == npos ? "" : s.substr(a, b - a + 1);
  }
  static bool is_header(const std::string& l) { return !trim(l).empty() && trim(l)[0] == '['; }
  std::size_t end_of(std::size_t h) const {
    std::size_t e = h + 1;
    while (e < lines_.size() && !is_header(lines_[e])) ++e;
    return e;
  }
  std::size_t find_header(const std::string& header, const std::string& entry) const {
    for (std::size_t h = 0; h < lines_.size(); ++h) {
      if (trim(lines_[h]) != header) continue;
      if (entry.empty()) return h;
      for (std::size_t k = h + 1; k < end_of(h); ++k)
        if (trim(lines_[k]) == entry) return h;
    }
    throw std::runtime_error("scene text: no section " + header + " " + entry);
  }
  std::size_t find_key(std::size_t h, const std::string& key) const {
    for (std::size_t k = h + 1; k < end_of(h); ++k) {
      const std::string t = trim(lines_[k]);
      if (t.rfind(key, 0) == 0 && trim(t.substr(key.size())).rfind('=', 0) == 0) return k;
    }
    return npos;
  }
  std::vector<std::string> lines_;
};

struct TriaxialRun {
  double seconds = 0, phi_peak = 0, imbalance = 0, rate = 0, inertial = 0;
  double output_seconds = 0;  // the runner's Output phase (macro rows, the first checkpoint)
  std::uint64_t steps = 0, rebuilds = 0, membrane_updates = 0, consolidation_steps = 0;
  std::vector<double> strain, ratio;
};

double json_number(const std::string& text, const std::string& key) {
  const auto k = text.find("\"" + key + "\":");
  if (k == std::string::npos) throw std::runtime_error("summary.json: no " + key);
  return std::strtod(text.c_str() + k + key.size() + 3, nullptr);
}

TriaxialRun run_triaxial(const SceneText& text, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path scene_file = dir / "scene.toml", out = dir / "out";
  text.write(scene_file.string());
  auto scene = dem::scene::load_scene(scene_file.string());
  // No time series, dumps or checkpoints beyond the two the runner always writes; macro.csv
  // and summary.json (the curve and the peak) are all that is read back.
  scene->output.timeseries_interval = 0;
  scene->output.dump_interval = 0;
  scene->output.checkpoint_interval = 0;
  scene->output.checkpoint_seconds = 0;
  dem::scene::RunOptions opt;
  opt.out_dir = out.string();
  opt.threads = 1;
  opt.overwrite = true;
  opt.quiet = true;
  const dem::scene::RunResult res = dem::scene::run_scene(*scene, opt);
  TriaxialRun r;
  r.seconds = res.wall_seconds;
  r.steps = scene->sim.counters().step;
  r.output_seconds = scene->sim.timers().get(dem::Phase::Output);
  r.rebuilds = scene->sim.counters().rebuilds;
  r.membrane_updates = scene->membrane ? scene->membrane->updates() : 0;
  r.rate = scene->triaxial->axial_strain_rate();
  r.inertial = scene->triaxial->inertial_number();
  std::ifstream js(out / "summary.json");
  const std::string summary((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  r.imbalance = json_number(summary, "platen_force_imbalance_max");
  r.consolidation_steps = std::uint64_t(json_number(summary, "consolidation_steps"));
  // macro.csv: axial_strain is column 2, stress_ratio column 6 (Triaxial::write_header).
  std::ifstream mc(out / "macro.csv");
  std::string line;
  std::getline(mc, line);
  double peak = -1;
  while (std::getline(mc, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(std::strtod(c.c_str(), nullptr));
    if (v.size() < 7) continue;
    r.strain.push_back(v[2]);
    r.ratio.push_back(v[6]);
    peak = std::max(peak, v[6]);  // as Triaxial::record
  }
  if (r.strain.empty()) throw std::runtime_error("triaxial run wrote no macro.csv rows");
  r.phi_peak = std::asin(peak) * 180.0 / kPi;
  // The summary's own peak (4 decimals) must agree with the one from the rows.
  if (std::abs(r.phi_peak - json_number(summary, "phi_peak_deg")) > 1e-3)
    throw std::runtime_error("phi_peak from macro.csv differs from summary.json");
  fs::remove_all(dir);
  return r;
}

// RMS of (run - reference) stress ratio at the reference's strains inside the run's range.
double curve_rms(const TriaxialRun& run, const TriaxialRun& ref) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < ref.strain.size(); ++k) {
    const double e = ref.strain[k];
    if (e < run.strain.front() || e > run.strain.back()) continue;
    const auto it = std::lower_bound(run.strain.begin(), run.strain.end(), e);
    const std::size_t b = std::size_t(it - run.strain.begin());
    double y = run.ratio[b];
    if (b > 0 && run.strain[b] > e) {
      const double w = (e - run.strain[b - 1]) / (run.strain[b] - run.strain[b - 1]);
      y = (1 - w) * run.ratio[b - 1] + w * run.ratio[b];
    }
    s += (y - ref.ratio[k]) * (y - ref.ratio[k]);
    ++n;
  }
  return n ? std::sqrt(s / double(n)) : kNone;
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A copy of a particle file (x y z r per line, '#' comments) with every centre moved by up
// to `amplitude` x its radius in each coordinate (uniform, seeded).
void perturbed_copy(const std::string& from, const std::string& to, double amplitude,
                    unsigned seed) {
  std::ifstream in(from);
  std::ofstream out(to);
  if (!in || !out) throw std::runtime_error("cannot copy " + from + " to " + to);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::string l; std::getline(in, l);) {
    std::stringstream ss(l);
    double x, y, z, r;
    if (l.empty() || l[0] == '#' || !(ss >> x >> y >> z >> r)) {
      out << l << "\n";
      continue;
    }
    const double a = amplitude * r;
    char b[128];
    std::snprintf(b, sizeof b, "%.17g %.17g %.17g %.17g\n", x + a * u(rng), y + a * u(rng),
                  z + a * u(rng), r);
    out << b;
  }
}

void triaxial_case(Output& csv, const std::string& scene_path, const fs::path& work) {
  SceneText base(scene_path);
  // The particle file relative to the scene's folder, as an absolute path for the copies.
  std::string pfile = base.get("[particles]", "file");
  pfile = pfile.substr(1, pfile.size() - 2);
  const std::string particles =
      (fs::absolute(scene_path).parent_path() / pfile).lexically_normal().string();
  base.set("[particles]", "file", "\"" + particles + "\"");
  base.erase("[triaxial.shear]", "dump_strains");
  // The settings of the scene, read back through the loader.
  auto probe = dem::scene::load_scene(scene_path);
  const double f0 = probe->dt_rayleigh_fraction;
  const int reorder0 = probe->sim.params.reorder_every;
  const auto& tp = probe->triaxial->params();
  const auto& mp = probe->membrane->params();
  double rmin = std::numeric_limits<double>::infinity(), rmean = 0;
  for (std::size_t q = 0; q < probe->sim.particles().size(); ++q) {
    rmin = std::min(rmin, probe->sim.particles().radius[q]);
    rmean += probe->sim.particles().radius[q] / double(probe->sim.particles().size());
  }
  if (!(f0 > 0)) throw std::runtime_error(scene_path + ": needs dt_rayleigh_fraction");

  struct Setting {
    std::string knob;
    double value;
    std::function<SceneText()> text;
    std::string what;
  };
  std::vector<Setting> set;
  // Time step: every interval counted in steps (consolidation cap and checks, macro rows,
  // membrane stress checks) scaled so that it spans the same simulated time as in the scene,
  // and the servo gain (per step) scaled to the same rate per unit time.
  auto with_dt = [&](double f) {
    SceneText t = base;
    const double k = f0 / f;
    t.set("[simulation]", "dt_rayleigh_fraction", num(f));
    t.set("[triaxial.consolidation]", "max_steps",
          std::to_string(std::llround(double(tp.consolidation_max_steps) * k)));
    t.set("[triaxial.consolidation]", "check_interval",
          std::to_string(std::llround(double(tp.check_interval) * k)));
    t.set("[triaxial.shear]", "macro_interval",
          std::to_string(std::llround(double(tp.macro_interval) * k)));
    t.set("[membrane]", "check_interval",
          std::to_string(std::llround(double(mp.check_interval) * k)));
    // The servo removes the fraction `gain` of the force error per step
    // (boundaries/include/dem/boundaries/platens.hpp): the same fraction per unit time.
    if (f != f0)
      t.set("[triaxial.consolidation]", "gain", num(1.0 - std::pow(1.0 - tp.servo_gain, 1.0 / k)));
    return t;
  };
  // The reference first: dt 0.05 of the Rayleigh step.
  for (double f : kDtFractions)
    set.push_back({"dt_rayleigh_fraction", f, [=] { return with_dt(f); },
                   std::string(f == kDtFractions.front() ? "reference" : "dt sweep") +
                       (f == f0 ? "; shipped default" : "")});
  const std::string at = "at dt " + fmt("%.2f", f0);
  // The base scene with one key set.
  auto one_key = [&](const char* table, const char* key, std::string value) {
    return [=] {
      SceneText t = base;
      t.set(table, key, value);
      return t;
    };
  };
  // Membrane stress tolerance (shipped 0.02) and displacement limit (default rmin / 10).
  for (double tol : {0.005, 0.01, 0.05, 0.1})
    set.push_back({"membrane_stress_tolerance", tol,
                   one_key("[membrane]", "stress_tolerance", num(tol)), at});
  for (double lim : {0.05, 0.2, 0.5})
    set.push_back({"membrane_displacement_limit_over_rmin", lim,
                   one_key("[membrane]", "displacement_limit", num(lim * rmin)), at});
  // Density scaling at the reference's axial strain rate (with the inertial number fixed
  // instead, the rate would fall with the scale and the step count would not change), with
  // the macro rows at the same strain spacing. The rate is the reference run's, known once
  // it has run (it comes first in every round).
  double rate = 0;
  for (double sc : {4.0, 16.0, 64.0})
    set.push_back({"density_scale", sc,
                   [=, &rate] {
                     SceneText t = base;
                     t.set("[[material]]", "density_scale", num(sc), "name = \"steel\"");
                     t.erase("[triaxial.shear]", "inertial_number");
                     t.set("[triaxial.shear]", "axial_strain_rate", num(rate));
                     t.set("[triaxial.shear]", "macro_interval",
                           std::to_string(std::llround(double(tp.macro_interval) / std::sqrt(sc))));
                     return t;
                   },
                   at + "; axial strain rate of the reference"});
  // Skin and reorder interval change only the summation order (round-off).
  for (double sk : {0.05, 0.1, 0.4})
    set.push_back({"skin_over_radius", sk, one_key("[simulation]", "skin", num(sk * rmean)),
                   at + "; round-off only"});
  for (int ro : {0, 10})
    if (ro != reorder0)
      set.push_back({"reorder_every", double(ro),
                     one_key("[simulation]", "reorder_every", std::to_string(ro)),
                     at + "; round-off only"});
  // The specimen's own scatter: the same run from centres moved at random by up to 1e-6 of
  // the radius (2.5 nm), six seeds. Any change to the path (a time step, a membrane update
  // earlier or later) changes phi'_peak by about as much as these do.
  fs::create_directories(work);
  const double amplitude = 1e-6;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const std::string file = (work / ("perturbed_" + std::to_string(seed) + ".xyzr")).string();
    perturbed_copy(particles, file, amplitude, seed);
    set.push_back({"perturbed_start_seed", double(seed),
                   one_key("[particles]", "file", "\"" + file + "\""),
                   at + "; scatter of the specimen: centres moved by up to " +
                       fmt("%.0e", amplitude) + " r"});
  }

  int run_no = 0;
  std::vector<std::function<TriaxialRun()>> jobs;
  for (std::size_t k = 0; k < set.size(); ++k)
    jobs.push_back([&, k] {
      TriaxialRun r = run_triaxial(set[k].text(), work / ("run_" + std::to_string(run_no++)));
      if (k == 0) rate = r.rate;
      return r;
    });
  const auto res = fastest_of<TriaxialRun>(
      jobs, kRepeats,
      [](const TriaxialRun& a, const TriaxialRun& b) {
        return a.phi_peak == b.phi_peak && a.steps == b.steps && a.ratio == b.ratio;
      },
      "triaxial");
  const TriaxialRun& ref = res.front();
  const TriaxialRun* shipped = nullptr;
  for (std::size_t k = 0; k < set.size(); ++k)
    if (set[k].knob == "dt_rayleigh_fraction" && set[k].value == f0) shipped = &res[k];
  for (std::size_t k = 0; k < set.size(); ++k) {
    const TriaxialRun& r = res[k];
    std::string vs;
    if (shipped && set[k].knob != "dt_rayleigh_fraction")
      vs = "; vs the dt " + fmt("%.2f", f0) + " run " +
           fmt("%.4f", std::abs(r.phi_peak - shipped->phi_peak)) + " deg curve rms " +
           fmt("%.4f", curve_rms(r, *shipped));
    csv.add({"triaxial", set[k].knob, set[k].value, r.seconds, std::abs(r.phi_peak - ref.phi_peak),
             curve_rms(r, ref), r.steps,
             set[k].what + "; phi_peak " + fmt("%.4f", r.phi_peak) + " deg" + vs +
                 "; platen_imbalance " + fmt("%.4f", r.imbalance) + "; I " +
                 fmt("%.2e", r.inertial) + "; " + std::to_string(r.consolidation_steps) +
                 " consolidation steps; " + std::to_string(r.rebuilds) + " rebuilds; " +
                 std::to_string(r.membrane_updates) + " membrane updates; output phase " +
                 fmt("%.3f", r.output_seconds) + " s"});
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path, cases = "impact,elastic,triaxial";
  std::string scene = std::string(DEM_SOURCE_DIR) + "/tests/data/scenes/restart_triaxial.toml";
  // Scratch scenes and run folders, on a RAM disk where there is one (the runner's files
  // are written inside the timed loop).
  std::error_code ec;
  const fs::path tmp =
      fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
  fs::path work = tmp / ("time_vs_error." + std::to_string(::getpid()));
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) throw std::invalid_argument(s + " needs a value");
      return argv[++a];
    };
    if (s == "--out")
      out_path = value();
    else if (s == "--cases")
      cases = value();
    else if (s == "--scene")
      scene = value();
    else if (s == "--work")
      work = value();
    else {
      std::fprintf(stderr,
                   "usage: time_vs_error [--out FILE.csv] [--cases impact,elastic,triaxial] "
                   "[--scene TRIAXIAL.toml] [--work DIR]\n");
      return 2;
    }
  }
  omp_set_num_threads(1);
  try {
    Output csv(out_path);
    const auto t0 = clk::now();
    auto wanted = [&](const char* c) {
      return ("," + cases + ",").find(std::string(",") + c + ",") != std::string::npos;
    };
    if (wanted("impact")) impact_case(csv);
    if (wanted("elastic")) elastic_case(csv);
    if (wanted("triaxial")) triaxial_case(csv, scene, work);
    fs::remove_all(work, ec);
    std::fprintf(stderr, "timed loops %.1f s; whole sweep %.1f s\n", csv.total_seconds(),
                 seconds_since(t0));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "time_vs_error: %s\n", e.what());
    return 1;
  }
  return 0;
}
