// Fracture energy of the PMB and bilinear laws (docs/model.md 2.1, 2.2):
// a pre-notched block pulled apart at its
// ends until it splits in two, with the energy actually dissipated measured
// from the balance  dissipated = external work - (kinetic - kinetic_0) -
// elastic,  the external work being the work of the support reactions on the
// prescribed nodes (trapezoidal rule over the steps).
//
// Independent expectations:
// - conservation: what the balance calls dissipated is exactly the energy
//   the broken bonds held when they broke, c s^2 |xi| / 2 V_i V_j per pair
//   with s just above s0 (PMB removes a bond's energy at breakage);
// - calibration: the bonds crossing the crack plane, each broken at s0, hold
//   G0 A (G0 = pi c s0^2 delta^5 / 10 is that sum per unit area in the
//   continuum; the lattice sum differs by its own discretisation and edge
//   terms, computed here by brute force);
// - the running crack also breaks bonds next to the plane (its process zone,
//   about delta wide): the total is reported against G0 A and bounded.
// - bilinear softening, under both calibration rules: what the balance calls
//   dissipated is the energy under the envelope minus the secant energy,
//   summed over the bonds from their damage (c s1 sc (s* - s1) / (2 (sc - s1))
//   per unit length per V_i V_j, s* the largest stretch the damage implies;
//   c s1 sc / 2 for a broken bond), and the crack-plane bonds hold G A with
//   G = (s1 / s0) G0 under the paper's rule and G = G0 under the
//   energy-equivalent one (computed here from s1, s0 and G0, not by the law).
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <utility>
#include <vector>

namespace {

using pdem::Vec3d;
constexpr double E = 4.5e6, h = 1e-3, G0 = 1.0;

struct SplitResult {
  double dissipated = 0, external = 0, kinetic = 0, elastic = 0;
  double broken_s0 = 0;        // sum over pairs broken by the run of c s0^2 |xi| V^2 / 2 [J]
  double plane_s0 = 0;         // the part of it on pairs crossing the crack plane [J]
  double plane_all_s0 = 0;     // every pair crossing the plane outside the notch, at s0 [J]
  double G0A = 0;              // G (the law's expected fracture energy) times the ligament area [J]
  double damage_energy = 0;    // what the bonds' histories say they dissipated [J]
  long long steps = 0, plane_pairs = 0, off_pairs = 0, intact_crossing = 0;
  bool separated = false;
};

// Union-find over intact bonds: are the two grips in different pieces?
template <class H>
bool grips_separated(const pdem::Families& f, const std::vector<H>& hist, const pdem::NodeSet& a,
                     const pdem::NodeSet& b) {
  std::vector<std::size_t> parent(f.num_nodes());
  std::iota(parent.begin(), parent.end(), std::size_t(0));
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t i = 0; i < f.num_nodes(); ++i)
    for (pdem::offset_t k = f.offsets[i]; k < f.offsets[i + 1]; ++k)
      if (!(hist[std::size_t(k)] >= H(1))) parent[find(i)] = find(std::size_t(f.neighbors[std::size_t(k)]));
  return find(std::size_t(a.nodes[0])) != find(std::size_t(b.nodes[0]));
}

// Energy a bond of the law dissipates per unit length and per V_i V_j [J/m^7]
// at history h, and the energy it held at the moment it broke: PMB, its
// elastic energy at s0 (it breaks just above); bilinear, the area under the
// envelope up to the largest stretch s* the damage implies, d = sc (s* - s1) /
// (s* (sc - s1)), minus the secant energy (1 - d) c s*^2 / 2 still held,
// which is c s1 sc (s* - s1) / (2 (sc - s1)); c s1 sc / 2 once broken.
double bond_dissipation(const pdem::Pmb<double>& law, std::uint32_t hist) {
  return hist ? 0.5 * law.c * law.s0 * law.s0 : 0.0;
}
double bond_dissipation(const pdem::BilinearSoftening<double>& law, float d) {
  const double c = law.c, s1 = law.s1, sc = law.sc;
  if (d >= 1.0f) return 0.5 * c * s1 * sc;
  const double ss = sc * s1 / (sc - double(d) * (sc - s1));
  return 0.5 * c * s1 * sc * (ss - s1) / (sc - s1);
}
// The energy to break a bond completely, per unit length and per V_i V_j.
double break_energy(const pdem::Pmb<double>& law) { return 0.5 * law.c * law.s0 * law.s0; }
double break_energy(const pdem::BilinearSoftening<double>& law) { return 0.5 * law.c * law.s1 * law.sc; }

