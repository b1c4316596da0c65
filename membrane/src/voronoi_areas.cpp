// Voronoi cell areas on the periodic strip (Cui, O'Sullivan & O'Neill 2007, Figs 2 and 3).
//
// Method. A CGAL Delaunay triangulation of the real points, their periodic copies one period
// to either side and the mirror images of those across the platen lines. The Voronoi cell of
// a real point is the loop of circumcentres of its incident faces; it is clipped to the band
// z_bottom <= z <= z_top and measured with the shoelace formula.
//
// Why this is exact (up to round-off):
// - Each real cell is the cell of that point in the periodic tiling, so the real cells tile
//   one period of the strip. A cell lies within half a period of its point (its own copies at
//   +-width bound it), so for any point of the cell the nearest copy of any other point is
//   less than half a period away from it along s: copies at +-1 period suffice, never +-2.
// - A mirror image is never nearer to a point of the band than the point it mirrors, so the
//   mirrors take no area from the band; they only make the cell edges at the platens lie on
//   the platen lines (the bisector of a point and its mirror is the line itself) and keep the
//   cells near the lines bounded. Clipping to the band then only removes round-off slivers.
// - Shared Voronoi vertices are computed once per Delaunay face, and a clipped edge gives the
//   same crossing point whichever cell clips it, so the areas telescope to width * height.
//
// Speed. Only points within a margin of the periodic ends are copied, and only points within
// a margin of the platen lines are mirrored (a few mean spacings). Leaving out far copies can
// only make a cell too big, never too small; each computed cell is checked (no left-out copy
// may lie inside the empty circle of any of its vertices) and the margin is doubled, up to
// all copies, until every cell passes. Four far guard points keep every real cell bounded even
// when the points are degenerate (e.g. all on one platen line), without touching the band.
#include "dem/membrane/voronoi_areas.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace dem::membrane {
namespace {

// Exact predicates keep the triangulation valid for lattices (cocircular points) and for
// points a round-off apart; the circumcentres need no exact arithmetic (see the tests).
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct VertexInfo {
  int index = -1;  // input index of a real point, -1 for copies, mirrors and guards
};
struct FaceInfo {
  int centre = -1;  // index of the cached circumcentre, -1 when not computed yet
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Fb = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;
using Point = K::Point_2;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Initial margin in mean point spacings. Delaunay circumcircles of a uniform set are rarely
// larger than two spacings; the check below catches the rare sets that need more.
constexpr double kMarginSpacings = 3.0;

struct Pt {
  double s, z;
};

// Circumcentre about the vertex of the largest angle (opposite the longest edge), with the
// determinant by Kahan's fma scheme. CGAL's construction works about vertex 0; for the thin
// triangle of a point, its mirror a round-off away and a far neighbour (a point within 1e-9
// of a platen line) that can put the vertex 1e-8 off the line.
Pt circumcentre(const Point& p0, const Point& p1, const Point& p2) {
  const Point* v[3] = {&p0, &p1, &p2};
  auto len2 = [](const Point& a, const Point& b) {
    return (a.x() - b.x()) * (a.x() - b.x()) + (a.y() - b.y()) * (a.y() - b.y());
  };
  const double l0 = len2(p1, p2), l1 = len2(p2, p0), l2 = len2(p0, p1);
  const int o = l0 >= l1 && l0 >= l2 ? 0 : (l1 >= l2 ? 1 : 2);
  const Point& a = *v[o];
  const Point& b = *v[(o + 1) % 3];
  const Point& c = *v[(o + 2) % 3];
  const double ux = b.x() - a.x(), uy = b.y() - a.y(), wx = c.x() - a.x(), wy = c.y() - a.y();
  const double t = uy * wx;
  const double det = std::fma(ux, wy, -t) + std::fma(-uy, wx, t);
  const double u2 = ux * ux + uy * uy, w2 = wx * wx + wy * wy, den = 2 * det;
  return {a.x() + (wy * u2 - uy * w2) / den, a.y() + (ux * w2 - wx * u2) / den};
}

// Where the edge a-b crosses the line z = c. The ends are put in a fixed order first so that
// the two cells sharing the edge get the same point, bit for bit.
Pt crossing(Pt a, Pt b, double c) {
  if (a.z > b.z || (a.z == b.z && a.s > b.s)) std::swap(a, b);
  const double t = (c - a.z) / (b.z - a.z);
  return {a.s + t * (b.s - a.s), c};
}

// Sutherland–Hodgman against one horizontal line: keeps z <= c (below) or z >= c.
void clip(const std::vector<Pt>& in, std::vector<Pt>& out, double c, bool below) {
  out.clear();
  const std::size_t n = in.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Pt& a = in[i];
    const Pt& b = in[i + 1 == n ? 0 : i + 1];
    const bool ia = below ? a.z <= c : a.z >= c;
    const bool ib = below ? b.z <= c : b.z >= c;
    if (ia) out.push_back(a);
    if (ia != ib) out.push_back(crossing(a, b, c));
  }
}

// Shoelace area, taken about the cell's own point to keep the products small.
double polygon_area(const std::vector<Pt>& poly, Pt o) {
  double twice = 0.0;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Pt& a = poly[i];
    const Pt& b = poly[i + 1 == n ? 0 : i + 1];
    twice += (a.s - o.s) * (b.z - o.z) - (b.s - o.s) * (a.z - o.z);
  }
  return 0.5 * twice;
}

