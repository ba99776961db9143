#pragma once
/// The free nodes' rotations as an integrator sees them (docs/model.md 3):
/// what the rotation hooks of an Integrator (concepts.hpp) update.

#include <pdem/detail/parallel.hpp>
#include <pdem/types.hpp>

#include <cstddef>
#include <vector>

namespace pdem {

/// Angular velocities, contact torques and moments of inertia of the
/// nodes that may rotate, handed to the integrator twice a step by a
/// solver with contact (before the drift, after the new forces). A node
/// rotates only while it has no intact bond ("bonded nodes do not
/// rotate", docs/model.md 3); for_each_free() keeps the angular velocity
/// of every other contact candidate at zero, so an integrator writes only
/// the update of one free node.
template <class T>
struct FreeRotations {
  using scalar_type = T;

  Field3<T>& omega;                  ///< angular velocity of every node [rad/s]
  const Field3<T>& torque;           ///< contact torque on every node [N m]
  const std::vector<T>& mass;        ///< node mass [kg]
  const std::vector<index_t>& nodes;   ///< the contact candidates (the only nodes that can be free)
  const std::vector<index_t>& intact;  ///< intact bonds per node (from the last bond loop)
  const std::vector<T>& radius2;     ///< squared contact radius r^2 of every node [m^2]

  /// Moment of inertia of node i, a solid sphere: 2/5 m r^2 [kg m^2].
  T inertia(std::size_t i) const noexcept { return T(0.4) * mass[i] * radius2[i]; }

  /// Calls f(i) for every free node i (no intact bond), under OpenMP: f
  /// must write only node i. Bonded candidates get omega = 0.
  template <class F>
  void for_each_free(F&& f) const {
    const std::size_t nc = nodes.size();
#pragma omp parallel for if (nc > detail::omp_min_items) schedule(static)
    for (std::size_t a = 0; a < nc; ++a) {
      const std::size_t i = std::size_t(nodes[a]);
      if (intact[i] != 0) {
        omega.x[i] = omega.y[i] = omega.z[i] = T(0);
        continue;
      }
      f(i);
    }
  }
};

}  // namespace pdem
