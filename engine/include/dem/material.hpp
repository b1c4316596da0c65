// Materials and the per-pair contact coefficients (Hertz–Mindlin, SPEC.md §1).
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace dem {

struct Material {
  std::string name;
  double youngs_modulus = 0.0;  // E [Pa]; +inf for a rigid body (walls)
  double shear_modulus = 0.0;   // G [Pa]
  double poisson_ratio = 0.0;   // nu
  double density = 0.0;         // rho [kg/m^3], before scaling
  double density_scale = 1.0;   // mass (and inertia) multiplier for quasi-static runs
  bool rigid() const { return youngs_modulus == std::numeric_limits<double>::infinity(); }
  double scaled_density() const { return density * density_scale; }
};

/// What two materials in contact share: friction and restitution, plus the
/// Hertz–Mindlin constants derived from both materials' elastic moduli.
struct PairCoefficients {
  double friction = 0.0;       // Coulomb coefficient mu
  double restitution = 1.0;    // normal (and tangential) coefficient of restitution e
  double e_star = 0.0;         // 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
  double g_star = 0.0;         // 1/G* = (2-nu1)/G1 + (2-nu2)/G2
  double damping_ratio = 0.0;  // eta(e): gamma = eta * sqrt(m* k_tangent), see restitution.hpp
  // Kernel constants, with a = sqrt(R* delta):
  //   F_n elastic = kn * a * delta,   k_t = kt * a,
  //   gamma_n = cn * sqrt(m* a),      gamma_t = ct * sqrt(m* a).
  double kn = 0.0, kt = 0.0, cn = 0.0, ct = 0.0;
};

class MaterialTable {
 public:
  /// Adds a material; returns its index. Throws if the name exists.
  std::uint32_t add(Material m);
  std::uint32_t index_of(const std::string& name) const;  // throws if unknown
  bool has(const std::string& name) const;
  const Material& operator[](std::uint32_t i) const { return materials_[i]; }
  std::size_t size() const { return materials_.size(); }

  /// Friction and restitution used for pairs that set_pair() does not name.
  void set_default(double friction, double restitution);
  void set_pair(std::uint32_t a, std::uint32_t b, double friction, double restitution);

  /// Computes every pair's coefficients. Call after the last add()/set_pair().
  void finalize();
  const PairCoefficients& pair(std::uint32_t a, std::uint32_t b) const {
    return pairs_[a * materials_.size() + b];
  }
  const std::vector<PairCoefficients>& pairs() const { return pairs_; }

  bool any_friction() const;
  bool any_damping() const;

 private:
  std::vector<Material> materials_;
  struct PairSetting {
    std::uint32_t a, b;
    double friction, restitution;
  };
  std::vector<PairSetting> settings_;
  double default_friction_ = 0.0, default_restitution_ = 1.0;
  std::vector<PairCoefficients> pairs_;
};

}  // namespace dem
