#include "dem/analysis/region.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include "dem/toml.hpp"

namespace dem::analysis {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Azimuth in degrees in [0, 360).
double azimuth_deg(double x, double y) {
  double phi = std::atan2(y, x) / kDeg;
  if (phi < 0.0) phi += 360.0;
  if (phi >= 360.0) phi -= 360.0;
  return phi;
}

double cross2(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

int sector_of(double x, double y, double alpha, int n) {
  if (x == 0.0 && y == 0.0) return 0;
  double phi = std::atan2(y, x);
  if (phi < 0.0) phi += 2.0 * kPi;
  int k = static_cast<int>(std::floor(phi / alpha));
  return ((k % n) + n) % n;
}

int sectors_of(double alpha) {
  return static_cast<int>(std::lround(2.0 * kPi / alpha));
}

Vec3 rotate_z(const Vec3& p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()};
}

// Insertion sort of a few values (std::sort on small stack arrays trips -Warray-bounds).
void small_sort(double* v, int n) {
  for (int i = 1; i < n; ++i) {
    const double x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > x) {
      v[j + 1] = v[j];
      --j;
    }
    v[j + 1] = x;
  }
}

// Length of the overlap of [a0, a1] and [b0, b1].
double overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

// Signed area of the intersection of the disk |p| <= r with the triangle (0, a, b).
double tri_disk_area(double ax, double ay, double bx, double by, double r) {
  // Points where the segment a -> b crosses the circle split it into pieces that are
  // wholly inside (triangle part) or wholly outside (circular sector part).
  const double dx = bx - ax, dy = by - ay;
  const double A = dx * dx + dy * dy, B = 2.0 * (ax * dx + ay * dy), C = ax * ax + ay * ay - r * r;
  std::array<double, 4> ts{0.0, 1.0, 0.0, 0.0};
  int nt = 2;
  if (A > 0.0) {
    const double disc = B * B - 4.0 * A * C;
    if (disc > 0.0) {
      const double sq = std::sqrt(disc);
      for (double t : {(-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A)})
        if (t > 0.0 && t < 1.0) ts[nt++] = t;
    }
  }
  small_sort(ts.data(), nt);
  double area = 0.0;
  for (int i = 0; i + 1 < nt; ++i) {
    const double px = ax + ts[i] * dx, py = ay + ts[i] * dy;
    const double qx = ax + ts[i + 1] * dx, qy = ay + ts[i + 1] * dy;
    const double tm = 0.5 * (ts[i] + ts[i + 1]);
    const double mx = ax + tm * dx, my = ay + tm * dy;
    if (mx * mx + my * my <= r * r) {
      area += 0.5 * cross2(px, py, qx, qy);
    } else {
      area += 0.5 * r * r * std::atan2(cross2(px, py, qx, qy), px * qx + py * qy);
    }
  }
  return area;
}

// Area of the disk (centre c, radius r) inside the convex polygon poly (counter-clockwise).
double disk_polygon_area(double cx, double cy, double r,
                         const std::vector<std::array<double, 2>>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % poly.size()];
    a += tri_disk_area(p[0] - cx, p[1] - cy, q[0] - cx, q[1] - cy, r);
  }
  return std::abs(a);
}

// Clips a polygon with the half-plane cross(u, p) * sign >= 0 (a line through the origin).
std::vector<std::array<double, 2>> clip(const std::vector<std::array<double, 2>>& poly, double ux,
                                        double uy, double sign) {
  std::vector<std::array<double, 2>> out;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % n];
    const double sp = sign * cross2(ux, uy, p[0], p[1]), sq = sign * cross2(ux, uy, q[0], q[1]);
    if (sp >= 0.0) out.push_back(p);
    if ((sp >= 0.0) != (sq >= 0.0)) {
      const double t = sp / (sp - sq);
      out.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])});
    }
  }
  return out;
}

double polygon_area(const std::vector<std::array<double, 2>>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % poly.size()];
    a += cross2(p[0], p[1], q[0], q[1]);
  }
  return 0.5 * std::abs(a);
}

