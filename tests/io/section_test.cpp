// io::mid_plane_nodes and io::take_section: the layer of a box lattice is
// one whole row of nodes (nx * nz of them, all at the lattice y nearest to
// the requested one, the positive side on a tie), and a section holds each
// node's value at its deformed position, leaving out (and counting) the
// nodes displaced outside its window.
#include <doctest/doctest.h>

#include <pdem/io/section.hpp>
#include <pdem/pdem.hpp>

#include <cmath>
#include <set>
#include <utility>
#include <vector>

namespace {

using S = pdem::Solver<pdem::Pmb<double>>;
constexpr double h = 1e-3;

S box_solver(const pdem::Scene& scene) {
  return S(scene, pdem::Pmb<double>::from_material(4.5e6, 0.01, pdem::Horizon(h)));
}

}  // namespace

TEST_CASE("section: the layer nearest y0 is a whole lattice row, the positive side on a tie") {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box({0, 0, 0}, {0.010, 0.006, 0.004}), pdem::Material{}, "box");
  const S s = box_solver(scene);
  const auto& X = s.state().X;
  std::set<double> xs, ys, zs;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    xs.insert(X.x[i]);
    ys.insert(X.y[i]);
    zs.insert(X.z[i]);
  }
  REQUIRE(xs.size() * ys.size() * zs.size() == s.num_nodes());  // a full box lattice
  const std::vector<double> y(ys.begin(), ys.end());
  REQUIRE(y.size() >= 3);

  for (std::size_t k = 0; k < y.size(); ++k) {
    // Slightly off a layer: that layer. Exactly between two: the upper one.
    for (const double y0 : {y[k] + 0.2 * h, y[k] - 0.2 * h}) {
      const auto layer = pdem::io::mid_plane_nodes(s, y0);
      CHECK(layer.size() == xs.size() * zs.size());
      for (auto i : layer) CHECK(X.y[i] == y[k]);
    }
    if (k + 1 < y.size()) {
      const auto layer = pdem::io::mid_plane_nodes(s, 0.5 * (y[k] + y[k + 1]));
      REQUIRE_FALSE(layer.empty());
      CHECK(X.y[layer.front()] == y[k + 1]);
    }
  }
}

TEST_CASE("section: values at the deformed positions, nodes outside the window counted, not drawn") {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box({0, 0, 0}, {0.010, 0.006, 0.004}), pdem::Material{}, "box");
  S s = box_solver(scene);
  const auto layer = pdem::io::mid_plane_nodes(s, 0.003);
  REQUIRE(layer.size() > 4);
  // Move two of the layer's nodes far away in +x, the rest by a small shift.
  auto& st = s.state();
  for (std::size_t a = 0; a < layer.size(); ++a) {
    st.u.x[layer[a]] = a < 2 ? 1.0 : 1e-4;
    st.u.z[layer[a]] = -2e-4;
  }
  std::vector<double> value(s.num_nodes());
  for (std::size_t i = 0; i < s.num_nodes(); ++i) value[i] = double(i);
  const pdem::io::Window frame{-0.01, 0.02, -0.01, 0.01};
  const auto sec = pdem::io::take_section(std::as_const(s), layer, value, frame);
  CHECK(sec.outside == 2);
  REQUIRE(sec.x.size() == layer.size() - 2);
  REQUIRE(sec.z.size() == sec.x.size());
  REQUIRE(sec.value.size() == sec.x.size());
  const auto& X = std::as_const(s).state().X;
  for (std::size_t b = 0; b < sec.x.size(); ++b) {
    const auto i = std::size_t(sec.value[b]);  // the value names the node
    CHECK(sec.x[b] == doctest::Approx(X.x[i] + 1e-4));
    CHECK(sec.z[b] == doctest::Approx(X.z[i] - 2e-4));
  }
  CHECK(sec.y == X.y[layer.front()]);
  CHECK(sec.x0 == frame.x0);
  CHECK(sec.z1 == frame.z1);
}
