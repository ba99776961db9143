/// poured_spheres: pure DEM. Polydisperse spheres (radii 0.5-1 mm, each its
/// own mass and moment of inertia) fall under gravity into a box of five
/// rigid walls and settle into a packing (Hertz-Mindlin with Coulomb
/// friction; no peridynamic body at all: a sphere has no bonds).
///
///   ./build/examples/poured_spheres [out_dir] [spheres_per_side]    (default out/poured 8: 512 spheres)
///
/// Writes poured.csv (time, kinetic and rotational energy, contacts, the
/// packing's top, the energy account's gravity work and residual),
/// poured.pvd + VTU snapshots (velocity, radius: ParaView's Glyph filter
/// with "Scale Array" radius draws the spheres), energy.png, and prints
/// the solid fraction of the settled packing and the energy balance.

#include <pdem/pdem.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

int main(int argc, char** argv) {
  using namespace pdem;
  const std::string out = argc > 1 ? argv[1] : "out/poured";
  const int n = argc > 2 ? std::atoi(argv[2]) : 8;
  if (n < 2 || n > 40) {
    std::fprintf(stderr, "poured_spheres: spheres_per_side = %s must lie in [2, 40]\n", argc > 2 ? argv[2] : "?");
    return 2;
  }
  const double r_min = 0.5e-3, r_max = 1.0e-3, pitch = 2.2 * r_max;  // [m]
  const double L = n * pitch;                                          // box width [m]

  Material grain;  // the paper's clay as a granular material
  grain.restitution = 0.5;
  grain.friction = 0.5;
  // The lattice spacing only sets the contact lists' skin here (no PD body).
  Scene scene(r_min);
  std::uint32_t seed = 2026;  // a fixed linear congruential sequence: the same packing every run
  auto uniform = [&seed] {
    seed = 1664525u * seed + 1013904223u;
    return double(seed >> 8) / double(1u << 24);
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        scene.add_sphere(Vec3d((i + 0.5) * pitch, (j + 0.5) * pitch, (k + 0.5) * pitch + r_max),
                         r_min + (r_max - r_min) * uniform(), grain);

  SolverConfig cfg;
  cfg.gravity = Vec3d(0, 0, -9.81);
  using Law = Pmb<double>;  // no body has bonds: the bond law is never evaluated
  Solver<Law, HertzMindlin<double>> s(scene, Law::from_material(grain.E, 1.0, Horizon(r_min)), cfg);
  for (int a = 0; a < 2; ++a) {
    s.add_wall({.point = Vec3d::Zero(), .normal = Vec3d::Unit(a), .friction = 0.5});
    s.add_wall({.point = L * Vec3d::Unit(a), .normal = -Vec3d::Unit(a), .friction = 0.5});
  }
  s.add_wall({.point = Vec3d::Zero(), .normal = Vec3d::UnitZ(), .friction = 0.5, .name = "floor"});
  for (std::size_t i = 0; i < s.num_nodes(); ++i)  // a little sideways motion: no columns
    s.state().v.set(i, Vec3d(0.05 * (uniform() - 0.5), 0.05 * (uniform() - 0.5), 0));

  const auto& rad = s.radius();
  auto top = [&] {
    double z = 0.0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) z = std::max(z, s.state().X.z[i] + s.state().u.z[i] + rad[i]);
    return z;
  };
  io::Recorder rec(s, out, "poured");
  rec.add_column("rotational_J", [&] { return s.diagnostics().rotational; });
  rec.add_column("contacts", [&] { return double(s.num_contacts()); });
  rec.add_column("top_m", top);
  rec.add_column("gravity_work_J", [&] { return s.energy_account().work_in(); });
  rec.add_column("residual_J", [&] { return s.energy_account().residual(); });

  // The top layer falls n pitches in sqrt(2 n pitch / g); then as long again to settle.
  const double t_end = 0.15 + 3.0 * std::sqrt(2.0 * n * pitch / 9.81);
  const long long steps = std::llround(t_end / s.dt()) / 100 * 100;
  std::printf("poured_spheres: %zu spheres, radii %.2f-%.2f mm, box %.1f mm wide; dt = %.3g s (%s limit), %lld steps\n",
              s.num_nodes(), 1e3 * r_min, 1e3 * r_max, 1e3 * L, s.dt(), to_string(s.stable_dt_limit()), steps);
  for (long long k = 0; k <= steps; ++k) {
    if (k % (steps / 100) == 0) rec.record();
    if (k % (steps / 4) == 0) rec.snapshot();
    s.step();
  }

  double V = 0.0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) V += 4.0 / 3.0 * std::numbers::pi * rad[i] * rad[i] * rad[i];
  const EnergyAccount a = s.energy_account();
  const auto d = s.diagnostics();
  std::printf("poured_spheres: settled %.2f mm high, solid fraction %.3f; %zu contacts\n", 1e3 * top(),
              V / (L * L * top()), s.num_contacts());
  std::printf("poured_spheres: gravity work %.4g J, kinetic + rotational %.3g J, dissipated %.4g J, residual %.2e of "
              "the work\n",
              a.work_in(), d.kinetic + d.rotational, a.dissipated(), a.residual() / a.work_in());
  io::PlotOptions po;
  po.title = "Poured spheres: energy";
  po.x_label = "time [s]";
  po.y_label = "energy [J]";
  io::plot_png(rec.dir() / "poured.csv",
               {{"time", "kinetic", "kinetic"}, {"time", "gravity_work_J", "gravity work"},
                {"time", "residual_J", "residual"}},
               rec.dir() / "energy.png", po);
  return 0;
}
