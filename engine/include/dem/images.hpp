// Periodic images: the engine's side of the circumferential periodic wedge (boundaries/).
//
// An image is a rotation about z by k*theta, theta = 2 pi / n, k in [0, n). A contact is
// (i, j, k): particle j seen through image k. Ghosts are rotated copies of particles that
// lie within the interaction range of the domain; the engine builds them at each neighbour
// rebuild from the list a GhostSource provides, and refreshes their kinematics every step.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/particles.hpp"
#include "dem/vec3.hpp"

namespace dem {

struct ImageGroup {
  int n = 1;                   // number of images, the identity included; 1 = no periodicity
  std::vector<Mat3> rotation;  // rotation[k] = R(k theta)

  static ImageGroup cyclic_z(int n);
  int compose(int a, int b) const { return ((a + b) % n + n) % n; }
  int inverse(int k) const { return (n - k) % n; }
  /// The image under which the pair (a, a@k) is stored: k and n-k name the same contact.
  bool canonical_self(int k) const { return k != 0 && 2 * k <= n; }
};

class GhostSource {
 public:
  virtual ~GhostSource() = default;
  virtual const ImageGroup& images() const = 0;
  /// Brings every real particle whose centre left the domain back in, rotating its
  /// position, velocity, spin and accumulated rotation; moved_by[p] = the image applied.
  virtual void wrap(ParticleStore& p, std::vector<std::int32_t>& moved_by) = 0;
  /// Appends (owner, image) for every image of a real particle, other than itself, that lies
  /// within `range` of the domain. Order: by owner index, then image.
  virtual void list_ghosts(const ParticleStore& p, double range,
                           std::vector<std::pair<std::int32_t, std::int32_t>>& out) const = 0;
};

}  // namespace dem
