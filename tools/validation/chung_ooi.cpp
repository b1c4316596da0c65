// chung_ooi OUTDIR: the Chung & Ooi (2011) particle-impact benchmarks run with the engine.
//
// Y.C. Chung, J.Y. Ooi, "Benchmark tests for verifying discrete element modelling codes at
// particle impact level", Granular Matter 13:643-656 (2011). Inputs and the analytical
// limits follow the LIGGGHTS-PFM / Kratos / YADE implementations of the benchmark; see
// docs/validation.md, which also shows the figures that tools/validation/plot_chung_ooi.py
// makes from the CSV files written here:
//
//   test1.csv, test2.csv  force-time histories of the elastic impacts with the Hertz solution
//   test1_2_summary.csv   peak force, largest overlap and duration against Hertz
//   test3.csv             measured vs input coefficient of restitution
//   test4.csv             oblique impact: e_t, rebound spin and angle vs incidence
//   test4_ref_angles.csv  the same at the paper's angles 5, 10, ..., 85 degrees
//   test5.csv             oblique impacts of tiny spheres at constant normal speed: the
//                         normalised rebound spin and angle vs the normalised incidence
//   test6.csv             spinning sphere on a plane: beta and normalised rebound angle
//   test7.csv             two spheres with opposite spins
//   test8.csv             test 6 with a five times larger, 1000 times denser sphere at rest
//                         instead of the plane (case B: both spheres of one material)
//   plane_impacts.csv     the inputs of every impact of tests 5 and 6, one row each, in the
//                         order of test5.csv and test6.csv: what run_chung_ooi.sh gives
//                         LIGGGHTS for its cross-check
//
// Every impact is one Simulation with one sphere and a rigid plane (or a second sphere) that
// start a few time steps apart; it runs until the overlap has opened again.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/simulation.hpp"
#include "test_support.hpp"

namespace {

using dem::Simulation;
using dem::Vec3;
constexpr double kPi = std::numbers::pi;

struct Solid {
  const char* name;
  double E, nu, rho;  // [Pa], [-], [kg/m^3]
};

double sphere_mass(double rho, double r) {
  return rho * 4.0 / 3.0 * kPi * r * r * r;
}
double deg(double rad) {
  return rad * 180.0 / kPi;
}

// ---- The analytical Hertz impact -------------------------------------------------------
//
// m* d'' = -K d^(3/2), K = 4/3 E* sqrt(R*), d(0) = 0, d'(0) = v (Hertz theory). Closed form
// for the extremes; the history is integrated with RK4 at 1e-5 of the contact duration.
class HertzImpact {
 public:
  HertzImpact(double e_star, double r_star, double m_star, double v)
      : k_(4.0 / 3.0 * e_star * std::sqrt(r_star)), m_(m_star), v_(v) {
    integrate();
  }
  double max_overlap() const { return std::pow(1.25 * m_ * v_ * v_ / k_, 0.4); }
  double max_force() const { return k_ * std::pow(max_overlap(), 1.5); }
  /// 2 d_max/v int_0^1 dx / sqrt(1 - x^(5/2)) = 2 d_max/v (2/5) B(2/5, 1/2).
  double duration() const {
    const double b = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
    return 2.0 * max_overlap() / v_ * 0.4 * b;
  }
  /// Overlap at time t after first touch (0 outside the contact).
  double overlap(double t) const {
    if (t <= 0.0 || t >= duration()) return 0.0;
    const double u = t / h_;
    const std::size_t k = std::min(static_cast<std::size_t>(u), d_.size() - 2);
    const double f = u - static_cast<double>(k);
    return std::max(0.0, (1.0 - f) * d_[k] + f * d_[k + 1]);
  }
  double force(double t) const { return k_ * std::pow(overlap(t), 1.5); }

