// The two estimators of the displacement gradient: moving least squares and the Delaunay
// (Bagi-type) tessellation. CGAL stays inside this file (linked privately).
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dem/analysis/region.hpp"
#include "dem/analysis/strain.hpp"

namespace dem::analysis::strain {

namespace {

/// Points binned in a uniform grid of cubic cells: the neighbours within r of a point.
class Bins {
 public:
  Bins() = default;
  Bins(const std::vector<Vec3>& pts, double cell) {
    if (pts.empty()) return;
    lo_ = pts[0];
    Vec3 hi = pts[0];
    for (const Vec3& p : pts) lo_ = lo_.cwiseMin(p), hi = hi.cwiseMax(p);
    // Not more cells than a few per point (a thin or sparse cloud).
    const Vec3 ext = hi - lo_;
    cell_ = std::max(cell, 1e-300);
    for (;;) {
      for (int k = 0; k < 3; ++k) n_[k] = 1 + int(std::floor(ext[k] / cell_));
      if (double(n_[0]) * n_[1] * n_[2] <= 4.0 * double(pts.size()) + 64.0) break;
      cell_ *= 1.5;
    }
    const std::size_t cells = std::size_t(n_[0]) * n_[1] * n_[2];
    start_.assign(cells + 1, 0);
    std::vector<std::size_t> cell_of(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      cell_of[i] = flat(coord(pts[i]));
      ++start_[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    index_.resize(pts.size());
    sorted_.resize(pts.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::size_t q = fill[cell_of[i]]++;
      index_[q] = std::uint32_t(i);
      sorted_[q] = pts[i];
    }
  }

  /// Calls f(i, d) for each point i with |p_i - p| < r, d = p_i - p; in a fixed order.
  template <class F>
  void for_each_within(const Vec3& p, double r, F&& f) const {
    if (start_.empty()) return;
    std::array<int, 3> a, b;
    for (int k = 0; k < 3; ++k) {
      a[k] = std::max(0, int(std::floor((p[k] - r - lo_[k]) / cell_)));
      b[k] = std::min(n_[k] - 1, int(std::floor((p[k] + r - lo_[k]) / cell_)));
      if (a[k] > b[k]) return;
    }
    const double r2 = r * r;
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x) {
          const std::size_t c = flat({x, y, z});
          for (std::size_t q = start_[c]; q < start_[c + 1]; ++q) {
            const Vec3 d = sorted_[q] - p;
            if (d.squaredNorm() < r2) f(index_[q], d);
          }
        }
  }

 private:
  std::array<int, 3> coord(const Vec3& p) const {
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(int(std::floor((p[k] - lo_[k]) / cell_)), 0, n_[k] - 1);
    return c;
  }
  std::size_t flat(const std::array<int, 3>& c) const {
    return (std::size_t(c[2]) * n_[1] + c[1]) * n_[0] + c[0];
  }

  Vec3 lo_ = Vec3::Zero();
  double cell_ = 1.0;
  std::array<int, 3> n_{1, 1, 1};
  std::vector<std::size_t> start_;
  std::vector<std::uint32_t> index_;  // original index of each point, in cell order
  std::vector<Vec3> sorted_;          // the points in cell order (a copy: Bins owns its data)
};

/// Cubic B-spline weight on q = r / h in [0, 1] (the EFG weight of Belytschko et al. 1994).
double cubic_spline(double q) {
  if (q <= 0.5) return 2.0 / 3.0 - 4.0 * q * q + 4.0 * q * q * q;
  if (q < 1.0) return 4.0 / 3.0 - 4.0 * q + 4.0 * q * q - (4.0 / 3.0) * q * q * q;
  return 0.0;
}

/// Eigen-decomposition of a symmetric 4x4 matrix by cyclic Jacobi rotations: A = V diag(lam)
/// V^T, lam ascending. (Small, deterministic, and free of the -Wmaybe-uninitialized noise GCC
/// gives for Eigen's tridiagonal solver under AVX-512.)
void jacobi4(Eigen::Matrix4d A, Eigen::Vector4d& lam, Eigen::Matrix4d& V) {
  V.setIdentity();
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (int p = 0; p < 4; ++p) {
      diag += A(p, p) * A(p, p);
      for (int q = p + 1; q < 4; ++q) off += A(p, q) * A(p, q);
    }
    if (off <= 1e-300 || off <= 1e-34 * diag) break;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) {
        if (A(p, q) == 0.0) continue;
        const double tau = (A(q, q) - A(p, p)) / (2.0 * A(p, q));
        const double t = (tau >= 0 ? 1.0 : -1.0) / (std::abs(tau) + std::sqrt(1.0 + tau * tau));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = t * c;
        for (int k = 0; k < 4; ++k) {  // A <- J^T A J, columns then rows
          const double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) {
          const double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {
          const double vkp = V(k, p), vkq = V(k, q);
          V(k, p) = c * vkp - s * vkq;
          V(k, q) = s * vkp + c * vkq;
        }
      }
  }
  // Sort ascending (insertion sort of 4, columns of V with them).
  lam = A.diagonal();
  for (int i = 1; i < 4; ++i)
    for (int j = i; j > 0 && lam(j) < lam(j - 1); --j) {
      std::swap(lam(j), lam(j - 1));
      V.col(j).swap(V.col(j - 1));
    }
}

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;

}  // namespace

struct Field::Impl {
  Bins particles;
  // Tetrahedra kept: centroid, |volume| and |volume| * G.
  std::vector<Vec3> centroid;
  std::vector<double> volume;
  std::vector<Mat3> vg;
  Bins centroids;
  std::size_t dropped = 0;
};

Field::~Field() = default;
Field::Field(Field&&) noexcept = default;
Field& Field::operator=(Field&&) noexcept = default;

Field::Field(const Displacements& d, const Options& opt) : opt_(opt), wedge_(d.wedge_angle) {
  if (d.X.empty()) throw std::invalid_argument("no particle is in both frames");
  const double dm = d.mean_diameter();
  h_ = opt.support > 0.0 ? opt.support : opt.support_diameters * dm;
  cell_ = opt.cell > 0.0 ? opt.cell : opt.cell_diameters * dm;
  if (!(h_ > 0.0) || !(cell_ > 0.0))
    throw std::invalid_argument("the support and cell radii must be positive");
  const double max_edge = opt.max_edge_diameters > 0.0 ? opt.max_edge_diameters * dm : 0.0;
  // Images far enough out that every neighbourhood (h) and every tetrahedron with its
  // centroid in a cell of a point of the sector is whole.
  const double band = std::max(h_, cell_ + std::max(max_edge, 3.0 * dm)) + d.max_diameter();
  cloud_ = make_cloud(d, band);
  impl_ = std::make_unique<Impl>();
  impl_->particles = Bins(cloud_.X, h_);
  if (!opt.delaunay) return;

  std::vector<std::pair<K::Point_3, std::uint32_t>> pts;
  pts.reserve(cloud_.X.size());
  for (std::size_t i = 0; i < cloud_.X.size(); ++i)
    pts.emplace_back(K::Point_3(cloud_.X[i].x(), cloud_.X[i].y(), cloud_.X[i].z()),
                     std::uint32_t(i));
  const Delaunay dt(pts.begin(), pts.end());
  const double max_edge2 = max_edge * max_edge;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    std::array<std::uint32_t, 4> v;
    for (int k = 0; k < 4; ++k) v[k] = c->vertex(k)->info();
    const Vec3& X0 = cloud_.X[v[0]];
    Mat3 D, U;  // columns: edges from vertex 0 and their displacement differences
    for (int k = 1; k < 4; ++k) {
      D.col(k - 1) = cloud_.X[v[k]] - X0;
      U.col(k - 1) = cloud_.u[v[k]] - cloud_.u[v[0]];
    }
    if (max_edge > 0.0) {
      double longest = 0.0;
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b)
          longest = std::max(longest, (cloud_.X[v[a]] - cloud_.X[v[b]]).squaredNorm());
      if (longest > max_edge2) {
        ++impl_->dropped;
        continue;
      }
    }
    // G D = U, so V G = U adj(D) / 6 with V = det(D) / 6: no division, slivers included
    // with the small weight their volume gives them.
    const double det = D.determinant();
    if (det == 0.0) continue;
    Mat3 adj;  // adjugate: adj(D) = det(D) D^{-1}, from the cofactors
    adj.row(0) = D.col(1).cross(D.col(2)).transpose();
    adj.row(1) = D.col(2).cross(D.col(0)).transpose();
    adj.row(2) = D.col(0).cross(D.col(1)).transpose();
    const double sign = det > 0.0 ? 1.0 : -1.0;
    impl_->centroid.push_back(0.25 * (X0 + cloud_.X[v[1]] + cloud_.X[v[2]] + cloud_.X[v[3]]));
    impl_->volume.push_back(std::abs(det) / 6.0);
    impl_->vg.push_back(sign * (U * adj) / 6.0);
  }
  impl_->centroids = Bins(impl_->centroid, cell_);
}

