// The snippets of docs/extending.md, compiled and run: a user's bond law
// (linear elastic, never breaks), a user's integrator (semi-implicit
// Euler) and a user's shape (a ring), each outside the library, in a small
// scene. Oracles: the ring's node volume against its analytic volume, and a
// free-vibrating bar whose energy stays bounded (no blow-up, no damping).
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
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

// [contact-law]
/// A linear spring-dashpot contact law with constants of its own (not the
/// materials'): Fn = kn dn - cn v_n along the normal, frictionless.
template <class T>
struct SpringDashpot {
  using scalar_type = T;
  using vec_type = Eigen::Matrix<T, 3, 1>;
  static constexpr bool enabled = true;
  struct Pair {
    T kn, cn;  ///< stiffness [N/m], dashpot [N s/m]
  };
  using pair_type = Pair;
  T kn = T(1e3), cn = T(0);

  Pair pair(const pdem::Material&, const pdem::Material&) const { return {kn, cn}; }
  Pair wall(const pdem::Material&, double) const { return {kn, cn}; }
  vec_type force(const Pair& p, T, T, T dn, const vec_type& n, const vec_type& vrel, T, vec_type&) const {
    return (p.kn * dn - p.cn * vrel.dot(n)) * n;
  }
  double normal_stiffness(const Pair& p, double, double) const { return double(p.kn); }
  double tangential_stiffness(const Pair&, double, double) const { return 0.0; }
  double damping_ratio(const Pair& p, double ms) const { return double(p.cn) / (2 * std::sqrt(double(p.kn) * ms)); }
  double rayleigh_dt(const pdem::Material&, double) const { return std::numeric_limits<double>::infinity(); }
};
static_assert(pdem::ContactLaw<SpringDashpot<double>>);
// [contact-law]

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

TEST_CASE("extending: two spheres with the user's spring-dashpot exchange their velocities in pi sqrt(m* / kn)") {
// [contact-solver]
  const double h = 1e-3;
  pdem::Scene scene(h);
  scene.add_sphere({0, 0, 0}, 0.5e-3, pdem::Material{}, "left");   // DEM spheres: radius 0.5 mm
  scene.add_sphere({1.2e-3, 0, 0}, 0.5e-3, pdem::Material{}, "right");
  const SpringDashpot<double> contact{.kn = 1e3, .cn = 0};
  pdem::Solver<pdem::Pmb<double>, SpringDashpot<double>> s(
      scene, pdem::Pmb<double>::from_material(4.5e6, 1.0, pdem::Horizon(h)), contact);
// [contact-solver]
  const double v = 0.05, m = s.state().mass[0], ms = 0.5 * m;
  s.set_time_step(0.05 * s.stable_dt());
  s.state().v.set(0, {v, 0, 0});
  s.state().v.set(1, {-v, 0, 0});
  double t_on = -1, t_off = -1;
  while (t_off < 0 && s.step_count() < 100000) {
    s.step();
    if (s.num_contacts() > 0 && t_on < 0) t_on = s.time();
    if (s.num_contacts() == 0 && t_on >= 0) t_off = s.time();
  }
  CHECK(m == doctest::Approx(1900.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.5e-3, 3)));
  CHECK(s.state().v.x[0] == doctest::Approx(-v).epsilon(1e-3));  // equal masses, elastic: exchanged
  CHECK(s.state().v.x[1] == doctest::Approx(v).epsilon(1e-3));
  CHECK(t_off - t_on == doctest::Approx(std::numbers::pi * std::sqrt(ms / 1e3)).epsilon(0.03));
}
