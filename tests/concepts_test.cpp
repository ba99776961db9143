// The policy contracts (include/pdem/concepts.hpp) from a user's side:
// policies written here, outside the library, against the concepts alone,
// run in a small scene; and types that are not policies are refused.
// Expectations come from mechanics (a law that is the PMB law without its
// failure gives PMB's unbroken trajectory; symplectic Euler keeps the energy
// of an oscillator bounded, first order in dt), not from the code under test.
#include "thread_count.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <tuple>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace user {

/// A linear-elastic bond law without failure: f = c s, no history.
template <class T>
struct LinearElastic {
  using scalar_type = T;
  using history_type = std::uint8_t;  // unused: a bond never breaks (0 = intact)
  T c = T(0);                         ///< micromodulus [N/m^6]
  double delta = 0.0;                 ///< horizon it was calibrated for [m]

  T update(T s, history_type&) const noexcept { return c * s; }
  T force(T s, history_type) const noexcept { return c * s; }
  T energy(T s, history_type) const noexcept { return T(0.5) * c * s * s; }
  static constexpr history_type intact_history() noexcept { return 0; }
  static constexpr history_type broken_history() noexcept { return 1; }
  static constexpr bool is_broken(history_type h) noexcept { return h != 0; }
  T max_stiffness() const noexcept { return c; }
  double horizon() const noexcept { return delta; }
};

/// Semi-implicit (symplectic) Euler: u += dt v, then v += dt a(u_new);
/// prescribed dofs keep their velocity.
struct SemiImplicitEuler {
  static constexpr const char* name = "semi-implicit-euler";
  template <class S, class T>
  void before_force(S& s, T dt) const {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < s.size(); ++i) s.u[c][i] += dt * s.v[c][i];
  }
  template <class S, class T>
  void after_force(S& s, T dt) const {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < s.size(); ++i)
        s.v[c][i] = (s.fix[i] & (1u << c)) ? s.v_fix[c][i] : s.v[c][i] + dt * (s.f[c][i] * s.inv_mass[i] + s.gravity[c]);
  }
};

/// A linear spring-dashpot contact law with Coulomb friction (Cundall &
/// Strack 1979) and constants of its own, not the materials':
/// Fn = kn dn - cn v_n (not clipped: the pair is an exact damped
/// oscillator while it touches), an incremental tangential spring kt with
/// its dashpot, capped at mu |Fn|. `by_group` gives a pair of
/// Material::group its own constants; walls take the wall's friction.
template <class T>
struct LinearSpringDashpot {
  using scalar_type = T;
  using vec_type = Eigen::Matrix<T, 3, 1>;
  static constexpr bool enabled = true;
  struct Pair {
    T kn = T(0), cn = T(0), kt = T(0), ct = T(0), mu = T(0);  // [N/m], [N s/m], [N/m], [N s/m], [-]
  };
  using pair_type = Pair;

  Pair base;                                    ///< every pair without its own entry
  std::map<std::pair<int, int>, Pair> by_group;  ///< (smaller group, larger group) -> constants

  Pair pair(const pdem::Material& a, const pdem::Material& b) const {
    const auto it = by_group.find({std::min(a.group, b.group), std::max(a.group, b.group)});
    return it == by_group.end() ? base : it->second;
  }
  Pair wall(const pdem::Material& a, double friction) const {
    Pair p = pair(a, a);
    p.mu = T(friction);
    return p;
  }
  vec_type force(const Pair& p, T, T, T dn, const vec_type& n, const vec_type& vrel, T dt, vec_type& ft) const {
    const T vn = vrel.dot(n);
    const T Fn = p.kn * dn - p.cn * vn;
    const vec_type vt = vrel - vn * n;
    ft -= ft.dot(n) * n;  // into the current tangent plane
    ft -= p.kt * dt * vt;
    vec_type Ft = ft - p.ct * vt;
    const T lim = p.mu * std::abs(Fn);
    if (Ft.norm() > lim) {
      Ft *= lim / Ft.norm();
      ft = Ft;
    }
    return Fn * n + Ft;
  }
  /// For the energy account: spring energies and the dashpots' powers.
  pdem::ContactTerms energy_terms(const Pair& p, T, T dn, const vec_type& n, const vec_type& vrel,
                                  const vec_type& F, const vec_type& ft) const {
    pdem::ContactTerms c;
    const double vn = double(vrel.dot(n)), Fn = double(F.dot(n)), kdn = double(p.kn) * double(dn);
    c.normal = 0.5 * kdn * double(dn);
    if (p.kt > T(0)) c.tangential = double(ft.squaredNorm()) / (2.0 * double(p.kt));
    c.p_normal = -(Fn - kdn) * vn;
    const vec_type vt = vrel - vrel.dot(n) * n, Ft = F - F.dot(n) * n;
    c.p_tangential_work = -double(Ft.dot(vt));
    if (double(Ft.norm()) >= double(p.mu) * std::abs(Fn) * (1.0 - 1e-5)) c.p_slide = -double(Ft.dot(vt));
    else c.p_tangential = -double((Ft - ft).dot(vt));
    return c;
  }
  double normal_stiffness(const Pair& p, double, double) const { return double(p.kn); }
  double tangential_stiffness(const Pair& p, double, double) const { return double(p.kt); }
  double damping_ratio(const Pair& p, double ms) const { return double(p.cn) / (2.0 * std::sqrt(double(p.kn) * ms)); }
  double rayleigh_dt(const pdem::Material&, double) const { return std::numeric_limits<double>::infinity(); }
  /// Its constants, for the checkpoint's model fingerprint (optional).
  std::vector<double> parameters() const {
    std::vector<double> v;
    auto add = [&v](const Pair& p) { v.insert(v.end(), {double(p.kn), double(p.cn), double(p.kt), double(p.ct), double(p.mu)}); };
    add(base);
    for (const auto& [groups, p] : by_group) {
      v.insert(v.end(), {double(groups.first), double(groups.second)});
      add(p);
    }
    return v;
  }
};

