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

}  // namespace user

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
