// `dem analyze stress|fabric|coordination|forces|rotations|shape|summary DUMP --out DIR`: the
// micro-scale measures of issue 6 (analysis/core, docs/analysis.md). Each writes CSV into DIR
// and, unless --no-plot, a PNG drawn by tools/analysis/plot_micro.py.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis_commands.hpp"
#include "cmd_analyze.hpp"
#include "dem/analysis/csv.hpp"
#include "dem/analysis/frames.hpp"
#include "dem/analysis/measures.hpp"
#include "dem/analysis/region.hpp"
#include "dem/dump.hpp"
#include "dem/scene/toml_reader.hpp"

namespace dem::cli {

namespace {

namespace fs = std::filesystem;
namespace an = dem::analysis;
using an::Region;

// Frames before shearing (before macro.csv's first step) stay in the CSV files but are
// left out of the plots against axial strain (set by prepare()).
long long g_from_step = -1;

// Options every measure takes.
struct Common {
  std::string dump, out, frames, macro;
  bool no_plot = false, quiet = false;
  int threads = 0;
};

struct Options {
  Common c;
  std::vector<std::string> regions;  // --region (specs or @file.toml)
  std::string size_bins = "auto";
  double k = 1.0;
  std::string from = "first", to = "last", plane = "xz";
  int bands = 20;
  double void_spacing = 0.0;  // coordination: column spacing of the solid volume, 0 = r_min/5
};

void add_common(CLI::App* sub, Common& c, const std::string& default_frames) {
  c.frames = default_frames;
  sub->add_option("DUMP", c.dump, "Dump file (dump.bin of a run)")->required();
  sub->add_option("--out", c.out, "Output folder (created; files of the same name are replaced)")
      ->required();
  sub->add_option("--frames", c.frames,
                  "Frames: all, first, last, K, -K, A..B, every=N, step=S, strain=E (comma "
                  "list; default " +
                      default_frames + ")");
  sub->add_option("--macro", c.macro,
                  "macro.csv of the run, for the axial strain of each frame (default: next to "
                  "the dump if there; 'none' for none)");
  sub->add_option("--threads", c.threads, "OpenMP threads (default: all cores)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--no-plot", c.no_plot, "CSV only, no PNG");
  sub->add_flag("--quiet", c.quiet, "No summary on stdout");
}

void add_regions(CLI::App* sub, Options& o, const std::string& what) {
  sub->add_option("--region", o.regions,
                  "Region SHAPE:key=value,... or @regions.toml (repeatable; docs/analysis.md). "
                  "Default: " +
                      what)
      ->allow_extra_args(false);  // one region per --region, so DUMP is never taken for one
}

// Input errors (exit status 2) from the analysis library's argument errors.
template <class F>
int guarded(F&& f) {
  try {
    return f();
  } catch (const an::RegionError& e) {
    throw scene::InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw scene::InputError(e.what());
  }
}

// What each measure needs before it reads frames: the output folder, threads, strain.
struct Setup {
  an::AxialStrain strain;
  std::string macro_path;  // "" if none
  an::FrameSelection sel;
};

Setup prepare(const Common& c) {
  Setup s;
  if (!fs::exists(c.dump)) throw scene::InputError(c.dump + ": dump file not found");
  s.sel = an::FrameSelection::parse(c.frames);
  std::error_code ec;
  fs::create_directories(c.out, ec);
  if (!fs::is_directory(c.out))
    throw scene::InputError(c.out + ": cannot create the output folder");
  if (c.threads > 0) omp_set_num_threads(c.threads);
  std::string macro = c.macro;
  if (macro.empty()) {
    const fs::path guess = fs::path(c.dump).parent_path() / "macro.csv";
    if (fs::exists(guess)) macro = guess.string();
  } else if (macro == "none") {
    macro.clear();
  } else if (!fs::exists(macro)) {
    throw scene::InputError(macro + ": macro.csv not found");
  }
  if (!macro.empty()) {
    s.strain = an::AxialStrain::from_macro(macro);
    s.macro_path = macro;
    g_from_step = s.strain.first_step();
  }
  return s;
}

std::string out_file(const Common& c, const std::string& name) {
  return (fs::path(c.out) / name).string();
}

// Regions given on the command line, named region1.. unless named; all must hold spheres.
std::vector<Region> user_regions(const std::vector<std::string>& args) {
  std::vector<Region> r;
  for (const auto& a : args)
    for (auto& x : an::regions_from_argument(a)) r.push_back(std::move(x));
  an::name_regions(r);
  return r;
}

// The first selected frame must have a sphere centre in every fixed region: a region outside
// the specimen is an input error, not a column of zeros.
// (Thrown as a RegionError: for_each_frame prefixes the file and frame, guarded() makes it an
// input error.)
void check_regions_hold_spheres(const std::vector<Region>& regions, const dem::dump::Frame& f) {
  for (const Region& r0 : regions) {
    const Region r = r0.in_wedge(f.wedge_angle);
    bool any = false;
    for (std::size_t i = 0; i < f.particles() && !any; ++i)
      any = r.contains(an::Vec3(f.x[i], f.y[i], f.z[i]));
    if (!any) {
      const auto [zlo, zhi] = an::sphere_extent_z(f);
      double rmax = 0.0;
      for (std::size_t i = 0; i < f.particles(); ++i)
        rmax = std::max(rmax, std::hypot(f.x[i], f.y[i]) + f.radius[i]);
      char ext[160];
      std::snprintf(ext, sizeof ext, "the spheres span z %.4g .. %.4g and radius <= %.4g", zlo, zhi,
                    rmax);
      throw an::RegionError("region '" + r0.name() + "' (" + r0.spec() +
                            ") holds no sphere centre: is it inside the specimen? (" + ext + ")");
    }
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int plot(const Common& c, std::vector<std::string> args) {
  if (c.no_plot) return 0;
  if (g_from_step >= 0) args.insert(args.end(), {"--from-step", std::to_string(g_from_step)});
  const int rc = run_python_script("analysis/plot_micro.py", args);
  if (rc != 0)
    std::fprintf(
        stderr, "dem analyze: the plot script failed (exit status %d); the CSV files are written\n",
        rc);
  return rc == 0 ? 0 : 1;
}

void report(const Common& c, const std::string& what, std::size_t frames, double secs,
            const std::vector<std::string>& files) {
  if (c.quiet) return;
  std::printf("%s: %zu frame%s in %.3g s (%.3g s per frame)\n", what.c_str(), frames,
              frames == 1 ? "" : "s", secs, frames ? secs / frames : 0.0);
  for (const auto& f : files) std::printf("  %s\n", f.c_str());
}

// Frame columns shared by the per-frame CSV files.
const std::vector<std::string> kFrameCols{"frame", "step", "time", "axial_strain"};

void frame_cells(an::CsvWriter& w, std::size_t index, const dem::dump::Frame& f, double eps) {
  w << static_cast<std::uint64_t>(index) << static_cast<std::uint64_t>(f.step) << f.time << eps;
}

std::vector<std::string> cols(std::vector<std::string> extra) {
  std::vector<std::string> c = kFrameCols;
  c.insert(c.end(), extra.begin(), extra.end());
  return c;
}

// Paper zones of a frame (moving with the platens) and, last, the whole specimen.
struct Target {
  std::string name;
  std::optional<Region> region;
};
std::vector<Target> zone_targets(const dem::dump::Frame& f) {
  std::vector<Target> t;
  const auto [zb, zt] = an::specimen_z_range(f);
  for (auto& z : an::paper_zones(zb, zt)) t.push_back({z.name(), z});
  t.push_back({"specimen", std::nullopt});
  return t;
}
// What a frame is measured over: the user's regions, or else the paper's zones of the frame
// and (with_specimen) the whole specimen.
std::vector<Target> frame_targets(const std::vector<Region>& regions, const dem::dump::Frame& f,
                                  bool with_specimen = true) {
  std::vector<Target> targets;
  if (regions.empty()) {
    targets = zone_targets(f);
    if (!with_specimen) targets.pop_back();
  } else {
    for (const auto& r : regions) targets.push_back({r.name(), r});
  }
  return targets;
}

// ---- stress -------------------------------------------------------------------------------

int run_stress(const Options& o) {
  Setup s = prepare(o.c);
  std::vector<Region> regions = user_regions(o.regions);
  const bool paper = regions.empty();
  const std::string csv = out_file(o.c, "stress.csv");
  an::CsvWriter w(
      csv, cols({"region", "volume_m3", "contacts", "touching", "sxx", "syy", "szz", "sxy", "sxz",
                 "syz", "syx", "szx", "szy", "s1", "s2", "s3", "p", "q", "stress_ratio"}));
  const auto t0 = std::chrono::steady_clock::now();
  double t_measure = 0.0;
  bool first = true;
  const std::size_t n =
      an::for_each_frame(o.c.dump, s.sel, &s.strain, [&](const dem::dump::Frame& f, std::size_t k) {
        if (first) {
          if (paper) regions = an::paper_stress_regions(an::specimen_z_range(f).first);
          check_regions_hold_spheres(regions, f);
          first = false;
        }
        const double eps = s.strain.of(f);
        const auto t1 = std::chrono::steady_clock::now();
        const an::FrameView v(f);
        std::vector<an::StressResult> res;
        for (const Region& r : regions) res.push_back(an::average_stress(v, r));
        t_measure += seconds_since(t1);
        for (std::size_t i = 0; i < regions.size(); ++i) {
          const auto& r = res[i];
          frame_cells(w, k, f, eps);
          const an::Mat3& m = r.sigma;
          w << regions[i].name() << r.volume << r.contacts << static_cast<std::uint64_t>(r.touching)
            << m(0, 0) << m(1, 1) << m(2, 2) << m(0, 1) << m(0, 2) << m(1, 2) << m(1, 0) << m(2, 0)
            << m(2, 1) << r.principal[0] << r.principal[1] << r.principal[2] << r.mean()
            << r.deviator() << r.ratio();
          w.end_row();
        }
      });
  w.close();
  report(o.c, "stress", n, seconds_since(t0), {csv});
  if (!o.c.quiet && n) std::printf("  (measures alone: %.3g s per frame)\n", t_measure / n);
  if (n == 0) throw scene::InputError(o.c.dump + ": no frames selected (" + o.c.frames + ")");
  std::vector<std::string> args{"stress", csv, "--out", out_file(o.c, "stress.png")};
  if (!s.macro_path.empty()) args.insert(args.end(), {"--macro", s.macro_path});
  if (!o.c.no_plot && !o.c.quiet) std::printf("  %s\n", out_file(o.c, "stress.png").c_str());
  return plot(o.c, args);
}

// ---- fabric -------------------------------------------------------------------------------

int run_fabric(const Options& o) {
  Setup s = prepare(o.c);
  const std::vector<Region> regions = user_regions(o.regions);
  const std::string csv = out_file(o.c, "fabric.csv");
  an::CsvWriter w(csv, cols({"region", "contacts", "Fxx", "Fyy", "Fzz", "Fxy", "Fxz", "Fyz", "phi1",
                             "phi2", "phi3", "deviator"}));
  const auto t0 = std::chrono::steady_clock::now();
  double t_measure = 0.0;
  bool first = true;
  const std::size_t n =
      an::for_each_frame(o.c.dump, s.sel, &s.strain, [&](const dem::dump::Frame& f, std::size_t k) {
        if (first) check_regions_hold_spheres(regions, f), first = false;
        const double eps = s.strain.of(f);
        const std::vector<Target> targets = frame_targets(regions, f);
        const auto t1 = std::chrono::steady_clock::now();
        const an::FrameView v(f);
        std::vector<an::FabricResult> res;
        for (const auto& t : targets) res.push_back(an::fabric(v, t.region));
        t_measure += seconds_since(t1);
        for (std::size_t i = 0; i < targets.size(); ++i) {
          const auto& r = res[i];
          frame_cells(w, k, f, eps);
          w << targets[i].name << r.contacts << r.F(0, 0) << r.F(1, 1) << r.F(2, 2) << r.F(0, 1)
            << r.F(0, 2) << r.F(1, 2) << r.principal[0] << r.principal[1] << r.principal[2]
            << r.deviator();
          w.end_row();
        }
      });
  w.close();
  if (n == 0) throw scene::InputError(o.c.dump + ": no frames selected (" + o.c.frames + ")");
  report(o.c, "fabric", n, seconds_since(t0), {csv});
  if (!o.c.quiet) std::printf("  (measures alone: %.3g s per frame)\n", t_measure / n);
  if (!o.c.no_plot && !o.c.quiet) std::printf("  %s\n", out_file(o.c, "fabric.png").c_str());
  return plot(o.c, {"fabric", csv, "--out", out_file(o.c, "fabric.png")});
}

// ---- coordination -------------------------------------------------------------------------

std::vector<double> parse_edges(const std::string& s) {
  std::vector<double> e;
  std::size_t pos = 0;
  while (pos <= s.size()) {
    const std::size_t end = s.find(',', pos);
    const std::string tok = s.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    char* stop = nullptr;
    const double v = std::strtod(tok.c_str(), &stop);
    if (tok.empty() || stop != tok.c_str() + tok.size())
      throw std::invalid_argument("--size-bins '" + s + "': '" + tok +
                                  "' is not a number (give radius edges r0,r1,...)");
    e.push_back(v);
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return e;
}

int run_coordination(const Options& o) {
  Setup s = prepare(o.c);
  const std::vector<Region> regions = user_regions(o.regions);
  std::optional<an::SizeClasses> fixed_classes;
  if (o.size_bins != "auto") fixed_classes = an::size_classes_from_edges(parse_edges(o.size_bins));
  const std::string csv = out_file(o.c, "coordination.csv");
  an::CsvWriter w(csv, cols({"region", "class", "spheres", "contacts", "Z", "N0", "N1",
                             "Z_thornton", "spheres_mech", "rattlers", "Z_mech", "volume_m3",
                             "solid_m3", "porosity", "void_ratio"}));
  const auto t0 = std::chrono::steady_clock::now();
  double t_measure = 0.0;
  bool first = true;
  an::SizeClasses classes;
  const std::size_t n =
      an::for_each_frame(o.c.dump, s.sel, &s.strain, [&](const dem::dump::Frame& f, std::size_t k) {
        if (first) {
          check_regions_hold_spheres(regions, f);
          classes = fixed_classes ? *fixed_classes : an::size_classes_auto(f);
          first = false;
        }
        const double eps = s.strain.of(f);
        const std::vector<Target> targets = frame_targets(regions, f);
        const auto t1 = std::chrono::steady_clock::now();
        const an::FrameView v(f);
        const an::ContactCounts counts = an::contact_counts(v);
        std::vector<an::CoordinationResult> res;
        // Porosity and void ratio of the bounded regions (not of slabs or the whole specimen).
        std::vector<std::optional<an::PorosityResult>> por;
        for (const auto& t : targets) {
          res.push_back(an::coordination(v, counts, t.region, classes));
          por.emplace_back();
          if (t.region && t.region->shape() != an::Shape::slab)
            por.back() = an::porosity(v, *t.region, o.void_spacing);
        }
        t_measure += seconds_since(t1);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        auto row = [&](const std::string& region, const std::string& cls,
                       const an::CoordinationStats& st, const an::PorosityResult* p) {
          frame_cells(w, k, f, eps);
          w << region << cls << st.spheres << st.contacts << st.z << st.n0 << st.n1 << st.z_thornton
            << st.spheres_mech << st.rattlers << st.z_mech;
          if (p)
            w << p->volume << p->solid << p->porosity << p->void_ratio;
          else
            w << nan << nan << nan << nan;
          w.end_row();
        };
        for (std::size_t i = 0; i < targets.size(); ++i) {
          row(targets[i].name, "all", res[i].total, por[i] ? &*por[i] : nullptr);
          if (classes.classes() > 1)
            for (std::size_t c = 0; c < classes.classes(); ++c)
              row(targets[i].name, classes.labels[c], res[i].by_class[c], nullptr);
        }
      });
  w.close();
  if (n == 0) throw scene::InputError(o.c.dump + ": no frames selected (" + o.c.frames + ")");
  report(o.c, "coordination", n, seconds_since(t0), {csv});
  if (!o.c.quiet) std::printf("  (measures alone: %.3g s per frame)\n", t_measure / n);
  if (!o.c.no_plot && !o.c.quiet) std::printf("  %s\n", out_file(o.c, "coordination.png").c_str());
  return plot(o.c, {"coordination", csv, "--out", out_file(o.c, "coordination.png")});
}

// ---- forces -------------------------------------------------------------------------------

int run_forces(const Options& o) {
  Setup s = prepare(o.c);
  const std::vector<Region> regions = user_regions(o.regions);
  if (!(o.k >= 0.0) && !(o.k < 0.0)) throw scene::InputError("--k: not a number");
  const std::string summary = out_file(o.c, "forces_summary.csv");
  an::CsvWriter ws(summary,
                   cols({"contacts", "mean_N", "std_N", "k", "threshold_N", "zone", "strong"}));
  std::vector<std::string> files{summary}, plots;
  bool first = true;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n =
      an::for_each_frame(o.c.dump, s.sel, &s.strain, [&](const dem::dump::Frame& f, std::size_t k) {
        if (first) check_regions_hold_spheres(regions, f), first = false;
        const double eps = s.strain.of(f);
        // The zones only (Figs 11 and 12), or the user's regions.
        const std::vector<Target> targets = frame_targets(regions, f, false);
        const an::FrameView v(f);
        const an::ForceStats st = an::force_stats(v, o.k);
        const std::string name = "forces_frame" + std::to_string(k);
        const std::string csv = out_file(o.c, name + ".csv");
        an::CsvWriter w(
            csv, cols({"zone", "id1", "id2", "image", "x1", "y1", "z1", "x2", "y2", "z2", "fx",
                       "fy", "fz", "f", "fn", "px", "py", "pz", "threshold_N"}));
        for (const auto& t : targets) {
          const auto strong = an::strong_contacts(v, t.region, st.threshold);
          frame_cells(ws, k, f, eps);
          ws << static_cast<std::uint64_t>(f.contacts()) << st.mean << st.stddev << o.k
             << st.threshold << t.name << static_cast<std::uint64_t>(strong.size());
          ws.end_row();
          for (std::size_t c : strong) {
            const an::Vec3 a = v.first_centre(c), b = v.second_centre(c), fc = v.force(c),
                           p = v.contact_point(c);
            frame_cells(w, k, f, eps);
            w << t.name << f.c_id1[c] << f.c_id2[c] << static_cast<std::int64_t>(f.c_image[c])
              << a.x() << a.y() << a.z() << b.x() << b.y() << b.z() << fc.x() << fc.y() << fc.z()
              << fc.norm() << v.normal_force(c).norm() << p.x() << p.y() << p.z() << st.threshold;
            w.end_row();
          }
        }
        w.close();
        files.push_back(csv);
        plots.push_back(csv);
      });
  ws.close();
  if (n == 0) throw scene::InputError(o.c.dump + ": no frames selected (" + o.c.frames + ")");
  report(o.c, "forces", n, seconds_since(t0), files);
  int rc = 0;
  for (const auto& csv : plots) {
    const std::string base = csv.substr(0, csv.size() - 4);
    if (!o.c.no_plot && !o.c.quiet)
      std::printf("  %s_network.png\n  %s_rose.png\n", base.c_str(), base.c_str());
    rc |= plot(o.c, {"forces", csv, "--out", base + "_network.png", "--rose", base + "_rose.png"});
  }
  return rc;
}

// ---- rotations ----------------------------------------------------------------------------

int run_rotations(const Options& o) {
  Common c = o.c;
  c.frames = o.from + "," + o.to;
  Setup s = prepare(c);
  an::rotation_in_view(an::Vec3::Zero(), o.plane);  // checks the plane
  const std::vector<Region> regions = user_regions(o.regions);
  const an::FrameSelection from = an::FrameSelection::parse(o.from),
                           to = an::FrameSelection::parse(o.to);
  // Resolve both ends with one first pass over the dump (steps and strains).
  std::vector<std::uint64_t> steps;
  std::vector<double> strains;
  {
    an::AxialStrain local = s.strain;
    an::for_each_frame(c.dump, an::FrameSelection(), nullptr,
                       [&](const dem::dump::Frame& f, std::size_t) {
                         steps.push_back(f.step);
                         strains.push_back(local.of(f));
                       });
  }
  const auto a = from.resolve(steps, strains), b = to.resolve(steps, strains);
  if (a.size() != 1 || b.size() != 1)
    throw scene::InputError("--from and --to must each name one frame (got " +
                            std::to_string(a.size()) + " and " + std::to_string(b.size()) + ")");
  if (a[0] >= b[0])
    throw scene::InputError("--from (frame " + std::to_string(a[0]) +
                            ") must come before --to (frame " + std::to_string(b[0]) + ")");
  std::vector<an::ParticleState> earlier;
  std::vector<an::RotationRow> rows;
  std::uint64_t step_a = 0, step_b = 0;
  double eps_a = NAN, eps_b = NAN;
  std::vector<Region> in;
  const std::string csv = out_file(c, "rotations.csv");
  const auto t0 = std::chrono::steady_clock::now();
  an::for_each_frame(c.dump,
                     an::FrameSelection::parse(std::to_string(a[0]) + "," + std::to_string(b[0])),
                     &s.strain, [&](const dem::dump::Frame& f, std::size_t k) {
                       if (k == a[0]) {
                         check_regions_hold_spheres(regions, f);
                         earlier = an::particle_states(f);
                         step_a = f.step, eps_a = s.strain.of(f);
                       } else {
                         rows = an::rotations_between(earlier, f);
                         step_b = f.step, eps_b = s.strain.of(f);
                         for (const auto& r : regions) in.push_back(r.in_wedge(f.wedge_angle));
                       }
                     });
  an::CsvWriter w(csv, {"id",          "x",         "y",       "z",          "rho",
                        "radius",      "drx",       "dry",     "drz",        "magnitude",
                        "about_view",  "clockwise", "wrap",    "from_frame", "from_step",
                        "from_strain", "to_frame",  "to_step", "to_strain",  "plane"});
  std::size_t kept = 0;
  for (const auto& r : rows) {
    bool inside = in.empty();
    for (const auto& reg : in) inside = inside || reg.contains(r.position);
    if (!inside) continue;
    const double about = an::rotation_in_view(r.rotation, o.plane, r.position);
    w << r.id << r.position.x() << r.position.y() << r.position.z()
      << std::hypot(r.position.x(), r.position.y()) << r.radius << r.rotation.x() << r.rotation.y()
      << r.rotation.z() << r.rotation.norm() << about
      << static_cast<std::int64_t>(about < 0.0 ? 1 : 0) << static_cast<std::int64_t>(r.wrap)
      << static_cast<std::uint64_t>(a[0]) << step_a << eps_a << static_cast<std::uint64_t>(b[0])
      << step_b << eps_b << o.plane;
    w.end_row();
    ++kept;
  }
  w.close();
  report(c, "rotations", 2, seconds_since(t0), {csv});
  if (!c.quiet) std::printf("  %zu spheres (frame %zu -> frame %zu)\n", kept, a[0], b[0]);
  const std::string png = out_file(c, "rotations_" + o.plane + ".png");
  if (!c.no_plot && !c.quiet) std::printf("  %s\n", png.c_str());
  return plot(c, {"rotations", csv, "--out", png});
}

// ---- shape --------------------------------------------------------------------------------

int run_shape(const Options& o) {
  Setup s = prepare(o.c);
  if (o.bands < 1) throw scene::InputError("--bands: need at least 1");
  const std::string csv = out_file(o.c, "shape.csv");
  an::CsvWriter w(
      csv, cols({"band", "z_lo", "z_hi", "z_mid", "r_max", "r_mean", "spheres", "height_m"}));
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n =
      an::for_each_frame(o.c.dump, s.sel, &s.strain, [&](const dem::dump::Frame& f, std::size_t k) {
        const double eps = s.strain.of(f);
        const auto [zb, zt] = an::specimen_z_range(f);
        const auto bands = an::outer_radius_profile(f, o.bands, zb, zt);
        for (std::size_t b = 0; b < bands.size(); ++b) {
          frame_cells(w, k, f, eps);
          w << static_cast<std::uint64_t>(b) << bands[b].z_lo << bands[b].z_hi
            << 0.5 * (bands[b].z_lo + bands[b].z_hi) << bands[b].r_max << bands[b].r_mean
            << static_cast<std::uint64_t>(bands[b].spheres) << zt - zb;
          w.end_row();
        }
      });
  w.close();
  if (n == 0) throw scene::InputError(o.c.dump + ": no frames selected (" + o.c.frames + ")");
  report(o.c, "shape", n, seconds_since(t0), {csv});
  if (!o.c.no_plot && !o.c.quiet) std::printf("  %s\n", out_file(o.c, "shape.png").c_str());
  return plot(o.c, {"shape", csv, "--out", out_file(o.c, "shape.png")});
}

// ---- summary ------------------------------------------------------------------------------

int run_summary(const Options& o) {
  Setup s = prepare(o.c);
  const std::string csv = out_file(o.c, "summary.csv");
  an::CsvWriter w(csv,
                  cols({"particles", "contacts", "height_m", "z_min", "z_max", "r_outer_max", "Z",
                        "Z_mech", "rattlers", "mean_force_N", "max_force_N", "mean_overlap_rel"}));
  const auto t0 = std::chrono::steady_clock::now();
  if (!o.c.quiet)
    std::printf("%6s %10s %9s %9s %8s %9s %6s %7s %10s\n", "frame", "step", "strain%", "spheres",
                "contacts", "height", "Z", "Z_mech", "<|f|> N");
  const std::size_t n =
      an::for_each_frame(o.c.dump, s.sel, &s.strain, [&](const dem::dump::Frame& f, std::size_t k) {
        const double eps = s.strain.of(f);
        const an::FrameView v(f);
        const auto counts = an::contact_counts(v);
        const auto co = an::coordination(v, counts, std::nullopt, an::SizeClasses{});
        const auto fs = an::force_stats(v, 1.0);
        double fmax = 0.0, ov = 0.0, rmax = 0.0;
        for (std::size_t c = 0; c < f.contacts(); ++c) {
          fmax = std::max(fmax, v.force(c).norm());
          ov += f.c_overlap[c] / (f.radius[v.first(c)] + f.radius[v.second(c)]) * 2.0;
        }
        for (std::size_t i = 0; i < f.particles(); ++i)
          rmax = std::max(rmax, std::hypot(f.x[i], f.y[i]) + f.radius[i]);
        const auto [zlo, zhi] = an::sphere_extent_z(f);
        const an::Platens pl = an::find_platens(f);
        const double h = pl.found ? pl.height() : NAN;
        frame_cells(w, k, f, eps);
        w << static_cast<std::uint64_t>(f.particles()) << static_cast<std::uint64_t>(f.contacts())
          << h << zlo << zhi << rmax << co.total.z << co.total.z_mech << co.total.rattlers
          << fs.mean << fmax << (f.contacts() ? ov / f.contacts() : NAN);
        w.end_row();
        if (!o.c.quiet)
          std::printf("%6zu %10llu %9.3f %9zu %8zu %9.5g %6.3f %7.3f %10.4g\n", k,
                      static_cast<unsigned long long>(f.step), 100 * eps, f.particles(),
                      f.contacts(), h, co.total.z, co.total.z_mech, fs.mean);
      });
  w.close();
  if (n == 0) throw scene::InputError(o.c.dump + ": no frames selected (" + o.c.frames + ")");
  report(o.c, "summary", n, seconds_since(t0), {csv});
  if (!o.c.quiet)
    std::printf("  axial strain reference: %s\n",
                s.strain.has_reference() ? s.strain.source().c_str() : "none (no platens)");
  return 0;
}

}  // namespace

void add_micro_commands(CLI::App& analyze, Action& action) {
  auto reg = [&](const char* name, const char* help, const std::string& frames,
                 int (*run)(const Options&)) -> std::pair<CLI::App*, std::shared_ptr<Options>> {
    auto o = std::make_shared<Options>();
    CLI::App* sub = analyze.add_subcommand(name, help);
    add_common(sub, o->c, frames);
    sub->callback(
        [&action, o, run] { action = [o, run] { return guarded([&] { return run(*o); }); }; });
    return {sub, o};
  };
  {
    auto [sub, o] =
        reg("stress", "Average stress in regions per frame (Eq. 2, Fig. 9)", "all", run_stress);
    add_regions(sub, *o,
                "the paper's R1-R3: cylinders R = 40 mm, h = 40 mm at mid-heights 30, 80, 130 mm");
  }
  {
    auto [sub, o] =
        reg("fabric", "Fabric tensor and deviator fabric per zone (Fig. 15a,b)", "all", run_fabric);
    add_regions(sub, *o,
                "the zones of Fig. 10 (three H/6 slices from the bottom) and the whole specimen");
  }
  {
    auto [sub, o] =
        reg("coordination",
            "Coordination numbers per zone and sphere size, with and without rattlers (Table 1, "
            "Fig. 15c,d)",
            "all", run_coordination);
    add_regions(sub, *o, "the zones of Fig. 10 and the whole specimen");
    sub->add_option("--size-bins", o->size_bins,
                    "Radius classes: auto (one per distinct radius, up to 8) or edges r0,r1,...");
    sub->add_option("--void-spacing", o->void_spacing,
                    "Column spacing (m) of the solid volume for porosity and void ratio of "
                    "bounded regions (default r_min/5)")
        ->check(CLI::PositiveNumber);
  }
  {
    auto [sub, o] = reg("forces", "Strong contact force network and rose per zone (Figs 11-14)",
                        "last", run_forces);
    add_regions(sub, *o, "the zones of Fig. 10");
    sub->add_option("--k", o->k, "Plot forces above mean + k standard deviations (default 1)");
  }
  {
    auto o = std::make_shared<Options>();
    CLI::App* sub =
        analyze.add_subcommand("rotations", "Particle rotations between two frames (Fig. 18)");
    add_common(sub, o->c, "first,last");
    sub->remove_option(sub->get_option("--frames"));
    sub->add_option("--from", o->from, "Earlier frame (as --frames, one frame; default first)");
    sub->add_option("--to", o->to, "Later frame (default last)");
    sub->add_option(
        "--plane", o->plane,
        "View plane: xz (default), xy, yz, ... or rz (the meridian plane: rotation about -e_phi)");
    add_regions(sub, *o, "all spheres (e.g. a slab to take a slice)");
    sub->callback(
        [&action, o] { action = [o] { return guarded([&] { return run_rotations(*o); }); }; });
  }
  {
    auto [sub, o] = reg("shape", "Specimen outer radius against height (bulging, Figs 6 and 8)",
                        "all", run_shape);
    sub->add_option("--bands", o->bands, "Height bands between the platens (default 20)");
  }
  reg("summary", "Per-frame overview: counts, height, coordination, forces", "all", run_summary);
}

}  // namespace dem::cli
