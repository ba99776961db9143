// Neighbour searches (docs/model.md 1): the KD-tree and the cell list produce the
// same families, and both equal an O(n^2) brute-force search.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using pdem::Vec3d;

// O(n^2) reference: same body, not itself, |xi| <= delta up to a tolerance
// that only matters for lattice points at exactly delta (distances on the
// lattice are sqrt(integer) h, so any tolerance in (1e-12, 1e-3) is the same).
pdem::Families brute_force(const pdem::Scene& s, double delta) {
  pdem::Families f;
  const std::size_t n = s.num_nodes();
  f.offsets.assign(1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j || s.body_of()[i] != s.body_of()[j]) continue;
      if ((s.position(j) - s.position(i)).norm() <= delta * (1 + 1e-6)) f.neighbors.push_back(pdem::index_t(j));
    }
    f.offsets.push_back(pdem::offset_t(f.neighbors.size()));
  }
  return f;
}

pdem::PointSet points(const pdem::Scene& s) { return {s.x(), s.y(), s.z(), s.body_of()}; }

pdem::Scene small_scene(double h) {
  // Two bodies: a tilted cylinder and a sphere next to it, so the searches
  // must respect body boundaries where lattices of different anchors meet.
  pdem::Scene s(h);
  s.add_body(pdem::Cylinder(Vec3d(0, 0, 0), Vec3d(1, 1, 0.3), 4.2 * h, 9.7 * h), pdem::Material{}, "cyl");
  s.add_body(pdem::Sphere(Vec3d(0, 0, 9.4 * h), 3.9 * h), pdem::Material{}, "ball");
  return s;
}

}  // namespace

TEST_CASE("families: cell list and KD-tree both equal an O(n^2) brute-force search (two bodies, tilted cylinder)") {
  const double h = 1e-3;
  const pdem::Scene s = small_scene(h);
  REQUIRE(s.bodies().size() == 2);
  for (double m : {3.0, 2.0, 1.5}) {
    const double delta = m * h;
    const pdem::Families ref = brute_force(s, delta);
    const pdem::Families cl = pdem::CellListSearch{}.build(points(s), delta);
    const pdem::Families kd = pdem::KdTreeSearch{}.build(points(s), delta);
    CHECK(ref.num_bonds() > 0);
    CHECK(cl == ref);
    CHECK(kd == ref);
    MESSAGE("m = " << m << ": " << s.num_nodes() << " nodes, " << ref.num_bonds() << " directed bonds");
  }
}

TEST_CASE("families: symmetric (j in H_i <=> i in H_j), sorted, never across bodies") {
  const double h = 1e-3;
  const pdem::Scene s = small_scene(h);
  const pdem::Families f = pdem::CellListSearch{}.build(points(s), 3 * h);
  for (std::size_t i = 0; i < f.num_nodes(); ++i) {
    const auto r = f.row(i);
    CHECK(std::is_sorted(r.begin(), r.end()));
    for (pdem::index_t j : r) {
      CHECK(s.body_of()[std::size_t(j)] == s.body_of()[i]);
      const auto rj = f.row(std::size_t(j));
      CHECK(std::binary_search(rj.begin(), rj.end(), pdem::index_t(i)));
    }
  }
}

TEST_CASE("families: an interior node of a box has 122 bonds at m = 3 (lattice points in a sphere)") {
  const double h = 1e-3;
  pdem::Scene s(h);
  s.add_body(pdem::Box(Vec3d::Constant(-5.9 * h), Vec3d::Constant(5.9 * h)), pdem::Material{});
  const pdem::Families f = pdem::KdTreeSearch{}.build(points(s), 3 * h);
  // Brute-force count of integer offsets with a^2 + b^2 + c^2 <= 9.
  int expect = 0;
  for (int a = -3; a <= 3; ++a)
    for (int b = -3; b <= 3; ++b)
      for (int c = -3; c <= 3; ++c) expect += (a * a + b * b + c * c <= 9) ? 1 : 0;
  --expect;  // the node itself
  CHECK(expect == 122);
  int interior = 0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    const Vec3d p = s.position(i);
    if ((p.cwiseAbs().array() < 3 * h).all()) {  // >= 3 h (delta) from every face
      CHECK(f.row(i).size() == std::size_t(expect));
      ++interior;
    } else {
      CHECK(f.row(i).size() < std::size_t(expect));
    }
  }
  CHECK(interior == 6 * 6 * 6);
}

TEST_CASE("families: KD-tree and cell list give the same families and pre-cracked bonds on the DC cylinder") {
  // The paper's specimen at a coarse h = D/24: cylinder D = 50 mm, t = 25 mm,
  // axis along y, a 15 mm pre-crack at 45 degrees through the whole thickness.
  const double D = 0.05, t = 0.025, h = D / 24;
  pdem::Scene s(h);
  s.add_body(pdem::Cylinder(Vec3d::Zero(), Vec3d::UnitY(), 0.5 * D, t), pdem::Material{});
  const Vec3d along = Vec3d(1, 0, 1).normalized() * 0.0075;  // half the crack length
  s.add_precrack(pdem::Polygon::rectangle(Vec3d::Zero(), along, Vec3d(0, 0.5 * t + h, 0)));
  const auto law = pdem::BilinearSoftening<double>::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h),
                                                                     pdem::SofteningRule::paper);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  pdem::Solver<pdem::BilinearSoftening<double>, pdem::NoContact, pdem::CellListSearch> a(s, law, cfg);
  pdem::Solver<pdem::BilinearSoftening<double>, pdem::NoContact, pdem::KdTreeSearch> b(s, law, cfg);
  CHECK(a.families() == b.families());
  CHECK(a.families() == brute_force(s, 3 * h));
  CHECK(a.bond_history() == b.bond_history());
  const auto broken = std::count(a.bond_history().begin(), a.bond_history().end(), 1.0f);
  MESSAGE(s.num_nodes() << " nodes, " << a.num_bonds() << " directed bonds, " << broken << " cut by the pre-crack");
  CHECK(broken > 0);
}
