// `dem analyze strain`: local strains between two frames of a dump (analysis/strain,
// docs/analysis-strain.md), on a grid of points in a region, by moving least squares and by a
// Delaunay tessellation; writes strain.csv, strain_summary.json and the Fig. 17-like maps
// (tools/analysis/plot_strain.py).
#include "analysis_commands.hpp"
#include "cmd_analyze.hpp"

#if __has_include("dem/analysis/strain.hpp")  // dem_analysis_strain is built (analysis/strain)
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/analysis/region.hpp"
#include "dem/analysis/strain.hpp"
#include "dem/scene/toml_reader.hpp"

namespace dem::cli {

namespace {

namespace st = dem::analysis::strain;

struct StrainArgs {
  std::string dump, from, to, region, grid = "1000", out, support = "3", cell = "1.5";
  std::string measure = "green", view = "auto";
  int min_neighbours = 12, threads = 0;
  bool no_plot = false, no_delaunay = false;
};

// "3" (mean diameters) or "15mm" / "0.015m" (a length): sets the length or the multiple.
void parse_size(const std::string& opt, const std::string& s, double& length, double& diameters) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const std::string unit = used ? s.substr(used) : "";
  if (!used || !(v > 0.0) || !std::isfinite(v) || (unit != "" && unit != "m" && unit != "mm"))
    throw std::invalid_argument(opt + " '" + s +
                                "': expected a number of mean diameters (3) or a length (15mm)");
  length = 0.0, diameters = 0.0;
  if (unit.empty())
    diameters = v;
  else
    length = unit == "mm" ? v * 1e-3 : v;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o.push_back('\\');
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o.push_back(c);
  }
  return o + "\"";
}

std::string json_mat(const st::Mat3& m) {
  std::string o = "[";
  for (int i = 0; i < 3; ++i) {
    o += i ? ", [" : "[";
    for (int j = 0; j < 3; ++j) o += (j ? ", " : "") + num(m(i, j));
    o += "]";
  }
  return o + "]";
}

std::string json_tensor(const st::Estimate& e) {
  std::ostringstream o;
  o << "{\"status\": " << json_str(st::to_string(e.status)) << ", \"count\": " << e.count;
  if (e.ok()) {
    const st::Mat3 eps = st::small_strain(e.G), E = st::green_lagrange(e.G);
    o << ", \"G\": " << json_mat(e.G) << ", \"eps\": " << json_mat(eps)
      << ", \"E\": " << json_mat(E) << ", \"eps_vol\": " << num(eps.trace())
      << ", \"J_minus_1\": " << num((st::Mat3::Identity() + e.G).determinant() - 1.0);
  }
  return o.str() + "}";
}

int run_plot(const std::string& csv, const std::string& meta, const std::string& out_dir) {
  return run_python_script("analysis/plot_strain.py", {csv, "--meta", meta, "--out", out_dir});
}