/// Velocity Verlet whose rotation hooks leave the free nodes unturned: a
/// user's own rotation update (here none at all).
struct NoSpinVerlet : pdem::VelocityVerlet {
  static constexpr const char* name = "velocity-verlet-no-spin";
  template <class T>
  void before_force_rotation(pdem::FreeRotations<T>&, T) const {}
  template <class T>
  void after_force_rotation(pdem::FreeRotations<T>&, T) const {}
};

}  // namespace user

static_assert(pdem::ContactLaw<user::LinearSpringDashpot<double>>);
static_assert(pdem::EnabledContactLaw<user::LinearSpringDashpot<float>>);
static_assert(pdem::Integrator<user::NoSpinVerlet, pdem::NodeState<double>>);
static_assert(pdem::BondLaw<user::LinearElastic<double>>);
static_assert(pdem::BondLaw<user::LinearElastic<float>>);
static_assert(pdem::Integrator<user::SemiImplicitEuler, pdem::NodeState<double>>);
// Not policies: the solver refuses them at the point of use.
static_assert(!pdem::BondLaw<int>);
static_assert(!pdem::BondLaw<pdem::HertzMindlin<double>>);
static_assert(!pdem::Integrator<int, pdem::NodeState<double>>);
static_assert(!pdem::Integrator<user::LinearElastic<double>, pdem::NodeState<double>>);
static_assert(!pdem::ContactLaw<int>);
static_assert(!pdem::ContactLaw<pdem::Pmb<double>>);
static_assert(!pdem::NeighborSearch<int>);
static_assert(pdem::ContactLaw<pdem::NoContact> && pdem::ContactLaw<pdem::HertzMindlin<double>>);

namespace {

using pdem::Vec3d;
constexpr double h = 1e-3, E = 4.5e6;

pdem::Scene bar() {
  pdem::Scene s(h);
  s.add_body(pdem::Box(Vec3d::Zero(), Vec3d(12 * h, 3 * h, 3 * h)), pdem::Material{}, "bar");
  return s;
}

// A standing wave along the bar.
template <class S>
void pluck(S& s) {
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    s.state().v.set(i, Vec3d(0.02 * std::cos(3.14159265358979 * s.state().X.x[i] / (12 * h)), 0, 0));
}

}  // namespace

TEST_CASE("a user's bond law: linear elastic without failure gives the PMB law's unbroken trajectory, bit for bit") {
  const pdem::test::ThreadCount one(1);
  const pdem::Horizon hz(h);
  const double c = pdem::micromodulus(E, hz, pdem::Calibration::lattice);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  pdem::Solver<user::LinearElastic<double>> mine(bar(), user::LinearElastic<double>{c, hz.delta()}, cfg);
  pdem::Solver<pdem::Pmb<double>> pmb(bar(), pdem::Pmb<double>(c, 1e9, hz.delta()), cfg);
  CHECK(mine.stable_dt() == pmb.stable_dt());  // from max_stiffness()
  mine.set_time_step(0.5 * mine.stable_dt());
  pmb.set_time_step(0.5 * pmb.stable_dt());
  pluck(mine);
  pluck(pmb);
  mine.run(500);
  pmb.run(500);
  bool same = true;
  for (std::size_t i = 0; i < mine.num_nodes(); ++i)
    same = same && mine.state().u.get(i) == pmb.state().u.get(i) && mine.state().v.get(i) == pmb.state().v.get(i);
  CHECK(same);
  CHECK(mine.elastic_energy() == doctest::Approx(pmb.elastic_energy()).epsilon(1e-14));
}

