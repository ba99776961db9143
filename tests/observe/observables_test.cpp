// Observables of pdem/observe/observables.hpp against independent
// expectations: the kinetic energy of a rigid translation is M |v|^2 / 2
// with M the sum of the node masses (rho V per node); the broken bonds
// counted from the history equal Solver::diagnostics()'s count, for the
// whole body and summed over a split of it; a body's bond count is the
// families' total; an intact body has zero mean bond damage and a
// pulled-apart bar has some, never above 1; a sum over a node list is the
// exact sum, the same bits in any order of the list.
#include <pdem/observe/observables.hpp>
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <vector>

namespace {

using Law = pdem::BilinearSoftening<double>;
using S = pdem::Solver<Law>;

struct Bar {
  double h = 0.05 / 12;
  pdem::Scene scene{h};
  Law law = Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper);
  Bar() {
    scene.add_body(pdem::Box({0, 0, 0}, {0.05, 0.02, 0.02}), pdem::Material{}, "bar");
    // a crack across half the section: bonds broken from the start
    scene.add_precrack(pdem::Polygon::rectangle({0.025, 0.005, 0.01}, {0, 0.006, 0}, {0, 0, 0.011}));
  }
};

}  // namespace

TEST_CASE("observe: kinetic energy of a rigid translation is M |v|^2 / 2") {
  Bar b;
  S s(b.scene, b.law);
  const pdem::Vec3d v(0.3, -0.4, 1.2);
  s.set_velocity([&](const pdem::Vec3d&) { return v; });
  double M = 0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) M += double(s.state().mass[i]);
  CHECK(M == doctest::Approx(double(s.num_nodes()) * 1900.0 * b.h * b.h * b.h).epsilon(1e-12));
  CHECK(pdem::observe::kinetic_energy(s) == doctest::Approx(0.5 * M * v.squaredNorm()).epsilon(1e-12));
}

TEST_CASE("observe: sum_over a node list is the exact sum, the same bits in any order of the list") {
  Bar b;
  S s(b.scene, b.law);
  // Terms of mixed magnitude, for which a plain left-to-right sum depends on the order.
  auto term = [](std::size_t i) { return (i % 7 == 0 ? 1e16 : 1.0) * (i % 2 ? -1.0 : 1.0) + 1e-3 * double(i); };
  std::vector<pdem::index_t> nodes(s.num_nodes());
  std::iota(nodes.begin(), nodes.end(), pdem::index_t(0));
  // The exact value: the big terms cancel in pairs or leave whole multiples of 1e16, computed apart.
  long double big = 0, small = 0;
  for (auto i : nodes) {
    const std::size_t k = std::size_t(i);
    (k % 7 == 0 ? big : small) += (long double)term(k);
  }
  const double a = pdem::observe::sum_over(s, nodes, term);
  std::shuffle(nodes.begin(), nodes.end(), std::mt19937(7));
  const double c = pdem::observe::sum_over(s, nodes, term);
  CHECK(std::memcmp(&a, &c, sizeof a) == 0);
  CHECK(a == doctest::Approx(double(big + small)).epsilon(1e-15));
}

TEST_CASE("Solver::damage of a node list is the list's entries of damage(), in the list's order") {
  Bar b;
  S s(b.scene, b.law);
  const auto all = s.damage();
  std::vector<pdem::index_t> nodes;
  for (std::size_t i = s.num_nodes(); i-- > 0;)
    if (i % 3 == 0) nodes.push_back(pdem::index_t(i));
  const auto some = s.damage(nodes);
  REQUIRE(some.size() == nodes.size());
  long differ = 0, cracked = 0;
  for (std::size_t q = 0; q < nodes.size(); ++q) {
    differ += some[q] == all[std::size_t(nodes[q])] ? 0 : 1;
    cracked += some[q] > 0.0 ? 1 : 0;
  }
  CHECK(differ == 0);
  CHECK(cracked > 0);  // the pre-crack damaged some of them
}

TEST_CASE("observe: broken bonds equal Solver::diagnostics(), for the body and summed over a split of it") {
  Bar b;
  S s(b.scene, b.law);
  s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() < 0.004; }), pdem::Vec3d(-0.5, 0, 0),
                       pdem::dof_x);
  s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() > 0.046; }), pdem::Vec3d(0.5, 0, 0),
                       pdem::dof_x);
  const long long cut = pdem::observe::broken_bonds(s);
  CHECK(cut > 0);
  CHECK(cut == s.diagnostics().broken_bonds);
  CHECK(pdem::observe::bond_count(s, 0, s.num_nodes()) == (long long)s.num_bonds());
  s.run(600);
  const long long n = pdem::observe::broken_bonds(s);
  CHECK(n > cut);
  CHECK(n == s.diagnostics().broken_bonds);
  const std::size_t half = s.num_nodes() / 2;
  CHECK(pdem::observe::broken_bonds(s, 0, half) + pdem::observe::broken_bonds(s, half, s.num_nodes() - half) == n);
  std::vector<pdem::index_t> all(s.num_nodes());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = pdem::index_t(i);
  CHECK(pdem::observe::broken_bonds_of(s, all) == n);
  CHECK(pdem::observe::bond_count_of(s, all) == (long long)s.num_bonds());
}

TEST_CASE("observe: mean bond damage is 0 in an intact body and lies in (0, 1] near a crack that grew") {
  Bar b;
  pdem::Scene intact(b.h);
  intact.add_body(pdem::Box({0, 0, 0}, {0.05, 0.02, 0.02}), pdem::Material{}, "bar");
  S s0(intact, b.law);
  const auto d0 = pdem::observe::mean_bond_damage(s0);
  CHECK(*std::max_element(d0.begin(), d0.end()) == 0.0);
  S s(b.scene, b.law);
  s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() > 0.046; }), pdem::Vec3d(0.5, 0, 0),
                       pdem::dof_x);
  s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() < 0.004; }), pdem::Vec3d::Zero(), pdem::dof_x);
  s.run(600);
  const auto d = pdem::observe::mean_bond_damage(s);
  CHECK(*std::min_element(d.begin(), d.end()) >= 0.0);
  CHECK(*std::max_element(d.begin(), d.end()) > 0.0);
  CHECK(*std::max_element(d.begin(), d.end()) <= 1.0);
}