// N x N cross-section, length L = N h, a centred through-thickness notch of
// height `notch` h in the mid-plane x = L/2 (ligaments at the top and bottom
// faces), the two end layers pulled apart at v [m/s] each. `G` is the
// fracture energy the law's bonds are expected to dissipate [J/m^2].
template <class Law>
SplitResult split(const Law& law, double G, int N, int notch, double v, long long max_steps) {
  const double L = N * h, W = N * h;
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d(L, W, W)), pdem::Material{}, "block");
  const pdem::Polygon notch_poly =
      pdem::Polygon::rectangle(Vec3d(0.5 * L, 0.5 * W, 0.5 * W), Vec3d(0, 0.5 * W + h, 0), Vec3d(0, 0, 0.5 * notch * h));
  scene.add_precrack(notch_poly);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  pdem::Solver<Law> s(scene, law, cfg);
  const auto left = s.select([&](const Vec3d& X) { return X.x() < 2 * h; });
  const auto right = s.select([&](const Vec3d& X) { return X.x() > L - 2 * h; });
  // Start from the linear velocity field of a uniform stretch: no launch shock.
  s.set_velocity([&](const Vec3d& X) -> Vec3d {
    return Vec3d(v * std::clamp((X.x() - 0.5 * L) / (0.5 * L - 1.5 * h), -1.0, 1.0), 0, 0);
  });
  s.prescribe_velocity(left, Vec3d(-v, 0, 0), pdem::dof_x);
  s.prescribe_velocity(right, Vec3d(v, 0, 0), pdem::dof_x);
  // Power of the support reactions: the support holds the prescribed dof
  // against the bond force f, so it exerts -f_x and works at v_x.
  // (The const state(): the mutable one marks the forces stale, and the next
  // step would evaluate them twice.)
  const auto& st = std::as_const(s).state();
  auto power = [&] {
    double p = 0;
    for (auto i : left.nodes) p += -double(st.f.x[std::size_t(i)]) * -v;
    for (auto i : right.nodes) p += -double(st.f.x[std::size_t(i)]) * v;
    return p;
  };
  const auto d0 = s.diagnostics();
  const auto hist0 = s.bond_history();
  SplitResult r;
  double P = power();
  long long last = d0.broken_bonds, calm = 0;
  while (r.steps < max_steps) {
    s.step();
    ++r.steps;
    const double Pn = power();
    r.external += 0.5 * (P + Pn) * s.dt();
    P = Pn;
    if (r.steps % 50 == 0) {
      // Stop 500 steps after the last bond broke, once the body is in two.
      const auto b = s.diagnostics().broken_bonds;
      calm = (b == last && b > d0.broken_bonds) ? calm + 50 : 0;
      last = b;
      if (calm >= 500 && grips_separated(s.families(), s.bond_history(), left, right)) break;
    }
  }
  const auto d = s.diagnostics();
  r.kinetic = d.kinetic - d0.kinetic;
  r.elastic = d.elastic;
  r.dissipated = r.external - r.kinetic - r.elastic;
  r.separated = grips_separated(s.families(), s.bond_history(), left, right);
  // Bond energies at breakage, pair by pair (i < j), by brute force over
  // positions; damaged bonds' dissipation from their history.
  const double V = h * h * h;
  const auto& f = s.families();
  const auto& hist = s.bond_history();
  for (std::size_t i = 0; i < f.num_nodes(); ++i)
    for (pdem::offset_t k = f.offsets[i]; k < f.offsets[i + 1]; ++k) {
      const auto j = std::size_t(f.neighbors[std::size_t(k)]);
      if (j < i || hist0[std::size_t(k)]) continue;  // each pair once; not the notch
      const Vec3d Xi = scene.position(i), Xj = scene.position(j);
      const double len = (Xj - Xi).norm() * V * V;
      const double e = break_energy(law) * len;
      const bool crossing = (Xi.x() < 0.5 * L) != (Xj.x() < 0.5 * L);
      if (crossing) r.plane_all_s0 += e;
      r.damage_energy += bond_dissipation(law, hist[std::size_t(k)]) * len;
      if (!Law::is_broken(hist[std::size_t(k)])) {
        r.intact_crossing += crossing;
        continue;
      }
      r.broken_s0 += e;
      if (crossing) {
        r.plane_s0 += e;
        ++r.plane_pairs;
      } else {
        ++r.off_pairs;
      }
    }
  r.G0A = G * W * (W - notch * h);
  return r;
}

}  // namespace