// Adaptive Simpson integration.
double simpson(const std::function<double(double)>& f, double a, double b, double fa, double fm,
               double fb, double whole, double tol, int depth) {
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = f(lm), frm = f(rm);
  const double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
  const double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
  const double delta = left + right - whole;
  if (depth <= 0 || std::abs(delta) <= 15.0 * tol) return left + right + delta / 15.0;
  return simpson(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1) +
         simpson(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1);
}

double integrate(const std::function<double(double)>& f, double a, double b, double tol) {
  // A fixed first split so that narrow features are not missed by the first estimate.
  constexpr int kPanels = 64;
  double sum = 0.0;
  const double h = (b - a) / kPanels;
  for (int i = 0; i < kPanels; ++i) {
    const double x0 = a + i * h, x1 = x0 + h, xm = 0.5 * (x0 + x1);
    const double f0 = f(x0), fm = f(xm), f1 = f(x1);
    sum += simpson(f, x0, x1, f0, fm, f1, h / 6.0 * (f0 + 4.0 * fm + f1), tol / kPanels, 40);
  }
  return sum;
}

// Shortest of %.15g and %.17g that reads back as the same double.
std::string num(double v) {
  char s[40];
  std::snprintf(s, sizeof s, "%.15g", v);
  if (std::strtod(s, nullptr) != v) std::snprintf(s, sizeof s, "%.17g", v);
  return s;
}

std::string vec(const Vec3& v) {
  return num(v.x()) + "," + num(v.y()) + "," + num(v.z());
}

// ---- building a region from keys --------------------------------------------------------

struct Value {
  std::vector<double> numbers;
  std::string text;  // for name
  bool is_text = false;
};

struct KeySpec {
  const char* key;
  int count;  // 1 or 3
  bool required;
  double fallback;
};

Region build(const std::string& shape, std::map<std::string, Value>& keys,
             const std::function<std::string(const std::string&)>& where) {
  auto fail = [&](const std::string& key, const std::string& msg) -> RegionError {
    return RegionError(where(key) + (key.empty() ? "" : "key '" + key + "': ") + msg);
  };
  std::vector<KeySpec> specs;
  Shape sh;
  if (shape == "cylinder") {
    sh = Shape::cylinder;
    specs = {{"r_out", 1, true, 0}, {"z0", 1, true, 0},    {"z1", 1, true, 0},
             {"r_in", 1, false, 0}, {"phi0", 1, false, 0}, {"phi1", 1, false, 360}};
  } else if (shape == "box") {
    sh = Shape::box;
    specs = {{"lo", 3, true, 0}, {"hi", 3, true, 0}};
  } else if (shape == "sphere") {
    sh = Shape::sphere;
    specs = {{"c", 3, true, 0}, {"r", 1, true, 0}};
  } else if (shape == "slab") {
    sh = Shape::slab;
    specs = {{"n", 3, true, 0}, {"d0", 1, true, 0}, {"d1", 1, true, 0}};
  } else {
    throw fail("", "unknown shape '" + shape + "' (cylinder, box, sphere or slab)");
  }
  std::string name;
  if (auto it = keys.find("name"); it != keys.end()) {
    if (!it->second.is_text) throw fail("name", "must be a string");
    name = it->second.text;
    keys.erase(it);
  }
  for (const auto& [k, v] : keys) {
    bool known = false;
    for (const auto& s : specs) known = known || k == s.key;
    if (!known) {
      std::string allowed;
      for (const auto& s : specs) allowed += std::string(allowed.empty() ? "" : ", ") + s.key;
      throw fail(k, "unknown key for a " + shape + " (" + allowed + ", name)");
    }
  }
  std::map<std::string, std::vector<double>> val;
  for (const auto& s : specs) {
    auto it = keys.find(s.key);
    if (it == keys.end()) {
      if (s.required) throw fail(s.key, "is required but missing");
      val[s.key] = std::vector<double>(s.count, s.fallback);
      continue;
    }
    if (it->second.is_text)
      throw fail(s.key, "must be a number" + std::string(s.count == 3 ? "s x,y,z" : ""));
    const auto& nums = it->second.numbers;
    if (static_cast<int>(nums.size()) != s.count)
      throw fail(s.key, s.count == 3
                            ? "needs three numbers x,y,z (got " + std::to_string(nums.size()) + ")"
                            : "needs one number (got " + std::to_string(nums.size()) + ")");
    for (double x : nums)
      if (!std::isfinite(x)) throw fail(s.key, "is not finite");
    val[s.key] = nums;
  }
  auto v3 = [&](const char* k) { return Vec3(val[k][0], val[k][1], val[k][2]); };
  Region r = Region::box(Vec3::Zero(), Vec3::Ones());
  try {
    switch (sh) {
      case Shape::cylinder:
        r = Region::cylinder(val["r_out"][0], val["z0"][0], val["z1"][0], val["r_in"][0],
                             val["phi0"][0], val["phi1"][0]);
        break;
      case Shape::box:
        r = Region::box(v3("lo"), v3("hi"));
        break;
      case Shape::sphere:
        r = Region::sphere(v3("c"), val["r"][0]);
        break;
      case Shape::slab:
        r = Region::slab(v3("n"), val["d0"][0], val["d1"][0]);
        break;
    }
  } catch (const RegionError& e) {
    throw RegionError(where("") + e.what());
  }
  r.set_name(name);
  return r;
}

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

}  // namespace

