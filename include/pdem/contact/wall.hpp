#pragma once
/// Rigid planar walls with a prescribed velocity (docs/model.md 3).

#include <pdem/errors.hpp>
#include <pdem/types.hpp>

#include <cmath>
#include <functional>
#include <string>

namespace pdem {

/// A rigid infinite plane moving with a prescribed velocity. Nodes touch it
/// as spheres of their contact radius (h/2 for lattice nodes; sphere-plane Hertz-Mindlin, R* = R, m* = m,
/// E* = E/(1 - nu^2) of the node's body); it is added to a solver with
/// `Solver::add_wall`, which reports its reaction force every step.
///
/// @code
/// pdem::Wall bottom{.point = {0, 0, -0.025}, .normal = {0, 0, 1},
///                   .velocity = {0, 0, 1e-3}, .friction = 0.3, .name = "lower"};
/// const int id = solver.add_wall(bottom);
/// @endcode
struct Wall {
  Vec3d point = Vec3d::Zero();     ///< a point of the plane at t = 0 [m]
  Vec3d normal = Vec3d::Zero();    ///< normal pointing into the side where the nodes are (normalised on add; must be non-zero) [-]
  Vec3d velocity = Vec3d::Zero();  ///< prescribed velocity [m/s]
  double friction = 0.0;           ///< Coulomb friction coefficient node-wall [-]
  std::string name{};              ///< label for outputs and CSV column names (default "wall<id>")
  /// Optional prescribed displacement history u(t) of the plane [m] at
  /// solver time t [s]: when set, the wall sits at point + u(t) and moves
  /// each step with the velocity (u(t + dt) - u(t)) / dt (`velocity` is
  /// then ignored). u(0) = 0 puts it at `point` at t = 0.
  std::function<Vec3d(double)> motion{};

  /// Throws pdem::InvalidArgument naming the first bad field ("Wall.normal",
  /// "Wall.point", "Wall.velocity", "Wall.friction").
  void validate() const {
    detail::require(point.allFinite(), "Wall.point", point.transpose(), "must be finite");
    detail::require(normal.allFinite() && normal.norm() > 0.0, "Wall.normal", normal.transpose(),
                    "must be a finite non-zero vector");
    detail::require(velocity.allFinite(), "Wall.velocity", velocity.transpose(), "must be finite");
    detail::require(std::isfinite(friction) && friction >= 0.0, "Wall.friction", friction, "must be >= 0");
  }
};

}  // namespace pdem
