// Very large deformation: a bilinear-softening clay disc (the paper's
// material) squeezed between two rigid walls to 50 % of its diameter. It
// cracks, crushes and flattens; nothing may go non-finite, no node may
// pass a wall, no two nodes may pass through each other, damage stays in
// [0, 1].
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3, R = 0.5 * h, D = 10e-3, t = 3e-3;
using Law = BilinearSoftening<double>;
using PdDem = Solver<Law, HertzMindlin<double>>;

}  // namespace

TEST_CASE("50 % compression of a disc between rigid walls: no NaN, no node through a wall or through another node, "
          "damage in [0, 1]") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  Scene scene(h);
  scene.add_body(Cylinder(Vec3d::Zero(), Vec3d::UnitY(), 0.5 * D, t), Material{}, "disc");
  SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = Vec3d(0, 0, -9.81);
  PdDem s(scene, Law::from_material(4.5e6, 18e3, 12.0, Horizon(h), SofteningRule::energy_equivalent), cfg);
  // Walls touching the outermost node spheres, each moving in at 0.05 m/s
  // (the paper's stack rate) until the gap is half the diameter.
  double ztop = -1e9, zbot = 1e9;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    ztop = std::max(ztop, double(s.state().X.z[i]));
    zbot = std::min(zbot, double(s.state().X.z[i]));
  }
  const double v = 0.05;
  const int top = s.add_wall({.point = {0, 0, ztop + R}, .normal = {0, 0, -1}, .velocity = {0, 0, -v}, .name = "top"});
  const int bottom =
      s.add_wall({.point = {0, 0, zbot - R}, .normal = {0, 0, 1}, .velocity = {0, 0, v}, .name = "bottom"});
  const double gap0 = (ztop + R) - (zbot - R);
  const long long steps = (long long)std::ceil(0.25 * gap0 / v / s.dt());
  const std::size_t n = s.num_nodes();
  double wall_overlap = 0.0, closest = 1e9, peak = 0.0;
  bool finite = true, bounded = true;
  const long long every = std::max<long long>(1, steps / 100);
  for (long long k = 0; k < steps; k += every) {
    s.run(std::min(every, steps - k));
    const double zt = s.wall_position(top).z(), zb = s.wall_position(bottom).z();
    std::vector<Vec3d> x(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = s.state().X.get(i) + s.state().u.get(i);
      finite = finite && x[i].allFinite() && s.state().v.get(i).allFinite();
      wall_overlap = std::max({wall_overlap, x[i].z() + R - zt, zb - (x[i].z() - R)});
    }
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) closest = std::min(closest, (x[i] - x[j]).norm());
    for (auto phi : s.damage()) bounded = bounded && phi >= 0 && phi <= 1;
    peak = std::max(peak, s.wall_force(top).norm());
  }
  const auto d = s.diagnostics();
  MESSAGE(n << " nodes, " << steps << " steps of " << s.dt() << " s (" << std::string(to_string(s.stable_dt_limit()))
            << " limit): largest wall overlap " << wall_overlap / R << " R, closest pair " << closest / h
            << " h, peak wall force " << peak << " N, " << d.broken_bonds << " of " << d.bonds
            << " bonds broken; final gap " << (s.wall_position(top).z() - s.wall_position(bottom).z()) / gap0 << " of the "
            << "initial");
  CHECK(finite);
  CHECK(bounded);
  CHECK(wall_overlap < R);     // no node centre beyond a wall
  CHECK(closest > 0.5 * h);    // node spheres overlap by less than half a radius each
  CHECK(d.broken_bonds > 0);
  CHECK((s.wall_position(top).z() - s.wall_position(bottom).z()) / gap0 == doctest::Approx(0.5).epsilon(0.01));
}
