#pragma once
/// Velocity Verlet (kick-drift-kick) with prescribed-velocity dofs.

#include <pdem/concepts.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/integrate/node_state.hpp>
#include <pdem/integrate/rotation.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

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
    // Through the arrays' pointers: a store through a vector reference
    // could change the other vectors' data pointers, as far as the
    // compiler knows, which keeps it from vectorising the loop.
    T *ox = r.omega.x.data(), *oy = r.omega.y.data(), *oz = r.omega.z.data();
    const T *tx = r.torque.x.data(), *ty = r.torque.y.data(), *tz = r.torque.z.data();
    const T *m = r.mass.data(), *r2 = r.radius2.data();
    r.for_each_free([=](std::size_t i) {
      const T c = h / FreeRotations<T>::sphere_inertia(m[i], r2[i]);
      ox[i] += c * tx[i];
      oy[i] += c * ty[i];
      oz[i] += c * tz[i];
    });
  }

  /// v += h (f/m + g); prescribed dofs are set to their velocity.
  template <class T>
  static void kick(NodeState<T>& s, T h) {
    kick_with(s, h, [](T a, T) { return a; });
  }

  /// v += h accel(a, v) per dof, with a = f/m + g and v the velocity before
  /// the kick (a damped kick: LocalDampingVerlet); prescribed dofs are set
  /// to their velocity. The nodes of NodeState::spans only, when set.
  template <class T, class Accel>
  static void kick_with(NodeState<T>& s, T h, Accel&& accel) {
    const T gx = s.gravity[0], gy = s.gravity[1], gz = s.gravity[2];
    // The three components in one pass (inv_mass read once), then the
    // prescribed dofs overwritten: the same bits as a select per dof, in
    // about two thirds of the memory traffic.
    for_nodes(s, [&](std::size_t b, std::size_t e) {
      T* __restrict vx = s.v.x.data();
      T* __restrict vy = s.v.y.data();
      T* __restrict vz = s.v.z.data();
      const T* __restrict fx = s.f.x.data();
      const T* __restrict fy = s.f.y.data();
      const T* __restrict fz = s.f.z.data();
      const T* __restrict im = s.inv_mass.data();
#pragma omp simd
      for (std::size_t i = b; i < e; ++i) {
        const T m = im[i];
        vx[i] = vx[i] + h * accel(fx[i] * m + gx, vx[i]);
        vy[i] = vy[i] + h * accel(fy[i] * m + gy, vy[i]);
        vz[i] = vz[i] + h * accel(fz[i] * m + gz, vz[i]);
      }
      prescribe(s, b, e);
    });
  }

  /// u += dt v (the nodes of NodeState::spans only, when set).
  template <class T>
  static void drift(NodeState<T>& s, T dt) {
    for_nodes(s, [&](std::size_t b, std::size_t e) {
      T* __restrict ux = s.u.x.data();
      T* __restrict uy = s.u.y.data();
      T* __restrict uz = s.u.z.data();
      const T* __restrict vx = s.v.x.data();
      const T* __restrict vy = s.v.y.data();
      const T* __restrict vz = s.v.z.data();
#pragma omp simd
      for (std::size_t i = b; i < e; ++i) {
        ux[i] += dt * vx[i];
        uy[i] += dt * vy[i];
        uz[i] += dt * vz[i];
      }
    });
  }

  /// f(b, e) over the integrated nodes [b, e), in parallel: blocks of
  /// every node, or NodeState::spans. Each node is its own item, so the
  /// results do not depend on the blocks or the thread count.
  template <class T, class F>
  static void for_nodes(const NodeState<T>& s, F&& f) {
    if (s.spans.empty()) {
      constexpr std::size_t B = 4096;
      const std::size_t n = s.size(), nb = (n + B - 1) / B;
#pragma omp parallel for if (n > detail::omp_min_items) schedule(static)
      for (std::size_t k = 0; k < nb; ++k) f(k * B, std::min(n, (k + 1) * B));
      return;
    }
    const std::size_t m = s.spans.size() / 2;
    const std::size_t items = s.integrated();
#pragma omp parallel for if (items > detail::omp_min_items) schedule(static)
    for (std::size_t k = 0; k < m; ++k) f(std::size_t(s.spans[2 * k]), std::size_t(s.spans[2 * k + 1]));
  }

private:
  // The prescribed dofs of [b, e) take their velocity; the flags are
  // scanned 8 at a time (most nodes are free).
  template <class T>
  static void prescribe(NodeState<T>& s, std::size_t b, std::size_t e) {
    const std::uint8_t* fix = s.fix.data();
    std::size_t i = b;
    auto one = [&](std::size_t q) {
      const unsigned bits = fix[q];
      if (bits & dof_x) s.v.x[q] = s.v_fix.x[q];
      if (bits & dof_y) s.v.y[q] = s.v_fix.y[q];
      if (bits & dof_z) s.v.z[q] = s.v_fix.z[q];
    };
    for (; i + 8 <= e; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, fix + i, 8);
      if (w == 0) continue;
      for (std::size_t q = i; q < i + 8; ++q) one(q);
    }
    for (; i < e; ++i) one(i);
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
