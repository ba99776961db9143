// The bond loop against the energy it derives from (docs/model.md 2): the force on
// every node is minus the gradient of the elastic energy (central finite
// differences), bond forces are central and pairwise (Newton's third law:
// zero net force and torque), and a free body conserves momentum.
#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>

namespace {

using pdem::Vec3d;
constexpr double h = 1e-3, E = 4.5e6;

// A 7 x 6 x 5 block with a pre-crack, so nodes with full, partial and cut
// families all appear.
pdem::Scene block() {
  pdem::Scene s(h);
  s.add_body(pdem::Box(Vec3d::Zero(), Vec3d(7 * h, 6 * h, 5 * h)), pdem::Material{}, "block");
  s.add_precrack(pdem::Polygon::rectangle(Vec3d(3.5 * h, 3 * h, 1.5 * h), Vec3d(0, 4 * h, 0), Vec3d(0, 0, 1.7 * h)));
  return s;
}

// A smooth plus a random displacement field of amplitude amp [m].
template <class S>
void deform(S& s, double amp) {
  unsigned long long x = 7;
  auto rnd = [&] {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(x >> 11) / double(1ULL << 53) - 0.5;
  };
  s.set_displacement([&](const Vec3d& X) -> Vec3d {
    const double a = rnd(), b = rnd(), c = rnd();
    return amp * (Vec3d(a, b, c) + Vec3d(std::sin(X.y() / h), X.x() / h * 0.3, -X.z() / h * 0.2));
  });
}

// Max over nodes and components of |f + dW/du| / max |f|, by central differences.
template <class S>
double gradient_mismatch(S& s, double eps) {
  s.compute_forces();  // updates the histories at the base state (damage), then held fixed
  const auto f = s.state().f;
  double fmax = 0, worst = 0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) fmax = std::max(fmax, f.get(i).norm());
  for (std::size_t i = 0; i < s.num_nodes(); i += 7)  // a sample of the nodes, every component
    for (int c = 0; c < 3; ++c) {
      auto& u = s.state().u[c][i];
      const double u0 = u;
      u = u0 + eps;
      const double wp = s.elastic_energy();
      u = u0 - eps;
      const double wm = s.elastic_energy();
      u = u0;
      worst = std::max(worst, std::abs(f[c][i] + (wp - wm) / (2 * eps)) / fmax);
    }
  return worst;
}

template <class S>
std::pair<double, double> net_force_and_torque(S& s) {
  s.compute_forces();
  Vec3d F = Vec3d::Zero(), M = Vec3d::Zero();
  double scale = 0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    const Vec3d f = s.state().f.get(i), x = s.state().X.get(i) + s.state().u.get(i);
    F += f;
    M += x.cross(f);
    scale += f.norm();
  }
  return {F.norm() / scale, M.norm() / (scale * 7 * h)};
}

}  // namespace

TEST_CASE("forces are minus the gradient of the elastic energy: PMB, partial volume, surface correction, pre-crack") {
  const pdem::test::ThreadCount one(1);
  const pdem::Scene sc = block();
  for (int variant = 0; variant < 4; ++variant) {
    pdem::SolverConfig cfg;
    cfg.quiet = true;
    cfg.partial_volume = variant & 1;
    cfg.surface_correction = variant & 2;
    const pdem::Horizon hz(h, 3.0, cfg.partial_volume);
    pdem::Solver<pdem::Pmb<double>> s(sc, pdem::Pmb<double>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 1.0, hz.delta()), cfg);
    deform(s, 1e-5);
    const double m = gradient_mismatch(s, 1e-10);
    MESSAGE("PMB pv=" << cfg.partial_volume << " sc=" << cfg.surface_correction << ": max |f + dW/du| / max|f| = " << m);
    CHECK(m < 1e-6);
  }
}

TEST_CASE("bilinear forces with damage are minus the gradient of the secant energy at fixed damage") {
  const pdem::test::ThreadCount one(1);
  const pdem::Scene sc = block();
  const pdem::Horizon hz(h);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  pdem::Solver<pdem::BilinearSoftening<double>> s(
      sc, pdem::BilinearSoftening<double>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 0.002, 0.02, hz.delta()), cfg);
  deform(s, 1e-5);  // stretches up to ~1e-2: many bonds softening
  s.compute_forces();
  long long softening = 0;
  for (float d : s.bond_history()) softening += (d > 0.0f && d < 1.0f) ? 1 : 0;
  REQUIRE(softening > 100);
  const double m = gradient_mismatch(s, 1e-10);
  MESSAGE(softening << " softening bonds; max |f + dW/du| / max|f| = " << m);
  CHECK(m < 1e-6);
}

