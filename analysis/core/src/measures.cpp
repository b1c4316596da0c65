#include "dem/analysis/measures.hpp"

#include <omp.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace dem::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Rotation by angle about z as a matrix.
Mat3 rot_z(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

// The rotations that bring sector k home (by -k alpha), k = 0..n-1.
std::vector<Mat3> home_rotations(const FrameView& v) {
  std::vector<Mat3> r;
  const int n = std::max(1, v.sectors());
  for (int k = 0; k < n; ++k) r.push_back(rot_z(-k * v.frame().wedge_angle));
  return r;
}

std::string describe(const Region& r) {
  return "region '" + r.name() + "' (" + r.spec() + ")";
}

}  // namespace

Eigen::Vector3d principal_values(const Mat3& m) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (m + m.transpose()), Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  return {ev[2], ev[1], ev[0]};
}

// ---- stress ---------------------------------------------------------------------------------

double StressResult::ratio() const {
  const double s = principal[0] + principal[2];
  return s != 0.0 ? (principal[0] - principal[2]) / s : kNaN;
}

StressResult average_stress(const FrameView& v, const Region& region_in) {
  const Region region = region_in.in_wedge(v.frame().wedge_angle);
  StressResult out;
  out.volume = region.volume();
  if (!std::isfinite(out.volume))
    throw RegionError(describe(region_in) +
                      " is unbounded: the average stress needs a finite volume");
  if (!(out.volume > 0.0))
    throw RegionError(describe(region_in) + " has no volume inside the wedge of the dump");
  const std::vector<Mat3> home = home_rotations(v);
  const std::size_t nc = v.contacts();
  // Parallel only for large frames: a 15,000-sphere frame (40,000 contacts) takes ~5 ms per
  // region on one core, less than a fork/join costs on a loaded machine.
  const int nthreads = nc > 50000 ? omp_get_max_threads() : 1;
  std::vector<Mat3> part(nthreads, Mat3::Zero());
  std::vector<double> part_n(nthreads, 0.0);
  std::vector<std::size_t> part_t(nthreads, 0);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    std::vector<SectorShare> shares;
    Mat3 sum = Mat3::Zero();
    double n = 0.0;
    std::size_t touching = 0;
#pragma omp for schedule(static)
    for (std::size_t c = 0; c < nc; ++c) {
      const Vec3 b = v.first_centre(c), l = v.branch(c);
      region.segment_shares(b - l, b, shares);
      if (shares.empty()) continue;
      const Mat3 lf = l * v.force(c).transpose();
      const double w = v.contact_weight(c);
      for (const SectorShare& s : shares) {
        const double ws = w * s.fraction;
        if (s.sector == 0)
          sum += ws * lf;
        else
          sum += ws * (home[s.sector] * lf * home[s.sector].transpose());
        n += ws;
      }
      ++touching;
    }
    part[t] = sum, part_n[t] = n, part_t[t] = touching;
  }
  for (int t = 0; t < nthreads; ++t) {
    out.sigma += part[t];
    out.contacts += part_n[t];
    out.touching += part_t[t];
  }
  out.sigma /= out.volume;
  out.principal = principal_values(out.sigma);
  return out;
}

// ---- fabric ---------------------------------------------------------------------------------

FabricResult fabric(const FrameView& v, const std::optional<Region>& region_in) {
  std::optional<Region> region;
  if (region_in) region = region_in->in_wedge(v.frame().wedge_angle);
  const double alpha = v.frame().wedge_angle;
  const std::vector<Mat3> home = home_rotations(v);
  const std::size_t nc = v.contacts();
  Mat3 F = Mat3::Zero();
  double n = 0.0;
  const int nthreads = nc > 200000 ? omp_get_max_threads() : 1;
  std::vector<Mat3> part(nthreads, Mat3::Zero());
  std::vector<double> part_n(nthreads, 0.0);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    Mat3 sum = Mat3::Zero();
    double cnt = 0.0;
#pragma omp for schedule(static)
    for (std::size_t c = 0; c < nc; ++c) {
      const Vec3 p = v.contact_point(c);
      if (region && !region->contains(p)) continue;
      Vec3 u = v.branch(c);
      const double len = u.norm();
      if (!(len > 0.0)) continue;
      u /= len;
      const int k = wedge_sector(p.x(), p.y(), alpha);
      if (k != 0) u = home[k] * u;
      const double w = v.contact_weight(c);
      sum += w * u * u.transpose();
      cnt += w;
    }
    part[t] = sum, part_n[t] = cnt;
  }
  for (int t = 0; t < nthreads; ++t) F += part[t], n += part_n[t];
  FabricResult out;
  out.contacts = n;
  if (n > 0.0) {
    out.F = F / n;
    out.principal = principal_values(out.F);
  } else {
    out.F.setConstant(kNaN);
    out.principal.setConstant(kNaN);
  }
  return out;
}

