// Local strains between two frames of a dump (issue 6, Fig. 17 of Cui, O'Sullivan & O'Neill
// 2007): the displacement gradient G = du/dX on a grid of points, by two independent methods,
//   * moving least squares (MLS): at each point a weighted linear fit u(X) = u0 + G (X - x0)
//     to the particle displacements, cubic-spline weight of compact support h;
//   * Delaunay (Bagi type): a 3D Delaunay triangulation (CGAL) of the particle centres of the
//     reference frame, a constant G per tetrahedron from its four vertices, volume-weighted
//     averages over the tetrahedra whose centroids lie near the point (or in a region);
// and, from G, the small strain sym(G), the Green-Lagrange strain E = (F^T F - I)/2 with
// F = I + G, and their cylindrical components. Extension (dilation) is positive.
//
// Displacements are matched by particle id. In a periodic wedge (Frame::wedge_angle > 0) a
// particle that wrapped through the periodic planes between the frames is unwrapped, and the
// neighbourhoods near the planes include the rotated images of the particles across them (with
// rotated displacements). The reference configuration (X) is the `from` frame. The method,
// the kernel, its support and the checks are documented in docs/analysis-strain.md.
//
// Usage:
//   auto d = dem::analysis::strain::match(frame_from, frame_to);
//   dem::analysis::strain::Options opt;           // defaults: docs/analysis-strain.md
//   auto field = dem::analysis::strain::Field(d, opt);
//   auto res = field.mls(x0);                     // or field.delaunay(x0), field.delaunay_in(r)
//   if (res.status == Status::ok) { auto m = measures(res.G, x0); ... }
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dem/dump.hpp"

namespace dem::analysis {
class Region;
}

namespace dem::analysis::strain {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// The particle data of one frame that strain needs (a small copy, so that two frames of a
/// streamed dump fit in memory next to the reader's buffer).
struct Snapshot {
  std::uint64_t step = 0;
  std::size_t frame_index = 0;
  double time = 0.0;
  double wedge_angle = 0.0;
  std::vector<std::uint64_t> id;
  std::vector<Vec3> x;
  std::vector<double> radius;
};
Snapshot snapshot(const dump::Frame& f, std::size_t frame_index = 0);

/// Number of sectors n = 2 pi / wedge_angle (0 for wedge_angle = 0). Throws
/// std::invalid_argument if the angle is not 2 pi / n for an integer n >= 2.
int sectors_of(double wedge_angle);
/// Rotation by k * wedge_angle about z.
Mat3 sector_rotation(double wedge_angle, int k);
/// Distance from (x, y) to the sector 0 <= phi <= wedge_angle (0 inside), wedge_angle < pi.
double distance_to_sector(double x, double y, double wedge_angle);
/// True if p lies in the closed sector 0 <= phi <= wedge_angle (up to tol in distance);
/// always true when wedge_angle = 0.
bool in_sector(const Vec3& p, double wedge_angle, double tol = 0.0);

/// The particles present in both frames: reference position X (the `from` frame) and
/// displacement u = x_to - X, with x_to unwrapped through the periodic planes.
struct Displacements {
  double wedge_angle = 0.0;
  int sectors = 0;  // 0: no periodic wedge
  std::uint64_t step_from = 0, step_to = 0;
  std::vector<std::uint64_t> id;
  std::vector<Vec3> X, u;
  std::vector<double> radius;
  std::size_t only_in_from = 0, only_in_to = 0;  // ids that are not matched (left out)
  std::size_t unwrapped = 0;                     // particles rotated back by k * wedge_angle
  // Particles for which another image of the later position is less than twice as far from
  // the earlier position, horizontally, as the nearest one (and more than a radius away from
  // it): the unwrapping is a guess there (horizontal moves of the order of the sector's arc,
  // near the axis).
  std::size_t ambiguous = 0;
  double mean_diameter() const;
  double max_diameter() const;
};
/// Matches the frames by id. Throws std::invalid_argument if the wedge angles differ or an
/// id appears twice in a frame.
Displacements match(const Snapshot& from, const Snapshot& to);
Displacements match(const dump::Frame& from, const dump::Frame& to);

/// The particles and, in a periodic wedge, their rotated images within `band` of the
/// sector: the point cloud both methods work on.
struct Cloud {
  std::vector<Vec3> X, u;
  std::vector<std::uint32_t> owner;  // index into Displacements
  std::vector<std::int32_t> image;   // k: rotated by k * wedge_angle (0: the particle itself)
  std::size_t real = 0;              // X[0, real) are the particles themselves
};
Cloud make_cloud(const Displacements& d, double band);

enum class Status : std::uint8_t {
  ok,
  too_few_neighbours,  // MLS: fewer than min_neighbours inside the support
  ill_conditioned,     // MLS: moment matrix reciprocal condition below min_rcond
  too_few_tetrahedra,  // Delaunay: fewer than min_tetrahedra centroids in the cell
  not_computed,        // the method was switched off
};
const char* to_string(Status s);

struct Options {
  // MLS support radius h: `support` if > 0, else support_diameters * mean diameter.
  double support = 0.0;
  double support_diameters = 3.0;
  int min_neighbours = 12;  // particles (with images) at distance < h
  double min_rcond = 1e-3;  // smallest / largest eigenvalue of the scaled moment matrix
  // Delaunay: radius of the averaging sphere around a point, `cell` if > 0, else
  // cell_diameters * mean diameter; tetrahedra with an edge longer than
  // max_edge_diameters * mean diameter (bridges over the free surface) are left out
  // (0: keep all).
  double cell = 0.0;
  double cell_diameters = 1.5;
  double max_edge_diameters = 3.0;
  int min_tetrahedra = 6;
  bool delaunay = true;  // build the triangulation (false: MLS only)
};

/// One estimate of the displacement gradient G(i, j) = du_i / dX_j at a point.
struct Estimate {
  Status status = Status::ok;
  int count = 0;         // MLS: neighbours with non-zero weight; Delaunay: tetrahedra
  double quality = 0.0;  // MLS: reciprocal condition; Delaunay: tetrahedron volume / cell volume
  Mat3 G = Mat3::Constant(std::numeric_limits<double>::quiet_NaN());
  bool ok() const { return status == Status::ok; }
};

/// Cylindrical components of a symmetric strain tensor at a point (phi = atan2(y, x), 0 on the
/// axis). gamma_* are engineering shear strains (twice the tensor components).
struct Cylindrical {
  double rad = 0, circ = 0, z = 0, vol = 0;
  double gamma_z_rad = 0, gamma_z_circ = 0, gamma_rad_circ = 0;
};
Cylindrical cylindrical(const Mat3& strain, const Vec3& at);

Mat3 small_strain(const Mat3& G);    // (G + G^T) / 2
Mat3 green_lagrange(const Mat3& G);  // (F^T F - I) / 2, F = I + G

/// Everything derived from one G at a point.
struct Measures {
  Mat3 eps, E;           // small strain, Green-Lagrange strain
  Cylindrical cyl_eps;   // of eps; vol = trace
  Cylindrical cyl_E;     // of E; vol = trace(E)
  double J_minus_1 = 0;  // det F - 1: the exact relative volume change
};
Measures measures(const Mat3& G, const Vec3& at);

/// The two estimators over one pair of frames.
class Field {
 public:
  Field(const Displacements& d, const Options& opt);
  ~Field();
  Field(Field&&) noexcept;
  Field& operator=(Field&&) noexcept;

