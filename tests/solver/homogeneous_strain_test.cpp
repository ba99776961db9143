// Stress approximation under a homogeneous strain (docs/model.md 2.3, 4a):
// sigma_i = 1/2 sum_j f_ij (x) xi_ij V_j at a node deep inside a box, against
// C : eps with the stiffness computed independently from the lattice stencil.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <span>

namespace {

constexpr double E = 4.5e6, h = 1e-3;

// Stencil sums over an interior node's family, in units of h, with the
// PA-HHB weight of docs/model.md 4a: m4 = sum xi_x^4/|xi|^3, m22 = sum
// xi_x^2 xi_y^2/|xi|^3.
struct Stencil {
  double m4 = 0, m22 = 0;
};
Stencil stencil(bool pv) {
  Stencil s;
  for (int a = -4; a <= 4; ++a)
    for (int b = -4; b <= 4; ++b)
      for (int c = -4; c <= 4; ++c) {
        const double l2 = a * a + b * b + c * c;
        if (l2 == 0 || l2 > 9.0 * (1 + 1e-9)) continue;
        const double l = std::sqrt(l2);
        const double beta = pv ? std::clamp(3.5 - l, 0.0, 1.0) : 1.0;
        s.m4 += a * a * a * a / (l * l * l) * beta;
        s.m22 += a * a * b * b / (l * l * l) * beta;
      }
  return s;
}
const double continuum_m4 = std::numbers::pi * 81.0 / 5.0;  // pi (delta/h)^4 / 5

// Small strain: the stretch is linear in eps up to O(eps), and a float
// stretch needs eps well above its 1e-7 resolution.
template <class T>
double strain() {
  return std::is_same_v<T, float> ? 1e-4 : 1e-7;
}
template <class T>
double tol() {
  return std::is_same_v<T, float> ? 2e-3 : 2e-6;
}

pdem::Scene box_scene(int n) {
  // n^3 nodes, cell-centred about the origin: nodes at (k + 1/2) h.
  pdem::Scene s(h);
  const double a = 0.5 * n * h - 0.25 * h;
  s.add_body(pdem::Box(pdem::Vec3d::Constant(-a), pdem::Vec3d::Constant(a)), pdem::Material{});
  return s;
}

template <class T>
std::size_t nearest(const pdem::NodeState<T>& st, const pdem::Vec3d& p) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < st.size(); ++i)
    if ((st.X.get(i) - p).norm() < (st.X.get(best) - p).norm()) best = i;
  return best;
}

// Stress (xx, yy, zz, xy, yz, xz) at node `i` under u = eps_xx x e_x.
template <class T>
std::array<double, 6> uniaxial_stress(const pdem::Scene& sc, pdem::Calibration cal, bool pv_law, bool pv, bool surf,
                                      std::size_t& i, const pdem::Vec3d& where) {
  const pdem::Horizon hz(h, 3.0, pv_law);
  const pdem::Pmb<T> law(pdem::micromodulus(E, hz, cal), 1e6, hz.delta());
  pdem::SolverConfig cfg;
  cfg.partial_volume = pv;
  cfg.surface_correction = surf;
  cfg.quiet = true;
  pdem::Solver<pdem::Pmb<T>> s(sc, law, cfg);
  const double eps = strain<T>();
  s.set_displacement([&](const pdem::Vec3d& X) { return pdem::Vec3d(eps * X.x(), 0, 0); });
  i = nearest(s.state(), where);
  const auto sig = s.stress();
  const pdem::index_t node = pdem::index_t(i);  // the same node's stress, asked of it alone
  const auto one = s.stress(std::span<const pdem::index_t>(&node, 1));
  for (std::size_t c = 0; c < 6; ++c) CHECK(one[c].at(0) == sig[c][i]);
  std::array<double, 6> r{};
  for (int c = 0; c < 6; ++c) r[std::size_t(c)] = double(sig[std::size_t(c)][i]) / (E * eps);
  return r;
}

}  // namespace

TEST_CASE_TEMPLATE("homogeneous strain: lattice-calibrated interior node gives C11 = 1.2 E exactly and C12 = 1.2 E "
                   "m22/m4 from the lattice stencil",
                   T, float, double) {
  const pdem::Scene sc = box_scene(14);  // interior node 6.5 h (> 2 delta) from every face
  std::size_t i = 0;
  const auto r = uniaxial_stress<T>(sc, pdem::Calibration::lattice, false, false, false, i,
                                    pdem::Vec3d::Constant(0.5 * h));
  const Stencil st = stencil(false);
  const double c12 = 1.2 * st.m22 / st.m4;  // C12 / E on the cubic lattice
  CHECK(r[0] == doctest::Approx(1.2).epsilon(tol<T>()));
  CHECK(r[1] == doctest::Approx(c12).epsilon(tol<T>()));
  CHECK(r[2] == doctest::Approx(c12).epsilon(tol<T>()));
  for (int c = 3; c < 6; ++c) CHECK(std::abs(r[std::size_t(c)]) < tol<T>());
  MESSAGE("lattice calibration: C11/E = " << r[0] << ", C12/E = " << r[1] << " (stencil " << c12
                                          << "; C12/C11 = " << r[1] / r[0] << " vs 1/3 isotropic; C12 is "
                                          << 100 * (c12 / 0.4 - 1) << " % above 0.4 E)");
  // The m = 3 cubic stencil is not isotropic: C12/C11 = m22/m4 = 0.384, not
  // 1/3, so C12 exceeds the isotropic 0.4 E by about 15 %.
  CHECK(c12 / 0.4 - 1 == doctest::Approx(0.1525).epsilon(0.01));
}

