#pragma once
/// Per-body material data.

#include <pdem/errors.hpp>

namespace pdem {

/// Material of one body. The bond law carries the peridynamic parameters
/// (micromodulus, critical stretches); this carries what the rest of the
/// model needs: density for the node masses and the DEM contact parameters
/// of the node spheres (docs/model.md 3). The paper gives neither density nor the
/// contact constants; the defaults are this library's choice (docs/model.md 5).
struct Material {
  double E = 4.5e6;          ///< Young's modulus [Pa] (also the contact modulus)
  double rho = 1900.0;       ///< density [kg/m^3] (paper: not given; 1900 assumed)
  double nu = 0.25;          ///< Poisson ratio of the contact law [-] (bond-based PD fixes 1/4 for the bulk)
  double restitution = 0.5;  ///< normal coefficient of restitution of contacts, in (0, 1] [-]
  double friction = 0.5;     ///< Coulomb friction coefficient between nodes [-]
  /// Contact group [-]: a label for contact laws with their own constants
  /// per pair of groups (concepts.hpp, EnabledContactLaw). HertzMindlin
  /// ignores it; bodies of different groups are distinct contact classes.
  int group = 0;

  /// Throws pdem::InvalidArgument naming the first bad field.
  void validate() const {
    detail::require_positive("Material.E", E);
    detail::require_positive("Material.rho", rho);
    detail::require(std::isfinite(nu) && nu > -1.0 && nu < 0.5, "Material.nu", nu, "must lie in (-1, 0.5)");
    detail::require(std::isfinite(restitution) && restitution > 0.0 && restitution <= 1.0, "Material.restitution",
                    restitution, "must lie in (0, 1]");
    detail::require(std::isfinite(friction) && friction >= 0.0, "Material.friction", friction, "must be >= 0");
  }
};

}  // namespace pdem
