// A small triaxial test end to end, so that a broken pipeline fails fast: generation to a
// void ratio, the scene loader ([triaxial], the membrane, the periodic quadrant, a platen
// placed by `touch`), consolidation, shearing, macro.csv and summary.json. Checks quasi-static
// platen balance, dilation after the peak and a peak stress ratio inside a wide physical band
// (the paper's monodisperse DEM peak is sin 19.2 deg = 0.329; SPEC.md §5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "dem/dump.hpp"
#include "dem/scene/runner.hpp"
#include "dem/scene/scene.hpp"
#include "dem/scene/triaxial.hpp"
#include "dem/specimen/generate.hpp"
#include "scratch.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<double>> read_csv(const fs::path& p, std::vector<std::string>& head) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> r;
    for (std::string c; std::getline(ss, c, ',');) r.push_back(std::stod(c));
    rows.push_back(r);
  }
  return rows;
}

// The default scene's physics on a small quadrant (by default the 145 spheres of
// tests/data/particles with periodic boundaries), with the [membrane],
// [triaxial.consolidation] and [output] keys given.
struct SmallScene {
  std::string particles = std::string(DEM_SOURCE_DIR) + "/tests/data/particles/small_quadrant.xyzr";
  std::string boundary = "[periodic]\nsectors = 4";
  std::string membrane, consolidation, output;
  std::string shear = "inertial_number = 2.0e-3\naxial_strain = 0.001\nmacro_interval = 200";
};

void write_small_scene(const fs::path& file, const SmallScene& c) {
  std::ofstream(file) << R"([scene]
name = "small-triaxial"
[simulation]
dt_rayleigh_fraction = 0.3
skin = 0.0005
[[material]]
name = "steel"
shear_modulus = 7.9e10
poisson_ratio = 0.28
density = 7800.0
[[material]]
name = "platen"
rigid = true
[[material]]
name = "radial-wall"
rigid = true
[contact]
friction = 0.096
restitution = 0.5
[[contact.pair]]
materials = ["steel", "platen"]
friction = 0.228
[[contact.pair]]
materials = ["steel", "radial-wall"]
friction = 0.228
[particles]
file = ")" << c.particles
                      << R"("
material = "steel"
)" << c.boundary << R"(
[[wall]]
name = "bottom"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "platen"
[[wall]]
name = "top"
touch = true
normal = [0.0, 0.0, -1.0]
material = "platen"
[membrane]
pressure = 8.0e4
)" << c.membrane << R"(
[triaxial.consolidation]
)" << c.consolidation << R"(
[triaxial.shear]
)" << c.shear << R"(
[output]
dump_interval = 100000000
)" << c.output << "\n";
}

// A small quadrant spec for generate(): r = 2.5 mm in R = 25 mm, H = 60 mm.
specimen::GenerateSpec small_spec(bool radial_walls, double void_ratio, double tolerance) {
  specimen::GenerateSpec g;
  g.file = "test";
  g.domain = {4, 0.025, 0.06, radial_walls};
  g.sizes = {0.0025};
  g.fractions = {1.0};
  g.void_ratio = void_ratio;
  g.tolerance = tolerance;
  g.seed = 7;
  g.growth_steps = 5000;
  g.max_steps = 60000;
  return g;
}

std::size_t column(const std::vector<std::string>& head, const std::string& name) {
  const auto it = std::find(head.begin(), head.end(), name);
  EXPECT_NE(it, head.end()) << name;
  return std::size_t(it - head.begin());
}

// Runs a loaded scene quietly into DIR/out.
void run_quietly(scene::Scene& sc, const fs::path& dir) {
  scene::RunOptions opt;
  opt.out_dir = (dir / "out").string();
  opt.quiet = true;
  scene::run_scene(sc, opt);
}

// Loads DIR/scene.toml and runs it quietly into DIR/out.
std::unique_ptr<scene::Scene> run_in(const fs::path& dir) {
  auto sc = scene::load_scene((dir / "scene.toml").string());
  run_quietly(*sc, dir);
  return sc;
}

