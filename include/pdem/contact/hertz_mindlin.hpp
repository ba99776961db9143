#pragma once
/// Hertz-Mindlin contact with restitution damping and Coulomb friction
/// (docs/model.md 3): the pointwise contact law of one pair of node spheres, or
/// of a node sphere and a rigid wall.

#include <pdem/concepts.hpp>
#include <pdem/contact/contact_terms.hpp>
#include <pdem/detail/inline.hpp>
#include <pdem/errors.hpp>
#include <pdem/scene/material.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

namespace pdem {
namespace detail {

/// Restitution coefficient of a damped Hertz impact whose normal force
/// `Fn = K dn^(3/2) + gamma sqrt(Sn m) d(dn)/dt` (Sn = 3/2 K dn^(1/2)) is
/// clipped at zero, for the damping factor gamma [-]. By dimensional
/// analysis it does not depend on K, m or the impact speed, so it is one
/// scaled ODE, x'' = -max(0, x^(3/2) + gamma sqrt(3/2) x^(1/4) x'),
/// x(0) = 0, x'(0) = 1, integrated by RK4 until the pair separates (once the
/// clipped force is zero in the restitution phase it stays zero: free flight).
inline double hertz_restitution(double gamma) {
  const double c = gamma * std::sqrt(1.5), dt = 2e-4;
  auto acc = [c](double x, double v) {
    if (x <= 0.0) return 0.0;
    return -std::max(0.0, x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v);
  };
  double x = 0.0, v = 1.0;
  for (int k = 0; k < 10000000; ++k) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * dt * k1v, k2v = acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v);
    const double k3x = v + 0.5 * dt * k2v, k3v = acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v);
    const double k4x = v + dt * k3v, k4v = acc(x + dt * k3x, v + dt * k3v);
    x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (v < 0.0 && (x <= 0.0 || acc(x, v) >= 0.0)) return -v;
  }
  return 0.0;  // over-damped: the pair never separates
}