int wedge_sector(double x, double y, double wedge_angle) {
  if (!(wedge_angle > 0.0)) return 0;
  return sector_of(x, y, wedge_angle, sectors_of(wedge_angle));
}

Vec3 rotate_about_z(const Vec3& p, double angle) {
  return rotate_z(p, angle);
}

const char* to_string(Shape s) {
  switch (s) {
    case Shape::cylinder:
      return "cylinder";
    case Shape::box:
      return "box";
    case Shape::sphere:
      return "sphere";
    case Shape::slab:
      return "slab";
  }
  return "?";
}

// ---- constructors -------------------------------------------------------------------------

Region Region::cylinder(double r_out, double z0, double z1, double r_in, double phi0_deg,
                        double phi1_deg) {
  if (!(r_in >= 0.0)) throw RegionError("cylinder: r_in must be >= 0 (got " + num(r_in) + ")");
  if (!(r_out > r_in))
    throw RegionError("cylinder: r_out must exceed r_in (got r_out = " + num(r_out) +
                      ", r_in = " + num(r_in) + ")");
  if (!(z1 > z0))
    throw RegionError("cylinder: z1 must exceed z0 (got z0 = " + num(z0) + ", z1 = " + num(z1) +
                      ")");
  if (!(phi1_deg > phi0_deg) || phi1_deg - phi0_deg > 360.0)
    throw RegionError("cylinder: need phi0 < phi1 <= phi0 + 360 degrees (got phi0 = " +
                      num(phi0_deg) + ", phi1 = " + num(phi1_deg) + ")");
  Region r;
  r.shape_ = Shape::cylinder;
  r.r_in_ = r_in, r.r_out_ = r_out, r.z0_ = z0, r.z1_ = z1;
  r.phi0_ = phi0_deg, r.phi1_ = phi1_deg;
  return r;
}

Region Region::box(const Vec3& lo, const Vec3& hi) {
  if (!(hi.array() > lo.array()).all())
    throw RegionError("box: hi must exceed lo in x, y and z (got lo = " + vec(lo) +
                      ", hi = " + vec(hi) + ")");
  Region r;
  r.shape_ = Shape::box;
  r.lo_ = lo, r.hi_ = hi;
  return r;
}

Region Region::sphere(const Vec3& centre, double radius) {
  if (!(radius > 0.0)) throw RegionError("sphere: r must be > 0 (got " + num(radius) + ")");
  Region r;
  r.shape_ = Shape::sphere;
  r.c_ = centre, r.rad_ = radius;
  return r;
}

Region Region::slab(const Vec3& normal, double d0, double d1) {
  const double len = normal.norm();
  if (!(len > 0.0) || !std::isfinite(len)) throw RegionError("slab: the normal n must not be zero");
  if (!(d1 > d0))
    throw RegionError("slab: d1 must exceed d0 (got d0 = " + num(d0) + ", d1 = " + num(d1) + ")");
  Region r;
  r.shape_ = Shape::slab;
  // Offsets are along the unit normal: n.p / |n| in [d0, d1].
  r.n_ = normal / len, r.d0_ = d0, r.d1_ = d1;
  return r;
}