  double support() const { return h_; }
  double cell() const { return cell_; }
  const Cloud& cloud() const { return cloud_; }
  bool has_delaunay() const { return opt_.delaunay; }
  std::size_t tetrahedra() const;          // kept (finite, short-edged)
  std::size_t tetrahedra_dropped() const;  // left out by the edge filter

  /// MLS estimate at x0 (in the reference configuration).
  Estimate mls(const Vec3& x0) const;
  /// Delaunay estimate: tetrahedra with centroid within cell() of x0.
  Estimate delaunay(const Vec3& x0) const;
  /// Delaunay average over the tetrahedra whose centroid is in the region (and in the sector
  /// of a periodic wedge, so that no tetrahedron is counted twice). quality: kept volume.
  Estimate delaunay_in(const Region& region) const;

 private:
  struct Impl;
  Options opt_;
  double h_ = 0, cell_ = 0, wedge_ = 0;
  Cloud cloud_;
  std::unique_ptr<Impl> impl_;
};

// ---- grids -------------------------------------------------------------------------------

/// How the points are chosen: about `target` points (spacing found for it), or a spacing, or
/// the reference centres of the particles in the region.
struct GridSpec {
  std::size_t target = 1000;
  double spacing = 0.0;  // > 0: use it
  bool at_particles = false;
};
/// Parses "1000" (a count), "2.5mm" / "0.0025m" / "0.0025" (a spacing: a number with a unit
/// or a decimal point) or "particles". Throws std::invalid_argument.
GridSpec parse_grid(const std::string& s);

struct Grid {
  std::vector<Vec3> points;
  double spacing = 0.0;  // 0 for particle centres
  bool polar = false;    // cylinder region: rings (rho, phi, z), else a Cartesian lattice
};
/// Points of the region (already restricted to the wedge by the caller or not: points are
/// kept only in the sector [0, wedge_angle] of the displacements) and within the bounding box
/// of the reference centres. Cylinder regions get rings of points at constant rho (spacing
/// along the arc), the others a Cartesian lattice; cell centres, so a layer thinner than the
/// spacing gets one layer of points in its middle.
Grid make_grid(const Region& region, const GridSpec& spec, const Displacements& d);

// ---- the whole analysis ------------------------------------------------------------------

/// Which frame: a step number, or a frame index (from 0; negative: from the end).
struct FrameRef {
  bool by_index = false;
  std::int64_t value = 0;
  std::string text;
};
/// "120000" (a step), "@3" / "@-1" (frame index), "first", "last". Throws invalid_argument.
FrameRef parse_frame_ref(const std::string& s);

/// Reads the two frames from a dump, streaming (one frame buffer plus two snapshots). A torn
/// last frame is ignored (warning in `warnings`). Throws std::runtime_error if a frame is not
/// found (the message lists the steps available).
struct FramePair {
  Snapshot from, to;
  std::vector<std::string> warnings;
};
FramePair read_frame_pair(const std::string& dump_path, const FrameRef& from, const FrameRef& to);

/// Per point results of both methods.
struct PointResult {
  Vec3 x = Vec3::Zero();
  Estimate mls, del;
};
/// Evaluates both methods at all points (OpenMP over points; independent of the thread count).
std::vector<PointResult> evaluate(const Field& field, const std::vector<Vec3>& points);

/// Writes the CSV (docs/analysis-strain.md lists the columns).
void write_csv(const std::string& path, const std::vector<PointResult>& results);

}  // namespace dem::analysis::strain
