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
// Speed. Only the points within a margin of the periodic ends are copied at first, and only
// the points within a margin of the platen lines are mirrored (a few mean spacings). Leaving
// out a copy can only make a cell too big. A computed cell is final when no left-out copy
// lies inside the empty circle about any of its vertices (every point of the cell is then
// nearer its own point than any left-out copy, as the circles about the cell's points are
// covered by those about its vertices). Otherwise the copies found in those circles are added
// and the cell computed again. Four far guard points keep every real cell bounded even when
// the points are degenerate (e.g. all on one platen line), without touching the band.
#include "dem/membrane/voronoi_areas.hpp"

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace dem::membrane::detail {

// The triangulation's containers get their blocks from a per-thread cache that outlives the
// call: freeing them to malloc let it give the pages back to the system, and the page faults
// of the next call then took half its time. The cache holds the blocks of the largest
// triangulation built on the thread (about 1 MB for 4,000 points).
class BlockCache {
 public:
  BlockCache() = default;
  BlockCache(const BlockCache&) = delete;
  BlockCache& operator=(const BlockCache&) = delete;
  ~BlockCache() {
    for (auto& [bytes, p] : free_) ::operator delete(p);
  }
  void* get(std::size_t bytes) {
    // The containers ask for the same sequence of block sizes on every call.
    for (std::size_t k = free_.size(); k-- > 0;)
      if (free_[k].first == bytes) {
        void* p = free_[k].second;
        free_[k] = free_.back();
        free_.pop_back();
        return p;
      }
    return ::operator new(bytes);
  }
  void put(void* p, std::size_t bytes) { free_.emplace_back(bytes, p); }

 private:
  std::vector<std::pair<std::size_t, void*>> free_;
};

inline BlockCache& block_cache() {
  thread_local BlockCache cache;
  return cache;
}

template <class T>
struct CachingAllocator {
  using value_type = T;
  CachingAllocator() = default;
  template <class U>
  CachingAllocator(const CachingAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(block_cache().get(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) { block_cache().put(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const CachingAllocator<U>&) const {
    return true;
  }
};

}  // namespace dem::membrane::detail

// CGAL's containers take their allocator from this macro (CGAL/memory.h); CGAL is used by
// this file alone, so the choice stays here.
#define CGAL_ALLOCATOR(T) dem::membrane::detail::CachingAllocator<T>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace dem::membrane {
namespace {

// Exact predicates keep the triangulation valid for lattices (cocircular points, and every
// point with its neighbour and their mirrors) and for points a round-off apart; the
// circumcentres are computed here, in doubles.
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
// Initial margins in mean point spacings. Delaunay circumcircles of a uniform set are rarely
// larger than two spacings; the copies the others need are added afterwards.
constexpr double kMarginSpacings = 2.0;

struct Pt {
  double s, z;
};

// Circumcentre about the vertex of the largest angle (opposite the longest edge), with the
// determinant by Kahan's fma scheme. CGAL's construction works about vertex 0, which put the
// circumcentre of a thin triangle (a point within 1e-9 of a platen line, its mirror and a far
// neighbour) up to 1e-8 off the line. The vertices are taken from the lexicographically
// smallest one on, so that the result depends on the triangle only, not on how a face
// happens to store it.
Pt circumcentre(const Delaunay::Face_handle& f) {
  const Point* v[3] = {&f->vertex(0)->point(), &f->vertex(1)->point(), &f->vertex(2)->point()};
  std::rotate(v, std::min_element(v, v + 3, [](auto a, auto b) { return *a < *b; }), v + 3);
  auto len2 = [](const Point& a, const Point& b) {
    return (a.x() - b.x()) * (a.x() - b.x()) + (a.y() - b.y()) * (a.y() - b.y());
  };
  const double l0 = len2(*v[1], *v[2]), l1 = len2(*v[2], *v[0]), l2 = len2(*v[0], *v[1]);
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
  // `by_s` lists the points in increasing s.
  StripCells(const std::vector<Pt>& pts, const std::vector<std::size_t>& by_s, double width,
             double zb, double zt, double mirror_margin)
      : pts_(pts),
        by_s_(by_s),
        w_(width),
        zb_(zb),
        zt_(zt),
        mirror_margin_(mirror_margin),
        real_(pts.size()),
        asked_(pts.size(), 0),
        in_(pts.size(), 0) {
    // Guards: far corners, farther from any point of a cell than the cell's own point can be
    // (a cell lies within half a period along s and the band height along z).
    const double far = 2.0 * (width + (zt - zb));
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
    s_sorted_.reserve(pts.size());
    for (std::size_t i : by_s_) s_sorted_.push_back(pts[i].s);
    for (const Pt& p : pts_) mirror(p.s, p.z);
  }

  // Copies (and their mirrors) of the points within `margin` of a periodic end: a point near
  // s = 0 is copied to s + width, one near s = width to s - width.
  void add_end_copies(double margin) {
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      if (pts_[i].s < margin) copy(i, kPlus);
      if (w_ - pts_[i].s < margin) copy(i, kMinus);
    }
  }

  // Inserts the points gathered since the last call, in spatial order with a hint, as the
  // range insertion does. A point that lands on an existing vertex returns that vertex and
  // leaves its info alone.
  void insert_pending() {
    CGAL::spatial_sort(extra_.begin(), extra_.end(), K());
    Delaunay::Face_handle hint;
    for (const Point& q : extra_) hint = tri_.insert(q, hint)->face();
    extra_.clear();
    for (std::size_t i = 0; i < asked_.size(); ++i) in_[i] = asked_[i];
  }

  // Areas of the real cells listed in `todo`. A cell stays in `todo` if a copy not yet
  // inserted lies in one of its vertex circles (about a vertex of the clipped cell, through
  // the cell's point); those copies are gathered for insert_pending(). `margin`: the copies
  // of the points within it of an end are all in, so circles that stay inside
  // [-margin, width + margin] need no search. Returns whether `todo` is empty.
  bool areas(std::vector<double>& area, std::vector<std::size_t>& todo, double margin,
             std::vector<std::vector<StripPoint>>* cells) {
    // Insertions flip faces in place, so the cached circumcentres are dropped each round.
    for (auto f = tri_.all_faces_begin(); f != tri_.all_faces_end(); ++f) f->info().centre = -1;
    centres_.clear();
    std::size_t left = 0;
    for (const std::size_t i : todo) {
      cell_.clear();
      auto fc = tri_.incident_faces(real_[i]), done = fc;
      do {
        if (tri_.is_infinite(fc))
          throw std::logic_error("strip_voronoi_areas: unbounded cell (guards missing)");
        int& c = fc->info().centre;
        if (c < 0) {
          c = int(centres_.size());
          centres_.push_back(circumcentre(fc));
        }
        cell_.push_back(centres_[std::size_t(c)]);
      } while (++fc != done);
      clip(cell_, tmp_, zt_, true);
      clip(tmp_, cell_, zb_, false);
      const Pt p = pts_[i];
      area[i] = polygon_area(cell_, p);
      if (cells) {
        (*cells)[i].clear();
        for (const Pt& v : cell_) (*cells)[i].push_back({v.s, v.z});
      }
      bool final = true;
      for (const Pt& v : cell_) {
        const double r2 = (v.s - p.s) * (v.s - p.s) + (v.z - p.z) * (v.z - p.z);
        const double r = std::sqrt(r2);
        if (v.s + r - w_ <= margin && r - v.s <= margin) continue;
        final &= !gather_copies_in_circle(v, r2 * (1 + 1e-9));  // widened for round-off
      }
      if (!final) todo[left++] = i;
    }
    todo.resize(left);
    return left == 0;
  }

 private:
  enum : std::uint8_t { kPlus = 1, kMinus = 2 };

  // The virtual points of Fig. 3 of Cui et al. (2007), z -> 2 z_top - z and
  // z -> 2 z_bottom - z, for a point within the mirror margin of a line. A point on a line is
  // its own mirror and is not inserted twice.
  void mirror(double s, double z) {
    if (zt_ - z < mirror_margin_) {
      const double m = 2 * zt_ - z;
      if (m != z) extra_.emplace_back(s, m);
    }
    if (z - zb_ < mirror_margin_) {
      const double m = 2 * zb_ - z;
      if (m != z) extra_.emplace_back(s, m);
    }
  }

  void copy(std::size_t i, std::uint8_t side) {
    if (asked_[i] & side) return;
    asked_[i] |= side;
    const double s = side == kPlus ? pts_[i].s + w_ : pts_[i].s - w_;
    extra_.emplace_back(s, pts_[i].z);
    mirror(s, pts_[i].z);
  }

  // Gathers the copies not yet inserted within the circle (centre v, squared radius r2);
  // returns whether there was any (including those already gathered in this round).
  bool gather_copies_in_circle(Pt v, double r2) {
    const double r = std::sqrt(r2);
    bool found = false;
    for (const std::uint8_t side : {kPlus, kMinus}) {
      const double shift = side == kPlus ? w_ : -w_;
      // Points whose copy may lie in the circle's span along s.
      const auto lo = std::lower_bound(s_sorted_.begin(), s_sorted_.end(), v.s - r - shift);
      const auto hi = std::upper_bound(lo, s_sorted_.end(), v.s + r - shift);
      for (auto it = lo; it != hi; ++it) {
        const std::size_t j = by_s_[std::size_t(it - s_sorted_.begin())];
        if (in_[j] & side) continue;
        const double ds = pts_[j].s + shift - v.s, dz = pts_[j].z - v.z;
        if (ds * ds + dz * dz < r2) {
          copy(j, side);
          found = true;
        }
      }
    }
    return found;
  }

  const std::vector<Pt>& pts_;
  const std::vector<std::size_t>& by_s_;
  double w_, zb_, zt_, mirror_margin_;
  Delaunay tri_;
  std::vector<Delaunay::Vertex_handle> real_;
  // kPlus | kMinus: the copies asked for, and those inserted.
  std::vector<std::uint8_t> asked_, in_;
  std::vector<double> s_sorted_;
  std::vector<Point> extra_;
  std::vector<Pt> centres_, cell_, tmp_;
};

}  // namespace

VoronoiResult strip_voronoi_areas(const std::vector<StripPoint>& points, double width,
                                  double z_bottom, double z_top, bool with_cells) {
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
  // Sorted along s: to find duplicates, and the points whose copies fall in a given span.
  struct Key {
    double s, z;
    std::size_t i;
  };
  std::vector<Key> keys(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) keys[i] = {pts[i].s, pts[i].z, i};
  std::sort(keys.begin(), keys.end(),
            [](const Key& a, const Key& b) { return a.s < b.s || (a.s == b.s && a.z < b.z); });
  std::vector<std::size_t> by_s(pts.size());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    by_s[k] = keys[k].i;
    if (k > 0 && keys[k].s == keys[k - 1].s && keys[k].z == keys[k - 1].z)
      throw std::invalid_argument("strip_voronoi_areas: points " + std::to_string(keys[k - 1].i) +
                                  " and " + std::to_string(keys[k].i) +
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
  StripCells cells(pts, by_s, width, z_bottom, z_top, mirror_margin);
  cells.add_end_copies(margin);
  std::vector<std::size_t> todo(pts.size());
  std::iota(todo.begin(), todo.end(), std::size_t{0});
  // Each round inserts at least one more copy, so this ends; a cell that passed is final,
  // as the copies added later lie outside its vertex circles.
  if (with_cells) out.cells.assign(pts.size(), {});
  do cells.insert_pending();
  while (!cells.areas(out.area, todo, margin, with_cells ? &out.cells : nullptr));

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