FabricResult fabric_of_normals(const std::vector<Vec3>& normals) {
  FabricResult out;
  for (const Vec3& n : normals) {
    const Vec3 u = n.normalized();
    out.F += u * u.transpose();
  }
  out.contacts = static_cast<double>(normals.size());
  if (normals.empty()) {
    out.F.setConstant(kNaN);
    out.principal.setConstant(kNaN);
    return out;
  }
  out.F /= out.contacts;
  out.principal = principal_values(out.F);
  return out;
}

// ---- coordination ---------------------------------------------------------------------------

ContactCounts contact_counts(const FrameView& v) {
  const std::size_t np = v.particles(), nc = v.contacts();
  ContactCounts cc;
  cc.all.assign(np, 0.0);
  for (std::size_t c = 0; c < nc; ++c) {
    cc.all[v.first(c)] += v.end_weight_first(c);
    cc.all[v.second(c)] += v.end_weight_second(c);
  }
  // Contacts of each sphere (CSR), for the removal of rattlers.
  std::vector<std::int32_t> begin(np + 1, 0), items(2 * nc);
  for (std::size_t c = 0; c < nc; ++c) ++begin[v.first(c) + 1], ++begin[v.second(c) + 1];
  for (std::size_t i = 0; i < np; ++i) begin[i + 1] += begin[i];
  {
    std::vector<std::int32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t c = 0; c < nc; ++c) {
      items[fill[v.first(c)]++] = static_cast<std::int32_t>(c);
      items[fill[v.second(c)]++] = static_cast<std::int32_t>(c);
    }
  }
  cc.mech = cc.all;
  cc.rattler.assign(np, 0);
  std::vector<char> gone(nc, 0);
  std::vector<std::int32_t> queue;
  constexpr double kTwo = 1.5;  // counts are whole numbers up to round-off: < 2 means 0 or 1
  for (std::size_t i = 0; i < np; ++i)
    if (cc.mech[i] < kTwo) cc.rattler[i] = 1, queue.push_back(static_cast<std::int32_t>(i));
  while (!queue.empty()) {
    const std::int32_t i = queue.back();
    queue.pop_back();
    for (std::int32_t m = begin[i]; m < begin[i + 1]; ++m) {
      const std::int32_t c = items[m];
      if (gone[c]) continue;
      gone[c] = 1;
      // The other end loses this contact (a contact of a sphere with its own image has
      // both ends here).
      const std::int32_t a = v.first(c), b = v.second(c);
      cc.mech[a] -= v.end_weight_first(c);
      cc.mech[b] -= v.end_weight_second(c);
      for (std::int32_t j : {a, b})
        if (!cc.rattler[j] && cc.mech[j] < kTwo) cc.rattler[j] = 1, queue.push_back(j);
    }
  }
  for (std::size_t i = 0; i < np; ++i)
    if (cc.rattler[i]) cc.mech[i] = 0.0;
  return cc;
}

std::size_t SizeClasses::classify(double r) const {
  const std::size_t m = labels.size();
  if (m == 0 || r < edges.front() || r > edges.back()) return m;
  auto it = std::upper_bound(edges.begin(), edges.end(), r);
  std::size_t k = static_cast<std::size_t>(it - edges.begin());
  k = k == 0 ? 0 : k - 1;
  return std::min(k, m - 1);
}

namespace {
std::string label_of(double v) {
  char s[48];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}
}  // namespace

SizeClasses size_classes_auto(const dump::Frame& f, std::size_t max, std::size_t bins) {
  SizeClasses sc;
  if (f.particles() == 0) return sc;
  std::vector<double> r(f.radius.begin(), f.radius.end());
  std::sort(r.begin(), r.end());
  std::vector<double> distinct{r.front()};
  for (double x : r)
    if (x > distinct.back() * (1.0 + 1e-6)) distinct.push_back(x);
  if (distinct.size() <= max) {
    // Edges half way between the distinct radii (and a little outside the ends).
    sc.edges.push_back(distinct.front() * (1.0 - 1e-6));
    for (std::size_t k = 0; k + 1 < distinct.size(); ++k)
      sc.edges.push_back(0.5 * (distinct[k] + distinct[k + 1]));
    sc.edges.push_back(distinct.back() * (1.0 + 1e-6));
    for (double d : distinct) sc.labels.push_back("r=" + label_of(d));
    return sc;
  }
  const double lo = r.front(), hi = r.back();
  for (std::size_t k = 0; k <= bins; ++k) sc.edges.push_back(lo + (hi - lo) * k / bins);
  for (std::size_t k = 0; k < bins; ++k)
    sc.labels.push_back(label_of(sc.edges[k]) + "-" + label_of(sc.edges[k + 1]));
  return sc;
}