// A number of DIR/out/summary.json.
double summary_number(const fs::path& dir, const std::string& key) {
  std::ifstream js(dir / "out" / "summary.json");
  const std::string summary((std::istreambuf_iterator<char>(js)), {});
  const std::size_t k = summary.find("\"" + key + "\"");
  EXPECT_NE(k, std::string::npos) << key;
  return k == std::string::npos ? NAN : std::stod(summary.substr(summary.find(':', k) + 1));
}

TEST(Triaxial, SmallQuadrantEndToEnd) {
  const fs::path dir = dem::test::scratch_path("dem_test_triaxial");
  fs::remove_all(dir);
  fs::create_directories(dir);

  // e = 0.62: a specimen this small (278 spheres) that is looser scatters about zero volume
  // change at 8% strain. Over seeds 1-7 at e = 0.64, 5 (and after the pair loop's new sum
  // order of 18 December 2026, 4) ended dilated; at 0.62, 6 of 7 did, this seed (7) by 1.2%.
  const specimen::GenerateSpec g = small_spec(false, 0.62, 0.01);
  const specimen::GenerateResult spec = specimen::generate(g, nullptr);
  ASSERT_TRUE(spec.reached) << spec.void_ratio;
  specimen::write_specimen((dir / "specimen.xyzr").string(), g, spec);

  SmallScene text;
  text.particles = (dir / "specimen.xyzr").string();
  text.membrane = "stress_tolerance = 0.02";
  // The scenes' protocol: the pressure ramps down from the generation's 3 MPa (a sudden drop
  // lets the specimen spring out and settle elsewhere: e 0.012 below the generated one here).
  text.consolidation = "tolerance = 0.01\nramp_from = 3.0e6\nramp_steps = 10000";
  text.shear =
      "inertial_number = 1.0e-3\naxial_strain = 0.08\nmacro_interval = 2000\n"
      "dump_strains = [0.02, 0.05]";
  write_small_scene(dir / "scene.toml", text);
  auto sc = scene::load_scene((dir / "scene.toml").string());
  ASSERT_TRUE(sc->triaxial);
  run_quietly(*sc, dir);
  const scene::Triaxial& tx = *sc->triaxial;
  ASSERT_TRUE(tx.done());
  EXPECT_NEAR(tx.inertial_number(), 1e-3, 1e-12);
  // At rest by the stage's test (frictional platens: the membrane's share of the radial
  // stress), not stopped by max_steps.
  EXPECT_LT(summary_number(dir, "consolidation_steps"),
            double(scene::TriaxialParams{}.consolidation_max_steps));

  std::vector<std::string> head;
  const auto rows = read_csv(dir / "out" / "macro.csv", head);
  ASSERT_GT(rows.size(), 20u);
  auto col = [&](const std::string& name) { return column(head, name); };
  const std::size_t eps = col("axial_strain"), ratio = col("stress_ratio"),
                    vol = col("volumetric_strain"), top = col("top_force_N"),
                    bottom = col("bottom_force_N"), e = col("void_ratio"),
                    side = col("side_force_z_N");
  for (const auto& r : rows) EXPECT_EQ(r[side], 0.0);  // periodic: no side walls
  // Starts isotropic, at the generated void ratio (consolidation from 3 MPa to 80 kPa along
  // the ramp changes it by little).
  EXPECT_NEAR(rows[0][eps], 0.0, 1e-12);
  EXPECT_NEAR(rows[0][ratio], 0.0, 0.02);
  EXPECT_NEAR(rows[0][e], spec.void_ratio, 0.01);
  double peak = -1, peak_eps = 0, worst = 0;
  for (const auto& r : rows) {
    if (r[ratio] > peak) peak = r[ratio], peak_eps = r[eps];
    if (r[eps] > 0.005)
      worst = std::max(worst, std::abs(r[top] - r[bottom]) / (0.5 * (r[top] + r[bottom])));
  }
  // A peak inside a wide physical band: sin(phi') between 8.6 and 26.7 degrees.
  EXPECT_GT(peak, 0.15);
  EXPECT_LT(peak, 0.45);
  // Quasi-static: the platen forces (means over each output interval) agree.
  EXPECT_LT(worst, 0.05);
  // Dilation after the peak: the volume at the end is larger than at the start, and than at
  // the peak.
  const auto& last = rows.back();
  EXPECT_GT(last[eps], peak_eps);
  EXPECT_GT(last[vol], 0.0);
  // summary.json's mean stress is the specimen's (it was 0: the platens enclose no volume by
  // themselves), tr(sum f (x) l) / 3 V over the sphere-sphere contacts and the envelope's
  // volume V = A_env H. Those contacts carry sigma1 A between the centres of the spheres on
  // the platens, H - 2r apart, and sigma3 over S' (A H), so their mean stress is
  // A / A_env (sigma1 (1 - 2r / H) + 2 sigma3) / 3 of the last row. The row's forces are means
  // over its interval, and the stress still rises at its end (here 5.5% apart;
  // (sigma1 + 2 sigma3) / 3 alone is 17% off, and 0 was 100%).
  const double h = last[col("height_m")];
  const double a_ratio = last[col("area_m2")] / last[col("envelope_area_m2")];
  const double p_end = a_ratio *
                       (last[col("sigma1_area_corrected_Pa")] * (1.0 - 2.0 * g.sizes[0] / h) +
                        2.0 * last[col("sigma3_Pa")]) /
                       3.0;
  EXPECT_NEAR(summary_number(dir, "mean_stress_pa"), p_end, 0.1 * p_end);
  // summary.json has the peak angles.
  std::ifstream js(dir / "out" / "summary.json");
  const std::string summary((std::istreambuf_iterator<char>(js)), {});
  for (const char* k :
       {"\"phi_peak_deg\"", "\"phi_peak_area_corrected_deg\"", "\"phi_peak_axial_strain\"",
        "\"initial_particles\"", "\"initial_void_ratio\""})
    EXPECT_NE(summary.find(k), std::string::npos) << k;
  // Dump frames: the start, one as shearing passes each of dump_strains, and the end.
  {
    dump::Reader rd;
    rd.open((dir / "out" / "dump.bin").string());
    dump::Frame f;
    int frames = 0;
    while (rd.next(f)) ++frames;
    EXPECT_EQ(frames, 4);
  }
  const double phi = std::asin(peak) * 180 / M_PI;
  std::printf(
      "small triaxial: %zu spheres, e0 %.4f, peak sin(phi) %.4f (%.2f deg) at %.4f, "
      "platen imbalance %.4f, final volumetric strain %.4f\n",
      spec.centres.size(), rows[0][e], peak, phi, peak_eps, worst, last[vol]);
  fs::remove_all(dir);
}

