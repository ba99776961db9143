#include <pdem/pdem.hpp>

int main() {
  using namespace pdem;
  const double D = 0.05, h = D / 16;              // 16 nodes across the disc

  // Geometry: bodies are the lattice nodes inside a shape (cylinder, box,
  // sphere or a predicate), each with its own material; pre-cracks are
  // polygons that cut every bond crossing them.
  Scene scene(h);
  Material clay;                                   // E = 4.5 MPa, rho = 1900 kg/m^3, contact nu, e, mu
  scene.add_body(Cylinder({0, 0, 0}, {0, 1, 0}, D / 2, 0.025), clay, "disc");
  const double a = 0.0075 / std::sqrt(2.0);        // 15 mm flaw at 45 degrees
  scene.add_precrack(Polygon::rectangle({0, 0, 0}, {a, 0, a}, {0, 0.02, 0}));

  // Physics, chosen at compile time: bond law, contact law, search, integrator.
  using Law = BilinearSoftening<double>;
  using S = Solver<Law, HertzMindlin<double>, CellListSearch, VelocityVerlet>;
  const auto law = Law::from_material(4.5e6, 18e3, 12.0, Horizon(h, 3.0),  // E, sigma_u, Gf
                                      SofteningRule::paper);                // sc = s0_PMB(Gf)
  SolverConfig cfg;
  cfg.gravity = {0, 0, -9.81};                     // dt = 0: 0.8 x the stable estimate
  S solver(scene, law, cfg);

  // Rigid walls with a prescribed velocity; their reactions are recorded.
  const int lower = solver.add_wall({.point = {0, 0, -D / 2}, .normal = {0, 0, 1}, .velocity = {0, 0, 1e-3}, .name = "lower"});
  solver.add_wall({.point = {0, 0, D / 2}, .normal = {0, 0, -1}, .name = "upper"});

  // Outputs: CSV time series (flushed per row) and VTU + PVD for ParaView.
  io::Recorder rec(solver, "out/tour", "disc");
  rec.add_column("P", [&] { return solver.wall_force(lower).z(); });
  for (int k = 0; k < 50; ++k) {
    solver.run(100);
    rec.record();
    if (k % 10 == 0) rec.snapshot();
  }
  io::save_checkpoint(solver, "out/tour/disc.ckpt");   // io::load_checkpoint resumes bit for bit
}
