// Circumferential periodic boundaries (Cui, O'Sullivan & O'Neill 2007, "Implementation of
// periodic boundaries", Fig. 1, Eq. 1): the specimen is the wedge 0 <= phi < theta about the
// z axis, theta = 2 pi / n. A sphere whose centre leaves through one bounding half-plane
// re-enters through the other, rotated by T(theta); contacts across the planes use rotated
// images (ghosts). Spheres near the axis touch both planes and their own images; a sphere
// centred on the axis is its own image and cannot move in x-y.
#pragma once
#include "dem/images.hpp"

namespace dem::boundaries {

class PeriodicWedge : public GhostSource {
 public:
  /// n >= 3 sectors: theta = 360/n degrees (n = 4: the paper's quadrant).
  explicit PeriodicWedge(int n);

  const ImageGroup& images() const override { return images_; }
  void wrap(ParticleStore& p, std::vector<std::int32_t>& moved_by) override;
  void list_ghosts(const ParticleStore& p, double range,
                   std::vector<std::pair<std::int32_t, std::int32_t>>& out) const override;

  int sectors() const { return images_.n; }
  double angle() const;  // theta [rad]
  /// The image k whose rotation R(k theta) brings (x, y) into the wedge.
  int image_into_wedge(double x, double y) const;
  /// Distance in x-y from (x, y) to the wedge (0 inside).
  double distance_to_wedge(double x, double y) const;
  /// Marks the spheres within `tolerance` of the axis as on-axis (ParticleFlag kOnAxis):
  /// they are moved onto the axis and their x-y velocity is zeroed. Returns their count.
  std::size_t mark_axis_spheres(ParticleStore& p, double tolerance) const;

 private:
  ImageGroup images_;
  double cos_t_, sin_t_;
};

}  // namespace dem::boundaries