TEST_CASE("PMB split: energy dissipated = energy of the broken bonds; crack-plane bonds hold G0 A within 10 %; "
          "the running crack's process zone adds to it (reported, bounded)" *
          doctest::test_suite("long")) {
  const auto r = split(pdem::Pmb<double>::from_material(E, G0, pdem::Horizon(h)), G0, 14, 6, 0.004, 14000);
  MESSAGE("split after " << r.steps << " steps: external work " << r.external << " J, kinetic " << r.kinetic
                         << " J, elastic left " << r.elastic << " J -> dissipated " << r.dissipated << " J");
  MESSAGE("G0 A = " << r.G0A << " J; dissipated / G0 A = " << r.dissipated / r.G0A
                    << "; crack-plane bonds broken at s0 / G0 A = " << r.plane_s0 / r.G0A << " ("
                    << r.plane_pairs << " pairs; all plane pairs outside the notch: " << r.plane_all_s0 / r.G0A
                    << " G0 A, " << r.intact_crossing << " still intact); off-plane pairs broken: " << r.off_pairs
                    << " (" << (r.broken_s0 - r.plane_s0) / r.G0A << " G0 A)");
  MESSAGE("dissipated / energy of the broken bonds at s0 = " << r.dissipated / r.broken_s0);
  CHECK(r.separated);
  // Conservation: the balance finds exactly the energy the broken bonds held
  // (s at breakage exceeds s0 by less than one step's increment).
  CHECK(r.dissipated / r.broken_s0 == doctest::Approx(1.0).epsilon(0.01));
  // Calibration: the crack-plane bonds, broken by the dynamics, hold G0 A.
  CHECK(r.plane_s0 / r.G0A == doctest::Approx(1.0).epsilon(0.10));
  CHECK(r.plane_s0 / r.plane_all_s0 > 0.97);
  // Total: at least G0 A (every plane bond broke), and the process zone of a
  // running PMB crack adds a bounded amount.
  CHECK(r.dissipated / r.G0A > 0.9);
  CHECK(r.dissipated / r.G0A < 1.3);
}

namespace {

// The bilinear law from (E, sigma_u, G0) under `rule`, pulled apart; checks
// shared by both rules. s0 is the PMB critical stretch of G0 with the same
// micromodulus, computed here from its definition G0 = pi c s0^2 delta^5 / 10.
double check_bilinear_split(pdem::SofteningRule rule) {
  const pdem::Horizon hz(h);
  const double c = pdem::micromodulus(E, hz, pdem::Calibration::lattice), delta = 3 * h;
  const double s0 = std::sqrt(10 * G0 / (std::numbers::pi * c * std::pow(delta, 5)));
  const double s1 = 0.25 * s0, sigma_u = s1 * E;
  const auto law = pdem::BilinearSoftening<double>::from_material(E, sigma_u, G0, hz, rule);
  const double G = rule == pdem::SofteningRule::paper ? (s1 / s0) * G0 : G0;
  CHECK(law.sc == doctest::Approx(rule == pdem::SofteningRule::paper ? s0 : s0 * s0 / s1).epsilon(1e-12));
  const auto r = split(law, G, 10, 4, 0.01, 40000);
  MESSAGE("rule " << pdem::to_string(rule) << ": split after " << r.steps << " steps; dissipated " << r.dissipated
                  << " J = " << r.dissipated / r.G0A << " G A (G = " << G << " J/m^2); bond histories say "
                  << r.damage_energy / r.G0A << " G A; crack-plane bonds broken " << r.plane_s0 / r.G0A << " G A ("
                  << r.plane_pairs << " pairs, " << r.intact_crossing << " still intact), off-plane broken "
                  << r.off_pairs);
  CHECK(r.separated);
  // Conservation: the balance finds what the damage of the bonds dissipated.
  CHECK(r.dissipated / r.damage_energy == doctest::Approx(1.0).epsilon(0.01));
  // Calibration: the crack takes G A, with G the rule's, within the PMB
  // test's bounds (the process zone adds to the plane's share). The
  // softening crack does not stay on the mid-plane as the PMB one does (it
  // steps a spacing aside, leaving 5-15 % of the plane's bonds intact), so
  // the crack-plane sum is reported, not checked.
  CHECK(r.dissipated / r.G0A > 0.9);
  CHECK(r.dissipated / r.G0A < 1.3);
  return r.dissipated;
}

}  // namespace

TEST_CASE("bilinear split: the paper's rule (sc = s0) dissipates (s1 / s0) G0 per unit crack area, the "
          "energy-equivalent rule (sc = s0^2 / s1) G0" *
          doctest::test_suite("long")) {
  const double paper = check_bilinear_split(pdem::SofteningRule::paper);
  const double equivalent = check_bilinear_split(pdem::SofteningRule::energy_equivalent);
  // Same block, same ligament: the two rules' dissipations stand as s1 / s0
  // (0.25 here), within the bounds above.
  MESSAGE("dissipated, paper / energy-equivalent = " << paper / equivalent);
  CHECK(paper / equivalent > 0.25 * 0.9 / 1.3);
  CHECK(paper / equivalent < 0.25 * 1.3 / 0.9);
}