 private:
  void integrate() {
    const int n = 100000;
    h_ = duration() / n;
    auto acc = [&](double d) { return d > 0.0 ? -k_ / m_ * std::pow(d, 1.5) : 0.0; };
    double d = 0.0, w = v_;
    d_.assign(1, 0.0);
    for (int i = 0; i < n + 1; ++i) {
      const double k1d = w, k1w = acc(d);
      const double k2d = w + 0.5 * h_ * k1w, k2w = acc(d + 0.5 * h_ * k1d);
      const double k3d = w + 0.5 * h_ * k2w, k3w = acc(d + 0.5 * h_ * k2d);
      const double k4d = w + h_ * k3w, k4w = acc(d + h_ * k3d);
      d += h_ / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d);
      w += h_ / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
      d_.push_back(d);
    }
  }
  double k_, m_, v_;
  double h_ = 0.0;
  std::vector<double> d_;
};

// ---- One impact with the engine --------------------------------------------------------

struct Impact {
  Solid solid;
  double radius = 0.0;
  double restitution = 1.0, friction = 0.0;
  double dt = 0.0;
  bool on_plane = true;  // sphere on a rigid plane z = 0; else a second sphere below
  // The (upper) sphere's velocity and spin; the second sphere gets -v and spin2, or stays at
  // rest with lower_at_rest.
  Vec3 v = Vec3::Zero(), spin = Vec3::Zero(), spin2 = Vec3::Zero();
  // The second sphere: its radius and density as multiples of the first's (test 8).
  double radius_ratio2 = 1.0, density_ratio2 = 1.0;
  bool lower_at_rest = false;
  int record_every = 0;  // > 0: keep (t, overlap, normal force) every N steps
};

struct Sample {
  double t, overlap, force;
};

struct Outcome {
  double peak_force = 0.0, max_overlap = 0.0, duration = 0.0;
  std::uint64_t contact_steps = 0;
  Vec3 v1, w1, v2, w2;  // after the impact: upper sphere, lower sphere (if any)
  double energy_before = 0.0, energy_after = 0.0;
  std::vector<Sample> history;  // t measured from the first touch
};

Outcome run(const Impact& c) {
  Simulation s;
  const std::uint32_t mat =
      dem::test::add_material(s, c.solid.name, c.solid.E, c.solid.nu, c.solid.rho);
  s.materials.set_default(c.friction, c.restitution);
  s.params.dt = c.dt;
  s.params.skin = 0.2 * c.radius;
  const double r = c.radius, r2 = c.radius_ratio2 * c.radius;
  // Start a few steps before the touch, so the first crossing is resolved.
  const bool both_move = !c.on_plane && !c.lower_at_rest;
  const double approach = both_move ? -2.0 * c.v.z() : -c.v.z();
  if (!(approach > 0.0)) throw std::invalid_argument("impact: the bodies do not approach");
  const double gap = 5.0 * approach * c.dt;
  if (c.on_plane) {
    s.walls.push_back(dem::test::floor_wall(dem::test::add_rigid(s, "rigid plane")));
    s.add_particle(1, Vec3(0, 0, r + gap), r, mat, c.v, c.spin);
  } else {
    const std::uint32_t mat2 =
        c.density_ratio2 == 1.0 ? mat
                                : dem::test::add_material(s, "second sphere", c.solid.E, c.solid.nu,
                                                          c.density_ratio2 * c.solid.rho);
    const double g1 = both_move ? 0.5 * gap : gap;
    s.add_particle(1, Vec3(0, 0, r + g1), r, mat, c.v, c.spin);
    s.add_particle(2, Vec3(0, 0, -r2 - (gap - g1)), r2, mat2,
                   c.lower_at_rest ? Vec3::Zero() : Vec3(-c.v), c.spin2);
  }
  s.initialise();
  const auto& p = s.particles();
  auto overlap = [&] {
    const std::size_t a = s.index_of_id(1);
    if (c.on_plane) return r - p.z[a];
    const std::size_t b = s.index_of_id(2);
    const Vec3 d(p.x[a] - p.x[b], p.y[a] - p.y[b], p.z[a] - p.z[b]);
    return r + r2 - d.norm();
  };
  // The normal is z throughout (no tangential c.o.m. offset develops in these tests'
  // contact time), so the normal force is the z component of the force on sphere 1.
  auto normal_force = [&] { return std::abs(p.fz[s.index_of_id(1)]); };
  auto energy = [&] { return s.kinetic_energy_translational() + s.kinetic_energy_rotational(); };

  Outcome o;
  o.energy_before = energy();
  bool touching = false;
  double t_start = 0.0, prev = overlap();
  std::vector<Sample> raw;
  const std::uint64_t max_steps = 50000000;
  for (std::uint64_t k = 0;; ++k) {
    if (k == max_steps) throw std::runtime_error("impact did not end");
    s.step();
    const double d = overlap(), t = s.counters().time;
    if (!touching && d > 0.0) {
      touching = true;
      t_start = t - c.dt * d / (d - prev);  // linear interpolation of the crossing
    }
    if (touching) {
      ++o.contact_steps;
      const double f = normal_force();
      o.peak_force = std::max(o.peak_force, f);
      o.max_overlap = std::max(o.max_overlap, d);
      if (c.record_every > 0 && (o.contact_steps % c.record_every == 0 || d <= 0.0))
        raw.push_back({t, std::max(d, 0.0), f});
      if (d <= 0.0) {
        o.duration = (t - c.dt * d / (d - prev)) - t_start;
        break;
      }
    }
    prev = d;
  }
  for (Sample& q : raw) q.t -= t_start;
  if (c.record_every > 0) o.history.push_back({0.0, 0.0, 0.0});
  o.history.insert(o.history.end(), raw.begin(), raw.end());
  const std::size_t a = s.index_of_id(1);
  o.v1 = Vec3(p.vx[a], p.vy[a], p.vz[a]);
  o.w1 = Vec3(p.wx[a], p.wy[a], p.wz[a]);
  if (!c.on_plane) {
    const std::size_t b = s.index_of_id(2);
    o.v2 = Vec3(p.vx[b], p.vy[b], p.vz[b]);
    o.w2 = Vec3(p.wx[b], p.wy[b], p.wz[b]);
  }
  o.energy_after = energy();
  return o;
}