class StripCells {
 public:
  StripCells(const std::vector<Pt>& pts, double width, double zb, double zt)
      : pts_(pts), w_(width), zb_(zb), zt_(zt), real_(pts.size()) {
    // Guards: far corners, farther from any point of a cell than the cell's own point can be
    // (a cell lies within half a period along s and the band height along z).
    const double h = zt - zb, far = 2.0 * (width + h);
    std::vector<Point> guards = {{-width - far, zb - far},
                                 {2 * width + far, zb - far},
                                 {2 * width + far, zt + far},
                                 {-width - far, zt + far}};
    tri_.insert(guards.begin(), guards.end());

    std::vector<std::pair<Point, VertexInfo>> real;
    real.reserve(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
      real.emplace_back(Point(pts[i].s, pts[i].z), VertexInfo{int(i)});
    tri_.insert(real.begin(), real.end());
    for (auto v = tri_.finite_vertices_begin(); v != tri_.finite_vertices_end(); ++v)
      if (v->info().index >= 0) real_[std::size_t(v->info().index)] = v;
  }

  // Adds the copies of the points whose distance to the nearer periodic end is in [from, to)
  // (a point near s = 0 is copied to s + width, one near s = width to s - width) and the
  // mirrors of those copies; the first call (from = 0) also mirrors the real points. Only
  // points within mirror_margin of a platen line are mirrored across it.
  void add_band(double from, double to, double mirror_margin) {
    extra_.clear();
    auto mirror = [&](double s, double z) {
      // The virtual points of Fig. 3 of Cui et al. (2007): z -> 2 z_top - z and
      // z -> 2 z_bottom - z. A point on a line is its own mirror and is not inserted twice.
      if (zt_ - z < mirror_margin) {
        const double m = 2 * zt_ - z;
        if (m != z) extra_.emplace_back(s, m);
      }
      if (z - zb_ < mirror_margin) {
        const double m = 2 * zb_ - z;
        if (m != z) extra_.emplace_back(s, m);
      }
    };
    for (const Pt& p : pts_) {
      if (from == 0.0) mirror(p.s, p.z);  // the real points themselves, first time only
      if (p.s >= from && p.s < to) {
        extra_.emplace_back(p.s + w_, p.z);
        mirror(p.s + w_, p.z);
      }
      const double dr = w_ - p.s;
      if (dr >= from && dr < to) {
        extra_.emplace_back(p.s - w_, p.z);
        mirror(p.s - w_, p.z);
      }
    }
    // Inserted in spatial order with a hint, as the range insertion does. A point that lands
    // on an existing vertex returns that vertex and leaves its info alone.
    CGAL::spatial_sort(extra_.begin(), extra_.end(), K());
    Delaunay::Face_handle hint;
    for (const Point& q : extra_) hint = tri_.insert(q, hint)->face();
  }

  // Areas of all real cells. Returns false (areas incomplete) if some cell might see a copy
  // that was left out: a copy is left out at s >= width + margin or s <= -margin.
  bool areas(std::vector<double>& area, double margin) {
    for (auto f = tri_.all_faces_begin(); f != tri_.all_faces_end(); ++f) f->info().centre = -1;
    centres_.clear();
    const bool check = margin < kInf;
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      cell_.clear();
      auto fc = tri_.incident_faces(real_[i]), done = fc;
      do {
        if (tri_.is_infinite(fc))
          throw std::logic_error("strip_voronoi_areas: unbounded cell (guards missing)");
        int& c = fc->info().centre;
        if (c < 0) {
          c = int(centres_.size());
          centres_.push_back(
              circumcentre(fc->vertex(0)->point(), fc->vertex(1)->point(), fc->vertex(2)->point()));
        }
        cell_.push_back(centres_[std::size_t(c)]);
      } while (++fc != done);
      clip(cell_, tmp_, zt_, true);
      clip(tmp_, cell_, zb_, false);
      const Pt p = pts_[i];
      if (check)
        for (const Pt& v : cell_) {
          const double r = std::sqrt((v.s - p.s) * (v.s - p.s) + (v.z - p.z) * (v.z - p.z));
          if (v.s + r > w_ + margin || v.s - r < -margin) return false;
        }
      area[i] = polygon_area(cell_, p);
    }
    return true;
  }