Region Region::in_wedge(double wedge_angle) const {
  if (!(wedge_angle >= 0.0) || wedge_angle > kPi + 1e-12)
    throw RegionError("wedge angle " + num(wedge_angle) +
                      " rad: regions support periodic wedges of at most 180 degrees");
  if (wedge_angle > 0.0) {
    const int n = sectors_of(wedge_angle);
    if (n < 2 || n > 64 || std::abs(n * wedge_angle - 2.0 * kPi) > 1e-9)
      throw RegionError("wedge angle " + num(wedge_angle) +
                        " rad is not 2 pi / n for a whole number of sectors n in [2, 64]");
  }
  Region r = *this;
  r.wedge_ = wedge_angle;
  return r;
}

// ---- membership -----------------------------------------------------------------------------

// Half-open everywhere but the sphere: lower bounds in, upper bounds out, so that regions
// that tile space (z slices, azimuth sectors, annuli, boxes side by side) count every point
// exactly once, also a point on a shared face.
bool Region::contains_local(const Vec3& p) const {
  switch (shape_) {
    case Shape::cylinder: {
      if (p.z() < z0_ || p.z() >= z1_) return false;
      const double rho2 = p.x() * p.x() + p.y() * p.y();
      if (rho2 >= r_out_ * r_out_ || rho2 < r_in_ * r_in_) return false;
      const double w = phi1_ - phi0_;
      if (w >= 360.0) return true;
      // The axis has azimuth 0.
      double d = std::fmod(azimuth_deg(p.x(), p.y()) - phi0_, 360.0);
      if (d < 0.0) d += 360.0;
      return d < w;
    }
    case Shape::box:
      return (p.array() >= lo_.array()).all() && (p.array() < hi_.array()).all();
    case Shape::sphere:
      return (p - c_).squaredNorm() <= rad_ * rad_;
    case Shape::slab: {
      const double s = n_.dot(p);
      return s >= d0_ && s < d1_;
    }
  }
  return false;
}

bool Region::contains(const Vec3& p) const {
  if (wedge_ == 0.0) return contains_local(p);
  const int n = sectors_of(wedge_);
  const int k = sector_of(p.x(), p.y(), wedge_, n);
  return contains_local(k == 0 ? p : rotate_z(p, -k * wedge_));
}

// ---- volume ---------------------------------------------------------------------------------

double Region::volume_local_in_sector() const {
  const double a = wedge_;
  switch (shape_) {
    case Shape::cylinder: {
      const double w = phi1_ - phi0_;
      double p0 = std::fmod(phi0_, 360.0);
      if (p0 < 0.0) p0 += 360.0;
      const double A = a / kDeg;
      const double measure =
          std::min(overlap(p0, p0 + w, 0.0, A) + overlap(p0, p0 + w, 360.0, 360.0 + A), A);
      return measure * kDeg / 2.0 * (r_out_ * r_out_ - r_in_ * r_in_) * (z1_ - z0_);
    }
    case Shape::box: {
      std::vector<std::array<double, 2>> poly{
          {lo_.x(), lo_.y()}, {hi_.x(), lo_.y()}, {hi_.x(), hi_.y()}, {lo_.x(), hi_.y()}};
      poly = clip(poly, 1.0, 0.0, 1.0);  // y >= 0
      if (!poly.empty())
        poly = clip(poly, std::cos(a), std::sin(a), -1.0);  // right of the ray at a
      return polygon_area(poly) * (hi_.z() - lo_.z());
    }
    case Shape::sphere: {
      const double ca = std::cos(a), sa = std::sin(a);
      const double cx = c_.x(), cy = c_.y();
      // Wholly inside: on the inner side of both planes by more than r.
      const double d_first = cy, d_second = -cross2(ca, sa, cx, cy);
      if (d_first >= rad_ && d_second >= rad_) return 4.0 / 3.0 * kPi * rad_ * rad_ * rad_;
      const double L = 4.0 * (std::hypot(cx, cy) + rad_) + 1.0;
      const double bis = 0.5 * a;
      // The sector as a polygon large enough to hold the sphere's part in it.
      std::vector<std::array<double, 2>> poly{{0.0, 0.0},
                                              {L, 0.0},
                                              {2.0 * L * std::cos(bis), 2.0 * L * std::sin(bis)},
                                              {L * ca, L * sa}};
      auto area = [&](double z) {
        const double h2 = rad_ * rad_ - (z - c_.z()) * (z - c_.z());
        if (h2 <= 0.0) return 0.0;
        return disk_polygon_area(cx, cy, std::sqrt(h2), poly);
      };
      const double v_full = 4.0 / 3.0 * kPi * rad_ * rad_ * rad_;
      return integrate(area, c_.z() - rad_, c_.z() + rad_, 1e-12 * v_full);
    }
    case Shape::slab:
      return kInf;
  }
  return 0.0;
}