// ---- CSV output --------------------------------------------------------------------------

class Csv {
 public:
  Csv(const std::filesystem::path& path, const std::string& header)
      : path_(path), f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw std::runtime_error("cannot write " + path.string());
    std::fprintf(f_, "%s\n", header.c_str());
  }
  ~Csv() {
    if (f_) std::fclose(f_);
  }
  Csv(const Csv&) = delete;
  Csv& operator=(const Csv&) = delete;
  /// One row: a leading text field and numbers.
  void row(const std::string& label, const std::vector<double>& values) {
    std::fprintf(f_, "%s", label.c_str());
    for (double v : values) std::fprintf(f_, ",%.10g", v);
    std::fprintf(f_, "\n");
  }
  void row(const std::vector<double>& values) {
    for (std::size_t i = 0; i < values.size(); ++i)
      std::fprintf(f_, i ? ",%.10g" : "%.10g", values[i]);
    std::fprintf(f_, "\n");
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::FILE* f_;
};

// The inputs of a sphere-on-plane impact, for a second code to run the same (run_chung_ooi.sh:
// LIGGGHTS). Its contact steps bound how long to run.
class PlaneImpacts {
 public:
  explicit PlaneImpacts(const std::filesystem::path& out)
      : csv_(out / "plane_impacts.csv",
             "test,label,radius,E,nu,rho,e,mu,vx,vz,wx,dt,contact_steps") {}
  void add(int test, const std::string& label, const Impact& c, const Outcome& o) {
    csv_.row(std::to_string(test) + "," + label,
             {c.radius, c.solid.E, c.solid.nu, c.solid.rho, c.restitution, c.friction, c.v.x(),
              c.v.z(), c.spin.x(), c.dt, double(o.contact_steps)});
  }

 private:
  Csv csv_;
};

double rel(double got, double want) {
  return (got - want) / want;
}

// ---- Tests 1 and 2: elastic normal impacts against Hertz ------------------------------