// The consolidation stage asks for the radial stress within its tolerance; a membrane that
// recomputes its cells only beyond a looser stress_tolerance left the default quadrant stalled
// between the two (130,500 steps at 1.1%; 24,000 with the stage's updates, docs/validation.md).
// At a check that finds the radial stress off by more than the stage's tolerance the stage
// updates the membrane ("consolidation" in membrane.csv). Here the membrane's own stress
// trigger is at 50%: the stage's updates come, only during consolidation and only when the
// radial stress is off by more than 1%; with a stage tolerance above the membrane's none come.
TEST(Triaxial, ConsolidationUpdatesTheMembraneBeyondTheStageTolerance) {
  const fs::path dir = dem::test::scratch_path("dem_test_triaxial_consolidation");
  struct Case {
    double stage_tolerance;
    bool expect_stage_updates;
  };
  for (const Case c : {Case{0.01, true}, Case{0.6, false}}) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    SmallScene sc_text;
    sc_text.membrane = "stress_tolerance = 0.5";
    sc_text.consolidation =
        "tolerance = " + std::to_string(c.stage_tolerance) + "\nmax_steps = 60000";
    write_small_scene(dir / "scene.toml", sc_text);
    const auto sc = run_in(dir);
    ASSERT_TRUE(sc->triaxial->done());
    const double steps = summary_number(dir, "consolidation_steps");
    int stage_updates = 0;
    for (const auto& u : sc->membrane->history())
      if (u.trigger == "consolidation") {
        ++stage_updates;
        EXPECT_LE(double(u.step), steps) << "a stage update after consolidation";
        EXPECT_GT(std::abs(u.carried_stress - 8.0e4), c.stage_tolerance * 8.0e4);
      }
    if (c.expect_stage_updates) {
      EXPECT_GT(stage_updates, 0);
      EXPECT_LT(steps, 60000.0) << "consolidation stalled";
    } else {
      EXPECT_EQ(stage_updates, 0);
    }
    std::printf("stage tolerance %.2f: %d stage updates, consolidation %.0f steps\n",
                c.stage_tolerance, stage_updates, steps);
  }
  fs::remove_all(dir);
}