double Region::volume() const {
  if (wedge_ > 0.0) return volume_local_in_sector();
  switch (shape_) {
    case Shape::cylinder:
      return (phi1_ - phi0_) * kDeg / 2.0 * (r_out_ * r_out_ - r_in_ * r_in_) * (z1_ - z0_);
    case Shape::box:
      return (hi_ - lo_).prod();
    case Shape::sphere:
      return 4.0 / 3.0 * kPi * rad_ * rad_ * rad_;
    case Shape::slab:
      return kInf;
  }
  return 0.0;
}

// ---- segments -------------------------------------------------------------------------------

int Region::breakpoints(const Vec3& a, const Vec3& d, double* t) const {
  int nt = 0;
  auto push = [&](double v) {
    if (v > 0.0 && v < 1.0) t[nt++] = v;
  };
  auto plane = [&](double a_c, double d_c, double level) {
    if (d_c != 0.0) push((level - a_c) / d_c);
  };
  auto quadratic = [&](double A, double B, double C) {
    if (A <= 0.0) return;
    const double disc = B * B - 4.0 * A * C;
    if (disc < 0.0) return;
    const double sq = std::sqrt(disc);
    push((-B - sq) / (2.0 * A));
    push((-B + sq) / (2.0 * A));
  };
  switch (shape_) {
    case Shape::cylinder: {
      const double A = d.x() * d.x() + d.y() * d.y();
      const double B = 2.0 * (a.x() * d.x() + a.y() * d.y());
      const double C = a.x() * a.x() + a.y() * a.y();
      quadratic(A, B, C - r_out_ * r_out_);
      if (r_in_ > 0.0) quadratic(A, B, C - r_in_ * r_in_);
      plane(a.z(), d.z(), z0_);
      plane(a.z(), d.z(), z1_);
      if (phi1_ - phi0_ < 360.0) {
        for (double phi : {phi0_ * kDeg, phi1_ * kDeg}) {
          const double ux = std::cos(phi), uy = std::sin(phi);
          const double cd = cross2(ux, uy, d.x(), d.y());
          if (cd != 0.0) push(-cross2(ux, uy, a.x(), a.y()) / cd);
        }
      }
      break;
    }
    case Shape::box:
      for (int c = 0; c < 3; ++c) {
        plane(a[c], d[c], lo_[c]);
        plane(a[c], d[c], hi_[c]);
      }
      break;
    case Shape::sphere: {
      const Vec3 e = a - c_;
      quadratic(d.squaredNorm(), 2.0 * e.dot(d), e.squaredNorm() - rad_ * rad_);
      break;
    }
    case Shape::slab: {
      const double sa = n_.dot(a), sd = n_.dot(d);
      if (sd != 0.0) {
        push((d0_ - sa) / sd);
        push((d1_ - sa) / sd);
      }
      break;
    }
  }
  return nt;
}

double Region::fraction_local(const Vec3& a, const Vec3& b) const {
  const Vec3 d = b - a;
  if (d.squaredNorm() == 0.0) return contains_local(a) ? 1.0 : 0.0;
  double t[kMaxBreakpoints + 2];
  int nt = breakpoints(a, d, t + 1);
  t[0] = 0.0;
  t[nt + 1] = 1.0;
  small_sort(t + 1, nt);
  double inside = 0.0;
  for (int i = 0; i <= nt; ++i) {
    const double t0 = t[i], t1 = t[i + 1];
    if (!(t1 > t0)) continue;
    if (contains_local(a + 0.5 * (t0 + t1) * d)) inside += t1 - t0;
  }
  return std::min(inside, 1.0);
}

