// The stack scene of the paper (docs/model.md 5.2): three uncracked copies of the
// DC disc in lower, middle and upper layers between z = 0 and z = 150 mm;
// node counts against the analytic volume, disc centres, touching but not
// overlapping neighbours, walls tangent to the node spheres.
#include "paper/scenes.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace {

pdem::examples::DiscGeometry disc(int n) {
  pdem::examples::DiscGeometry g;
  g.resolution = n;
  return g;
}

}  // namespace

TEST_CASE("Stack: each disc's node count times h^3 matches pi D^2 t / 4 within 2 % (even N >= 10 but 16), the three are identical") {
  for (int n : {12, 14, 18, 20, 24, 32, 64}) {
    CAPTURE(n);
    const auto st = pdem::examples::make_stack_scene(disc(n), pdem::Material{});
    const double h = st.disc.h(), v = std::numbers::pi * 0.25 * 0.05 * 0.05 * 0.025;
    REQUIRE(st.scene.bodies().size() == 3);
    for (const auto& b : st.scene.bodies()) {
      CAPTURE(b.name);
      CHECK(std::abs(double(b.count) * h * h * h / v - 1.0) < 0.02);
      CHECK(b.count == st.scene.bodies().front().count);
    }
    CHECK(st.scene.precracks().empty());
  }
  // The paper: "the total number of material points was about 300,000".
  const auto st64 = pdem::examples::make_stack_scene(disc(64), pdem::Material{});
  CHECK(st64.scene.num_nodes() > 285000);
  CHECK(st64.scene.num_nodes() < 330000);
}

TEST_CASE("Stack: lower, middle, upper discs centred at z = 25, 75, 125 mm; walls at z = 0 and 150 mm; neighbours touch without overlap") {
  for (int n : {16, 25, 30}) {
    CAPTURE(n);
    const auto st = pdem::examples::make_stack_scene(disc(n), pdem::Material{});
    const auto& bodies = st.scene.bodies();
    const double h = st.disc.h();
    const char* names[] = {"lower", "middle", "upper"};
    for (int k = 0; k < 3; ++k) {
      const auto& b = bodies[std::size_t(k)];
      CHECK(b.name == names[k]);
      const pdem::Vec3d mid = 0.5 * (b.bounds.lo + b.bounds.hi);
      CHECK(mid.x() == doctest::Approx(0.0).epsilon(1e-9));
      CHECK(std::abs(mid.y()) < 1e-9);
      CHECK(mid.z() == doctest::Approx(0.025 + 0.05 * k).epsilon(1e-9));
      CHECK(st.centres[std::size_t(k)].z() == doctest::Approx(0.025 + 0.05 * k).epsilon(1e-12));
    }
    CHECK(std::abs(st.lower_wall_z()) < 1e-9);
    CHECK(st.upper_wall_z() == doctest::Approx(0.150).epsilon(1e-9));
    // Closest pair of nodes of two neighbouring discs: exactly h apart (the
    // node spheres touch at the contact line), never closer.
    for (int k = 0; k < 2; ++k) {
      const auto& a = bodies[std::size_t(k)];
      const auto& b = bodies[std::size_t(k + 1)];
      double dmin = std::numeric_limits<double>::infinity();
      for (auto i = a.first; i < a.first + a.count; ++i) {
        const auto p = st.scene.position(std::size_t(i));
        if (p.z() < a.bounds.hi.z() - 0.5 * h) continue;
        for (auto j = b.first; j < b.first + b.count; ++j) {
          const auto q = st.scene.position(std::size_t(j));
          if (q.z() > b.bounds.lo.z() + 0.5 * h) continue;
          dmin = std::min(dmin, (p - q).norm());
        }
      }
      CHECK(dmin == doctest::Approx(h).epsilon(1e-9));
    }
  }
}