void elastic_tests(const std::filesystem::path& out) {
  Csv summary(out / "test1_2_summary.csv",
              "test,case,E_star,R_star,m_star,v_rel,dt,contact_steps,peak_force,"
              "hertz_peak_force,peak_force_rel_err,max_overlap,hertz_max_overlap,"
              "max_overlap_rel_err,duration,hertz_duration,duration_rel_err,"
              "curve_max_abs_err_over_fmax,energy_ratio");
  struct Case {
    int test;
    Solid solid;
  };
  const std::vector<Case> cases = {{1, {"glass", 4.8e10, 0.20, 2800}},
                                   {1, {"limestone", 2.0e10, 0.25, 2500}},
                                   {2, {"Al alloy", 7.0e10, 0.30, 2699}},
                                   {2, {"Mg alloy", 4.0e10, 0.35, 1800}}};
  std::unique_ptr<Csv> hist;
  int hist_test = 0;
  for (const Case& k : cases) {
    if (k.test != hist_test) {
      hist_test = k.test;
      hist = std::make_unique<Csv>(out / ("test" + std::to_string(k.test) + ".csv"),
                                   "case,t,overlap,force,hertz_overlap,hertz_force");
    }
    Impact c;
    c.solid = k.solid;
    const double e1 = k.solid.E / (1 - k.solid.nu * k.solid.nu);
    double e_star, r_star, m_star, v;
    if (k.test == 1) {  // two spheres at +-10 m/s, R = 10 mm, mu = 0.35 (irrelevant)
      c.radius = 0.010;
      c.on_plane = false;
      c.v = Vec3(0, 0, -10.0);
      c.friction = 0.35;
      c.dt = 1e-8;
      e_star = e1 / 2, r_star = c.radius / 2, m_star = sphere_mass(k.solid.rho, c.radius) / 2;
      v = 20.0;
    } else {  // sphere on a rigid plane at 0.2 m/s, R = 0.1 m, mu = 0
      c.radius = 0.10;
      c.v = Vec3(0, 0, -0.2);
      c.dt = 1e-7;
      e_star = e1, r_star = c.radius, m_star = sphere_mass(k.solid.rho, c.radius);
      v = 0.2;
    }
    c.record_every = 10;
    const Outcome o = run(c);
    const HertzImpact h(e_star, r_star, m_star, v);
    double curve_err = 0.0;
    for (const Sample& q : o.history) {
      hist->row(k.solid.name, {q.t, q.overlap, q.force, h.overlap(q.t), h.force(q.t)});
      curve_err = std::max(curve_err, std::abs(q.force - h.force(q.t)) / h.max_force());
    }
    summary.row(std::to_string(k.test) + "," + k.solid.name,
                {e_star, r_star, m_star, v, c.dt, double(o.contact_steps), o.peak_force,
                 h.max_force(), rel(o.peak_force, h.max_force()), o.max_overlap, h.max_overlap(),
                 rel(o.max_overlap, h.max_overlap()), o.duration, h.duration(),
                 rel(o.duration, h.duration()), curve_err, o.energy_after / o.energy_before});
    std::printf(
        "test %d %-9s  F_max %.5g N (Hertz %.5g, %+.2e)  d_max %.5g m (%+.2e)  "
        "t_c %.5g s (%+.2e)  %llu steps\n",
        k.test, k.solid.name, o.peak_force, h.max_force(), rel(o.peak_force, h.max_force()),
        o.max_overlap, rel(o.max_overlap, h.max_overlap()), o.duration,
        rel(o.duration, h.duration()), static_cast<unsigned long long>(o.contact_steps));
  }
}

// ---- Test 3: restitution -----------------------------------------------------------------

void restitution_test(const std::filesystem::path& out) {
  Csv csv(out / "test3.csv", "material,e_in,e_out,abs_err,contact_steps");
  const double v = 3.9, r = 0.0025;
  double worst = 0.0;
  for (const Solid& m :
       {Solid{"Al oxide", 3.8e11, 0.23, 4000}, Solid{"cast iron", 1.0e11, 0.25, 7000}})
    for (int i = 1; i <= 10; ++i) {
      const double e = 0.1 * i;
      Impact c;
      c.solid = m;
      c.radius = r;
      c.restitution = e;
      c.v = Vec3(0, 0, -v);
      c.dt = 2e-9;
      const Outcome o = run(c);
      const double e_out = o.v1.z() / v;
      worst = std::max(worst, std::abs(e_out - e));
      csv.row(m.name, {e, e_out, e_out - e, double(o.contact_steps)});
    }
  std::printf("test 3: worst |e_out - e_in| = %.3e\n", worst);
}