std::size_t Field::tetrahedra() const {
  return impl_ ? impl_->volume.size() : 0;
}
std::size_t Field::tetrahedra_dropped() const {
  return impl_ ? impl_->dropped : 0;
}

Estimate Field::mls(const Vec3& x0) const {
  Estimate e;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 3> B = Eigen::Matrix<double, 4, 3>::Zero();
  const double inv_h = 1.0 / h_;
  impl_->particles.for_each_within(x0, h_, [&](std::uint32_t i, const Vec3& d) {
    const double w = cubic_spline(d.norm() * inv_h);
    if (w <= 0.0) return;
    ++e.count;
    Eigen::Vector4d p;
    p << 1.0, d * inv_h;  // scaled, shifted basis: A is O(1) whatever the units
    A.noalias() += w * p * p.transpose();
    B.noalias() += w * p * cloud_.u[i].transpose();
  });
  if (e.count < opt_.min_neighbours) {
    e.status = Status::too_few_neighbours;
    return e;
  }
  Eigen::Vector4d lam;
  Eigen::Matrix4d V;
  jacobi4(A, lam, V);
  e.quality = lam(3) > 0.0 ? std::max(lam(0), 0.0) / lam(3) : 0.0;
  if (!(e.quality >= opt_.min_rcond)) {
    e.status = Status::ill_conditioned;
    return e;
  }
  // a = A^{-1} B; row 0: u(x0), rows 1..3: h du/dX_j.
  const Eigen::Matrix<double, 4, 3> a = V * (lam.cwiseInverse().asDiagonal() * (V.transpose() * B));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e.G(i, j) = a(1 + j, i) * inv_h;
  return e;
}

