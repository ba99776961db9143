/// impact: a PMB sphere strikes a brittle plate. The plate cracks under the
/// sphere and its fragments fly off; once their bonds are broken they
/// interact only by Hertz-Mindlin contact, as do the sphere and the plate.
///
///   ./build/examples/impact [out_dir] [nodes_across_plate]    (default out/impact 40)
///
/// Writes impact.csv (time, energies, broken bonds, momentum, contacts), impact.pvd + VTU snapshots (damage, velocity) and prints the
/// momentum balance: no gravity and no walls, so the total momentum must stay
/// that of the sphere before impact (bond and contact forces act in equal
/// and opposite pairs).

#include <pdem/pdem.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  using namespace pdem;
  const std::string out = argc > 1 ? argv[1] : "out/impact";
  const int n = argc > 2 ? std::atoi(argv[2]) : 40;
  const double L = 0.04, t = 0.004, R = 0.005, h = L / n;  // plate 40 x 40 x 4 mm, sphere 10 mm across
  const double v0 = 20.0;                                   // impact speed [m/s]

  // A stiff sphere and a plate of brittle clay (a small fracture energy).
  Material plate_mat, ball_mat;
  ball_mat.E = 5 * plate_mat.E;
  Scene scene(h);
  scene.add_body(Box({-L / 2, -L / 2, -t}, {L / 2, L / 2, 0}), plate_mat, "plate");
  scene.add_body(Sphere({0, 0, R + h}, R), ball_mat, "sphere");

  // One PMB law per body (Silling & Askari 2005): G0 sets the breaking stretch.
  using Law = Pmb<double>;
  const Horizon hz(h, 3.0);
  const std::vector<Law> laws = {Law::from_material(plate_mat.E, 0.5, hz), Law::from_material(ball_mat.E, 50.0, hz)};
  Solver<Law, HertzMindlin<double>> s(scene, laws);
  const double z_split = 0.5 * h;  // sphere nodes lie above, plate nodes below
  s.set_velocity([&](const Vec3d& X) { return X.z() > z_split ? Vec3d(0, 0, -v0) : Vec3d::Zero(); });

  auto momentum = [&] {
    Vec3d p = Vec3d::Zero();
    const auto& st = s.state();
    for (std::size_t i = 0; i < s.num_nodes(); ++i)
      p += double(st.mass[i]) * Vec3d(st.v.x[i], st.v.y[i], st.v.z[i]);
    return p;
  };
  const Vec3d p0 = momentum();
  io::Recorder rec(s, out, "impact");
  rec.add_column("momentum_z", [&] { return momentum().z(); });
  rec.add_column("contacts", [&] { return double(s.num_contacts()); });

  // Until the sphere, unhindered, would have travelled its diameter and the plate's thickness.
  const long long steps = std::max(50LL, std::llround((2 * R + t) / v0 / s.dt()) / 50 * 50);
  for (long long k = 0; k <= steps; ++k) {
    if (k % (steps / 50) == 0) rec.record();
    if (k % (steps / 5) == 0) rec.snapshot();
    s.step();
  }

  // Plate nodes moving faster than a tenth of v0: fragments thrown off.
  long long flying = 0;
  const auto& st = s.state();
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    if (st.X.z[i] < z_split && Vec3d(st.v.x[i], st.v.y[i], st.v.z[i]).norm() > 0.1 * v0) ++flying;
  const Vec3d p1 = momentum();
  std::printf("impact: %zu nodes, %lld steps of %.3g s; broken bonds %lld of %zu; %lld plate nodes faster than "
              "%.1f m/s\n",
              s.num_nodes(), s.step_count(), s.dt(), observe::broken_bonds(s), s.num_bonds(), flying, 0.1 * v0);
  std::printf("impact: momentum before %.9g, after %.9g kg m/s (relative change %.2e)\n", p0.z(), p1.z(),
              (p1 - p0).norm() / p0.norm());
  return 0;
}
