// Combinations that cannot be stable (or have no meaning) are refused up
// front, before the first step, by pdem::InvalidArgument naming the
// parameter, its value and why.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3, E = 4.5e6;

Scene block() {
  Scene s(h);
  s.add_body(Box(Vec3d::Zero(), Vec3d::Constant(5 * h)), Material{}, "block");
  return s;
}

Pmb<double> pmb(double m = 3.0) { return Pmb<double>::from_material(E, 12.0, Horizon(h, m)); }

SolverConfig quiet() {
  SolverConfig c;
  c.quiet = true;
  return c;
}

// A stand-in for `size` ranks that all hold this process's scene, except
// that rank 1 reports another build (tamper 1) or scene (tamper 2): what a
// bad launch looks like to Solver::distribute's check.
class FakeRanks final : public parallel::Communicator {
public:
  FakeRanks(int size, int tamper) : m_size(size), m_tamper(tamper) {}
  int rank() const noexcept override { return 0; }
  int size() const noexcept override { return m_size; }
  void allgather(std::span<const double> mine, std::vector<double>& all, std::vector<int>& counts) override {
    all.clear();
    for (int q = 0; q < m_size; ++q) all.insert(all.end(), mine.begin(), mine.end());
    counts.assign(std::size_t(m_size), int(mine.size()));
    if (m_tamper > 0) all[mine.size() + (m_tamper == 1 ? 0 : 2)] += 1.0;
  }
  void allreduce_sum(std::span<std::int64_t>) override {}
  void exchange(std::span<const std::vector<double>>, std::span<std::vector<double>>) override {}

private:
  int m_size, m_tamper;
};

using DemPmb = Solver<Pmb<double>, HertzMindlin<double>>;

// distribute() on FakeRanks(size, tamper) with `owner` (empty: a bisection).
void distribute_on(int size, int tamper, std::vector<int> owner) {
  SolverConfig c = quiet();
  DemPmb s(block(), pmb(), c);
  if (owner.empty()) owner = parallel::rcb_across_rows(s, size).owner;
  FakeRanks ranks(size, tamper);
  s.distribute(owner, ranks);
}

struct Refusal {
  std::string what;       // the combination
  const char* parameter;  // the parameter the message must name
  const char* why;        // a piece of the reason the message must give
  std::function<void()> attempt;
};

}  // namespace

