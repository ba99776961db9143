#pragma once
/// Velocity Verlet with Cundall's local (non-viscous) damping, the usual
/// quasi-static accelerator of DEM codes (PFC, YADE's NewtonIntegrator
/// `damping`): an integrator policy for pdem::Solver (the paper drivers'
/// `--damping` option; its cost and effect are measured in docs/tradeoffs.md).

#include <pdem/concepts.hpp>
#include <pdem/errors.hpp>
#include <pdem/integrate/node_state.hpp>

#include <cmath>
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
    const std::size_t n = s.size();
    for (int c = 0; c < 3; ++c) {
      T* __restrict u = s.u[c].data();
      const T* __restrict v = s.v[c].data();
#pragma omp parallel for simd schedule(static)
      for (std::size_t i = 0; i < n; ++i) u[i] += dt * v[i];
    }
  }

  template <class T>
  void after_force(NodeState<T>& s, T dt) const {
    kick(s, T(0.5) * dt);
  }

private:
  template <class T>
  void kick(NodeState<T>& s, T h) const {
    const std::size_t n = s.size();
    const T a_d = T(alpha);
    for (int c = 0; c < 3; ++c) {
      T* __restrict v = s.v[c].data();
      const T* __restrict f = s.f[c].data();
      const T* __restrict im = s.inv_mass.data();
      const T* __restrict vf = s.v_fix[c].data();
      const std::uint8_t* __restrict fix = s.fix.data();
      const T g = s.gravity[c];
      const std::uint8_t bit = std::uint8_t(1u << c);
#pragma omp parallel for simd schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        const T a = f[i] * im[i] + g;
        const T sgn = v[i] > T(0) ? T(1) : (v[i] < T(0) ? T(-1) : T(0));
        const T nv = v[i] + h * (a - a_d * std::abs(a) * sgn);
        v[i] = (fix[i] & bit) ? vf[i] : nv;
      }
    }
  }
};

static_assert(Integrator<LocalDampingVerlet, NodeState<double>>);
static_assert(Integrator<LocalDampingVerlet, NodeState<float>>);

}  // namespace pdem
