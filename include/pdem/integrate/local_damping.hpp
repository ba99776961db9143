#pragma once
/// Velocity Verlet with Cundall's local (non-viscous) damping, the usual
/// quasi-static accelerator of DEM codes (PFC, YADE's NewtonIntegrator
/// `damping`): an integrator policy for pdem::Solver (the paper drivers'
/// `--damping` option; its cost and effect are measured in docs/tradeoffs.md).

#include <pdem/concepts.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/errors.hpp>
#include <pdem/integrate/node_state.hpp>
#include <pdem/integrate/velocity_verlet.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace pdem {

/// Kick-drift-kick Velocity Verlet whose kicks use the damped acceleration
/// `a_d = a - alpha |a| sign(v)` per dof (a = f/m + g, v the velocity before
/// the kick; Cundall 1987). Unlike viscous damping `-c m v` it does not
/// resist steady motion: at equilibrium a = 0 and the damping force
/// vanishes, so a body moving with its wall carries no spurious load. It
/// damps every mode by about the same ratio (alpha ~ pi zeta).
/// alpha = 0 is undamped Velocity Verlet. Prescribed dofs take their
/// prescribed velocity; rotations (free DEM nodes) are not damped.
struct LocalDampingVerlet {
  static constexpr const char* name = "velocity-verlet+local-damping";
  double alpha = 0.0;  ///< damping coefficient in [0, 1) [-]

  LocalDampingVerlet() = default;
  /// Throws pdem::InvalidArgument unless 0 <= a < 1.
  explicit LocalDampingVerlet(double a) : alpha(a) {
    detail::require(a >= 0.0 && a < 1.0, "LocalDampingVerlet.alpha", a, "must lie in [0, 1)");
  }

  template <class T>
  void before_force(NodeState<T>& s, T dt) const {
    kick(s, T(0.5) * dt);
    VelocityVerlet::drift(s, dt);
  }

  template <class T>
  void after_force(NodeState<T>& s, T dt) const {
    kick(s, T(0.5) * dt);
  }

  /// Energy [J] that a damped kick of length h [s] from the current state
  /// takes out: per free dof, m h alpha |a| sign(v) (v + v') / 2, with v'
  /// the velocity after the kick as kick() computes it. The energy account
  /// (Solver::energy_account(), `local_damping`) calls it before each half
  /// kick; a fixed-order sum, independent of the thread count.
  template <class T>
  double kick_dissipation(const NodeState<T>& s, T h) const {
    const T a_d = T(alpha);
    const auto d = detail::fixed_order_sums<1>(s.size(), [&](std::size_t i, std::array<double, 1>& acc) {
      for (int c = 0; c < 3; ++c) {
        if (s.fix[i] & (1u << c)) continue;
        const T v = s.v[c][i], a = s.f[c][i] * s.inv_mass[i] + s.gravity[c];
        const T sgn = v > T(0) ? T(1) : (v < T(0) ? T(-1) : T(0));
        const T damp = a_d * std::abs(a) * sgn, nv = v + h * (a - damp);
        acc[0] += double(s.mass[i]) * double(h) * double(damp) * 0.5 * (double(v) + double(nv));
      }
    });
    return d[0];
  }

private:
  template <class T>
  void kick(NodeState<T>& s, T h) const {
    const T a_d = T(alpha);
    VelocityVerlet::kick_with(s, h, [a_d](T a, T v) {
      const T sgn = v > T(0) ? T(1) : (v < T(0) ? T(-1) : T(0));
      return a - a_d * std::abs(a) * sgn;
    });
  }
};

static_assert(Integrator<LocalDampingVerlet, NodeState<double>>);
static_assert(Integrator<LocalDampingVerlet, NodeState<float>>);

}  // namespace pdem