TEST_CASE("refused up front with the reason: horizon below one spacing, dt above the limit with strict_dt, bad dt and "
          "safety, non-finite loads, mismatched or unphysical laws and materials, ADR without stiffness, what "
          "set_owned_nodes cannot distribute yet, bad launches of distribute") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Refusal> cases = {
      {"m_ratio < 1 (no neighbour inside the horizon)", "Horizon.m_ratio", "must be >= 1",
       [] {
         SolverConfig c = quiet();
         c.m_ratio = 0.8;
         Solver<Pmb<double>> s(block(), Pmb<double>(1e17, 0.01, 0.8 * h), c);
       }},
      {"m_ratio NaN", "Horizon.m_ratio", "must be >= 1", [&] { Horizon(h, nan); }},
      {"dt above the stable estimate with strict_dt", "dt", "explicit integration will probably diverge",
       [] {
         SolverConfig c = quiet();
         c.strict_dt = true;
         c.dt = 1.0;  // seconds: 5e4 times the estimate
         Solver<Pmb<double>> s(block(), pmb(), c);
       }},
      {"dt raised above the limit later, with strict_dt", "dt", "above the stable estimate",
       [] {
         SolverConfig c = quiet();
         c.strict_dt = true;
         Solver<Pmb<double>> s(block(), pmb(), c);
         s.set_time_step(1.01 * s.stable_dt());
       }},
      {"negative dt", "SolverConfig.dt", "must be >= 0",
       [] {
         SolverConfig c = quiet();
         c.dt = -1e-6;
         Solver<Pmb<double>> s(block(), pmb(), c);
       }},
      {"NaN dt", "dt", "must be finite", [&] {
         Solver<Pmb<double>> s(block(), pmb(), quiet());
         s.set_time_step(nan);
       }},
      {"dt_safety above 1 (beyond the estimate)", "SolverConfig.dt_safety", "(0, 1]",
       [] {
         SolverConfig c = quiet();
         c.dt_safety = 1.2;
         Solver<Pmb<double>> s(block(), pmb(), c);
       }},
      {"non-finite gravity", "SolverConfig.gravity", "must be finite",
       [&] {
         SolverConfig c = quiet();
         c.gravity = Vec3d(0, 0, nan);
         Solver<Pmb<double>> s(block(), pmb(), c);
       }},
      {"non-finite prescribed velocity", "prescribed velocity", "must be finite",
       [] {
         Solver<Pmb<double>> s(block(), pmb(), quiet());
         s.prescribe_velocity(s.body_nodes(0), Vec3d(std::numeric_limits<double>::infinity(), 0, 0));
       }},
      {"bond law calibrated for another horizon", "bond law horizon", "another horizon",
       [] { Solver<Pmb<double>> s(block(), pmb(4.0), quiet()); }},
      {"bilinear law with sc <= s1 (no softening branch)", "BilinearSoftening.sc", "greater than s1",
       [] { BilinearSoftening<double>(1e17, 0.01, 0.005, 3 * h); }},
      {"fracture energy too small for sigma_u and E", "Gf (fracture energy)", "sc <= s1",
       [] { BilinearSoftening<double>::from_material(E, 18e3, 1e-6, Horizon(h), SofteningRule::paper); }},
      {"E <= 0", "E (Young's modulus)", "> 0", [] { Pmb<double>::from_material(-E, 12.0, Horizon(h)); }},
      {"density <= 0 (no mass)", "Material.rho", "> 0",
       [] {
         Material m;
         m.rho = 0.0;
         Scene s(h);
         s.add_body(Box(Vec3d::Zero(), Vec3d::Constant(2 * h)), m);
       }},
      {"Poisson ratio 0.5 (infinite contact modulus)", "Material.nu", "(-1, 0.5)",
       [] {
         Material m;
         m.nu = 0.5;
         m.validate();
       }},
      {"restitution 0 (damping ratio infinite)", "Material.restitution", "(0, 1]",
       [] {
         Material m;
         m.restitution = 0.0;
         m.validate();
       }},
      {"empty scene", "Scene.num_nodes()", "empty",
       [] {
         Scene s(h);
         Solver<Pmb<double>> x(s, pmb(), quiet());
       }},
      {"ADR safety below 1 (Gershgorin bound lost)", "AdaptiveDynamicRelaxation.safety", "below 1",
       [] { AdaptiveDynamicRelaxation a(0.9); }},
      {"ADR on a scene without bonds (no static equilibrium)", "AdaptiveDynamicRelaxation", "no static equilibrium",
       [] {
         Scene s(h);
         add_lattice_points(s, Vec3d::Zero(), {{0, 0, 0}}, Material{});
         Solver<Pmb<double>, NoContact, CellListSearch, AdaptiveDynamicRelaxation> x(s, pmb(), quiet());
       }},
      {"dt above the contact limit with strict_dt", "dt", "contact limit",
       [] {
         // Stiff spheres (E = 2e11, steel) with soft bonds: the contact
         // limit is below the bond limit.
         Material m;
         m.E = 2e11;
         m.rho = 7800;
         Scene s(h);
         s.add_body(Box(Vec3d::Zero(), Vec3d::Constant(3 * h)), m);
         SolverConfig c = quiet();
         c.strict_dt = true;
         Solver<Pmb<double>, HertzMindlin<double>> probe(s, pmb(), quiet());
         REQUIRE(probe.stable_dt_limit() != DtLimit::bond);
         c.dt = 0.99 * probe.bond_stable_dt();
         Solver<Pmb<double>, HertzMindlin<double>> x(s, pmb(), c);
       }},
      // Distributed runs (Solver::set_owned_nodes, docs/scaling.md): what
      // is not distributed yet is refused, not run wrongly.
      {"set_owned_nodes with a flag count that is not the node count", "set_owned_nodes flags", "one flag per node",
       [] {
         SolverConfig c = quiet();
         c.energy_account = false;
         Solver<Pmb<double>> s(block(), pmb(), c);
         s.set_owned_nodes(std::vector<std::uint8_t>(3, 1));
       }},
      {"set_owned_nodes with a contact law", "set_owned_nodes contact law", "contact across ranks",
       [] {
         Solver<Pmb<double>, HertzMindlin<double>> s(block(), pmb(), quiet());
         s.set_owned_nodes(std::vector<std::uint8_t>(s.num_nodes(), 1));
       }},
      {"set_owned_nodes with an integrator that sums over every node", "set_owned_nodes integrator",
       "only VelocityVerlet",
       [] {
         SolverConfig c = quiet();
         c.energy_account = false;
         Solver<Pmb<double>, NoContact, CellListSearch, AdaptiveDynamicRelaxation> s(block(), pmb(), c);
         s.set_owned_nodes(std::vector<std::uint8_t>(s.num_nodes(), 1));
       }},
      {"set_owned_nodes with the energy account", "SolverConfig::energy_account", "needs Solver::distribute",
       [] {
         Solver<Pmb<double>> s(block(), pmb(), quiet());
         s.set_owned_nodes(std::vector<std::uint8_t>(s.num_nodes(), 1));
       }},
      // Bad launches of a distributed run (Solver::distribute) stop every
      // rank alike, naming why (tests/mpi/ runs the good ones).
      {"distribute with an owner count that is not the node count", "distribute owner", "one rank per node",
       [] { distribute_on(2, 0, std::vector<int>(7, 0)); }},
      {"distribute with an owner outside the ranks", "distribute owner[0]", "must be a rank in [0, 2)",
       [] {
         std::vector<int> own(125, 0);
         own[0] = 2;
         distribute_on(2, 0, own);
       }},
      {"distribute with a rank that owns no node", "distribute ranks", "rank 1 owns no node",
       [] { distribute_on(2, 0, std::vector<int>(125, 0)); }},
      {"distribute splitting a lattice row", "distribute owner[1]", "splits a lattice row",
       [] {
         std::vector<int> own(125);
         for (std::size_t i = 0; i < own.size(); ++i) own[i] = int(i % 2);
         distribute_on(2, 0, own);
       }},
      {"distribute with ranks of another build", "distribute build", "built differently",
       [] { distribute_on(2, 1, {}); }},
      {"distribute with ranks of another scene", "distribute scene", "another scene",
       [] { distribute_on(2, 2, {}); }},
  };
  for (const Refusal& r : cases) {
    CAPTURE(r.what);
    bool thrown = false;
    try {
      r.attempt();
    } catch (const InvalidArgument& e) {
      thrown = true;
      const std::string w = e.what();
      MESSAGE(r.what << ": " << w);
      CHECK(e.parameter() == r.parameter);
      CHECK(w.find(r.why) != std::string::npos);
    }
    CHECK(thrown);
  }
}
