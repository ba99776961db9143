// Lattice discretisation of bodies (docs/model.md 1): nodes are cell-centred, so
// the cells of a box's nodes tile it exactly, every body is symmetric about
// its centre, and the node volume converges to the shape's volume.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <tuple>

namespace {

using pdem::Vec3d;

// Is the node set mapped onto itself by the point reflection through c?
bool symmetric_about(const pdem::Scene& s, const Vec3d& c, double h) {
  std::set<std::tuple<long long, long long, long long>> keys;
  auto key = [&](const Vec3d& p) {
    const Vec3d q = (p - c) / (0.5 * h);  // nodes sit at integer multiples of h/2 from c
    return std::make_tuple(std::llround(q.x()), std::llround(q.y()), std::llround(q.z()));
  };
  for (std::size_t i = 0; i < s.num_nodes(); ++i) keys.insert(key(s.position(i)));
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    if (!keys.count(key(2 * c - s.position(i)))) return false;
  return keys.size() == s.num_nodes();
}

}  // namespace

TEST_CASE("scene: a box of nx x ny x nz spacings gets exactly nx ny nz nodes whose cells tile it (odd and even n, "
          "any position)") {
  const double h = 1e-3;
  for (const Vec3d& lo : {Vec3d(0, 0, 0), Vec3d(0.37e-3, -2.71e-3, 1.013e-2)})
    for (const auto& [nx, ny, nz] : {std::tuple{10, 10, 10}, {15, 15, 15}, {7, 8, 9}, {1, 2, 3}, {16, 5, 4}}) {
      pdem::Scene s(h);
      const Vec3d hi = lo + h * Vec3d(nx, ny, nz);
      s.add_body(pdem::Box(lo, hi), pdem::Material{});
      INFO("box " << nx << " x " << ny << " x " << nz << " at " << lo.transpose());
      CHECK(s.num_nodes() == std::size_t(nx * ny * nz));
      CHECK(s.num_nodes() * s.node_volume() == doctest::Approx((hi - lo).prod()).epsilon(1e-9));
      // Every node is the centre of its own cell: h/2 from the faces at least.
      for (std::size_t i = 0; i < s.num_nodes(); ++i) {
        const Vec3d p = s.position(i);
        CHECK(((p - lo).minCoeff() > 0.499 * h && (hi - p).minCoeff() > 0.499 * h));
      }
      CHECK(symmetric_about(s, 0.5 * (lo + hi), h));
      CHECK(s.bodies()[0].bounds.lo.isApprox(lo + Vec3d::Constant(0.5 * h), 1e-12));
    }
}

TEST_CASE("scene: the paper's DC cylinder (D = 50 mm, t = 25 mm, h = D/64) has ~103,000 nodes, symmetric, volume "
          "within the lattice's surface error") {
  const double D = 0.05, t = 0.025, h = D / 64;
  pdem::Scene s(h);
  s.add_body(pdem::Cylinder(Vec3d::Zero(), Vec3d::UnitY(), 0.5 * D, t), pdem::Material{}, "disc");
  const double V = std::numbers::pi * D * D / 4 * t;
  MESSAGE("DC specimen: " << s.num_nodes() << " nodes, node volume / cylinder volume = "
                          << s.num_nodes() * s.node_volume() / V);
  CHECK(s.num_nodes() == 103296);
  CHECK(s.num_nodes() * s.node_volume() / V == doctest::Approx(1.0).epsilon(0.005));
  CHECK(symmetric_about(s, Vec3d::Zero(), h));
  // Odd diameter in spacings (D = 63 h): still symmetric, still close.
  pdem::Scene o(h);
  o.add_body(pdem::Cylinder(Vec3d::Zero(), Vec3d::UnitY(), 31.5 * h, 31 * h), pdem::Material{});
  CHECK(symmetric_about(o, Vec3d::Zero(), h));
  CHECK(o.num_nodes() * o.node_volume() / (std::numbers::pi * 31.5 * 31.5 * 31 * h * h * h) ==
        doctest::Approx(1.0).epsilon(0.005));
}

TEST_CASE("scene: node volume of a sphere converges to 4/3 pi R^3 as h -> 0 (surface error ~ h/R)") {
  const double R = 0.01;
  double prev = 1.0;
  for (int n : {5, 10, 20, 40}) {
    const double h = R / n;
    pdem::Scene s(h);
    s.add_body(pdem::Sphere(Vec3d(0.1, 0.2, 0.3), R), pdem::Material{});
    const double err = std::abs(s.num_nodes() * s.node_volume() / (4.0 / 3.0 * std::numbers::pi * R * R * R) - 1);
    MESSAGE("R/h = " << n << ": " << s.num_nodes() << " nodes, volume error " << err);
    CHECK(err < 1.5 / n);
    CHECK(symmetric_about(s, Vec3d(0.1, 0.2, 0.3), h));
    prev = err;
  }
  CHECK(prev < 0.01);
}

TEST_CASE("scene: several bodies keep contiguous node ranges, ids, materials; a predicate shape selects its nodes") {
  const double h = 1e-3;
  pdem::Scene s(h);
  pdem::Material soft;
  soft.E = 1e6;
  soft.rho = 1000;
  const int a = s.add_body(pdem::Box(Vec3d::Zero(), Vec3d(4 * h, 4 * h, 4 * h)), pdem::Material{}, "a");
  const int b = s.add_body(pdem::Sphere(Vec3d(2 * h, 2 * h, 8 * h), 2.5 * h), soft, "b");
  // A ring: the predicate carves the hole, the box only bounds it.
  const int c = s.add_body(pdem::PredicateShape(
                               [&](const Vec3d& p) {
                                 const double r = std::hypot(p.x() - 20 * h, p.y());
                                 return r > 2 * h && r < 4 * h;
                               },
                               pdem::Aabb{Vec3d(16 * h, -4 * h, 0), Vec3d(24 * h, 4 * h, 2 * h)}),
                           pdem::Material{}, "ring");
  REQUIRE(s.bodies().size() == 3);
  CHECK(a == 0);
  CHECK(b == 1);
  CHECK(c == 2);
  pdem::index_t next = 0;
  for (const auto& body : s.bodies()) {
    CHECK(body.first == next);
    CHECK(body.count > 0);
    for (pdem::index_t i = body.first; i < body.first + body.count; ++i) CHECK(s.body_of()[std::size_t(i)] == body.id);
    next += body.count;
  }
  CHECK(std::size_t(next) == s.num_nodes());
  CHECK(s.bodies()[1].material.E == 1e6);
  CHECK(s.bodies()[0].name == "a");
  for (pdem::index_t i = s.bodies()[2].first; i < next; ++i) {
    const Vec3d p = s.position(std::size_t(i));
    const double r = std::hypot(p.x() - 20 * h, p.y());
    CHECK((r > 2 * h && r < 4 * h));
  }
  // Masses follow each body's density.
  pdem::Solver<pdem::Pmb<double>> solver(s, pdem::Pmb<double>::from_material(4.5e6, 1.0, pdem::Horizon(h)));
  CHECK(solver.state().mass[0] == doctest::Approx(1900 * h * h * h));
  CHECK(solver.state().mass[std::size_t(s.bodies()[1].first)] == doctest::Approx(1000 * h * h * h));
  // Node sets by predicate and by body.
  CHECK(solver.body_nodes(1).size() == std::size_t(s.bodies()[1].count));
  const auto top = solver.select([&](const Vec3d& X, int body) { return body == 0 && X.z() > 3 * h; });
  CHECK(top.size() == 16);
}