TEST_CASE_TEMPLATE("homogeneous strain: continuum micromodulus is 5.6 % stiffer than 1.2 E (m4 / (pi delta^4/5))", T,
                   float, double) {
  const pdem::Scene sc = box_scene(14);
  std::size_t i = 0;
  const auto r = uniaxial_stress<T>(sc, pdem::Calibration::continuum, false, false, false, i,
                                    pdem::Vec3d::Constant(0.5 * h));
  const Stencil st = stencil(false);
  const double excess = st.m4 / continuum_m4;
  CHECK(r[0] == doctest::Approx(1.2 * excess).epsilon(tol<T>()));
  CHECK(r[1] == doctest::Approx(1.2 * st.m22 / continuum_m4).epsilon(tol<T>()));
  MESSAGE("continuum calibration: C11 / 1.2 E = " << r[0] / 1.2 << " (excess " << 100 * (r[0] / 1.2 - 1)
                                                  << " %, stencil " << 100 * (excess - 1) << " %)");
  CHECK(r[0] / 1.2 - 1 == doctest::Approx(0.056).epsilon(0.01));
}

TEST_CASE_TEMPLATE("homogeneous strain with partial volume: lattice calibration (with beta) still gives 1.2 E; the "
                   "modulus change of the weights is m4(beta)/m4",
                   T, float, double) {
  const pdem::Scene sc = box_scene(14);
  const Stencil pv = stencil(true), no = stencil(false);
  std::size_t i = 0;
  const pdem::Vec3d c = pdem::Vec3d::Constant(0.5 * h);
  const auto calibrated = uniaxial_stress<T>(sc, pdem::Calibration::lattice, true, true, false, i, c);
  CHECK(calibrated[0] == doctest::Approx(1.2).epsilon(tol<T>()));
  CHECK(calibrated[1] == doctest::Approx(1.2 * pv.m22 / pv.m4).epsilon(tol<T>()));
  // Weights switched on under a micromodulus calibrated without them.
  const auto uncal = uniaxial_stress<T>(sc, pdem::Calibration::lattice, false, true, false, i, c);
  CHECK(uncal[0] == doctest::Approx(1.2 * pv.m4 / no.m4).epsilon(tol<T>()));
  const auto cont = uniaxial_stress<T>(sc, pdem::Calibration::continuum, false, true, false, i, c);
  CHECK(cont[0] == doctest::Approx(1.2 * pv.m4 / continuum_m4).epsilon(tol<T>()));
  MESSAGE("partial volume: C11/1.2E = " << uncal[0] / 1.2 << " (lattice c without beta, " << 100 * (uncal[0] / 1.2 - 1)
                                        << " %), " << cont[0] / 1.2 << " (continuum c, "
                                        << 100 * (cont[0] / 1.2 - 1) << " %); C12/C11 with beta = "
                                        << calibrated[1] / calibrated[0]);
}

TEST_CASE_TEMPLATE("surface correction: a surface node's C11 moves toward 1.2 E, an interior node's is unchanged", T,
                   float, double) {
  const pdem::Scene sc = box_scene(14);
  std::size_t i = 0, j = 0;
  // A node in the top face (z = 6.5 h), centred in x and y; strain along x
  // (in the face plane) and the stress component of that direction.
  const pdem::Vec3d top(0.5 * h, 0.5 * h, 6.5 * h);
  const auto plain = uniaxial_stress<T>(sc, pdem::Calibration::lattice, false, false, false, i, top);
  const auto corr = uniaxial_stress<T>(sc, pdem::Calibration::lattice, false, false, true, j, top);
  REQUIRE(i == j);
  MESSAGE("surface node C11/E: " << plain[0] << " without, " << corr[0] << " with surface correction (target 1.2)");
  CHECK(std::abs(corr[0] - 1.2) < std::abs(plain[0] - 1.2));
  CHECK(plain[0] < 1.2);
  // A corner node, strained along x.
  const pdem::Vec3d corner = pdem::Vec3d::Constant(6.5 * h);
  const auto pc = uniaxial_stress<T>(sc, pdem::Calibration::lattice, false, false, false, i, corner);
  const auto cc = uniaxial_stress<T>(sc, pdem::Calibration::lattice, false, false, true, i, corner);
  MESSAGE("corner node C11/E: " << pc[0] << " without, " << cc[0] << " with surface correction");
  CHECK(std::abs(cc[0] - 1.2) < std::abs(pc[0] - 1.2));
  // Interior nodes whose whole family is interior keep the exact value.
  const auto in = uniaxial_stress<T>(sc, pdem::Calibration::lattice, false, false, true, i,
                                     pdem::Vec3d::Constant(0.5 * h));
  CHECK(in[0] == doctest::Approx(1.2).epsilon(tol<T>()));
}