// The consolidation ramp: the membrane and the servo start at the pressure the specimen was
// generated under and go to sigma3 geometrically, so that the specimen is unloaded
// quasi-statically (the polydisperse quadrant lost 0.016 of void ratio to a sudden drop from
// 3 MPa, docs/validation.md). The pressure written to timeseries.csv at step k is
// ramp_from (sigma3 / ramp_from)^(k / ramp_steps), sigma3 from ramp_steps on, and the stage
// does not end before the ramp.
TEST(Triaxial, ConsolidationRampsThePressureGeometrically) {
  const fs::path dir = dem::test::scratch_path("dem_test_triaxial_ramp");
  fs::remove_all(dir);
  fs::create_directories(dir);
  SmallScene text;
  text.membrane = "stress_tolerance = 0.02";
  text.consolidation = "tolerance = 0.01\nramp_from = 3.0e6\nramp_steps = 6000\nmax_steps = 60000";
  text.output = "timeseries_interval = 100\nprogress_seconds = 0.002";
  write_small_scene(dir / "scene.toml", text);
  auto sc = scene::load_scene((dir / "scene.toml").string());
  const scene::Triaxial& tx = *sc->triaxial;
  EXPECT_DOUBLE_EQ(tx.consolidation_pressure(0), 3.0e6);
  EXPECT_NEAR(tx.consolidation_pressure(3000), std::sqrt(3.0e6 * 8.0e4), 1e-6);
  EXPECT_DOUBLE_EQ(tx.consolidation_pressure(6000), 8.0e4);
  EXPECT_DOUBLE_EQ(tx.consolidation_pressure(60000), 8.0e4);
  EXPECT_DOUBLE_EQ(sc->membrane->params().pressure, 3.0e6);  // before the first step
  {
    scene::RunOptions opt;
    opt.out_dir = (dir / "out").string();
    opt.log = std::fopen((dir / "log.txt").string().c_str(), "w");
    ASSERT_TRUE(opt.log);
    scene::run_scene(*sc, opt);
    std::fclose(opt.log);
  }
  ASSERT_TRUE(tx.done());
  // The progress lines: the ramp has an ETA (its steps are known), the rest of consolidation
  // none (it ends at rest), shearing one. A line on a stage's first step has none yet (no
  // fraction done: under ASan a line fell on shearing's first step), so each stage may have
  // one line without it; every other line of the ramp and of shearing has one.
  {
    std::ifstream log(dir / "log.txt");
    int ramp = 0, ramp_none = 0, rest = 0, rest_eta = 0, shear = 0, shear_none = 0;
    for (std::string line; std::getline(log, line);) {
      const auto has = [&](const char* t) { return line.find(t) != std::string::npos; };
      const auto eta_known = [&](const char* of) {
        const std::size_t at = line.find(of);
        return at != std::string::npos && std::isdigit(line[at + std::strlen(of)]);
      };
      if (has("consolidation, pressure ramp")) ++(eta_known("ramp ETA ") ? ramp : ramp_none);
      if (has("consolidation, stresses")) ++(has("stage ETA --:--") ? rest : rest_eta);
      if (has("  shear, axial strain")) ++(eta_known("stage ETA ") ? shear : shear_none);
    }
    EXPECT_GT(ramp, 0);
    EXPECT_LE(ramp_none, 1);
    EXPECT_GT(rest, 0);
    EXPECT_EQ(rest_eta, 0);
    EXPECT_GT(shear, 0);
    EXPECT_LE(shear_none, 1);
  }
  EXPECT_DOUBLE_EQ(tx.confining_pressure(), 8.0e4);
  EXPECT_DOUBLE_EQ(sc->membrane->params().pressure, 8.0e4);

  std::vector<std::string> head;
  const auto rows = read_csv(dir / "out" / "timeseries.csv", head);
  const std::size_t col = column(head, "confining_pressure_Pa");
  ASSERT_LT(col, head.size());
  int in_ramp = 0;
  for (const auto& r : rows) {
    const auto k = std::uint64_t(r[0]);
    if (k == 0 || k > 8000) continue;
    EXPECT_NEAR(r[col], tx.consolidation_pressure(k), 1e-9 * r[col]) << "step " << k;
    in_ramp += k < 6000;
  }
  EXPECT_EQ(in_ramp, 59);
  EXPECT_GE(summary_number(dir, "consolidation_steps"), 6000.0);
  EXPECT_DOUBLE_EQ(summary_number(dir, "confining_pressure_pa"), 8.0e4);
  fs::remove_all(dir);
}

