// Measurement regions for the dump analyses: a cylinder wedge about the z axis, a box, a
// sphere and a slab, with point membership, exact volumes, the exact share of a segment
// inside (for the branch vectors that cross the surface) and the command-line / TOML syntax
// documented in docs/analysis.md ("Regions").
//
// A periodic-wedge dump (Frame::wedge_angle > 0) holds one sector [0, wedge_angle) of the
// specimen. `in_wedge(angle)` gives the region's part inside that sector, with periodic
// membership: a point outside the sector (an image centre, a point of a branch vector
// reaching into the next sector) is first rotated into the sector by a multiple of the
// angle, so that each contact counts by what its periodic copies contribute to the region.
//
// Usage:
//   auto r = dem::analysis::parse_region("cylinder:r_out=0.04,z0=0.01,z1=0.05,phi1=90");
//   auto in = r.in_wedge(frame.wedge_angle);  // no-op when the angle is 0
//   if (in.contains(p)) ...; double v = in.volume();
#pragma once
#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem::analysis {

using Vec3 = Eigen::Vector3d;

/// A bad region specification or a region that cannot be measured; the message names the
/// spec (or file and table) and the bad key and value.
class RegionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class Shape { cylinder, box, sphere, slab };
const char* to_string(Shape s);

/// Sector k in [0, n) of a periodic wedge of angle wedge_angle = 2 pi / n that holds the
/// point (x, y): floor(azimuth / angle); 0 on the axis and when wedge_angle is 0.
int wedge_sector(double x, double y, double wedge_angle);
/// p rotated by angle (radians) about the z axis.
Vec3 rotate_about_z(const Vec3& p, double angle);

/// The share of a segment that lies in the region after being brought home from sector
/// `sector`, i.e. rotated by -sector * wedge_angle about z (sector 0: where it is).
struct SectorShare {
  int sector;
  double fraction;
};

class Region {
 public:
  /// Cylinder wedge about the z axis: r_in <= rho <= r_out, z0 <= z <= z1 and azimuth phi
  /// (degrees, counter-clockwise from +x) in [phi0, phi1]; phi1 - phi0 in (0, 360].
  static Region cylinder(double r_out, double z0, double z1, double r_in = 0.0,
                         double phi0_deg = 0.0, double phi1_deg = 360.0);
  /// Axis-aligned box lo <= p <= hi.
  static Region box(const Vec3& lo, const Vec3& hi);
  static Region sphere(const Vec3& centre, double radius);
  /// Slab d0 <= n.p <= d1 (n normalised here). Its volume is infinite.
  static Region slab(const Vec3& normal, double d0, double d1);

  Shape shape() const { return shape_; }
  /// Label used in CSV files and plots ("" unless set or parsed with name=).
  const std::string& name() const { return name_; }
  Region& set_name(std::string n) {
    name_ = std::move(n);
    return *this;
  }

  /// The part inside the sector [0, wedge_angle) of a periodic wedge, with periodic
  /// membership (see the file comment). wedge_angle = 0: the region itself.
  Region in_wedge(double wedge_angle) const;
  double wedge_angle() const { return wedge_; }

  /// Half-open bounds (lower in, upper out: z0 <= z < z1, r_in <= rho < r_out,
  /// phi0 <= phi < phi1, lo <= p < hi, d0 <= n.p < d1), so that regions that tile space count
  /// every point once; a sphere is closed. The axis has azimuth 0.
  bool contains(const Vec3& p) const;
  /// Exact volume (of the part in the wedge when in_wedge was applied); +inf for a slab.
  /// A sphere cut by the wedge planes is integrated numerically (relative error < 1e-9).
  double volume() const;
  /// Share (0..1) of the segment a -> b inside the region: the segment is cut where it
  /// crosses the surface (and, in a wedge, the sector planes), exact up to round-off.
  double segment_fraction(const Vec3& a, const Vec3& b) const;
  /// The same split by sector (in a wedge): a tensor or a direction measured on the piece
  /// in sector k must be rotated by -k * wedge_angle before it is added to the region's
  /// sums. Fills `out` (cleared first) with one entry per sector that has a share > 0.
  void segment_shares(const Vec3& a, const Vec3& b, std::vector<SectorShare>& out) const;

  /// Canonical specification, accepted by parse_region (round trip).
  std::string spec() const;

  // Parameters (those of the shape; the others are zero).
  double r_in() const { return r_in_; }
  double r_out() const { return r_out_; }
  double phi0_deg() const { return phi0_; }
  double phi1_deg() const { return phi1_; }
  double z0() const { return z0_; }
  double z1() const { return z1_; }
  const Vec3& lo() const { return lo_; }
  const Vec3& hi() const { return hi_; }
  const Vec3& centre() const { return c_; }
  double radius() const { return rad_; }
  const Vec3& normal() const { return n_; }
  double d0() const { return d0_; }
  double d1() const { return d1_; }

 private:
  Region() = default;
  bool contains_local(const Vec3& p) const;                   // ignoring the wedge
  double fraction_local(const Vec3& a, const Vec3& b) const;  // ignoring the wedge
  static constexpr int kMaxBreakpoints = 12;
  // Parameters t in (0, 1) where a + t d crosses the surface (unsorted); returns the count.
  int breakpoints(const Vec3& a, const Vec3& d, double* t) const;
  double volume_local_in_sector() const;

  Shape shape_ = Shape::box;
  std::string name_;
  double r_in_ = 0, r_out_ = 0, phi0_ = 0, phi1_ = 0, z0_ = 0, z1_ = 0;
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero(), c_ = Vec3::Zero(), n_ = Vec3::Zero();
  double rad_ = 0, d0_ = 0, d1_ = 0;
  double wedge_ = 0.0;  // radians, 0: none
};

/// Parses "shape:key=value,key=value,..." (docs/analysis.md). Vector values take three
/// comma-separated numbers (lo=0,0,0); ';' also separates keys. Keys:
///   cylinder: r_out, z0, z1 (required), r_in=0, phi0=0, phi1=360 (degrees)
///   box:      lo, hi
///   sphere:   c (centre), r
///   slab:     n (normal), d0, d1
/// all shapes: name=LABEL. Throws RegionError naming the spec and the bad key/value.
Region parse_region(const std::string& spec);

/// Reads [[region]] tables of a TOML file: shape = "cylinder", name = "R1", and the keys
/// above (vectors as arrays). Throws RegionError naming the file, the table and the key.
std::vector<Region> read_regions_toml(const std::string& path);

/// A command-line value: "@file.toml" reads the file, anything else is one spec.
std::vector<Region> regions_from_argument(const std::string& arg);

/// Gives unnamed regions the names "region1", "region2", ... (by position).
void name_regions(std::vector<Region>& regions, const std::string& prefix = "region");

}  // namespace dem::analysis
