// The micro-scale measures of one frame (Cui, O'Sullivan & O'Neill 2007, "Analysis of
// particle-scale parameters"): average stress in a region (Eq. 2), fabric tensor,
// coordination numbers with and without rattlers, strong contact forces, particle
// rotations between two frames and the specimen's outer radius against height.
// Definitions and conventions: docs/analysis.md.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dem/analysis/frames.hpp"
#include "dem/analysis/region.hpp"

namespace dem::analysis {

using Mat3 = Eigen::Matrix3d;

/// Principal values of a symmetric 3x3 tensor, largest first.
Eigen::Vector3d principal_values(const Mat3& symmetric);

// ---- stress ----------------------------------------------------------------------------

struct StressResult {
  /// sigma_ij = (1/V) sum_c w_c s_c l_i f_j (compression positive): l the branch vector,
  /// f the force on the first sphere, w_c the wedge weight, s_c the share of the branch
  /// segment inside the region. Not symmetrised.
  Mat3 sigma = Mat3::Zero();
  double volume = 0.0;
  double contacts = 0.0;                                // sum of w_c s_c
  std::size_t touching = 0;                             // contacts with s_c > 0
  Eigen::Vector3d principal = Eigen::Vector3d::Zero();  // of the symmetric part, s1 >= s2 >= s3
  double mean() const { return sigma.trace() / 3.0; }
  double deviator() const { return principal[0] - principal[2]; }
  /// (s1 - s3) / (s1 + s3) = sin(phi'), NaN when s1 + s3 = 0.
  double ratio() const;
};
/// The region is given in space; in a wedge dump its part in the sector is used (the
/// function applies Region::in_wedge). Throws RegionError for an unbounded region.
StressResult average_stress(const FrameView& v, const Region& region);

// ---- fabric ----------------------------------------------------------------------------

struct FabricResult {
  Mat3 F = Mat3::Zero();                                // (1/Nc) sum_c w_c n_i n_j, trace 1
  double contacts = 0.0;                                // Nc = sum of w_c
  Eigen::Vector3d principal = Eigen::Vector3d::Zero();  // phi1 >= phi2 >= phi3
  double deviator() const { return principal[0] - principal[2]; }
};
/// Contacts whose contact point is in the region (periodic membership in a wedge, the
/// normal rotated with the point); region = nullopt: all contacts. NaN tensor when none.
FabricResult fabric(const FrameView& v, const std::optional<Region>& region);
/// Fabric of a bare set of unit vectors (equal weights); used by the tests.
FabricResult fabric_of_normals(const std::vector<Vec3>& normals);

// ---- coordination ----------------------------------------------------------------------

/// Contact counts of every sphere, with the wedge rules (a sphere on the axis counts a
/// contact with each copy of a neighbour), and the mechanical network: spheres with fewer
/// than two contacts (rattlers) removed, repeatedly, until every remaining sphere has at
/// least two among the remaining ones. Sphere–wall contacts are not in dumps and do not count.
struct ContactCounts {
  std::vector<double> all;    // per sphere (array index)
  std::vector<double> mech;   // in the mechanical network (0 for removed spheres)
  std::vector<char> rattler;  // removed
};
ContactCounts contact_counts(const FrameView& v);

/// Radius classes: edges r_0 < r_1 < ... < r_m give m classes [r_k, r_{k+1}); the last
/// includes its upper edge.
struct SizeClasses {
  std::vector<double> edges;
  std::vector<std::string> labels;
  std::size_t classify(double r) const;  // classes() when outside
  std::size_t classes() const { return labels.size(); }
};
/// One class per distinct radius (relative tolerance 1e-6) when there are at most `max`
/// distinct radii, else `bins` classes of equal width between the smallest and largest.
SizeClasses size_classes_auto(const dump::Frame& f, std::size_t max = 8, std::size_t bins = 4);
/// From explicit edges; throws std::invalid_argument unless increasing.
SizeClasses size_classes_from_edges(const std::vector<double>& edges);

struct CoordinationStats {
  double spheres = 0.0;       // sum of sphere weights (centres in the region)
  double contacts = 0.0;      // sum over those spheres of weight x contact count
  double z = 0.0;             // contacts / spheres: mean contacts per sphere
  double n0 = 0.0, n1 = 0.0;  // spheres with 0 and with 1 contact
  double z_thornton = 0.0;    // Thornton (2000) eq. (8): (sum c - N1) / (N - N0 - N1)
  double spheres_mech = 0.0;  // spheres of the mechanical network
  double z_mech = 0.0;        // their mean contact count in that network
  double rattlers = 0.0;      // spheres removed (weighted)
};
struct CoordinationResult {
  CoordinationStats total;
  std::vector<CoordinationStats> by_class;  // as the SizeClasses given
};
/// Spheres whose centre lies in the region (periodic membership); nullopt: all spheres.
CoordinationResult coordination(const FrameView& v, const ContactCounts& counts,
                                const std::optional<Region>& region, const SizeClasses& classes);

// ---- solid volume, porosity, void ratio ------------------------------------------------

struct PorosityResult {
  double volume = 0.0;          // region volume (its part in the wedge of a wedge dump)
  double solid = 0.0;           // volume of the parts of the spheres inside the region
  double porosity = 0.0;        // n = 1 - solid / volume (1 for a region without spheres)
  double void_ratio = 0.0;      // e = n / (1 - n) (+inf for a region without spheres)
  std::size_t spheres_cut = 0;  // spheres that meet the region (partly or wholly inside)
};
/// Solid volume of the spheres inside the region, counting the part of each sphere inside
/// (not only centres inside). Per sphere, the sphere is cut into vertical columns on a square
/// grid of `spacing` (0: r_min / 5 over the frame's radii; at least 4 columns per diameter);
/// each column's chord is cut exactly by the region (Region::segment_fraction) and the
/// sphere's share is sum(chord x share) / sum(chord) times its exact volume 4/3 pi r^3, so a
/// sphere wholly inside or outside counts exactly. In a wedge dump the periodic membership
/// of the region maps the part of a sphere sticking out of the sector onto its image's part
/// inside, and a sphere on the axis weighs 1/n. Overlaps between spheres are counted twice
/// (second order in the overlap, negligible at DEM overlaps). Throws RegionError for an
/// unbounded region (slab) or one without volume in the wedge.
PorosityResult porosity(const FrameView& v, const Region& region, double spacing = 0.0);

// ---- contact forces --------------------------------------------------------------------

struct ForceStats {
  double mean = 0.0, stddev = 0.0;  // of |f| over all contacts of the frame (weighted)
  double threshold = 0.0;           // mean + k stddev
};
ForceStats force_stats(const FrameView& v, double k);
/// Contacts with |f| > threshold whose contact point is in the region (nullopt: all).
std::vector<std::size_t> strong_contacts(const FrameView& v, const std::optional<Region>& region,
                                         double threshold);

// ---- rotations -------------------------------------------------------------------------

struct ParticleState {
  std::uint64_t id;
  Vec3 position, rotation;
  double radius;
};
std::vector<ParticleState> particle_states(const dump::Frame& f);
struct RotationRow {
  std::uint64_t id;
  Vec3 position;  // in the later frame
  double radius;
  Vec3 rotation;  // accumulated rotation of the later frame minus that of the earlier one
  int wrap;       // sector rotation the sphere went through (periodic wedge), 0 without
};
/// Matched by id (spheres in only one frame are left out). In a periodic wedge a sphere that
/// crossed a periodic plane was rotated with its rotation record; the earlier rotation
/// vector is turned by the same rotation (the one that brings the earlier position nearest
/// to the later one) before the difference.
std::vector<RotationRow> rotations_between(const std::vector<ParticleState>& earlier,
                                           const dump::Frame& later);
/// Rotation about the axis normal to a view plane ("xz", "xy", "yz", or any two of x, y, z),
/// positive counter-clockwise as the viewer sees the plane with its first axis to the right
/// and the second up (the axis toward the viewer is first x second). "rz" is the meridian
/// plane through the sphere at `position` (radius to the right, z up): the rotation about
/// -e_phi, the same for every azimuth of an axisymmetric specimen. Throws on another plane.
double rotation_in_view(const Vec3& rotation, const std::string& plane,
                        const Vec3& position = Vec3::Zero());

// ---- specimen shape --------------------------------------------------------------------

struct Band {
  double z_lo = 0.0, z_hi = 0.0;
  double r_max = 0.0;   // max over spheres centred in the band of (distance from axis + r)
  double r_mean = 0.0;  // mean of that over the outermost sphere of each of 16 azimuth bins
  std::size_t spheres = 0;
};
/// `bands` equal bands between z_lo and z_hi (sphere centres; a band with no sphere has
/// r_max = NaN).
std::vector<Band> outer_radius_profile(const dump::Frame& f, int bands, double z_lo, double z_hi);

// ---- paper regions ---------------------------------------------------------------------

/// The measurement regions of Fig. 9a: cylinders R = 40 mm, h = 40 mm at mid-heights 30, 80
/// and 130 mm above z_base (the bottom platen), named R1, R2, R3.
std::vector<Region> paper_stress_regions(double z_base = 0.0);
/// The zones of Fig. 10: three horizontal slices H/6 thick from the bottom platen up,
/// named zone1..zone3 (slabs, unbounded radially).
std::vector<Region> paper_zones(double z_bottom, double z_top);

}  // namespace dem::analysis
