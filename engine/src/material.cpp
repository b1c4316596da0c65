#include "dem/material.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/restitution.hpp"

namespace dem {

std::uint32_t MaterialTable::add(Material m) {
  if (has(m.name)) throw std::invalid_argument("material '" + m.name + "' is defined twice");
  materials_.push_back(std::move(m));
  pairs_.clear();
  return static_cast<std::uint32_t>(materials_.size() - 1);
}

bool MaterialTable::has(const std::string& name) const {
  for (const auto& m : materials_)
    if (m.name == name) return true;
  return false;
}

std::uint32_t MaterialTable::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < materials_.size(); ++i)
    if (materials_[i].name == name) return static_cast<std::uint32_t>(i);
  throw std::invalid_argument("unknown material '" + name + "'");
}

void MaterialTable::set_default(double friction, double restitution) {
  default_friction_ = friction;
  default_restitution_ = restitution;
}

void MaterialTable::set_pair(std::uint32_t a, std::uint32_t b, double friction,
                             double restitution) {
  settings_.push_back({a, b, friction, restitution});
}

void MaterialTable::finalize() {
  const std::size_t n = materials_.size();
  pairs_.assign(n * n, PairCoefficients{});
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      PairCoefficients& c = pairs_[a * n + b];
      c.friction = default_friction_;
      c.restitution = default_restitution_;
      for (const auto& s : settings_)
        if ((s.a == a && s.b == b) || (s.a == b && s.b == a)) {
          c.friction = s.friction;
          c.restitution = s.restitution;
        }
      const Material& ma = materials_[a];
      const Material& mb = materials_[b];
      // A rigid material contributes nothing to the compliances.
      auto e_term = [](const Material& m) {
        return m.rigid() ? 0.0 : (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
      };
      auto g_term = [](const Material& m) {
        return m.rigid() ? 0.0 : (2.0 - m.poisson_ratio) / m.shear_modulus;
      };
      const double ce = e_term(ma) + e_term(mb), cg = g_term(ma) + g_term(mb);
      if (ce <= 0.0 || cg <= 0.0) {
        c.e_star = c.g_star = 0.0;  // two rigid bodies never interact
      } else {
        c.e_star = 1.0 / ce;
        c.g_star = 1.0 / cg;
      }
      // The inversion integrates an ODE many times: once per distinct restitution, and
      // never for two rigid bodies, which do not interact.
      if (c.e_star > 0.0) {
        auto it = std::find_if(pairs_.begin(), pairs_.begin() + (a * n + b), [&](const auto& o) {
          return o.e_star > 0.0 && o.restitution == c.restitution;
        });
        c.damping_ratio = it != pairs_.begin() + (a * n + b)
                              ? it->damping_ratio
                              : damping_ratio_from_restitution(c.restitution);
      }
      c.kn = 4.0 / 3.0 * c.e_star;
      c.kt = 8.0 * c.g_star;
      c.cn = c.damping_ratio * std::sqrt(2.0 * c.e_star);
      c.ct = c.damping_ratio * std::sqrt(8.0 * c.g_star);
    }
}

bool MaterialTable::any_friction() const {
  for (const auto& c : pairs_)
    if (c.friction > 0.0) return true;
  return false;
}

bool MaterialTable::any_damping() const {
  for (const auto& c : pairs_)
    if (c.damping_ratio > 0.0) return true;
  return false;
}

}  // namespace dem
