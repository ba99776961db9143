// The snippets of docs/extending.md, compiled and run: a user's bond law
// (linear elastic, never breaks), a user's integrator (semi-implicit
// Euler) and a user's shape (a ring), each outside the library, in a small
// scene. Oracles: the ring's node volume against its analytic volume, and a
// free-vibrating bar whose energy stays bounded (no blow-up, no damping).
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

// [bond-law]
/// Linear elastic bonds that never break: f = c s [N/m^6].
template <class T>
struct LinearElastic {
  using scalar_type = T;
  using history_type = std::uint32_t;  // unused: no failure
  T c;          ///< micromodulus [N/m^6]
  double delta; ///< horizon [m]

  static constexpr history_type intact_history() noexcept { return 0; }
  static constexpr history_type broken_history() noexcept { return 1; }
  static constexpr bool is_broken(history_type h) noexcept { return h != 0; }
  T update(T s, history_type& h) const noexcept { return force(s, h); }
  T force(T s, history_type h) const noexcept { return h ? T(0) : c * s; }
  T energy(T s, history_type h) const noexcept { return h ? T(0) : T(0.5) * c * s * s; }
  T max_stiffness() const noexcept { return c; }
  double horizon() const noexcept { return delta; }
};
static_assert(pdem::BondLaw<LinearElastic<double>>);
// [bond-law]

// [integrator]
/// Semi-implicit (symplectic) Euler: v += dt a, then u += dt v.
struct SemiImplicitEuler {
  static constexpr const char* name = "semi-implicit-euler";
  template <class T>
  void before_force(pdem::NodeState<T>& s, T dt) const {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < s.size(); ++i) s.u[c][i] += dt * s.v[c][i];
  }
  template <class T>
  void after_force(pdem::NodeState<T>& s, T dt) const {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < s.size(); ++i) {
        const bool fixed = s.fix[i] & (1u << c);
        s.v[c][i] = fixed ? s.v_fix[c][i] : s.v[c][i] + dt * (s.f[c][i] * s.inv_mass[i] + s.gravity[c]);
      }
  }
};
static_assert(pdem::Integrator<SemiImplicitEuler, pdem::NodeState<double>>);
// [integrator]

// [shape]
/// A ring (hollow cylinder) about the z axis: any type with contains(),
/// bounds() and anchor() is a pdem::Shape.
struct Ring {
  pdem::Vec3d centre;
  double r_in, r_out, height;
  bool contains(const pdem::Vec3d& p) const {
    const double r = std::hypot(p.x() - centre.x(), p.y() - centre.y());
    return r >= r_in && r <= r_out && std::abs(p.z() - centre.z()) <= height / 2;
  }
  pdem::Aabb bounds() const {
    const pdem::Vec3d e(r_out, r_out, height / 2);
    return {centre - e, centre + e};
  }
  pdem::Vec3d anchor() const { return centre; }
};
static_assert(pdem::Shape<Ring>);
// [shape]

TEST_CASE("extending: a user's ring holds its analytic volume within 5 % on a lattice centred by lattice_centred") {
  const double h = 0.002;
  const Ring ring{{0, 0, 0}, 0.01, 0.02, 0.01};
  pdem::Scene scene(h);
  scene.add_body(pdem::lattice_centred(ring, h), pdem::Material{}, "ring");
  const double v = std::numbers::pi * (0.02 * 0.02 - 0.01 * 0.01) * 0.01;
  CHECK(double(scene.num_nodes()) * h * h * h == doctest::Approx(v).epsilon(0.05));
}

TEST_CASE("extending: a bar with the user's law and integrator vibrates freely with bounded energy") {
  const double h = 0.005;
  pdem::Scene scene(h);
  scene.add_body(pdem::Box({0, 0, 0}, {0.1, 0.02, 0.02}), pdem::Material{}, "bar");
  const pdem::Horizon hz(h, 3.0);
  const LinearElastic<double> law{pdem::micromodulus(4.5e6, hz, pdem::Calibration::lattice), hz.delta()};
  pdem::Solver<LinearElastic<double>, pdem::NoContact, pdem::CellListSearch, SemiImplicitEuler> s(scene, law);
  s.set_displacement([](const pdem::Vec3d& X) { return pdem::Vec3d(1e-4 * (X.x() - 0.05), 0, 0); });
  const double e0 = s.diagnostics().elastic;
  REQUIRE(e0 > 0);
  double e_max = 0;
  for (int k = 0; k < 20; ++k) {
    s.run(50);
    const auto d = s.diagnostics();
    e_max = std::max(e_max, d.elastic + d.kinetic);
  }
  CHECK(std::isfinite(e_max));
  CHECK(e_max < 1.25 * e0);  // first order: an O(dt) energy error, bounded (symplectic), no drift
  CHECK(s.diagnostics().broken_bonds == 0);
}