int cmd_strain(const StrainArgs& a) {
  using clock = std::chrono::steady_clock;
  const auto secs = [](clock::time_point t0, clock::time_point t1) {
    return std::chrono::duration<double>(t1 - t0).count();
  };
  if (a.threads > 0) omp_set_num_threads(a.threads);
  st::Options opt;
  opt.min_neighbours = a.min_neighbours;
  opt.delaunay = !a.no_delaunay;
  parse_size("--support", a.support, opt.support, opt.support_diameters);
  parse_size("--cell", a.cell, opt.cell, opt.cell_diameters);
  const st::GridSpec gspec = st::parse_grid(a.grid);
  const st::FrameRef from = st::parse_frame_ref(a.from), to = st::parse_frame_ref(a.to);
  std::vector<analysis::Region> regions;
  if (!a.region.empty()) {
    regions = analysis::regions_from_argument(a.region);
    if (regions.size() != 1)
      throw std::invalid_argument("--region: strain takes one region (" +
                                  std::to_string(regions.size()) + " given)");
  }

  const auto t0 = clock::now();
  const st::FramePair pair = st::read_frame_pair(a.dump, from, to);
  for (const auto& w : pair.warnings)
    std::fprintf(stderr, "dem analyze strain: warning: %s\n", w.c_str());
  const auto t1 = clock::now();
  const st::Displacements d = st::match(pair.from, pair.to);
  if (d.X.empty()) throw std::invalid_argument("no particle id is in both frames");
  std::printf("frames %zu (step %llu) -> %zu (step %llu): %zu particles matched",
              pair.from.frame_index, static_cast<unsigned long long>(pair.from.step),
              pair.to.frame_index, static_cast<unsigned long long>(pair.to.step), d.X.size());
  if (d.only_in_from + d.only_in_to)
    std::printf(", %zu only in the first, %zu only in the second (left out)", d.only_in_from,
                d.only_in_to);
  if (d.sectors) std::printf(", %zu unwrapped through the periodic planes", d.unwrapped);
  if (d.ambiguous) std::printf(", %zu ambiguous (another image almost as near)", d.ambiguous);
  std::printf("\n");

  // The region (default: the box of the reference centres), restricted to the wedge.
  if (regions.empty()) {
    st::Vec3 lo = d.X[0], hi = d.X[0];
    for (const auto& X : d.X) lo = lo.cwiseMin(X), hi = hi.cwiseMax(X);
    regions.push_back(analysis::Region::box(lo, hi).set_name("all"));
  }
  const analysis::Region region = regions[0].in_wedge(d.wedge_angle);

  const auto t2 = clock::now();
  const st::Field field(d, opt);
  const auto t3 = clock::now();
  const st::Grid grid = st::make_grid(region, gspec, d);
  const std::vector<st::PointResult> res = st::evaluate(field, grid.points);
  const auto t4 = clock::now();
  st::Estimate avg_del;
  avg_del.status = st::Status::not_computed;
  if (opt.delaunay) avg_del = field.delaunay_in(region);

  std::size_t mls_ok = 0, mls_few = 0, mls_ill = 0, del_ok = 0, del_few = 0;
  st::Mat3 mls_sum = st::Mat3::Zero();
  double rho_sum = 0;
  for (const auto& r : res) {
    rho_sum += std::hypot(r.x.x(), r.x.y());
    if (r.mls.ok()) ++mls_ok, mls_sum += r.mls.G;
    if (r.mls.status == st::Status::too_few_neighbours) ++mls_few;
    if (r.mls.status == st::Status::ill_conditioned) ++mls_ill;
    if (r.del.ok()) ++del_ok;
    if (r.del.status == st::Status::too_few_tetrahedra) ++del_few;
  }
  st::Estimate mls_mean;
  mls_mean.count = int(mls_ok);
  if (mls_ok)
    mls_mean.G = mls_sum / double(mls_ok);
  else
    mls_mean.status = st::Status::too_few_neighbours;

  // The view of the maps.
  std::string view = a.view;
  st::Vec3 tangent(1, 0, 0);
  if (view == "auto") {
    switch (region.shape()) {
      case analysis::Shape::cylinder:
        view = region.r_in() > 0.0 ? "unrolled" : "rz";
        break;
      case analysis::Shape::slab:
        view = std::abs(region.normal().z()) < 1e-9 ? "slab" : "xz";
        break;
      case analysis::Shape::box: {
        const st::Vec3 ext = region.hi() - region.lo();
        view = d.wedge_angle > 0.0 ? "rz" : ext.x() < ext.y() ? "yz" : "xz";
        break;
      }
      case analysis::Shape::sphere:
        view = "xz";
        break;
    }
  }
  if (view == "slab") {
    if (region.shape() != analysis::Shape::slab || std::abs(region.normal().z()) > 1e-9)
      throw std::invalid_argument("--view slab needs a vertical slab region");
    tangent = region.normal().cross(st::Vec3(0, 0, 1)).normalized();
  }

  namespace fs = std::filesystem;
  fs::create_directories(a.out);
  const std::string csv = (fs::path(a.out) / "strain.csv").string();
  const std::string meta = (fs::path(a.out) / "strain_summary.json").string();
  st::write_csv(csv, res);
  const auto t5 = clock::now();

  {
    std::ofstream j(meta);
    const auto frame = [&](const st::Snapshot& s) {
      return "{\"step\": " + std::to_string(s.step) +
             ", \"frame\": " + std::to_string(s.frame_index) + ", \"time\": " + num(s.time) + "}";
    };
    j << "{\n  \"dump\": " << json_str(a.dump) << ",\n  \"from\": " << frame(pair.from)
      << ",\n  \"to\": " << frame(pair.to) << ",\n  \"wedge_angle\": " << num(d.wedge_angle)
      << ",\n  \"particles_matched\": " << d.X.size() << ", \"only_in_from\": " << d.only_in_from
      << ", \"only_in_to\": " << d.only_in_to << ", \"unwrapped\": " << d.unwrapped
      << ", \"ambiguous\": " << d.ambiguous << ",\n  \"mean_diameter\": " << num(d.mean_diameter())
      << ", \"support\": " << num(field.support()) << ", \"cell\": " << num(field.cell())
      << ", \"min_neighbours\": " << opt.min_neighbours << ", \"min_rcond\": " << num(opt.min_rcond)
      << ",\n  \"images\": " << field.cloud().X.size() - field.cloud().real
      << ", \"tetrahedra\": " << field.tetrahedra()
      << ", \"tetrahedra_dropped\": " << field.tetrahedra_dropped()
      << ",\n  \"region\": " << json_str(regions[0].spec())
      << ", \"region_name\": " << json_str(regions[0].name())
      << ",\n  \"grid\": {\"points\": " << res.size() << ", \"spacing\": " << num(grid.spacing)
      << ", \"polar\": " << (grid.polar ? "true" : "false")
      << ", \"at_particles\": " << (gspec.at_particles ? "true" : "false") << "}"
      << ",\n  \"view\": " << json_str(view) << ", \"view_tangent\": [" << num(tangent.x()) << ", "
      << num(tangent.y()) << ", " << num(tangent.z())
      << "], \"view_radius\": " << num(res.empty() ? 0.0 : rho_sum / double(res.size()))
      << ", \"measure\": " << json_str(a.measure) << ",\n  \"mls\": {\"ok\": " << mls_ok
      << ", \"too_few_neighbours\": " << mls_few << ", \"ill_conditioned\": " << mls_ill
      << "},\n  \"delaunay\": {\"ok\": " << del_ok << ", \"too_few_tetrahedra\": " << del_few
      << "},\n  \"region_average\": {\"delaunay\": "
      << (opt.delaunay ? json_tensor(avg_del) : "null")
      << ",\n                     \"mls_mean_of_points\": " << json_tensor(mls_mean)
      << "},\n  \"threads\": " << omp_get_max_threads()
      << ",\n  \"timing_s\": {\"read\": " << num(secs(t0, t1))
      << ", \"match\": " << num(secs(t1, t2)) << ", \"field\": " << num(secs(t2, t3))
      << ", \"evaluate\": " << num(secs(t3, t4)) << ", \"write\": " << num(secs(t4, t5))
      << ", \"total\": " << num(secs(t0, t5)) << "}\n}\n";
    if (!j) throw std::runtime_error(meta + ": write failed");
  }

  std::printf(
      "support h = %.4g m (%.3g mean diameters), %zu periodic images, Delaunay cell %.4g m, "
      "%zu tetrahedra (%zu left out by the edge filter)\n",
      field.support(), field.support() / d.mean_diameter(),
      field.cloud().X.size() - field.cloud().real, field.cell(), field.tetrahedra(),
      field.tetrahedra_dropped());
  std::printf("%zu points in %s: MLS %zu ok, %zu too few neighbours, %zu ill-conditioned",
              res.size(), regions[0].spec().c_str(), mls_ok, mls_few, mls_ill);
  if (opt.delaunay)
    std::printf("; Delaunay %zu ok, %zu too few tetrahedra\n", del_ok, del_few);
  else
    std::printf("; Delaunay off\n");
  if (avg_del.ok()) {
    const st::Mat3 E = st::green_lagrange(avg_del.G);
    std::printf("region average (Delaunay): eps_vol = %.4g, det F - 1 = %.4g, E_zz = %.4g\n",
                st::small_strain(avg_del.G).trace(),
                (st::Mat3::Identity() + avg_del.G).determinant() - 1.0, E(2, 2));
  }
  std::printf(
      "time: read %.3f s, triangulation and images %.3f s, %zu points %.3f s (%d threads)\n",
      secs(t0, t1), secs(t2, t3), res.size(), secs(t3, t4), omp_get_max_threads());
  std::printf("wrote %s and %s\n", csv.c_str(), meta.c_str());
  if (a.no_plot) return 0;
  const int rc = run_plot(csv, meta, a.out);
  if (rc != 0) std::fprintf(stderr, "dem analyze strain: the plot script failed (status %d)\n", rc);
  return rc == 0 ? 0 : 1;
}

}  // namespace

