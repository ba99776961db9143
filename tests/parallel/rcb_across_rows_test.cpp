// parallel::rcb_across_rows: the bisection of a distributed run cuts across
// the lattice rows only (a row is the nodes one step apart along x with the
// same y and z, the fill order), so no row has two owners, and the parts'
// weights are their nodes' bond counts.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

TEST_CASE("rcb across rows: no lattice row is split, and the parts weigh their bond counts") {
  const double h = 1e-3;
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(pdem::Vec3d::Zero(), pdem::Vec3d(20 * h, 7 * h, 5 * h)), pdem::Material{}, "box");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Horizon hz(h);
  pdem::Solver<pdem::Pmb<double>> s(scene, pdem::Pmb<double>(1e18, 0.01, hz.delta()), cfg);
  const auto& X = s.state().X;
  const auto& fam = s.families();
  for (int parts : {2, 3, 4, 7}) {
    CAPTURE(parts);
    const auto p = pdem::parallel::rcb_across_rows(s, parts);
    REQUIRE(p.parts() == parts);
    std::vector<double> weight(std::size_t(parts), 0.0);
    long split = 0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      weight[std::size_t(p.owner[i])] += double(fam.offsets[i + 1] - fam.offsets[i]);
      const bool same_row = i > 0 && std::abs(X.x[i] - X.x[i - 1] - h) < 1e-9 && X.y[i] == X.y[i - 1] &&
                            X.z[i] == X.z[i - 1];
      if (same_row && p.owner[i] != p.owner[i - 1]) ++split;
    }
    CHECK(split == 0);
    for (int q = 0; q < parts; ++q) CHECK(weight[std::size_t(q)] == doctest::Approx(p.weight[std::size_t(q)]));
    if (parts == 2) {
      // Whole rows move between the parts, so two parts differ by at most
      // the heaviest plane of rows across the cut (here y, the longer side).
      std::vector<double> plane(7, 0.0);
      for (std::size_t i = 0; i < s.num_nodes(); ++i)
        plane[std::size_t(std::lround(X.y[i] / h - 0.5))] += double(fam.offsets[i + 1] - fam.offsets[i]);
      const double heaviest = *std::max_element(plane.begin(), plane.end());
      CHECK(std::abs(weight[0] - weight[1]) <= heaviest);
    }
  }
}
