// Every invalid input is rejected with pdem::InvalidArgument whose message
// names the parameter (errors.hpp), so a user can fix it without the source.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>

namespace {

using pdem::Vec3d;
constexpr double h = 1e-3, E = 4.5e6;
const double qnan = std::numeric_limits<double>::quiet_NaN();
const double inf = std::numeric_limits<double>::infinity();

// Runs `f`, which must throw pdem::InvalidArgument naming `param` (in
// parameter() and in what()); returns the message.
template <class F>
std::string rejects(F&& f, const std::string& param) {
  try {
    f();
  } catch (const pdem::InvalidArgument& e) {
    const std::string w = e.what();
    INFO("message: " << w);
    CHECK(e.parameter().find(param) != std::string::npos);
    CHECK(w.find(param) != std::string::npos);
    return w;
  } catch (const std::exception& e) {
    FAIL("threw another exception: " << e.what());
    return {};
  }
  FAIL("did not throw; expected pdem::InvalidArgument naming " << param);
  return {};
}

pdem::Scene cube(double n = 8) {
  pdem::Scene s(h);
  s.add_body(pdem::Box(Vec3d::Zero(), Vec3d::Constant(n * h)), pdem::Material{}, "cube");
  return s;
}

pdem::Pmb<double> pmb() { return pdem::Pmb<double>::from_material(E, 1.0, pdem::Horizon(h)); }

// Captures std::clog for the scope.
struct ClogCapture {
  std::ostringstream os;
  std::streambuf* old = std::clog.rdbuf(os.rdbuf());
  ~ClogCapture() { std::clog.rdbuf(old); }
  ClogCapture() = default;
  ClogCapture(const ClogCapture&) = delete;
  ClogCapture& operator=(const ClogCapture&) = delete;
};

}  // namespace

TEST_CASE("invalid moduli, stretches and fracture energies name the parameter") {
  const pdem::Horizon hz(h);
  rejects([&] { pdem::micromodulus(-E, hz, pdem::Calibration::lattice); }, "E (Young's modulus)");
  rejects([&] { pdem::Pmb<double>::from_material(-E, 1.0, hz); }, "E (Young's modulus)");
  rejects([&] { pdem::Pmb<double>::from_material(0.0, 1.0, hz); }, "E (Young's modulus)");
  rejects([&] { pdem::Pmb<double>::from_material(E, -1.0, hz); }, "G0");
  rejects([&] { pdem::Pmb<double>(-1e17, 0.01, 3 * h); }, "Pmb.c");
  rejects([&] { pdem::Pmb<double>(1e17, 0.0, 3 * h); }, "Pmb.s0");
  rejects([&] { pdem::Pmb<float>(1e17, qnan, 3 * h); }, "Pmb.s0");
  rejects([&] { pdem::BilinearSoftening<double>::from_material(-E, 18e3, 12.0, hz, pdem::SofteningRule::paper); }, "E (Young's modulus)");
  rejects([&] { pdem::BilinearSoftening<double>::from_material(E, -18e3, 12.0, hz, pdem::SofteningRule::paper); }, "sigma_u");
  rejects([&] { pdem::BilinearSoftening<double>::from_material(E, 18e3, 0.0, hz, pdem::SofteningRule::paper); }, "Gf");
  rejects([&] { pdem::BilinearSoftening<double>(-1e17, 0.004, 0.2, 3 * h); }, "BilinearSoftening.c");
  rejects([&] { pdem::BilinearSoftening<double>(1e17, 0.0, 0.2, 3 * h); }, "BilinearSoftening.s1");
  rejects([&] { pdem::BilinearSoftening<double>(1e17, 0.004, 0.0, 3 * h); }, "BilinearSoftening.sc");
  rejects([&] { pdem::BilinearSoftening<double>(1e17, 0.004, 3 * h, inf); }, "BilinearSoftening.delta");
  rejects([&] { pdem::Horizon(-h); }, "Horizon.h");
  rejects([&] { pdem::Horizon(h, 0.5); }, "Horizon.m_ratio");
  rejects([&] { pdem::Horizon(h, qnan); }, "Horizon.m_ratio");
}

TEST_CASE("bilinear law: sc <= s1 is rejected, directly and when Gf is too small for sigma_u") {
  const std::string w = rejects([] { pdem::BilinearSoftening<double>(1e17, 0.01, 0.005, 3 * h); }, "BilinearSoftening.sc");
  CHECK(w.find("s1") != std::string::npos);
  rejects([] { pdem::BilinearSoftening<double>(1e17, 0.01, 0.01, 3 * h); }, "BilinearSoftening.sc");
  // Gf so small that 10 Gf / (pi c s1 delta^5) < s1.
  rejects([] { pdem::BilinearSoftening<double>::from_material(E, 18e3, 1e-6, pdem::Horizon(h), pdem::SofteningRule::energy_equivalent); }, "Gf");
}