void Region::segment_shares(const Vec3& a, const Vec3& b, std::vector<SectorShare>& out) const {
  out.clear();
  if (wedge_ == 0.0) {
    const double f = fraction_local(a, b);
    if (f > 0.0) out.push_back({0, f});
    return;
  }
  const int n = sectors_of(wedge_);
  const Vec3 d = b - a;
  if (d.squaredNorm() == 0.0) {
    if (contains(a)) out.push_back({sector_of(a.x(), a.y(), wedge_, n), 1.0});
    return;
  }
  // Cut at the sector planes; each piece lies in one sector, which is rotated home.
  double tb[2 + 64];
  int nt = 0;
  tb[nt++] = 0.0;
  for (int k = 0; k < n; ++k) {
    const double ux = std::cos(k * wedge_), uy = std::sin(k * wedge_);
    const double cd = cross2(ux, uy, d.x(), d.y());
    if (cd == 0.0) continue;
    const double tk = -cross2(ux, uy, a.x(), a.y()) / cd;
    // Only where the line meets the ray (not its backward extension) is a sector plane.
    const Vec3 m = a + tk * d;
    if (tk > 0.0 && tk < 1.0 && ux * m.x() + uy * m.y() >= 0.0 && nt < 65) tb[nt++] = tk;
  }
  tb[nt++] = 1.0;
  small_sort(tb + 1, nt - 2);
  for (int i = 0; i + 1 < nt; ++i) {
    const double t0 = tb[i], t1 = tb[i + 1];
    if (!(t1 > t0)) continue;
    const Vec3 m = a + 0.5 * (t0 + t1) * d;
    const int k = sector_of(m.x(), m.y(), wedge_, n);
    const Vec3 p = a + t0 * d, q = a + t1 * d;
    const double f = k == 0 ? fraction_local(p, q)
                            : fraction_local(rotate_z(p, -k * wedge_), rotate_z(q, -k * wedge_));
    if (!(f > 0.0)) continue;
    bool merged = false;
    for (auto& s : out)
      if (s.sector == k) s.fraction += f * (t1 - t0), merged = true;
    if (!merged) out.push_back({k, f * (t1 - t0)});
  }
}

double Region::segment_fraction(const Vec3& a, const Vec3& b) const {
  if (wedge_ == 0.0) return fraction_local(a, b);
  thread_local std::vector<SectorShare> shares;
  segment_shares(a, b, shares);
  double f = 0.0;
  for (const auto& s : shares) f += s.fraction;
  return std::min(f, 1.0);
}

// ---- specification ---------------------------------------------------------------------------

std::string Region::spec() const {
  std::string s = to_string(shape_);
  s += ":";
  switch (shape_) {
    case Shape::cylinder:
      s += "r_out=" + num(r_out_) + ",z0=" + num(z0_) + ",z1=" + num(z1_);
      if (r_in_ != 0.0) s += ",r_in=" + num(r_in_);
      if (phi0_ != 0.0 || phi1_ != 360.0) s += ",phi0=" + num(phi0_) + ",phi1=" + num(phi1_);
      break;
    case Shape::box:
      s += "lo=" + vec(lo_) + ",hi=" + vec(hi_);
      break;
    case Shape::sphere:
      s += "c=" + vec(c_) + ",r=" + num(rad_);
      break;
    case Shape::slab:
      s += "n=" + vec(n_) + ",d0=" + num(d0_) + ",d1=" + num(d1_);
      break;
  }
  if (!name_.empty()) s += ",name=" + name_;
  return s;
}