// Between frictional rigid radial walls the walls carry part of the axial load, so the
// platen forces differ in equilibrium: macro.csv's side_force_z_N is the walls' share, and
// the quasi-static check is on the net vertical force F_top - F_bottom + F_side_z (the
// membrane's forces are horizontal). With periodic boundaries side_force_z_N is 0.
TEST(Triaxial, RadialWallsCarryTheVerticalForceThePlatensDoNotShare) {
  const fs::path dir = dem::test::scratch_path("dem_test_triaxial_walls");
  fs::remove_all(dir);
  fs::create_directories(dir);
  specimen::GenerateSpec g = small_spec(true, 0.68, 0.03);
  g.max_trials = 1;
  const specimen::GenerateResult spec = specimen::generate(g, nullptr);
  specimen::write_specimen((dir / "specimen.xyzr").string(), g, spec);
  SmallScene text;
  text.particles = (dir / "specimen.xyzr").string();
  text.boundary = "[radial_walls]\nsectors = 4\nmaterial = \"radial-wall\"";
  text.membrane = "stress_tolerance = 0.02";
  text.consolidation = "platens = \"both\"\ntolerance = 0.02\nmax_steps = 30000";
  text.shear =
      "platens = \"both\"\ninertial_number = 1.0e-3\naxial_strain = 0.03\nmacro_interval = 1000";
  write_small_scene(dir / "scene.toml", text);
  const auto sc = run_in(dir);
  ASSERT_TRUE(sc->triaxial->done());
  std::vector<std::string> head;
  const auto rows = read_csv(dir / "out" / "macro.csv", head);
  auto col = [&](const std::string& name) { return column(head, name); };
  const std::size_t eps = col("axial_strain"), top = col("top_force_N"),
                    bottom = col("bottom_force_N"), side = col("side_force_z_N");
  double worst_net = 0, largest_side = 0;
  for (const auto& r : rows) {
    if (r[eps] < 0.005) continue;
    const double mean = 0.5 * (r[top] + r[bottom]);
    worst_net = std::max(worst_net, std::abs(r[top] - r[bottom] + r[side]) / mean);
    largest_side = std::max(largest_side, std::abs(r[side]) / mean);
  }
  // The walls take a share of the load that the check must not count as imbalance...
  EXPECT_GT(largest_side, 0.01);
  // ... and the net vertical force on the specimen is small: quasi-static.
  EXPECT_LT(worst_net, 0.05);
  // summary.json's quasi-static figure is that net force, not the platens' difference.
  EXPECT_NEAR(summary_number(dir, "platen_force_imbalance_max"), worst_net, 1e-6);
  std::printf("radial walls: largest wall share %.4f, largest net vertical force %.4f\n",
              largest_side, worst_net);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dem
