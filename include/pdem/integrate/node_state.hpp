#pragma once
/// The per-node state the integrators advance (structure of arrays).

#include <pdem/types.hpp>

#include <cstdint>
#include <vector>

namespace pdem {

/// Degrees of freedom a boundary condition prescribes (bit mask).
enum Dof : std::uint8_t { dof_x = 1, dof_y = 2, dof_z = 4, dof_all = 7 };

/// Node state shared by the solver and its integrator. All arrays have one
/// entry per node; forces `f` are the total of bond, contact and wall
/// forces [N] (gravity is added by the integrator as m g).
template <class T>
struct NodeState {
  using scalar_type = T;

  Field3<T> X;                      ///< reference position [m]
  Field3<T> u;                      ///< displacement [m]
  Field3<T> v;                      ///< velocity [m/s]
  Field3<T> f;                      ///< force on the node [N]
  std::vector<T> mass;              ///< node mass [kg]
  std::vector<T> inv_mass;          ///< 1 / mass [1/kg]
  std::vector<T> volume;            ///< node volume [m^3]
  std::vector<int> body;            ///< body id
  std::vector<gid_t> gid;           ///< global node id
  std::vector<std::uint8_t> fix;    ///< prescribed dofs (Dof bits); 0 = free
  Field3<T> v_fix;                  ///< prescribed velocity of the fixed dofs [m/s]
  T gravity[3] = {T(0), T(0), T(0)};  ///< gravitational acceleration [m/s^2]
  /// The nodes the integrator advances, as ranges [spans[2k], spans[2k+1])
  /// ascending; empty: every node. A distributed run sets them to this
  /// rank's own nodes (Solver::distribute, Solver::set_owned_nodes): the
  /// others' state here is not read, or is refreshed from their owners
  /// where it is (ghosts, Solver::gather_state). VelocityVerlet's kicks and
  /// drift honour them.
  std::vector<index_t> spans;

  std::size_t size() const noexcept { return mass.size(); }
  /// Nodes the integrator advances: size(), or those of `spans`.
  std::size_t integrated() const noexcept {
    if (spans.empty()) return size();
    std::size_t m = 0;
    for (std::size_t k = 0; k + 1 < spans.size(); k += 2) m += std::size_t(spans[k + 1] - spans[k]);
    return m;
  }

  void resize(std::size_t n) {
    X.resize(n);
    u.resize(n);
    v.resize(n);
    f.resize(n);
    v_fix.resize(n);
    mass.assign(n, T(0));
    inv_mass.assign(n, T(0));
    volume.assign(n, T(0));
    body.assign(n, 0);
    gid.assign(n, 0);
    fix.assign(n, 0);
  }
};

}  // namespace pdem
