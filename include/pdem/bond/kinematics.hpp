#pragma once
/// Bond kinematics (docs/model.md 2): the deformed bond and its stretch,
/// the one definition the bond force loops, the observables (stress,
/// energies) and the energy account share.

#include <pdem/detail/inline.hpp>

#include <cmath>

namespace pdem::detail {

/// The deformed bond d = xi + (u_j - u_i) [m] from the reference bond
/// xi = (ex, ey, ez) and the two nodes' displacements, and its length |d|
/// [m] (returned). From displacements, not from X + u, so that float keeps
/// the stretch accurate far from the origin (docs/model.md 4).
template <class T>
PDEM_ALWAYS_INLINE T deformed_bond(T ex, T ey, T ez, T uxi, T uyi, T uzi, T uxj, T uyj, T uzj, T& dx, T& dy,
                                   T& dz) noexcept {
  dx = ex + (uxj - uxi);
  dy = ey + (uyj - uyi);
  dz = ez + (uzj - uzi);
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// Stretch s = |d| / |xi| - 1 of a lattice bond, from the stencil's exact
/// 1/|xi| (one multiplication: the bond loop's form).
template <class T>
PDEM_ALWAYS_INLINE T lattice_stretch(T l, T inv_l0) noexcept {
  return l * inv_l0 - T(1);
}

/// Stretch s = (|d| - |xi|) / |xi| of a bond off the lattice.
template <class T>
PDEM_ALWAYS_INLINE T stretch(T l, T l0) noexcept {
  return (l - l0) / l0;
}

}  // namespace pdem::detail