TEST_CASE("invalid time steps: not finite, negative, and above the stable limit with strict_dt (a warning without)") {
  const pdem::Scene s = cube();
  pdem::SolverConfig cfg;
  cfg.dt = -1e-6;
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, pmb(), cfg); }, "SolverConfig.dt");
  cfg.dt = qnan;
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, pmb(), cfg); }, "SolverConfig.dt");
  cfg.dt = inf;
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, pmb(), cfg); }, "SolverConfig.dt");
  cfg.dt = 0;
  cfg.dt_safety = 1.5;
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, pmb(), cfg); }, "SolverConfig.dt_safety");
  cfg.dt_safety = 0.8;
  cfg.max_speed = -1;
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, pmb(), cfg); }, "SolverConfig.max_speed");
  cfg.max_speed = 0;

  pdem::Solver<pdem::Pmb<double>> solver(s, pmb(), cfg);
  const double crit = solver.stable_dt();
  rejects([&] { solver.set_time_step(-crit); }, "dt");
  rejects([&] { solver.set_time_step(qnan); }, "dt");
  rejects([&] { solver.set_time_step(inf); }, "dt");
  {
    // Above the estimate without strict_dt: accepted, with a warning naming dt.
    ClogCapture cap;
    solver.set_time_step(1.5 * crit);
    CHECK(solver.dt() == doctest::Approx(1.5 * crit));
    const std::string w = cap.os.str();
    INFO("warning: " << w);
    CHECK(w.find("dt") != std::string::npos);
    CHECK(w.find("stable") != std::string::npos);
  }
  {
    ClogCapture cap;
    solver.set_time_step(0.5 * crit);
    CHECK(cap.os.str().empty());
  }
  cfg.strict_dt = true;
  pdem::Solver<pdem::Pmb<double>> strict(s, pmb(), cfg);
  const std::string w = rejects([&] { strict.set_time_step(1.5 * crit); }, "dt");
  CHECK(w.find("stable") != std::string::npos);
  CHECK(strict.dt() == doctest::Approx(0.8 * crit));  // unchanged
  cfg.dt = 2 * crit;
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, pmb(), cfg); }, "dt");
  // Quiet: no warning.
  cfg.strict_dt = false;
  cfg.quiet = true;
  ClogCapture cap;
  pdem::Solver<pdem::Pmb<double>> q(s, pmb(), cfg);
  CHECK(cap.os.str().empty());
}

TEST_CASE("invalid scenes: empty scene, empty body (shape smaller than h), overlapping bodies, bad spacing") {
  rejects([] { pdem::Scene s(0.0); }, "Scene.h");
  rejects([] { pdem::Scene s(-h); }, "Scene.h");
  {
    const pdem::Scene empty(h);
    rejects([&] { pdem::Solver<pdem::Pmb<double>> x(empty, pmb()); }, "Scene.num_nodes()");
  }
  {
    pdem::Scene s(h);
    // Box of 0.4 h about its centre: the nearest lattice nodes are h/2 away.
    const std::string w = rejects(
        [&] { s.add_body(pdem::Box(Vec3d::Zero(), Vec3d::Constant(0.4 * h)), pdem::Material{}, "speck"); },
        "Scene.add_body(speck)");
    CHECK(w.find("empty") != std::string::npos);
    rejects([&] { s.add_body(pdem::Sphere(Vec3d::Zero(), 0.2 * h), pdem::Material{}, "dot"); }, "Scene.add_body(dot)");
    CHECK(s.bodies().empty());
  }
  {
    pdem::Scene s(h);
    s.add_body(pdem::Box(Vec3d::Zero(), Vec3d::Constant(6 * h)), pdem::Material{}, "lower");
    const std::string w = rejects(
        [&] { s.add_body(pdem::Sphere(Vec3d(3 * h, 3 * h, 7 * h), 2 * h), pdem::Material{}, "ball"); },
        "Scene.add_body(ball)");
    CHECK(w.find("lower") != std::string::npos);
    CHECK(s.bodies().size() == 1);
    CHECK(s.num_nodes() == 216);  // the rejected body left no nodes behind
    // Touching (node spheres at exactly h) is allowed.
    s.add_body(pdem::Box(Vec3d(0, 0, 6 * h), Vec3d(6 * h, 6 * h, 12 * h)), pdem::Material{}, "upper");
    CHECK(s.bodies().size() == 2);
  }
}