TEST_CASE("a user's integrator: semi-implicit Euler keeps an oscillating bar's energy bounded, its error first order "
          "in dt, where velocity Verlet's is second order") {
  const pdem::test::ThreadCount one(1);
  const pdem::Horizon hz(h);
  const double c = pdem::micromodulus(E, hz, pdem::Calibration::lattice);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  // Largest |E(t) - E(0)| / E(0) over two periods of the fundamental mode.
  auto drift = [&]<class Integ>(Integ integ, double frac) {
    pdem::Solver<pdem::Pmb<double>, pdem::NoContact, pdem::CellListSearch, Integ> s(
        bar(), pdem::Pmb<double>(c, 1e9, hz.delta()), cfg, {}, integ);
    s.set_time_step(frac * s.stable_dt());
    pluck(s);
    auto energy = [&] {
      double k = 0.0;
      for (std::size_t i = 0; i < s.num_nodes(); ++i) k += 0.5 * s.state().mass[i] * s.state().v.get(i).squaredNorm();
      return k + s.elastic_energy();
    };
    const double e0 = energy();
    // Fundamental period 2 L / c_wave, c_wave = sqrt(E / rho).
    const double period = 2 * 12 * h / std::sqrt(E / pdem::Material{}.rho);
    const long long steps = (long long)std::ceil(2 * period / s.dt());
    double worst = 0.0;
    for (long long k = 0; k < steps; ++k) {
      s.step();
      worst = std::max(worst, std::abs(energy() - e0) / e0);
    }
    return worst;
  };
  const double e1 = drift(user::SemiImplicitEuler{}, 0.4), e2 = drift(user::SemiImplicitEuler{}, 0.2);
  const double v1 = drift(pdem::VelocityVerlet{}, 0.4), v2 = drift(pdem::VelocityVerlet{}, 0.2);
  MESSAGE("max relative energy error: semi-implicit Euler " << e1 << " (dt) " << e2 << " (dt/2); velocity Verlet " << v1
                                                             << ", " << v2);
  CHECK(e1 < 0.5);                                      // bounded: no blow-up at 0.4 of the stable step
  CHECK(e1 / e2 == doctest::Approx(2.0).epsilon(0.3));  // first order
  CHECK(v1 / v2 == doctest::Approx(4.0).epsilon(0.3));  // second order
  CHECK(v1 < e1);
}

namespace {

// Two free spheres of group ga and gb on the x axis, 1.2 h apart, closing
// at relative speed 2 v, with a spring-dashpot law; returns the
// restitution (rebound over impact speed) and the contact duration [s].
std::pair<double, double> head_on(const user::LinearSpringDashpot<double>& law, int ga, int gb) {
  using S = pdem::Solver<pdem::Pmb<double>, user::LinearSpringDashpot<double>>;
  pdem::Material ma, mb;
  ma.group = ga;
  mb.group = gb;
  pdem::Scene scene(h);
  scene.add_sphere(Vec3d::Zero(), 0.5 * h, ma, "a");
  scene.add_sphere(Vec3d(1.2 * h, 0, 0), 0.5 * h, mb, "b");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  S s(scene, pdem::Pmb<double>::from_material(E, 1e9, pdem::Horizon(h)), law, cfg);
  CHECK(&s.contact_law() != &law);  // the solver keeps its own copy
  s.set_time_step(0.02 * s.stable_dt());
  const double v = 0.05;
  s.state().v.set(0, Vec3d(v, 0, 0));
  s.state().v.set(1, Vec3d(-v, 0, 0));
  double t_on = -1.0, t_off = -1.0;
  for (int k = 0; k < 200000 && t_off < 0.0; ++k) {
    s.step();
    const bool touching = s.num_contacts() > 0;
    if (touching && t_on < 0.0) t_on = s.time();
    if (!touching && t_on >= 0.0) t_off = s.time();
  }
  REQUIRE(t_off > 0.0);
  const double vr = s.state().v.get(1).x() - s.state().v.get(0).x();
  return {vr / (2 * v), t_off - t_on};
}

}  // namespace