SizeClasses size_classes_from_edges(const std::vector<double>& edges) {
  if (edges.size() < 2) throw std::invalid_argument("size classes: need at least two radius edges");
  for (std::size_t k = 0; k + 1 < edges.size(); ++k)
    if (!(edges[k + 1] > edges[k]) || !(edges[k] >= 0.0))
      throw std::invalid_argument("size classes: radius edges must be increasing and >= 0 (" +
                                  label_of(edges[k]) + ", " + label_of(edges[k + 1]) + ")");
  SizeClasses sc;
  sc.edges = edges;
  for (std::size_t k = 0; k + 1 < edges.size(); ++k)
    sc.labels.push_back(label_of(edges[k]) + "-" + label_of(edges[k + 1]));
  return sc;
}

namespace {
void add_sphere(CoordinationStats& s, double w, double all, double mech, bool rattler) {
  s.spheres += w;
  s.contacts += w * all;
  if (all < 0.5)
    s.n0 += w;
  else if (all < 1.5)
    s.n1 += w;
  if (rattler) {
    s.rattlers += w;
  } else {
    s.spheres_mech += w;
    s.z_mech += w * mech;  // the sum for now
  }
}
void finish(CoordinationStats& s) {
  s.z = s.spheres > 0.0 ? s.contacts / s.spheres : kNaN;
  const double d = s.spheres - s.n0 - s.n1;
  s.z_thornton = d > 0.0 ? (s.contacts - s.n1) / d : kNaN;
  s.z_mech = s.spheres_mech > 0.0 ? s.z_mech / s.spheres_mech : kNaN;
}
}  // namespace

CoordinationResult coordination(const FrameView& v, const ContactCounts& counts,
                                const std::optional<Region>& region_in,
                                const SizeClasses& classes) {
  std::optional<Region> region;
  if (region_in) region = region_in->in_wedge(v.frame().wedge_angle);
  const dump::Frame& f = v.frame();
  CoordinationResult out;
  out.by_class.assign(classes.classes(), CoordinationStats{});
  for (std::size_t i = 0; i < v.particles(); ++i) {
    if (region && !region->contains(v.position(i))) continue;
    const double w = v.particle_weight(i);
    const bool rat = counts.rattler[i] != 0;
    add_sphere(out.total, w, counts.all[i], counts.mech[i], rat);
    const std::size_t k = classes.classify(f.radius[i]);
    if (k < out.by_class.size()) add_sphere(out.by_class[k], w, counts.all[i], counts.mech[i], rat);
  }
  finish(out.total);
  for (auto& s : out.by_class) finish(s);
  return out;
}

// ---- solid volume, porosity, void ratio ----------------------------------------------------