/// The damping factor gamma >= 0 for which hertz_restitution(gamma) = e, by
/// the Illinois (regula falsi) method; memoised, since every solver asks
/// for the same few values. e = 1 gives 0.
inline double hertz_damping_for_restitution(double e) {
  require(std::isfinite(e) && e > 0.0 && e <= 1.0, "restitution", e, "must lie in (0, 1]");
  if (e == 1.0) return 0.0;
  static std::mutex mtx;
  static std::map<double, double> memo;
  {
    const std::lock_guard<std::mutex> lock(mtx);
    if (auto it = memo.find(e); it != memo.end()) return it->second;
  }
  // Start from the unclipped closed form, which under-damps the clipped law.
  const double l = std::log(e);
  double a = 0.0, fa = 1.0 - e;
  double b = 2.0 * std::sqrt(5.0 / 6.0) * -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
  double fb = hertz_restitution(b) - e;
  while (fb > 0.0 && b < 1e4) {
    a = b;
    fa = fb;
    b *= 2.0;
    fb = hertz_restitution(b) - e;
  }
  int side = 0;
  double g = b;
  for (int it = 0; it < 100 && std::abs(b - a) > 1e-12 * b; ++it) {
    g = (a * fb - b * fa) / (fb - fa);
    const double fg = hertz_restitution(g) - e;
    if (std::abs(fg) < 1e-12) break;
    if ((fg > 0.0) == (fa > 0.0)) {
      a = g;
      fa = fg;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = g;
      fb = fg;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  const std::lock_guard<std::mutex> lock(mtx);
  memo[e] = g;
  return g;
}

}  // namespace detail

/// Hertz normal force, Mindlin tangential force with Coulomb's limit, and
/// viscous damping calibrated from the coefficient of restitution, in the
/// form of LIGGGHTS `hertz/history` (normal) and LAMMPS `gran mindlin`
/// (incremental tangential force):
///
/// - normal (Hertz 1882; damping after Tsuji et al. 1992 as in LIGGGHTS):
///   `Fn = max(0, 4/3 E* sqrt(R* dn) dn - gamma sqrt(Sn m*) v_n)`,
///   `Sn = 2 E* sqrt(R* dn)`, `gamma = -2 sqrt(5/6) beta` (see below for
///   beta; e = 1: no damping);
/// - tangential (Mindlin 1949, incremental form): the contact keeps its
///   tangential spring force `ft`; each step it is rotated into the current
///   tangent plane keeping its magnitude, `ft -= St v_t dt` with
///   `St = 8 G* sqrt(R* dn)`, the total `Ft = ft - gamma sqrt(St m*) v_t` is
///   capped at `mu |Fn|` and, when it slides, the spring is reset to the
///   capped force (sliding dissipates, the damping is then dropped).
///
/// `v_n = v_rel . n` is positive when the pair separates; `n` is the unit
/// normal pointing towards the node the force acts on.
///
/// Where this differs from LIGGGHTS and from the closed-form damping of
/// docs/model.md 3 (Departure 5 there): the normal force is
/// clipped at zero. Unclipped, the damping makes it attractive at the end
/// of every damped contact; with beta = ln e / sqrt(ln^2 e + pi^2) the
/// rebound speed is then exactly e v, but the attractive tail carries 10 %
/// (e = 0.2), 3.4 % (e = 0.5), 0.45 % (e = 0.8) of the normal impulse, and
/// Coulomb friction mu |Fn| on it gives 21 %, 6.7 %, 0.9 % more tangential
/// impulse than mu J_n (an oblique impact then misses rigid-body impulse
/// theory by 6.7 % at e = 0.5; measured). Clipped, the same beta would give
/// e = 0.325, 0.550, 0.808; so beta is instead calibrated for the clipped
/// law (detail::hertz_damping_for_restitution: the restitution of the
/// damped Hertz impact is independent of speed, stiffness and mass, one
/// scaled ODE solved once per value of e). The rebound speed is e v and
/// J_t = mu J_n in gross sliding, both to < 1e-4.
///
/// Pair constants, from the two bodies' Material (docs/model.md 3):
/// `1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j`,
/// `1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j`; a rigid wall
/// contributes nothing to either sum. The pair's restitution and friction
/// are the smaller of the two bodies' (the softer, smoother body governs);
/// a wall uses the node's restitution and the wall's own friction.
template <class T>
struct HertzMindlin {
  using scalar_type = T;
  using vec_type = Eigen::Matrix<T, 3, 1>;
  static constexpr bool enabled = true;
  static constexpr const char* name = "hertz-mindlin";

  /// Constants of one kind of contact (a pair of materials, or a material
  /// and a wall).
  struct Pair {
    T Estar = T(0);  ///< effective Young's modulus E* [Pa]
    T Gstar = T(0);  ///< effective shear modulus G* [Pa]
    T gamma = T(0);  ///< damping factor -2 sqrt(5/6) beta >= 0 [-]
    T mu = T(0);     ///< Coulomb friction coefficient [-]
    /// sqrt(St / Sn) = sqrt(4 G* / E*) [-]: the tangential damping
    /// sqrt(St m*) is this times the normal one, one square root less per pair.
    T rt = T(0);
  };
  using pair_type = Pair;

  /// The closed form beta = ln e / sqrt(ln^2 e + pi^2) (<= 0) of the
  /// unclipped law (LIGGGHTS, LAMMPS `coeff_restitution`), for a restitution
  /// e in (0, 1]; for comparison only.
  static double beta(double e) {
    detail::require(std::isfinite(e) && e > 0.0 && e <= 1.0, "restitution", e, "must lie in (0, 1]");
    if (e == 1.0) return 0.0;  // ln 1 = 0: elastic, no damping
    const double l = std::log(e);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
  }

  /// beta of the clipped law for restitution e: -gamma / (2 sqrt(5/6)).
  static double calibrated_beta(double e) {
    return -detail::hertz_damping_for_restitution(e) / (2.0 * std::sqrt(5.0 / 6.0));
  }

  /// Constants of a contact between a node of material `a` and one of `b`.
  static Pair pair(const Material& a, const Material& b) {
    a.validate();
    b.validate();
    Pair p;
    p.Estar = T(1.0 / ((1.0 - a.nu * a.nu) / a.E + (1.0 - b.nu * b.nu) / b.E));
    p.Gstar = T(1.0 / (2.0 * (2.0 - a.nu) * (1.0 + a.nu) / a.E + 2.0 * (2.0 - b.nu) * (1.0 + b.nu) / b.E));
    p.gamma = T(detail::hertz_damping_for_restitution(std::min(a.restitution, b.restitution)));
    p.mu = T(std::min(a.friction, b.friction));
    p.rt = T(std::sqrt(4.0 * double(p.Gstar) / double(p.Estar)));
    return p;
  }

  /// Constants of a contact between a node of material `a` and a rigid wall
  /// of Coulomb coefficient `friction`.
  static Pair wall(const Material& a, double friction) {
    a.validate();
    detail::require(std::isfinite(friction) && friction >= 0.0, "Wall.friction", friction, "must be >= 0");
    Pair p;
    p.Estar = T(a.E / (1.0 - a.nu * a.nu));
    p.Gstar = T(a.E / (2.0 * (2.0 - a.nu) * (1.0 + a.nu)));
    p.gamma = T(detail::hertz_damping_for_restitution(a.restitution));
    p.mu = T(friction);
    p.rt = T(std::sqrt(4.0 * double(p.Gstar) / double(p.Estar)));
    return p;
  }

  /// Contact force [N] on the node the normal points to.
  /// @param p     pair constants
  /// @param Rs    effective radius R* [m]
  /// @param ms    effective mass m* [kg]
  /// @param dn    overlap > 0 [m]
  /// @param n     unit normal, towards the node the force acts on
  /// @param vrel  velocity of that node's contact point relative to the other's [m/s]
  /// @param dt    time step [s]: the tangential displacement increment is v_t dt
  /// @param ft    in/out: the contact's tangential spring force [N]
  PDEM_ALWAYS_INLINE vec_type force(const Pair& p, T Rs, T ms, T dn, const vec_type& n, const vec_type& vrel, T dt,
                                    vec_type& ft) const noexcept {
    T fx = ft.x(), fy = ft.y(), fz = ft.z(), Fx, Fy, Fz;
    force_xyz(p, Rs, ms, dn, n.x(), n.y(), n.z(), vrel.x(), vrel.y(), vrel.z(), dt, fx, fy, fz, Fx, Fy, Fz);
    ft = vec_type(fx, fy, fz);
    return vec_type(Fx, Fy, Fz);
  }

  /// force() on components, for loops over many pairs that vectorise (no
  /// Eigen packet code, no branch): unit normal (nx, ny, nz), relative
  /// velocity (vx, vy, vz) [m/s], spring force (fx, fy, fz) [N] in/out, the
  /// contact force (Fx, Fy, Fz) [N] out.
  PDEM_ALWAYS_INLINE static void force_xyz(const Pair& p, T Rs, T ms, T dn, T nx, T ny, T nz, T vx, T vy, T vz,
                                           T dt, T& fx, T& fy, T& fz, T& Fx, T& Fy, T& Fz) noexcept {
    const T a = std::sqrt(Rs * dn);  // contact radius [m]
    const T Sn = T(2) * p.Estar * a;
    const T vn = vx * nx + vy * ny + vz * nz;
    // Damping coefficients gamma sqrt(S m*): sqrt(St m*) = rt sqrt(Sn m*).
    const T cn = p.gamma * std::sqrt(Sn * ms), ct = cn * p.rt;
    // No cohesion: the damped force is clipped at zero (see the class comment).
    const T Fn = std::max(T(0), T(4) / T(3) * p.Estar * a * dn - cn * vn);
    const T vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
    // Incremental Mindlin force: rotate the kept force into the current
    // tangent plane, keeping its magnitude (a zero force stays zero), then
    // add the increment.
    const T f2 = fx * fx + fy * fy + fz * fz;
    const T fdn = fx * nx + fy * ny + fz * nz;
    T gx = fx - fdn * nx, gy = fy - fdn * ny, gz = fz - fdn * nz;
    const T g2 = gx * gx + gy * gy + gz * gz;
    const T rot = g2 > T(0) ? std::sqrt(f2 / g2) : T(0);
    const T St = T(8) * p.Gstar * a, sdt = St * dt;
    gx = gx * rot - sdt * vtx;
    gy = gy * rot - sdt * vty;
    gz = gz * rot - sdt * vtz;
    T Tx = gx - ct * vtx, Ty = gy - ct * vty, Tz = gz - ct * vtz;
    const T lim = p.mu * Fn;
    const T F2 = Tx * Tx + Ty * Ty + Tz * Tz;
    // Gross sliding: the total is capped at Coulomb's limit and the spring
    // sits there (a factor of 1 otherwise changes no bit).
    const bool slide = F2 > lim * lim;
    const T cap = slide ? lim / std::sqrt(F2) : T(1);
    Tx *= cap;
    Ty *= cap;
    Tz *= cap;
    fx = slide ? Tx : gx;
    fy = slide ? Ty : gy;
    fz = slide ? Tz : gz;
    Fx = Fn * nx + Tx;
    Fy = Fn * ny + Ty;
    Fz = Fn * nz + Tz;
  }

  /// Stored energies and dissipated powers of one contact, for the energy
  /// account: Hertz 2/5 Fe dn, Mindlin |ft|^2 / (2 St), and the dashpots'
  /// and Coulomb's powers (pdem::hertz_mindlin_terms).
  ContactTerms energy_terms(const Pair& p, T Rs, T dn, const vec_type& n, const vec_type& vrel, const vec_type& F,
                            const vec_type& ft) const {
    return hertz_mindlin_terms<T>(p, Rs, dn, n, vrel, F, ft);
  }

  /// Tangent normal stiffness Sn = 2 E* sqrt(R* dn) [N/m].
  static double normal_stiffness(const Pair& p, double Rs, double dn) {
    return 2.0 * double(p.Estar) * std::sqrt(Rs * dn);
  }
  /// Tangential stiffness St = 8 G* sqrt(R* dn) [N/m].
  static double tangential_stiffness(const Pair& p, double Rs, double dn) {
    return 8.0 * double(p.Gstar) * std::sqrt(Rs * dn);
  }

  /// Damping ratio of the contact oscillator, zeta = gamma / 2 [-]
  /// (c = gamma sqrt(S m*) against the critical 2 sqrt(S m*)).
  /// It does not depend on the effective mass [kg], which the concept passes.
  static double damping_ratio(const Pair& p, double /*ms*/) { return 0.5 * double(p.gamma); }

  /// Rayleigh time of a sphere of radius R [m] of material `m`:
  /// pi R sqrt(rho / G) / (0.1631 nu + 0.8766) [s] (Li, Xu & Thornton 2005),
  /// the usual DEM step limit for the surface waves of a contact.
  static double rayleigh_dt(const Material& m, double R) {
    const double G = m.E / (2.0 * (1.0 + m.nu));
    return std::numbers::pi * R * std::sqrt(m.rho / G) / (0.1631 * m.nu + 0.8766);
  }
};

static_assert(ContactLaw<HertzMindlin<double>>);
static_assert(ContactLaw<HertzMindlin<float>>);

}  // namespace pdem