TEST_CASE("bond law horizon must match the solver's m_ratio * h; one law per body") {
  const pdem::Scene s = cube();
  const auto other = pdem::Pmb<double>::from_material(E, 1.0, pdem::Horizon(h, 4.0));
  const std::string w = rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, other); }, "bond law horizon");
  CHECK(w.find("cube") != std::string::npos);
  pdem::SolverConfig cfg;
  cfg.m_ratio = 4.0;
  CHECK_NOTHROW(pdem::Solver<pdem::Pmb<double>>(s, other, cfg));
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, std::vector<pdem::Pmb<double>>{pmb(), pmb()}); }, "laws.size()");
}

TEST_CASE("bad Material fields are rejected when the body is added") {
  auto add = [](const pdem::Material& m) {
    pdem::Scene s(h);
    s.add_body(pdem::Box(Vec3d::Zero(), Vec3d::Constant(4 * h)), m);
  };
  pdem::Material m;
  m.restitution = 0.0;
  rejects([&] { add(m); }, "Material.restitution");
  m.restitution = 1.2;
  rejects([&] { add(m); }, "Material.restitution");
  m.restitution = qnan;
  rejects([&] { add(m); }, "Material.restitution");
  m.restitution = 1.0;
  CHECK_NOTHROW(add(m));
  m.friction = -0.1;
  rejects([&] { add(m); }, "Material.friction");
  m.friction = 0.0;
  CHECK_NOTHROW(add(m));
  m.E = -1;
  rejects([&] { add(m); }, "Material.E");
  m.E = E;
  m.rho = 0;
  rejects([&] { add(m); }, "Material.rho");
  m.rho = 1900;
  m.nu = 0.5;
  rejects([&] { add(m); }, "Material.nu");
}

TEST_CASE("degenerate geometry: polygons, cylinders, boxes, spheres") {
  rejects([] { pdem::Polygon p({Vec3d::Zero(), Vec3d::UnitX()}); }, "Polygon.vertices");
  rejects([] { pdem::Polygon p({Vec3d::Zero(), Vec3d::UnitX(), 2 * Vec3d::UnitX()}); }, "Polygon.area");  // collinear
  rejects([] { pdem::Polygon p({Vec3d::Zero(), Vec3d::UnitX(), Vec3d::UnitX(), Vec3d::Zero()}); }, "Polygon.area");
  rejects([] { pdem::Polygon p({Vec3d::Zero(), Vec3d::UnitX(), Vec3d(1, 1, 0), Vec3d(0, 1, 0.5)}); },
          "Polygon.vertices");  // not planar
  rejects([] { pdem::Polygon::rectangle(Vec3d::Zero(), Vec3d::UnitX(), Vec3d::Zero()); }, "Polygon.area");
  rejects([] { pdem::Cylinder c(Vec3d::Zero(), Vec3d::Zero(), 1.0, 1.0); }, "Cylinder.axis");
  rejects([] { pdem::Cylinder c(Vec3d::Zero(), Vec3d(qnan, 0, 0), 1.0, 1.0); }, "Cylinder.axis");
  rejects([] { pdem::Cylinder c(Vec3d::Zero(), Vec3d::UnitY(), 0.0, 1.0); }, "Cylinder.radius");
  rejects([] { pdem::Cylinder c(Vec3d::Zero(), Vec3d::UnitY(), 1.0, -1.0); }, "Cylinder.length");
  rejects([] { pdem::Box b(Vec3d::Zero(), Vec3d(1, 0, 1)); }, "Box");
  rejects([] { pdem::Sphere s(Vec3d::Zero(), -1.0); }, "Sphere.radius");
}

TEST_CASE("boundary conditions: empty node sets and non-finite values are rejected") {
  const pdem::Scene s = cube();
  pdem::Solver<pdem::Pmb<double>> solver(s, pmb());
  const pdem::NodeSet none = solver.select([](const Vec3d& X) { return X.x() < 0; });
  rejects([&] { solver.prescribe_velocity(none, Vec3d::UnitX()); }, "prescribe_velocity(set)");
  const pdem::NodeSet left = solver.select([](const Vec3d& X) { return X.x() < h; });
  rejects([&] { solver.prescribe_velocity(left, Vec3d(qnan, 0, 0)); }, "prescribed velocity");
  rejects([&] { solver.prescribe_displacement(left, Vec3d(0, inf, 0)); }, "prescribed displacement");
  pdem::SolverConfig cfg;
  cfg.gravity = Vec3d(0, 0, qnan);
  rejects([&] { pdem::Solver<pdem::Pmb<double>> x(s, pmb(), cfg); }, "SolverConfig.gravity");
}
