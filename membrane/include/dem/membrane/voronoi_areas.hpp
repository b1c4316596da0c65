// Voronoi cell areas of the membrane spheres on the unrolled membrane surface S'
// (Cui, O'Sullivan & O'Neill 2007, "Implementation of stress-controlled cylindrical
// membrane", Figs 2 and 3).
//
// The surface S' is the strip [0, width) x [z_bottom, z_top] of the plane (s, z), where s is
// the arc length along the cylinder through the centre of the membrane zone. Along s the strip
// is periodic with period `width` (for a wedge the periodic planes are its ends; for the full
// cylinder width = 2 pi R_c and the circumference closes on itself). The cells are clipped
// exactly to the strip: the areas add up to width * (z_top - z_bottom) to round-off.
#pragma once
#include <vector>

namespace dem::membrane {

struct StripPoint {
  double s;  // arc length, taken modulo width
  double z;  // height, z_bottom <= z <= z_top
};

struct VoronoiResult {
  std::vector<double> area;     // cell area of each input point (same order)
  double total = 0.0;           // sum of the areas
  double coverage_error = 0.0;  // |total - width * height| / (width * height)
  /// The clipped cells (vertices in order, s not wrapped: a cell at an end reaches past
  /// 0 or width), filled only when asked for (for plots like the paper's Fig. 3b).
  std::vector<std::vector<StripPoint>> cells;
};

/// Cell areas of the points on the periodic strip. Throws std::invalid_argument on fewer than
/// one point, a non-positive width or height, a point outside [z_bottom, z_top], or two points
/// at the same place (modulo the period). Safe to call from several threads at once; each
/// thread keeps the triangulation's memory blocks for its next call.
VoronoiResult strip_voronoi_areas(const std::vector<StripPoint>& points, double width,
                                  double z_bottom, double z_top, bool with_cells = false);

}  // namespace dem::membrane