TEST_CASE("a user's contact law: a linear spring-dashpot with its own kn, cn, mu rebounds with the damped "
          "oscillator's restitution, per pair of material groups") {
  const pdem::test::ThreadCount one(1);
  // Sphere mass rho 4/3 pi R^3, effective mass m / 2.
  const double m = pdem::Material{}.rho * 4.0 / 3.0 * 3.14159265358979 * std::pow(0.5 * h, 3), ms = 0.5 * m;
  user::LinearSpringDashpot<double> law;
  auto constants = [&](double kn, double zeta) {
    user::LinearSpringDashpot<double>::Pair p;
    p.kn = kn;
    p.cn = 2.0 * zeta * std::sqrt(kn * ms);
    p.kt = 2.0 / 7.0 * kn;
    p.ct = 0.0;
    p.mu = 0.5;
    return p;
  };
  law.base = constants(1.0e3, 0.1);
  law.by_group[{0, 1}] = constants(4.0e3, 0.3);
  // Damped oscillator: e = exp(-zeta pi / sqrt(1 - zeta^2)), duration pi / omega_d.
  auto expected = [&](double kn, double zeta) {
    const double wd = std::sqrt(kn / ms) * std::sqrt(1 - zeta * zeta);
    return std::pair<double, double>{std::exp(-zeta * 3.14159265358979 / std::sqrt(1 - zeta * zeta)),
                                     3.14159265358979 / wd};
  };
  for (auto [ga, gb, kn, zeta] : {std::tuple{0, 0, 1.0e3, 0.1}, std::tuple{0, 1, 4.0e3, 0.3}}) {
    CAPTURE(gb);
    const auto [e, tc] = head_on(law, ga, gb);
    const auto [e0, tc0] = expected(kn, zeta);
    MESSAGE("groups " << ga << "-" << gb << ": restitution " << e << " (oscillator " << e0 << "), contact " << tc
                      << " s (" << tc0 << " s)");
    CHECK(e == doctest::Approx(e0).epsilon(0.01));
    CHECK(tc == doctest::Approx(tc0).epsilon(0.03));
  }
}

TEST_CASE("a user's contact law's parameters(): a checkpoint written under other constants is refused") {
  using S = pdem::Solver<pdem::Pmb<double>, user::LinearSpringDashpot<double>>;
  pdem::Scene scene(h);
  scene.add_sphere(Vec3d::Zero(), 0.5 * h, pdem::Material{}, "a");
  scene.add_sphere(Vec3d(1.2 * h, 0, 0), 0.5 * h, pdem::Material{}, "b");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const auto bond = pdem::Pmb<double>::from_material(E, 1e9, pdem::Horizon(h));
  user::LinearSpringDashpot<double> soft, stiff;
  soft.base.kn = 1.0e3;
  stiff.base.kn = 2.0e3;
  const auto file = std::filesystem::temp_directory_path() / "pdem_concepts_test_contact.ckpt";
  S a(scene, bond, soft, cfg);
  a.step();
  pdem::io::save_checkpoint(a, file);
  S same(scene, bond, soft, cfg);
  CHECK_NOTHROW(pdem::io::load_checkpoint(same, file));
  S other(scene, bond, stiff, cfg);
  CHECK_THROWS_WITH_AS(pdem::io::load_checkpoint(other, file), doctest::Contains("other physics"), pdem::IoError);
}

TEST_CASE("a user's rotation update: a sphere sliding on a frictional wall rolls away at 5/7 of its speed, or "
          "slides to rest when the integrator does not turn it") {
  const pdem::test::ThreadCount one(1);
  // Angular momentum about the contact line is conserved (gravity and the
  // normal force pass through the centre): m v R + I omega = m v0 R with
  // I = 2/5 m R^2 gives v = 5/7 v0 once it rolls. Without rotation,
  // friction mu m g stops it.
  auto run = [&]<class Integ>(Integ integ) {
    using S = pdem::Solver<pdem::Pmb<double>, pdem::HertzMindlin<double>, pdem::CellListSearch, Integ>;
    pdem::Material m;
    m.friction = 0.5;
    pdem::Scene scene(h);
    scene.add_sphere(Vec3d(0, 0, 0.5 * h), 0.5 * h, m, "ball");
    pdem::SolverConfig cfg;
    cfg.quiet = true;
    cfg.gravity = Vec3d(0, 0, -9.81);
    S s(scene, pdem::Pmb<double>::from_material(E, 1e9, pdem::Horizon(h)), pdem::HertzMindlin<double>{}, cfg, {},
        integ);
    s.add_wall(pdem::Wall{.point = Vec3d::Zero(), .normal = Vec3d::UnitZ(), .friction = 0.5});
    const double v0 = 0.05;
    s.state().v.set(0, Vec3d(v0, 0, 0));
    const double t_end = 2.0 * v0 / (0.5 * 9.81);  // twice the time to stop without rotation
    double vsum = 0.0;
    long long nsum = 0;
    while (s.time() < t_end) {
      s.step();
      if (s.time() > 0.75 * t_end) {
        vsum += s.state().v.get(0).x();
        ++nsum;
      }
    }
    return vsum / double(nsum) / v0;
  };
  const double rolled = run(pdem::VelocityVerlet{}), slid = run(user::NoSpinVerlet{});
  MESSAGE("final speed / v0: turned by Velocity Verlet " << rolled << " (5/7 = " << 5.0 / 7.0 << "), not turned "
                                                          << slid);
  CHECK(rolled == doctest::Approx(5.0 / 7.0).epsilon(0.02));
  CHECK(std::abs(slid) < 0.02);
}
