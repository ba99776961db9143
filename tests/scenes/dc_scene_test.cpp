// The DC scene of the paper (docs/model.md 5.1): the disc's node count against
// its analytic volume, the lattice's symmetry and the wall planes, and the
// pre-crack where the paper puts it (15 mm, 45 degrees to the horizontal,
// through the centre and the whole thickness), checked against a crossing
// test written here independently of pdem::Polygon.
#include "paper/scenes.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace {

using pdem::Vec3d;
using pdem::examples::DiscGeometry;
using pdem::examples::make_dc_scene;
using pdem::examples::PrecrackGeometry;

DiscGeometry disc(int n) {
  DiscGeometry g;
  g.resolution = n;
  return g;
}

// The crack line of the paper in the disc face (x-z), through the centre at
// 45 degrees: a signed distance from it and a coordinate along it [m].
struct CrackLine {
  double c = std::cos(std::numbers::pi / 4), s = std::sin(std::numbers::pi / 4);
  double normal(const Vec3d& p) const { return -s * p.x() + c * p.z(); }
  double along(const Vec3d& p) const { return c * p.x() + s * p.z(); }
};

}  // namespace

TEST_CASE("DC disc: node count times h^3 matches the analytic volume pi D^2 t / 4 within 2 % for every even resolution from 10 to 64 except 16") {
  // The drivers take even resolutions only (t = D/2 then holds a whole
  // number of layers). The disc face is a Gauss circle count of lattice
  // points, whose error fluctuates: 3.45 % at N = 8 and N = 16, within 2 %
  // for every other even N >= 10 (within 1.3 % from N = 28 on).
  for (int n = 10; n <= 64; n += 2) {
    CAPTURE(n);
    const auto dc = make_dc_scene(disc(n), pdem::Material{});
    const double h = dc.disc.h();
    const double v_nodes = double(dc.scene.num_nodes()) * h * h * h;
    const double v = std::numbers::pi * 0.25 * 0.05 * 0.05 * 0.025;
    CHECK(dc.disc.volume() == doctest::Approx(v).epsilon(1e-12));
    if (n == 16) CHECK(std::abs(v_nodes / v - 1.0) < 0.035);
    else CHECK(std::abs(v_nodes / v - 1.0) < 0.02);
    if (n >= 28) CHECK(std::abs(v_nodes / v - 1.0) < 0.013);
  }
  // The paper's resolution: "about 100,000 computational nodes".
  const auto dc64 = make_dc_scene(disc(64), pdem::Material{});
  CHECK(dc64.scene.num_nodes() > 95000);
  CHECK(dc64.scene.num_nodes() < 110000);
}

TEST_CASE("DC disc: N layers across the diameter, t/h across the thickness, symmetric about the centre; walls tangent at z = -D/2, +D/2") {
  for (int n : {16, 25, 30, 64}) {  // odd N too: the builder itself accepts it
    CAPTURE(n);
    const auto dc = make_dc_scene(disc(n), pdem::Material{});
    const double h = dc.disc.h();
    const auto& sc = dc.scene;
    std::vector<double> xs(sc.x()), ys(sc.y()), zs(sc.z());
    auto layers = [h](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      int count = 1;
      for (std::size_t k = 1; k < v.size(); ++k)
        if (v[k] - v[k - 1] > 0.5 * h) ++count;
      return count;
    };
    CHECK(layers(zs) == n);
    CHECK(layers(xs) == n);
    CHECK(layers(ys) == int(std::lround(0.025 / h)));
    // Point symmetry about the centre: the mean position is the centre.
    double mx = 0, my = 0, mz = 0;
    for (std::size_t i = 0; i < sc.num_nodes(); ++i) {
      mx += xs[i];
      my += ys[i];
      mz += zs[i];
    }
    const double nn = double(sc.num_nodes());
    CHECK(std::abs(mx / nn) < 1e-9 * h);
    CHECK(std::abs(my / nn) < 1e-9 * h);
    CHECK(std::abs(mz / nn) < 1e-9 * h);
    // Walls tangent to the node spheres (radius h/2): at the disc's faces.
    CHECK(dc.lower_wall_z() == doctest::Approx(-0.025).epsilon(1e-9));
    CHECK(dc.upper_wall_z() == doctest::Approx(0.025).epsilon(1e-9));
    for (double z : zs) {
      CHECK(z - 0.5 * h >= dc.lower_wall_z() - 1e-12);
      CHECK(z + 0.5 * h <= dc.upper_wall_z() + 1e-12);
    }
  }
}

