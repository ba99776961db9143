/// three_point_bending: a notched clay beam on two supports, loaded at
/// midspan, with the bilinear softening law (Niazi et al. 2021). The
/// supports and the loading pin are rigid node sets: their dofs are
/// prescribed (zero, and a downward velocity), and the load is the reaction
/// the pin provides, minus Solver::total_force of its nodes. Cundall's local
/// damping (LocalDampingVerlet) keeps the loading quasi-static.
///
///   ./build/examples/three_point_bending [out_dir] [nodes_through_depth]   (default out/bending 10)
///
/// Writes load_deflection.csv and .png and prints the initial stiffness
/// against Timoshenko beam theory for the unnotched beam,
///   k = 1 / (S^3 / (48 E I) + S / (4 kappa G A)),  kappa = 5/6, G = E / (2 (1 + nu)), nu = 1/4
/// (bond-based PD). The notch, the node sets' finite width and the PD surface
/// make the beam softer than that: the example expects 0.6 to 1.1 times k.

#include <pdem/pdem.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace pdem;
  const std::string out = argc > 1 ? argv[1] : "out/bending";
  const int n = argc > 2 ? std::atoi(argv[2]) : 10;
  const double W = 0.02, B = 0.01, S = 0.08, L = 0.1;  // depth, thickness, span, length [m]
  const double h = W / n, a = 0.25 * W;                // notch depth a/W = 1/4
  const double rate = 0.004;                           // pin speed [m/s]
  const double travel = 0.001;                         // pin travel [m]

  Material clay;  // E = 4.5 MPa, rho = 1900 kg/m^3
  Scene scene(h);
  scene.add_body(Box({-L / 2, 0, 0}, {L / 2, B, W}), clay, "beam");
  // The notch: a plane at midspan from the bottom face up to depth a.
  scene.add_precrack(Polygon::rectangle({0, B / 2, a / 2}, {0, B / 2 + h, 0}, {0, 0, a / 2}));

  using Law = BilinearSoftening<double>;
  const auto law = Law::from_material(clay.E, 18e3, 12.0, Horizon(h, 3.0), SofteningRule::paper);
  SolverConfig cfg;
  cfg.dt_safety = 0.5;
  cfg.surface_correction = true;  // the beam is only a few horizons deep
  Solver<Law, NoContact, CellListSearch, LocalDampingVerlet> s(scene, law, cfg, {}, LocalDampingVerlet(0.8));

  // Supports: the bottom layer within one spacing of x = +-S/2; pin: the
  // top layer within one spacing of x = 0.
  auto near = [h](double x, double x0) { return std::abs(x - x0) <= 1.01 * h; };
  const auto supports = s.select([&](const Vec3d& X) {
    return X.z() < h && (near(X.x(), -S / 2) || near(X.x(), S / 2));
  });
  const auto pin = s.select([&](const Vec3d& X) { return X.z() > W - h && near(X.x(), 0.0); });
  s.prescribe_velocity(supports, Vec3d::Zero(), dof_z);
  s.prescribe_velocity(pin, Vec3d(0, 0, -rate), dof_z);

  std::filesystem::create_directories(out);
  io::CsvSeries curve(out + "/load_deflection.csv", {"deflection_m", "load_N", "broken_bonds"});
  const long long steps = std::llround(travel / rate / s.dt());
  std::vector<double> d, P;
  for (long long k = 1; k <= steps; ++k) {
    s.step();
    if (k % 20 != 0) continue;
    d.push_back(rate * s.time());
    P.push_back(s.total_force(pin).z());  // the bonds pull the pin up: that is the load
    curve.row(d.back(), P.back(), double(observe::broken_bonds(s)));
  }
  io::PlotOptions po;
  po.title = "three-point bending of a notched beam (a/W = 0.25)";
  po.x_label = "deflection [mm]";
  po.x_scale = 1e3;
  po.y_label = "load [N]";
  io::plot_png(out + "/load_deflection.csv", "deflection_m", "load_N", out + "/load_deflection.png", po);

  // Initial stiffness: least squares through the origin over 10-40 % of the peak.
  const double peak = *std::max_element(P.begin(), P.end());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < P.size() && P[i] < 0.9 * peak; ++i)
    if (P[i] >= 0.1 * peak && P[i] <= 0.4 * peak) sxy += d[i] * P[i], sxx += d[i] * d[i];
  const double slope = sxy / sxx;
  const double I = B * W * W * W / 12, G = clay.E / 2.5;
  const double k_beam = 1.0 / (S * S * S / (48 * clay.E * I) + S / (4 * (5.0 / 6.0) * G * B * W));
  std::printf("three_point_bending: %zu nodes, %lld steps; peak load %.4g N at %.3g mm\n", s.num_nodes(), steps, peak,
              1e3 * d[std::size_t(std::max_element(P.begin(), P.end()) - P.begin())]);
  std::printf("three_point_bending: initial stiffness %.4g N/m = %.3f x Timoshenko's %.4g N/m (expected 0.6-1.1)\n",
              slope, slope / k_beam, k_beam);
  return slope / k_beam >= 0.6 && slope / k_beam <= 1.1 ? 0 : 3;
}
