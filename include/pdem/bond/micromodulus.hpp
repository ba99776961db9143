#pragma once
/// The horizon and the micromodulus of bond-based peridynamics
/// (docs/model.md 2 and 4a).

#include <pdem/errors.hpp>

#include <cmath>
#include <numbers>

namespace pdem {

/// How the micromodulus c is obtained from Young's modulus.
enum class Calibration {
  /// c = 12 E / (pi delta^4): continuum integral over a full sphere
  /// (Silling & Askari 2005). On a cubic lattice with m = 3 the discrete
  /// family is 5.6 % stiffer than this assumes.
  continuum,
  /// c = 2.4 E / sum_j (xi_x^4 / |xi|^3) V_j beta_j over an interior node's
  /// discrete family: reproduces C11 = 1.2 E exactly for interior nodes.
  lattice
};

/// The horizon of a lattice discretisation: spacing h, delta = m h, and the
/// optional partial-volume weighting of bonds near the horizon's edge
/// (PA-HHB, docs/model.md 4a).
struct Horizon {
  double h;                     ///< lattice spacing [m]
  double m_ratio = 3.0;         ///< delta / h [-]
  bool partial_volume = false;  ///< weight bonds by the part of the neighbour's cell inside the horizon

  Horizon(double h_, double m = 3.0, bool pv = false) : h(h_), m_ratio(m), partial_volume(pv) {
    detail::require_positive("Horizon.h", h);
    detail::require(std::isfinite(m) && m >= 1.0, "Horizon.m_ratio", m, "must be >= 1 (delta at least one spacing)");
  }
  /// Horizon radius delta [m].
  double delta() const noexcept { return m_ratio * h; }

  /// Volume weight beta of a bond of reference length `len` [m]: 1 inside,
  /// linear across the last half spacing, 0 outside (PA-HHB); always 1
  /// without partial-volume weighting.
  double weight(double len) const noexcept {
    if (!partial_volume) return 1.0;
    const double d = delta();
    if (len <= d - 0.5 * h) return 1.0;
    if (len >= d + 0.5 * h) return 0.0;
    return (d + 0.5 * h - len) / h;
  }

  /// Walks the discrete family of an interior lattice node and calls
  /// `f(dx, dy, dz, beta)` for each bond, with the same membership rule
  /// as the neighbour searches.
  template <class F>
  void for_each_interior_bond(F&& f) const {
    const double d = delta();
    const double r2 = d * (1.0 + 1e-9) * d * (1.0 + 1e-9);
    const int k = int(std::ceil(m_ratio)) + 1;
    for (int a = -k; a <= k; ++a)
      for (int b = -k; b <= k; ++b)
        for (int c = -k; c <= k; ++c) {
          if (a == 0 && b == 0 && c == 0) continue;
          const double x = a * h, y = b * h, z = c * h;
          const double l2 = x * x + y * y + z * z;
          if (l2 > r2) continue;
          f(x, y, z, weight(std::sqrt(l2)));
        }
  }

  /// sum_j (xi_x^4 / |xi|^3) V_j beta_j over an interior node's family [m^4].
  double lattice_moment() const {
    double s = 0.0;
    const double v = h * h * h;
    for_each_interior_bond([&](double x, double y, double z, double beta) {
      const double l = std::sqrt(x * x + y * y + z * z);
      s += x * x * x * x / (l * l * l) * v * beta;
    });
    return s;
  }

  /// Number of bonds of an interior node.
  int interior_bonds() const {
    int n = 0;
    for_each_interior_bond([&](double, double, double, double) { ++n; });
    return n;
  }
};

/// Micromodulus c [N/m^6] of a bond-based material of Young's modulus `E`
/// [Pa] (Poisson ratio 1/4), docs/model.md 2.
inline double micromodulus(double E, const Horizon& hz, Calibration cal) {
  detail::require_positive("E (Young's modulus)", E);
  const double d = hz.delta();
  if (cal == Calibration::continuum) return 12.0 * E / (std::numbers::pi * d * d * d * d);
  return 2.4 * E / hz.lattice_moment();
}

}  // namespace pdem