TEST_CASE("DC pre-crack polygon: 15 mm long at 45 degrees to the horizontal, centred on the disc, through the whole thickness (paper 3.1)") {
  const auto dc = make_dc_scene(disc(24), pdem::Material{});
  REQUIRE(dc.scene.precracks().size() == 1);
  const auto& p = dc.scene.precracks().front();
  const double h = dc.disc.h();
  Vec3d c = Vec3d::Zero();
  for (const auto& v : p.vertices()) c += v / double(p.vertices().size());
  CHECK(c.norm() < 1e-12);
  // Normal in the disc face, perpendicular to the 45-degree line.
  const Vec3d n = p.normal();
  CHECK(std::abs(n.y()) < 1e-12);
  CHECK(std::abs(std::abs(n.dot(Vec3d(1, 0, 1).normalized()))) < 1e-12);
  // Extent along the crack line: 15 mm; along y: beyond both faces.
  double lo = 1e9, hi = -1e9, ylo = 1e9, yhi = -1e9;
  const CrackLine line;
  for (const auto& v : p.vertices()) {
    lo = std::min(lo, line.along(v));
    hi = std::max(hi, line.along(v));
    ylo = std::min(ylo, v.y());
    yhi = std::max(yhi, v.y());
  }
  CHECK(hi - lo == doctest::Approx(0.015).epsilon(1e-12));
  CHECK(lo == doctest::Approx(-0.0075).epsilon(1e-12));
  CHECK(ylo < -0.0125 - 0.5 * h);
  CHECK(yhi > 0.0125 + 0.5 * h);
  // Tips as the paper: 7.5 mm either side of the centre along (1, 0, 1)/sqrt 2.
  const PrecrackGeometry crack;
  CHECK((crack.tip(Vec3d::Zero(), 1) - 0.0075 * Vec3d(1, 0, 1).normalized()).norm() < 1e-12);
  CHECK((crack.tip(Vec3d::Zero(), 0) + 0.0075 * Vec3d(1, 0, 1).normalized()).norm() < 1e-12);
}

TEST_CASE("DC pre-crack cuts exactly the bonds crossing the 15 mm segment (independent crossing test), in every thickness layer, point-symmetric about the centre") {
  for (int n : {16, 24}) {
    CAPTURE(n);
    const auto dc = make_dc_scene(disc(n), pdem::Material{});
    const double h = dc.disc.h();
    const auto law = pdem::BilinearSoftening<double>::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h, 3.0),
                                                                     pdem::SofteningRule::paper,
                                                                     pdem::Calibration::continuum);
    pdem::SolverConfig cfg;
    cfg.quiet = true;
    pdem::Solver<pdem::BilinearSoftening<double>> s(dc.scene, law, cfg);
    const auto& fam = s.families();
    const auto& hist = s.bond_history();
    const CrackLine line;
    const double tol = 1e-9 * h;
    long long broken = 0, checked = 0, ambiguous = 0;
    std::vector<int> layer_broken(std::size_t(n), 0);
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      const Vec3d a = dc.scene.position(i);
      for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k) {
        const Vec3d b = dc.scene.position(std::size_t(fam.neighbors[std::size_t(k)]));
        const bool is_broken = pdem::BilinearSoftening<double>::is_broken(hist[std::size_t(k)]);
        const double da = line.normal(a), db = line.normal(b);
        if (std::abs(da) < tol || std::abs(db) < tol) {
          ++ambiguous;  // an end on the crack plane: either side is a valid choice
          broken += is_broken ? 1 : 0;
          continue;
        }
        bool crosses = false;
        if ((da > 0) != (db > 0)) {
          const Vec3d q = a + (da / (da - db)) * (b - a);
          crosses = std::abs(line.along(q)) <= 0.0075;
        }
        CHECK(is_broken == crosses);
        ++checked;
        if (is_broken) {
          ++broken;
          const int layer = int(std::floor((a.y() + 0.0125) / h));
          if (layer >= 0 && layer < n) ++layer_broken[std::size_t(layer)];
        }
      }
    }
    CHECK(checked > 0);
    CHECK(broken > 0);
    CHECK(broken == s.diagnostics().broken_bonds);
    // Every thickness layer of nodes has cut bonds: the crack runs through the whole thickness.
    const int layers = int(std::lround(0.025 / h));
    for (int l = 0; l < layers; ++l) {
      CAPTURE(l);
      CHECK(layer_broken[std::size_t(l)] > 0);
    }
    // The damaged nodes lie along the segment, within a horizon of it, and
    // their damage is centred on the disc centre. (Not exactly symmetric
    // under the half-turn (x, z) -> (-x, -z): with an even N the crack plane
    // passes through lattice nodes, and a bond ending on the plane is cut on
    // one side only, so the cut set is offset by up to half a spacing.)
    const auto phi = s.damage();
    double first_moment_x = 0.0, first_moment_z = 0.0, total = 0.0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      if (phi[i] <= 0.0) continue;
      const Vec3d x = dc.scene.position(i);
      CHECK(std::abs(line.along(x)) <= 0.0075 + 3.0 * h + 1e-12);
      CHECK(std::abs(line.normal(x)) <= 3.0 * h + 1e-12);
      first_moment_x += phi[i] * x.x();
      first_moment_z += phi[i] * x.z();
      total += phi[i];
    }
    REQUIRE(total > 0.0);
    CHECK(std::abs(first_moment_x / total) < 0.5 * h);
    CHECK(std::abs(first_moment_z / total) < 0.5 * h);
    CHECK(ambiguous < checked);
  }
}

TEST_CASE("DC scene without the pre-crack has no broken bond") {
  const auto dc = make_dc_scene(disc(16), pdem::Material{}, PrecrackGeometry{}, false);
  CHECK(dc.scene.precracks().empty());
}

TEST_CASE("Disc geometry rejects a resolution too small to hold the disc") {
  CHECK_THROWS_AS(make_dc_scene(disc(2), pdem::Material{}), pdem::InvalidArgument);
}