// ---- Test 4: oblique impacts at constant speed ------------------------------------------

/// Runs the oblique impact at each incidence angle [deg] into one CSV; returns the largest
/// deviations from the gross-sliding limits between 40 and 85 degrees (relative for e_t and
/// the spin, in degrees for the rebound angle).
std::array<double, 3> oblique_impacts(const std::filesystem::path& path,
                                      const std::vector<int>& angles) {
  const double E = 3.8e11, nu = 0.23, rho = 4000, r = 0.0025, v = 3.9, e = 0.98, mu = 0.092;
  Csv csv(path,
          "theta_deg,vt_in,vn_in,vt_out,vn_out,omega_y,e_t,omega_mag,rebound_angle_deg,e_n,"
          "e_t_lim,omega_lim,rebound_angle_lim_deg,gross_sliding,contact_steps");
  std::array<double, 3> worst = {0, 0, 0};
  for (int a : angles) {
    const double th = a * kPi / 180.0;
    Impact c;
    c.solid = {"Al oxide", E, nu, rho};
    c.radius = r;
    c.restitution = e;
    c.friction = mu;
    c.v = Vec3(v * std::sin(th), 0, -v * std::cos(th));
    c.dt = 2e-9;
    const Outcome o = run(c);
    // Tangential direction +x; the sphere spins about y, its contact point (0, 0, -r)
    // moves at v_x - r w_y.
    const double vt = c.v.x(), vn = -c.v.z();
    const double e_t = o.v1.x() / vt;
    const double w = o.w1.y();
    const double phi = deg(std::atan((o.v1.x() - r * w) / o.v1.z()));
    // Rigid-body gross sliding (valid where the contact point never stops).
    const double et_lim = 1.0 - mu * (1 + e) / std::tan(th);
    const double w_lim = 2.5 * mu * (1 + e) * v * std::cos(th) / r;
    const double phi_lim = deg(std::atan((std::tan(th) - 3.5 * mu * (1 + e)) / e));
    const bool sliding = std::tan(th) >= 3.5 * mu * (1 + e);
    csv.row({double(a), vt, vn, o.v1.x(), o.v1.z(), w, e_t, std::abs(w), phi, o.v1.z() / vn, et_lim,
             w_lim, phi_lim, double(sliding), double(o.contact_steps)});
    if (a >= 40 && a <= 85) {
      worst[0] = std::max(worst[0], std::abs(rel(e_t, et_lim)));
      worst[1] = std::max(worst[1], std::abs(rel(std::abs(w), w_lim)));
      worst[2] = std::max(worst[2], std::abs(phi - phi_lim));
    }
  }
  return worst;
}

void oblique_test(const std::filesystem::path& out) {
  std::vector<int> grid, ref;
  for (int a = 2; a <= 88; a += 2) grid.push_back(a);
  // The incidence angles of the paper's simulations (its digitised curves).
  for (int a = 5; a <= 85; a += 5) ref.push_back(a);
  const auto worst = oblique_impacts(out / "test4.csv", grid);
  oblique_impacts(out / "test4_ref_angles.csv", ref);
  std::printf(
      "test 4 (40-85 deg vs gross sliding): e_t %.2e, omega %.2e (relative), "
      "angle %.3f deg\n",
      worst[0], worst[1], worst[2]);
}