PorosityResult porosity(const FrameView& v, const Region& region_in, double spacing) {
  const Region region = region_in.in_wedge(v.frame().wedge_angle);
  PorosityResult out;
  out.volume = region.volume();
  if (!std::isfinite(out.volume))
    throw RegionError(describe(region_in) + " is unbounded: its porosity is undefined");
  if (!(out.volume > 0.0))
    throw RegionError(describe(region_in) + " has no volume inside the wedge of the dump");
  const dump::Frame& f = v.frame();
  if (!(spacing > 0.0)) {
    double rmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < f.particles(); ++i) rmin = std::min(rmin, f.radius[i]);
    spacing = std::isfinite(rmin) ? rmin / 5.0 : 1.0;
  }
  // Quick rejection, invariant under the sector rotations: the region's z range and, for a
  // cylinder, its radial range.
  double zlo = -std::numeric_limits<double>::infinity(), zhi = -zlo;
  double rlo = 0.0, rhi = std::numeric_limits<double>::infinity();
  switch (region.shape()) {
    case Shape::cylinder:
      zlo = region.z0(), zhi = region.z1(), rlo = region.r_in(), rhi = region.r_out();
      break;
    case Shape::box:
      zlo = region.lo().z(), zhi = region.hi().z();
      break;
    case Shape::sphere:
      zlo = region.centre().z() - region.radius(), zhi = region.centre().z() + region.radius();
      break;
    case Shape::slab:
      break;
  }
  double solid = 0.0;
  std::size_t cut = 0;
  for (std::size_t i = 0; i < f.particles(); ++i) {
    const double r = f.radius[i];
    const Vec3 c = v.position(i);
    if (c.z() + r < zlo || c.z() - r > zhi) continue;
    const double rho = std::hypot(c.x(), c.y());
    if (rho + r < rlo || rho - r > rhi) continue;
    const int m = std::max(4, static_cast<int>(std::ceil(2.0 * r / spacing)));
    const double h = 2.0 * r / m;
    double chords = 0.0, inside = 0.0;
    for (int a = 0; a < m; ++a) {
      const double dx = -r + (a + 0.5) * h;
      for (int b = 0; b < m; ++b) {
        const double dy = -r + (b + 0.5) * h;
        const double q = r * r - dx * dx - dy * dy;
        if (q <= 0.0) continue;
        const double half = std::sqrt(q);
        chords += half;
        const Vec3 p0(c.x() + dx, c.y() + dy, c.z() - half), p1(p0.x(), p0.y(), c.z() + half);
        inside += half * region.segment_fraction(p0, p1);
      }
    }
    if (!(inside > 0.0)) continue;
    ++cut;
    solid += v.particle_weight(i) * (4.0 / 3.0) * std::numbers::pi * r * r * r * inside / chords;
  }
  out.solid = solid;
  out.spheres_cut = cut;
  out.porosity = 1.0 - solid / out.volume;
  out.void_ratio = out.porosity < 1.0 ? out.porosity / (1.0 - out.porosity)
                                      : std::numeric_limits<double>::infinity();
  return out;
}

// ---- forces ---------------------------------------------------------------------------------

ForceStats force_stats(const FrameView& v, double k) {
  ForceStats s;
  double sw = 0.0, s1 = 0.0, s2 = 0.0;
  for (std::size_t c = 0; c < v.contacts(); ++c) {
    const double w = v.contact_weight(c), m = v.force(c).norm();
    sw += w, s1 += w * m, s2 += w * m * m;
  }
  if (sw > 0.0) {
    s.mean = s1 / sw;
    s.stddev = std::sqrt(std::max(0.0, s2 / sw - s.mean * s.mean));
  }
  s.threshold = s.mean + k * s.stddev;
  return s;
}

std::vector<std::size_t> strong_contacts(const FrameView& v, const std::optional<Region>& region_in,
                                         double threshold) {
  std::optional<Region> region;
  if (region_in) region = region_in->in_wedge(v.frame().wedge_angle);
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < v.contacts(); ++c) {
    if (!(v.force(c).norm() > threshold)) continue;
    if (region && !region->contains(v.contact_point(c))) continue;
    out.push_back(c);
  }
  return out;
}

// ---- rotations ------------------------------------------------------------------------------

