#pragma once
/// Velocity Verlet (kick-drift-kick) with prescribed-velocity dofs.

#include <pdem/concepts.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/integrate/node_state.hpp>
#include <pdem/integrate/rotation.hpp>

#include <cstddef>
#include <cstdint>

namespace pdem {

/// Velocity Verlet, second order and symplectic (Swope et al. 1982):
/// v += dt/2 a; u += dt v; (forces); v += dt/2 a, with a = f/m + g.
/// Prescribed dofs take their prescribed velocity instead of the kick.
/// Free nodes rotate with the same kick-drift-kick (the rotation hooks):
/// omega += dt/2 tau / I before the drift and after the forces.
struct VelocityVerlet {
  static constexpr const char* name = "velocity-verlet";

  template <class T>
  void before_force(NodeState<T>& s, T dt) const {
    kick(s, T(0.5) * dt);
    drift(s, dt);
  }

  template <class T>
  void after_force(NodeState<T>& s, T dt) const {
    kick(s, T(0.5) * dt);
  }

  /// Rotation hooks (concepts.hpp): half kicks of the free nodes' angular
  /// velocities, around the drift.
  template <class T>
  void before_force_rotation(FreeRotations<T>& r, T dt) const {
    kick_rotation(r, T(0.5) * dt);
  }
  template <class T>
  void after_force_rotation(FreeRotations<T>& r, T dt) const {
    kick_rotation(r, T(0.5) * dt);
  }

  /// omega += h tau / I for every free node.
  template <class T>
  static void kick_rotation(FreeRotations<T>& r, T h) {
    r.for_each_free([&r, h](std::size_t i) {
      const T c = h / r.inertia(i);
      r.omega.x[i] += c * r.torque.x[i];
      r.omega.y[i] += c * r.torque.y[i];
      r.omega.z[i] += c * r.torque.z[i];
    });
  }

  /// v += h (f/m + g); prescribed dofs are set to their velocity.
  template <class T>
  static void kick(NodeState<T>& s, T h) {
    kick_with(s, h, [](T a, T) { return a; });
  }

  /// v += h accel(a, v) per dof, with a = f/m + g and v the velocity before
  /// the kick (a damped kick: LocalDampingVerlet); prescribed dofs are set
  /// to their velocity.
  template <class T, class Accel>
  static void kick_with(NodeState<T>& s, T h, Accel&& accel) {
    const std::size_t n = s.size();
    for (int c = 0; c < 3; ++c) {
      T* __restrict v = s.v[c].data();
      const T* __restrict f = s.f[c].data();
      const T* __restrict im = s.inv_mass.data();
      const T* __restrict vf = s.v_fix[c].data();
      const std::uint8_t* __restrict fix = s.fix.data();
      const T g = s.gravity[c];
      const std::uint8_t bit = std::uint8_t(1u << c);
#pragma omp parallel for simd if (n > detail::omp_min_items) schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        const T nv = v[i] + h * accel(f[i] * im[i] + g, v[i]);
        v[i] = (fix[i] & bit) ? vf[i] : nv;
      }
    }
  }

  /// u += dt v.
  template <class T>
  static void drift(NodeState<T>& s, T dt) {
    const std::size_t n = s.size();
    T* __restrict ux = s.u.x.data();
    T* __restrict uy = s.u.y.data();
    T* __restrict uz = s.u.z.data();
    const T* __restrict vx = s.v.x.data();
    const T* __restrict vy = s.v.y.data();
    const T* __restrict vz = s.v.z.data();
#pragma omp parallel for simd if (n > detail::omp_min_items) schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      ux[i] += dt * vx[i];
      uy[i] += dt * vy[i];
      uz[i] += dt * vz[i];
    }
  }
};

namespace detail {

/// The integrator's rotation hooks, or Velocity Verlet's half kicks for an
/// integrator without them.
template <class I, class T>
void rotate_before_force(I& integ, FreeRotations<T>& r, T dt) {
  if constexpr (requires { integ.before_force_rotation(r, dt); }) integ.before_force_rotation(r, dt);
  else VelocityVerlet::kick_rotation(r, T(0.5) * dt);
}
template <class I, class T>
void rotate_after_force(I& integ, FreeRotations<T>& r, T dt) {
  if constexpr (requires { integ.after_force_rotation(r, dt); }) integ.after_force_rotation(r, dt);
  else VelocityVerlet::kick_rotation(r, T(0.5) * dt);
}

}  // namespace detail

static_assert(Integrator<VelocityVerlet, NodeState<double>>);
static_assert(Integrator<VelocityVerlet, NodeState<float>>);

}  // namespace pdem