// ---- Test 5: oblique impacts of tiny spheres at constant normal speed ------------------
//
// A sphere of R = 0.01 mm hits a rigid plane at v_n = 5 m/s and v_t = 0.1 ... 21 m/s, no spin,
// e = 1, mu = 0.3, steel and polyethylene (LIGGGHTS-PFM test05, Kratos Benchmark5). In the
// paper's normalised form (Maw, Barber & Fawcett 1976): psi1 = v_t / (mu v_n), the rebound
// spin R w' / (mu v_n) and the rebound angle of the contact point psi2 = (v_t' + R w') /
// (mu v_n'), with the spin negative in the paper's axes for the spin that friction gives
// (here w_y > 0: the contact point (0, 0, -R) moves at v_x - R w_y). Where the contact slides
// throughout (psi1 >= 3.5 (1 + e) = 7, rigid-body impulse), R w' / (mu v_n) = -2.5 (1 + e) = -5
// and psi2 = psi1 - 7.

// The tangential speeds of LIGGGHTS-PFM test05 [m/s].
const std::vector<double> kTangential5 = {0.1,  0.3, 0.45, 0.6, 0.9, 1.2, 1.5, 1.8, 2.25, 2.7, 3.0,
                                          3.75, 4.5, 5.25, 6,   7.5, 9,   12,  15,  18,   21};

void tangential_test(const std::filesystem::path& out, PlaneImpacts& log) {
  const double r = 1e-5, vn = 5.0, e = 1.0, mu = 0.3;
  Csv csv(out / "test5.csv",
          "material,vt_in,psi1,vt_out,vn_out,omega_y_out,norm_spin,psi2,gross_sliding,"
          "norm_spin_sliding_limit,psi2_sliding_limit,e_n,dt,contact_steps");
  double worst_spin = 0.0, worst_psi2 = 0.0;
  for (const Solid& m :
       {Solid{"steel", 2.08e11, 0.30, 7850}, Solid{"polyethylene", 1.0e9, 0.40, 1400}}) {
    // 4,000 steps in the contact (Hertz duration of the normal impact).
    const HertzImpact h(m.E / (1 - m.nu * m.nu), r, sphere_mass(m.rho, r), vn);
    for (double vt : kTangential5) {
      Impact c;
      c.solid = m;
      c.radius = r;
      c.restitution = e;
      c.friction = mu;
      c.v = Vec3(vt, 0, -vn);
      c.dt = h.duration() / 4000.0;
      const Outcome o = run(c);
      log.add(5, m.name, c, o);
      const double psi1 = vt / (mu * vn);
      const double spin = -r * o.w1.y() / (mu * vn);
      const double psi2 = (o.v1.x() - r * o.w1.y()) / (mu * o.v1.z());
      const bool sliding = psi1 >= 3.5 * (1 + e);
      const double spin_lim = -2.5 * (1 + e), psi2_lim = psi1 - 3.5 * (1 + e);
      if (sliding) {
        worst_spin = std::max(worst_spin, std::abs(spin - spin_lim));
        worst_psi2 = std::max(worst_psi2, std::abs(psi2 - psi2_lim));
      }
      csv.row(m.name, {vt, psi1, o.v1.x(), o.v1.z(), o.w1.y(), spin, psi2, double(sliding),
                       spin_lim, psi2_lim, o.v1.z() / vn, c.dt, double(o.contact_steps)});
    }
  }
  std::printf(
      "test 5 (psi1 >= 7, gross sliding): largest |norm. spin + 5| %.2e, |psi2 - (psi1 - 7)| "
      "%.2e\n",
      worst_spin, worst_psi2);
}

// The initial spins of tests 6 and 7 [rad/s] (LIGGGHTS-PFM test06/test07).
const std::vector<double> kSpins = {0.175, 0.30, 0.42, 0.60, 0.80, 1.0, 1.2, 1.5, 2.0, 2.4,
                                    2.8,   3.0,  3.5,  4.0,  6.0,  8.0, 10,  12,  14,  21};

// ---- Test 6: spinning sphere on a rigid plane -------------------------------------------