Estimate Field::delaunay(const Vec3& x0) const {
  Estimate e;
  if (!opt_.delaunay)
    throw std::logic_error("analysis::strain: Field built without the triangulation");
  Mat3 sum = Mat3::Zero();
  double vol = 0.0;
  impl_->centroids.for_each_within(x0, cell_, [&](std::uint32_t t, const Vec3&) {
    sum += impl_->vg[t];
    vol += impl_->volume[t];
    ++e.count;
  });
  e.quality = vol / (4.0 / 3.0 * std::numbers::pi * cell_ * cell_ * cell_);
  if (e.count < opt_.min_tetrahedra || !(vol > 0.0)) {
    e.status = Status::too_few_tetrahedra;
    return e;
  }
  e.G = sum / vol;
  return e;
}

Estimate Field::delaunay_in(const Region& region) const {
  Estimate e;
  if (!opt_.delaunay)
    throw std::logic_error("analysis::strain: Field built without the triangulation");
  Mat3 sum = Mat3::Zero();
  double vol = 0.0;
  const double c = std::cos(wedge_), s = std::sin(wedge_);
  for (std::size_t t = 0; t < impl_->volume.size(); ++t) {
    const Vec3& p = impl_->centroid[t];
    // Half-open sector [0, wedge): a tetrahedron and its image are never both counted.
    if (wedge_ > 0.0 &&
        !((p.x() == 0.0 && p.y() == 0.0) || (p.y() >= 0.0 && c * p.y() - s * p.x() < 0.0)))
      continue;
    if (!region.contains(p)) continue;
    sum += impl_->vg[t];
    vol += impl_->volume[t];
    ++e.count;
  }
  e.quality = vol;
  if (e.count < opt_.min_tetrahedra || !(vol > 0.0)) {
    e.status = Status::too_few_tetrahedra;
    return e;
  }
  e.G = sum / vol;
  return e;
}

}  // namespace dem::analysis::strain