Region parse_region(const std::string& spec_in) {
  const std::string spec = trim(spec_in);
  auto where = [&](const std::string&) { return "region '" + spec + "': "; };
  const auto colon = spec.find(':');
  if (colon == std::string::npos)
    throw RegionError(where("") +
                      "expected SHAPE:key=value,... (e.g. cylinder:r_out=0.04,z0=0.01,z1=0.05)");
  const std::string shape = trim(spec.substr(0, colon));
  std::map<std::string, Value> keys;
  std::string current;
  std::string rest = spec.substr(colon + 1);
  std::size_t pos = 0;
  while (pos <= rest.size()) {
    const std::size_t end = rest.find_first_of(",;", pos);
    const std::string tok =
        trim(rest.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
    pos = end == std::string::npos ? rest.size() + 1 : end + 1;
    if (tok.empty()) {
      if (end == std::string::npos && current.empty() && keys.empty()) break;
      throw RegionError(where("") + "empty value" +
                        (current.empty() ? "" : " after key '" + current + "'"));
    }
    std::string value = tok;
    const auto eq = tok.find('=');
    if (eq != std::string::npos) {
      current = trim(tok.substr(0, eq));
      value = trim(tok.substr(eq + 1));
      if (current.empty()) throw RegionError(where("") + "'" + tok + "': missing key before '='");
      if (keys.count(current)) throw RegionError(where("") + "key '" + current + "' given twice");
      keys[current];
      if (current == "name") {
        keys[current].is_text = true;
        keys[current].text = value;
        continue;
      }
    } else if (current.empty()) {
      throw RegionError(where("") + "'" + tok + "': expected key=value");
    } else if (current == "name") {
      throw RegionError(where("") + "key 'name': a name cannot contain ',' or ';'");
    }
    double x = 0.0;
    if (!parse_number(value, x))
      throw RegionError(where("") + "key '" + current + "': '" + value + "' is not a number");
    keys[current].numbers.push_back(x);
  }
  return build(shape, keys, where);
}

std::vector<Region> read_regions_toml(const std::string& path) {
  if (!std::filesystem::exists(path)) throw RegionError(path + ": region file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RegionError(path + ": cannot open for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  toml::table root;
  try {
    root = parse_toml(text, path);
  } catch (const TomlSyntaxError& e) {
    throw RegionError(e.what());
  }
  const toml::array* arr = root["region"].as_array();
  if (!arr) throw RegionError(path + ": no [[region]] tables");
  auto line_of = [&](const toml::node& v) {
    const auto l = v.source().begin.line;
    return l == 0 ? path : path + ":" + std::to_string(l);
  };
  std::vector<Region> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& tab = *arr->get(i);
    const std::string table = "[region[" + std::to_string(i + 1) + "]] ";
    const toml::table* t = tab.as_table();
    if (!t) throw RegionError(line_of(tab) + ": " + table + "expected a table");
    auto where = [&](const std::string& key) {
      if (const toml::node* v = t->get(key); v && !key.empty()) return line_of(*v) + ": " + table;
      return line_of(tab) + ": " + table;
    };
    const auto* shape_node = t->get_as<std::string>("shape");
    if (!shape_node)
      throw RegionError(where("shape") +
                        "key 'shape': a string is required (cylinder, box, sphere, slab)");
    const std::string shape = shape_node->get();
    std::map<std::string, Value> keys;
    for (const auto& [key, v] : *t) {
      const std::string k(key.str());
      if (k == "shape") continue;
      Value val;
      if (const auto* s = v.as_string()) {
        val.is_text = true;
        val.text = s->get();
      } else if (const std::optional<double> d = toml_number(v)) {
        val.numbers.push_back(*d);
      } else if (const toml::array* a = v.as_array()) {
        for (const toml::node& e : *a) {
          const std::optional<double> x = toml_number(e);
          if (!x) throw RegionError(where(k) + "key '" + k + "': array elements must be numbers");
          val.numbers.push_back(*x);
        }
      } else {
        throw RegionError(where(k) + "key '" + k + "': must be a number, an array or a string");
      }
      keys[k] = val;
    }
    out.push_back(build(shape, keys, where));
  }
  return out;
}

std::vector<Region> regions_from_argument(const std::string& arg) {
  if (!arg.empty() && arg[0] == '@') return read_regions_toml(arg.substr(1));
  if (arg.size() > 5 && arg.substr(arg.size() - 5) == ".toml" && arg.find(':') == std::string::npos)
    return read_regions_toml(arg);
  return {parse_region(arg)};
}

void name_regions(std::vector<Region>& regions, const std::string& prefix) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    if (regions[i].name().empty()) regions[i].set_name(prefix + std::to_string(i + 1));
    if (!seen.insert(regions[i].name()).second)
      throw RegionError("region name '" + regions[i].name() + "' used twice");
  }
}

}  // namespace dem::analysis