std::vector<ParticleState> particle_states(const dump::Frame& f) {
  std::vector<ParticleState> s(f.particles());
  for (std::size_t i = 0; i < f.particles(); ++i)
    s[i] = {f.id[i], Vec3(f.x[i], f.y[i], f.z[i]), Vec3(f.rotx[i], f.roty[i], f.rotz[i]),
            f.radius[i]};
  std::sort(s.begin(), s.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return s;
}

std::vector<RotationRow> rotations_between(const std::vector<ParticleState>& earlier,
                                           const dump::Frame& later) {
  const double alpha = later.wedge_angle;
  const int n = alpha > 0.0 ? static_cast<int>(std::lround(2.0 * std::numbers::pi / alpha)) : 1;
  std::vector<Mat3> r;
  for (int k = 0; k < n; ++k) r.push_back(rot_z(k * alpha));
  std::vector<RotationRow> out;
  out.reserve(later.particles());
  for (std::size_t i = 0; i < later.particles(); ++i) {
    auto it = std::lower_bound(earlier.begin(), earlier.end(), later.id[i],
                               [](const ParticleState& s, std::uint64_t id) { return s.id < id; });
    if (it == earlier.end() || it->id != later.id[i]) continue;
    const Vec3 xb(later.x[i], later.y[i], later.z[i]);
    int best = 0;
    double best_d = (it->position - xb).squaredNorm();
    for (int k = 1; k < n; ++k) {
      const double d = (r[k] * it->position - xb).squaredNorm();
      if (d < best_d) best_d = d, best = k;
    }
    const Vec3 rb(later.rotx[i], later.roty[i], later.rotz[i]);
    out.push_back({later.id[i], xb, later.radius[i], rb - r[best] * it->rotation, best});
  }
  return out;
}

double rotation_in_view(const Vec3& rotation, const std::string& plane, const Vec3& position) {
  if (plane == "rz") {
    // e_r x e_z = -e_phi; on the axis take the azimuth 0 (e_phi = +y).
    const double rho = std::hypot(position.x(), position.y());
    const Vec3 e_phi =
        rho > 0.0 ? Vec3(-position.y() / rho, position.x() / rho, 0.0) : Vec3::UnitY();
    return -rotation.dot(e_phi);
  }
  auto axis = [&](char c) -> Vec3 {
    switch (c) {
      case 'x':
        return Vec3::UnitX();
      case 'y':
        return Vec3::UnitY();
      case 'z':
        return Vec3::UnitZ();
      default:
        throw std::invalid_argument("view plane '" + plane +
                                    "': use two of x, y, z (xz, xy, yz, ...) or rz");
    }
  };
  if (plane.size() != 2 || plane[0] == plane[1])
    throw std::invalid_argument("view plane '" + plane +
                                "': use two different axes (xz, xy, yz, ...) or rz");
  const Vec3 toward_viewer = axis(plane[0]).cross(axis(plane[1]));
  return rotation.dot(toward_viewer);
}

// ---- shape ----------------------------------------------------------------------------------

std::vector<Band> outer_radius_profile(const dump::Frame& f, int bands, double z_lo, double z_hi) {
  if (bands < 1) throw std::invalid_argument("shape: need at least one band");
  if (!(z_hi > z_lo)) throw std::invalid_argument("shape: empty height range");
  constexpr int kBins = 16;
  const double span = f.wedge_angle > 0.0 ? f.wedge_angle : 2.0 * std::numbers::pi;
  std::vector<Band> out(bands);
  std::vector<double> outer(static_cast<std::size_t>(bands) * kBins, -1.0);
  const double h = (z_hi - z_lo) / bands;
  for (int b = 0; b < bands; ++b) {
    out[b].z_lo = z_lo + b * h, out[b].z_hi = z_lo + (b + 1) * h;
    out[b].r_max = -1.0;
  }
  for (std::size_t i = 0; i < f.particles(); ++i) {
    if (f.z[i] < z_lo || f.z[i] > z_hi) continue;
    const int b = std::min(bands - 1, static_cast<int>((f.z[i] - z_lo) / h));
    const double rho = std::hypot(f.x[i], f.y[i]), r = rho + f.radius[i];
    Band& band = out[b];
    band.r_max = std::max(band.r_max, r);
    ++band.spheres;
    double phi = std::atan2(f.y[i], f.x[i]);
    if (phi < 0.0) phi += 2.0 * std::numbers::pi;
    const int bin = std::clamp(static_cast<int>(phi / span * kBins), 0, kBins - 1);
    double& o = outer[static_cast<std::size_t>(b) * kBins + bin];
    o = std::max(o, r);
  }
  for (int b = 0; b < bands; ++b) {
    double s = 0.0;
    int m = 0;
    for (int k = 0; k < kBins; ++k) {
      const double o = outer[static_cast<std::size_t>(b) * kBins + k];
      if (o >= 0.0) s += o, ++m;
    }
    out[b].r_mean = m ? s / m : kNaN;
    if (out[b].spheres == 0) out[b].r_max = kNaN;
  }
  return out;
}

// ---- paper regions --------------------------------------------------------------------------

std::vector<Region> paper_stress_regions(double z_base) {
  std::vector<Region> r;
  const double mids[3] = {0.030, 0.080, 0.130};
  for (int k = 0; k < 3; ++k) {
    r.push_back(Region::cylinder(0.040, z_base + mids[k] - 0.020, z_base + mids[k] + 0.020));
    std::string name = "R";  // (not "R" + to_string: a GCC 12 -Wrestrict false positive)
    name += std::to_string(k + 1);
    r.back().set_name(name);
  }
  return r;
}

std::vector<Region> paper_zones(double z_bottom, double z_top) {
  if (!(z_top > z_bottom)) throw std::invalid_argument("zones: the specimen has no height");
  const double h = (z_top - z_bottom) / 6.0;
  std::vector<Region> r;
  for (int k = 0; k < 3; ++k) {
    r.push_back(Region::slab(Vec3::UnitZ(), z_bottom + k * h, z_bottom + (k + 1) * h));
    std::string name = "zone";
    name += std::to_string(k + 1);
    r.back().set_name(name);
  }
  return r;
}

}  // namespace dem::analysis
