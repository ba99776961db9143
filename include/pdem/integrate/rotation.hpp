#pragma once
/// The free nodes' rotations as an integrator sees them (docs/model.md 3):
/// what the rotation hooks of an Integrator (concepts.hpp) update.

#include <pdem/detail/inline.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <cstddef>
#include <type_traits>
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
  T inertia(std::size_t i) const noexcept { return sphere_inertia(mass[i], radius2[i]); }
  /// The same from a mass and a squared radius (for loops over raw arrays).
  static T sphere_inertia(T m, T r2) noexcept { return T(0.4) * m * r2; }

  /// Calls f(i) for every free node i (no intact bond), under OpenMP: f
  /// must write only node i. Bonded candidates get omega = 0.
  template <class F>
  void for_each_free(F&& f) const {
    const std::size_t nc = nodes.size();
    using G = std::remove_cvref_t<F>;
    if constexpr (std::is_copy_constructible_v<G>) {
      if (nc > 0 && std::size_t(nodes.back() - nodes.front()) + 1 == nc) {
        // The candidates are consecutive nodes (every node of a packing):
        // the same loop by node number, in blocks, which the compiler
        // vectorises (free_run).
        const std::size_t i0 = std::size_t(nodes.front()), B = 2048, nb = (nc + B - 1) / B;
#pragma omp parallel for if (nc > detail::omp_min_items) schedule(static)
        for (std::size_t b = 0; b < nb; ++b) free_run(i0 + b * B, i0 + std::min(nc, (b + 1) * B), f);
        return;
      }
    }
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

 private:
  // Nodes i0 .. i1 - 1, the loop of for_each_free. f is copied here: called
  // through a reference, the closure's captures live in memory that a store
  // of f might change, as far as the compiler knows, and GCC 12 then does
  // not vectorise the loop (nor inside an OpenMP region's outlined body).
  template <class F>
  PDEM_NOINLINE void free_run(std::size_t i0, std::size_t i1, const F& f0) const {
    const F f = f0;
    const index_t* in = intact.data();
    T *ox = omega.x.data(), *oy = omega.y.data(), *oz = omega.z.data();
#pragma omp simd
    for (std::size_t i = i0; i < i1; ++i) {
      if (in[i] != 0) {
        ox[i] = T(0);
        oy[i] = T(0);
        oz[i] = T(0);
      } else {
        f(i);
      }
    }
  }
};

}  // namespace pdem
