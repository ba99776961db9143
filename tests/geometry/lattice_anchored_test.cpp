// lattice_centred(): a disc of N spacings across and a box of n spacings
// hold exactly N (n) node layers along each axis, for odd and even counts,
// placed symmetrically about the shape's centre (the node set is its own
// mirror image through the centre), and the shape's region is unchanged.
#include <pdem/geometry/lattice_anchored.hpp>
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <set>
#include <tuple>

namespace {

// Distinct lattice coordinates (in units of h about `c`) along each axis,
// and whether every node has its mirror image through `c`.
struct Layers {
  std::size_t n[3];
  bool symmetric;
};
Layers layers(const pdem::Scene& sc, const pdem::Vec3d& c) {
  const double h = sc.h();
  std::set<long> k[3];
  std::set<std::tuple<long, long, long>> all;
  const std::vector<double>* x[3] = {&sc.x(), &sc.y(), &sc.z()};
  for (std::size_t i = 0; i < sc.num_nodes(); ++i) {
    long q[3];
    for (int a = 0; a < 3; ++a) {
      q[a] = std::lround(2.0 * ((*x[a])[i] - c[a]) / h);  // twice the offset in h: integer for both lattices
      k[a].insert(q[a]);
    }
    all.insert({q[0], q[1], q[2]});
  }
  bool sym = true;
  for (const auto& [a, b, d] : all) sym = sym && all.count({-a, -b, -d}) == 1;
  return {{k[0].size(), k[1].size(), k[2].size()}, sym};
}

}  // namespace

TEST_CASE("lattice_centred: a disc of N spacings across holds N node layers across and t/h through, symmetric about its centre, for odd and even N") {
  for (int N = 7; N <= 16; ++N) {
    CAPTURE(N);
    const double D = 0.05, h = D / N, t = 4 * h + (N % 2) * h;  // thickness: 4 or 5 spacings
    const pdem::Vec3d c(0.01, -0.02, 0.3);
    pdem::Scene sc(h);
    sc.add_body(pdem::lattice_centred(pdem::Cylinder(c, pdem::Vec3d::UnitY(), D / 2, t), h), pdem::Material{});
    const Layers l = layers(sc, c);
    CHECK(l.n[0] == std::size_t(N));
    CHECK(l.n[2] == std::size_t(N));
    CHECK(l.n[1] == std::size_t(std::lround(t / h)));
    CHECK(l.symmetric);
  }
}

TEST_CASE("lattice_centred: the shape is unchanged, only its anchor moves (by h/2 along odd extents)") {
  const double h = 0.01;
  const pdem::Box box({0, 0, 0}, {0.05, 0.04, 0.03});  // 5, 4, 3 spacings
  const auto a = pdem::lattice_centred(box, h);
  CHECK(a.anchor().x() == doctest::Approx(0.025 + 0.005));
  CHECK(a.anchor().y() == doctest::Approx(0.02));
  CHECK(a.anchor().z() == doctest::Approx(0.015 + 0.005));
  CHECK(a.contains({0.001, 0.001, 0.001}) == box.contains({0.001, 0.001, 0.001}));
  CHECK(!a.contains({0.06, 0.0, 0.0}));
  pdem::Scene sc(h);
  sc.add_body(a, pdem::Material{});
  CHECK(sc.num_nodes() == 5u * 4u * 3u);
  CHECK_THROWS_AS(pdem::lattice_centred(box, 0.0), pdem::InvalidArgument);
}