void add_strain_command(CLI::App& analyze, Action& action) {
  auto args = std::make_shared<StrainArgs>();
  auto* c = analyze.add_subcommand(
      "strain",
      "Local strains between two frames: moving least squares and Delaunay (Fig. 17), "
      "docs/analysis-strain.md");
  c->add_option("DUMP", args->dump, "Dump file")->required();
  c->add_option("--from", args->from,
                "Reference frame: a step, @K (frame index, @-1 the last), first, last")
      ->required();
  c->add_option("--to", args->to, "Deformed frame (same forms)")->required();
  c->add_option("--region", args->region,
                "Region spec (docs/analysis.md), e.g. slab:n=0,1,0,d0=-0.005,d1=0.005 "
                "(default: the box of all particles)");
  c->add_option("--grid", args->grid,
                "About N points (1000), a spacing (2.5mm, 0.0025) or 'particles' (their centres)")
      ->capture_default_str();
  c->add_option("--out", args->out, "Output folder (created; its strain files are replaced)")
      ->required();
  c->add_option("--support", args->support,
                "MLS support radius: mean diameters (3) or a length (15mm)")
      ->capture_default_str();
  c->add_option("--cell", args->cell, "Delaunay averaging radius: mean diameters (1.5) or a length")
      ->capture_default_str();
  c->add_option("--min-neighbours", args->min_neighbours,
                "Fewest particles in an MLS support (fewer: the point is flagged)")
      ->check(CLI::Range(4, 100000))
      ->capture_default_str();
  c->add_option("--measure", args->measure, "Maps of the Green-Lagrange or the small strain")
      ->check(CLI::IsMember({"green", "small"}))
      ->capture_default_str();
  c->add_option("--view", args->view,
                "Map: auto, slab (along a vertical slab), unrolled (arc length, z), rz, xz, yz")
      ->check(CLI::IsMember({"auto", "slab", "unrolled", "rz", "xz", "yz"}))
      ->capture_default_str();
  c->add_flag("--no-plot", args->no_plot, "CSV and summary only");
  c->add_flag("--no-delaunay", args->no_delaunay, "MLS only");
  c->add_option("--threads", args->threads, "OpenMP threads (default: all cores)")
      ->check(CLI::PositiveNumber);
  c->callback([args, &action] {
    action = [args]() -> int {
      try {
        return cmd_strain(*args);
      } catch (const std::invalid_argument& e) {
        throw scene::InputError(std::string("analyze strain: ") + e.what());
      }
    };
  });
}

}  // namespace dem::cli

#else  // without the strain library: no `analyze strain`

namespace dem::cli {
void add_strain_command(CLI::App&, Action&) {}
}  // namespace dem::cli

#endif