TEST_CASE_TEMPLATE("Newton's third law: bond forces sum to zero force and zero torque for any deformation", T, float,
                   double) {
  const pdem::test::ThreadCount one(1);
  const pdem::Scene sc = block();
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.surface_correction = true;
  cfg.partial_volume = true;
  const pdem::Horizon hz(h, 3.0, true);
  pdem::Solver<pdem::Pmb<T>> s(sc, pdem::Pmb<T>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 1.0, hz.delta()), cfg);
  deform(s, 1e-4);
  const auto [F, M] = net_force_and_torque(s);
  const double tol = std::is_same_v<T, float> ? 1e-5 : 1e-13;
  MESSAGE("|sum f| / sum |f| = " << F << ", |sum x x f| / (sum |f| L) = " << M);
  CHECK(F < tol);
  CHECK(M < tol);
}

TEST_CASE("a free body conserves linear and angular momentum while it deforms and breaks") {
  const pdem::test::ThreadCount one(1);
  const pdem::Scene sc = block();
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Horizon hz(h);
  // Low critical stretch: the spinning, vibrating block breaks bonds.
  pdem::Solver<pdem::Pmb<double>> s(sc, pdem::Pmb<double>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 2e-3, hz.delta()), cfg);
  const Vec3d c(3.5 * h, 3 * h, 2.5 * h);
  s.set_velocity([&](const Vec3d& X) -> Vec3d {
    return Vec3d(0.3, -0.1, 0.2) + Vec3d(40, -30, 200).cross(X - c) + 0.5 * Vec3d(std::sin(X.x() / h), 0, 0);
  });
  auto moments = [&] {
    Vec3d p = Vec3d::Zero(), L = Vec3d::Zero();
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      const double m = s.state().mass[i];
      p += m * s.state().v.get(i);
      L += m * (s.state().X.get(i) + s.state().u.get(i)).cross(s.state().v.get(i));
    }
    return std::pair{p, L};
  };
  const auto [p0, L0] = moments();
  const long long b0 = s.diagnostics().broken_bonds;
  s.run(1000);
  const auto [p1, L1] = moments();
  const long long b1 = s.diagnostics().broken_bonds;
  MESSAGE("bonds broken during the run: " << b1 - b0 << "; |dp|/|p| = " << (p1 - p0).norm() / p0.norm()
                                          << ", |dL|/|L| = " << (L1 - L0).norm() / L0.norm());
  CHECK(b1 > b0);
  CHECK((p1 - p0).norm() / p0.norm() < 1e-12);
  // Angular momentum: Verlet conserves it exactly for central pair forces,
  // up to round-off.
  CHECK((L1 - L0).norm() / L0.norm() < 1e-10);
}

TEST_CASE("nodes whose bonds are all broken get no bond force; reviving their bonds through bond_history() brings it back") {
  // The bond loops skip the rows of nodes with every bond broken (a broken
  // bond stays broken). A caller that edits the history (here: revives the
  // bonds) must see the forces of the edited history, as the energy says.
  const pdem::test::ThreadCount one(1);
  const pdem::Scene sc = block();
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Horizon hz(h);
  pdem::Solver<pdem::Pmb<double>> s(sc, pdem::Pmb<double>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 1.0, hz.delta()), cfg);
  deform(s, 1e-5);
  s.compute_forces();
  const auto f_intact = s.state().f;
  // Free node 0: break both directions of each of its bonds.
  const pdem::Families& fam = s.families();
  const std::size_t i = 0;
  // Both directions of each bond of i (some are cut by the pre-crack).
  std::vector<std::size_t> ks;
  for (pdem::offset_t k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k) {
    ks.push_back(std::size_t(k));
    const std::size_t j = std::size_t(fam.neighbors[std::size_t(k)]);
    for (pdem::offset_t q = fam.offsets[j]; q < fam.offsets[j + 1]; ++q)
      if (fam.neighbors[std::size_t(q)] == pdem::index_t(i)) ks.push_back(std::size_t(q));
  }
  std::vector<std::uint32_t> saved;
  for (std::size_t k : ks) saved.push_back(s.bond_history()[k]);
  const pdem::index_t intact_before = s.intact_bonds()[i];
  REQUIRE(intact_before > 0);
  for (std::size_t k : ks) s.bond_history()[k] = 1;
  for (int rep = 0; rep < 2; ++rep) {  // the second evaluation skips the row
    s.compute_forces();
    CHECK(s.state().f.get(i).norm() == 0.0);
    CHECK(s.intact_bonds()[i] == 0);
  }
  CHECK(gradient_mismatch(s, 1e-10) < 1e-6);  // the other nodes still follow the energy
  for (std::size_t a = 0; a < ks.size(); ++a) s.bond_history()[ks[a]] = saved[a];
  s.compute_forces();
  CHECK(s.intact_bonds()[i] == intact_before);
  for (std::size_t n = 0; n < s.num_nodes(); ++n)
    for (int c = 0; c < 3; ++c) CHECK(s.state().f[c][n] == f_intact[c][n]);
}