/// Test 6 (on_plane) or test 8 (on a sphere of 5 R and 1000 times the density, at rest, of the
/// same material: the paper's case B) into one CSV; prints the largest deviation from the
/// gross-sliding limit. The plane's impacts go to `log` too.
void spin_impacts(const std::filesystem::path& path, bool on_plane, PlaneImpacts* log) {
  const double r = 0.10, vn = 0.2, e = 0.5, mu = 0.4;
  Csv csv(path,
          "omega_in,vy_out,vz_out,omega_x_out,beta,x_beta,beta_sliding_limit,beta_limit,"
          "norm_incident_angle,norm_rebound_angle,norm_rebound_sliding_limit,"
          "norm_rebound_sticking_limit,e_n,dt,contact_steps");
  double worst = 0.0;
  for (double w : kSpins) {
    Impact c;
    c.solid = {"Al alloy", 7.0e10, 0.33, 2700};
    c.radius = r;
    c.restitution = e;
    c.friction = mu;
    c.v = Vec3(0, 0, -vn);
    c.spin = Vec3(w, 0, 0);  // contact point (0, 0, -r) moves at v_y + r w_x
    c.dt = 1e-7;
    if (!on_plane) {
      c.on_plane = false;
      c.radius_ratio2 = 5.0;
      c.density_ratio2 = 1000.0;
      c.lower_at_rest = true;
    }
    const Outcome o = run(c);
    if (on_plane) log->add(6, std::to_string(w), c, o);
    const double vc_out = o.v1.y() + r * o.w1.x();
    const double beta = -vc_out / (r * w);
    const double x = 3.5 * mu * (1 + e) * vn / (r * w);
    const double nia = r * w / vn;
    const double nra = vc_out / o.v1.z();
    if (x < 1.0) worst = std::max(worst, std::abs(beta - (x - 1.0)));
    csv.row({w, o.v1.y(), o.v1.z(), o.w1.x(), beta, x, x - 1.0, std::min(x - 1.0, e), nia, nra,
             (nia - 3.5 * mu * (1 + e)) / e, -nia, o.v1.z() / vn, c.dt, double(o.contact_steps)});
  }
  std::printf("test %d: largest |beta - sliding limit| where x < 1 (gross sliding): %.3f\n",
              on_plane ? 6 : 8, worst);
}

// ---- Test 7: two spheres with opposite spins ---------------------------------------------

void opposite_spin_test(const std::filesystem::path& out) {
  Csv csv(out / "test7.csv",
          "omega_in,omega1_x_out,omega2_x_out,omega_rel_change_max,vt1_out,vt2_out,e_n,"
          "contact_steps");
  double worst = 0.0, worst_vt = 0.0;
  for (double w : kSpins) {
    Impact c;
    c.solid = {"Al alloy", 7.0e10, 0.33, 2700};
    c.radius = 0.10;
    c.on_plane = false;
    c.restitution = 0.5;
    c.friction = 0.4;
    c.v = Vec3(0, 0, -0.2);
    c.spin = Vec3(w, 0, 0);
    c.spin2 = Vec3(-w, 0, 0);
    c.dt = 1e-7;
    const Outcome o = run(c);
    const double change = std::max(std::abs(o.w1.x() - w), std::abs(o.w2.x() + w)) / w;
    const double vt1 = std::hypot(o.v1.x(), o.v1.y()), vt2 = std::hypot(o.v2.x(), o.v2.y());
    worst = std::max(worst, change);
    worst_vt = std::max({worst_vt, vt1, vt2});
    csv.row({w, o.w1.x(), o.w2.x(), change, vt1, vt2, o.v1.z() / 0.2, double(o.contact_steps)});
  }
  std::printf("test 7: largest relative spin change %.2e, largest tangential velocity %.2e m/s\n",
              worst, worst_vt);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path out(argv[1]);
    std::filesystem::create_directories(out);
    const auto t0 = std::chrono::steady_clock::now();
    elastic_tests(out);
    restitution_test(out);
    oblique_test(out);
    PlaneImpacts plane_impacts(out);
    tangential_test(out, plane_impacts);
    spin_impacts(out / "test6.csv", true, &plane_impacts);
    opposite_spin_test(out);
    spin_impacts(out / "test8.csv", false, nullptr);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("wrote %s/test{1,...,8}.csv in %.1f s\n", out.c_str(), secs);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "chung_ooi: %s\n", ex.what());
    return 1;
  }
  return 0;
}