 private:
  const std::vector<Pt>& pts_;
  double w_, zb_, zt_;
  Delaunay tri_;
  std::vector<Delaunay::Vertex_handle> real_;
  std::vector<Point> extra_;
  std::vector<Pt> centres_, cell_, tmp_;
};

}  // namespace

VoronoiResult strip_voronoi_areas(const std::vector<StripPoint>& points, double width,
                                  double z_bottom, double z_top) {
  if (points.empty()) throw std::invalid_argument("strip_voronoi_areas: no points");
  if (!(width > 0.0) || !std::isfinite(width))
    throw std::invalid_argument("strip_voronoi_areas: width must be positive and finite");
  if (!std::isfinite(z_bottom) || !std::isfinite(z_top) || !(z_top > z_bottom))
    throw std::invalid_argument("strip_voronoi_areas: need finite z_bottom < z_top");
  const double height = z_top - z_bottom;

  std::vector<Pt> pts(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto [s, z] = points[i];
    if (!std::isfinite(s) || !(z >= z_bottom && z <= z_top))
      throw std::invalid_argument("strip_voronoi_areas: point " + std::to_string(i) +
                                  " is not finite or lies outside [z_bottom, z_top]");
    double sm = std::fmod(s, width);
    if (sm < 0.0) sm += width;
    if (sm >= width) sm = 0.0;  // -tiny + width rounds to width
    pts[i] = {sm, z};
  }
  {
    std::vector<std::size_t> order(pts.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    auto key = [&](std::size_t i) { return std::pair(pts[i].s, pts[i].z); };
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
    for (std::size_t k = 1; k < order.size(); ++k)
      if (key(order[k]) == key(order[k - 1]))
        throw std::invalid_argument("strip_voronoi_areas: points " + std::to_string(order[k - 1]) +
                                    " and " + std::to_string(order[k]) +
                                    " are at the same place (modulo the period)");
  }

  // Mean spacing along s and along z: sqrt(area per point), or the spacing along the strip
  // when it is narrower than that (then the points sit in a single file).
  const double n = double(pts.size()), mean = std::sqrt(width * height / n);
  double margin = kMarginSpacings * std::max(mean, width / n);
  if (margin >= width) margin = kInf;
  double mirror_margin = kMarginSpacings * std::max(mean, height / n);
  if (mirror_margin >= height) mirror_margin = kInf;

  VoronoiResult out;
  out.area.assign(pts.size(), 0.0);
  StripCells cells(pts, width, z_bottom, z_top);
  double copied = 0.0;
  for (;;) {
    cells.add_band(copied, margin, mirror_margin);
    if (cells.areas(out.area, margin)) break;
    copied = margin;
    margin = 2 * margin >= width ? kInf : 2 * margin;
  }

  // Neumaier summation: the total is compared with width * height to ~1e-15.
  double sum = 0.0, comp = 0.0;
  for (double a : out.area) {
    const double t = sum + a;
    comp += std::abs(sum) >= std::abs(a) ? (sum - t) + a : (a - t) + sum;
    sum = t;
  }
  out.total = sum + comp;
  const double strip = width * height;
  out.coverage_error = std::abs(out.total - strip) / strip;
  return out;
}

}  // namespace dem::membrane
