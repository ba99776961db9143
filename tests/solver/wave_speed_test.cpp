// Longitudinal plane wave (docs/model.md 2, 4): in uniaxial strain a long-wave
// pulse travels at sqrt(C11 / rho) with C11 = 1.2 E (lattice-calibrated c).
//
// A right-moving Gaussian displacement pulse u_x = A exp(-(x - x0)^2 / 2
// sigma^2), v_x = -c0 du_x/dx, is launched along a block and timed at two
// stations on its axis. Its lateral faces are free, so the interior is in
// uniaxial strain only until the relief from the faces reaches the axis,
// at t = (W/2) / c0: the block is wide enough that the pulse peak passes the
// second station before that. The independent expectation is the exact plane
// wave of the same lattice, integrated here as a 1-D chain (the 3-D stencil
// summed over the lateral offsets) with the same Verlet step: the block's
// axis must follow it, and both must be within 3 % of sqrt(1.2 E / rho).
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

namespace {

constexpr double E = 4.5e6, rho = 1900.0, h = 1e-3, A = 1e-7;

double pulse(double x, double x0, double sig) { return A * std::exp(-(x - x0) * (x - x0) / (2 * sig * sig)); }

// Time of the first maximum above A/2 of a sampled signal (parabolic
// interpolation between samples), or -1.
double peak_time(const std::vector<double>& u, double dt) {
  for (std::size_t k = 1; k + 1 < u.size(); ++k)
    if (u[k] > 0.5 * A && u[k] >= u[k - 1] && u[k] > u[k + 1]) {
      const double a = u[k - 1], b = u[k], c = u[k + 1];
      return (double(k) + 0.5 * (a - c) / (a - 2 * b + c)) * dt;
    }
  return -1;
}

// The plane wave of the m = 3 cubic lattice: nodes at x0_chain + k h, the
// linearised bond force summed over each x-offset n h of the stencil:
// rho a_i = sum_xi c V xi_x^2 / |xi|^3 (u(x_i + xi_x) - u_i), with the
// lattice micromodulus c = 2.4 E / sum xi_x^4 / |xi|^3 V.
struct Chain {
  std::vector<double> kappa = std::vector<double>(4, 0.0);  // per |n| [1/s^2], both signs counted once each
  Chain() {
    double m4 = 0;
    for (int a = -3; a <= 3; ++a)
      for (int b = -3; b <= 3; ++b)
        for (int c = -3; c <= 3; ++c) {
          const int l2 = a * a + b * b + c * c;
          if (l2 == 0 || l2 > 9) continue;
          m4 += std::pow(a * h, 4) / std::pow(std::sqrt(l2) * h, 3) * h * h * h;
        }
    const double cm = 2.4 * E / m4, V = h * h * h;
    for (int a = -3; a <= 3; ++a)
      for (int b = -3; b <= 3; ++b)
        for (int c = -3; c <= 3; ++c) {
          const int l2 = a * a + b * b + c * c;
          if (l2 == 0 || l2 > 9 || a <= 0) continue;
          kappa[std::size_t(a)] += cm * V * (a * h) * (a * h) / std::pow(std::sqrt(l2) * h, 3) / rho;
        }
  }
  // Peak times at positions xs1 < xs2 of the pulse (x0, sig) launched on
  // nodes xmin + k h, k < n, integrated with step dt for `steps` steps.
  std::pair<double, double> run(double xmin, int n, double x0, double sig, double xs1, double xs2, double dt,
                                long long steps) const {
    const double c0 = std::sqrt(1.2 * E / rho);
    const auto nn = static_cast<std::size_t>(n);
    std::vector<double> u(nn), v(nn), a(nn);
    for (int i = 0; i < n; ++i) {
      const double x = xmin + i * h;
      u[std::size_t(i)] = pulse(x, x0, sig);
      v[std::size_t(i)] = c0 * (x - x0) / (sig * sig) * pulse(x, x0, sig);
    }
    auto acc = [&] {
      for (int i = 0; i < n; ++i) {
        double s = 0;
        for (int m = 1; m <= 3; ++m) {
          if (i + m < n) s += kappa[std::size_t(m)] * (u[std::size_t(i + m)] - u[std::size_t(i)]);
          if (i - m >= 0) s += kappa[std::size_t(m)] * (u[std::size_t(i - m)] - u[std::size_t(i)]);
        }
        a[std::size_t(i)] = s;
      }
    };
    const auto i1 = std::size_t(std::lround((xs1 - xmin) / h)), i2 = std::size_t(std::lround((xs2 - xmin) / h));
    std::vector<double> s1{u[i1]}, s2{u[i2]};
    acc();
    for (long long k = 0; k < steps; ++k) {
      for (std::size_t i = 0; i < u.size(); ++i) {
        v[i] += 0.5 * dt * a[i];
        u[i] += dt * v[i];
      }
      acc();
      for (std::size_t i = 0; i < u.size(); ++i) v[i] += 0.5 * dt * a[i];
      s1.push_back(u[i1]);
      s2.push_back(u[i2]);
    }
    return {peak_time(s1, dt), peak_time(s2, dt)};
  }
};

}  // namespace

// Every case here is long (thousands of steps of code the other tests run too):
// the sanitizer build does not build this file (tests/CMakeLists.txt).
TEST_SUITE_BEGIN("long");

TEST_CASE("plane wave: a long-wave pulse in uniaxial strain travels at sqrt(1.2 E / rho) within 3 %, following the "
          "lattice's exact plane wave until the lateral relief arrives") {
  const double c0 = std::sqrt(1.2 * E / rho);
  const double sig = 5 * h;  // pulse width: 1.7 delta
  const int W = 48;          // lateral width [h]
  const double x0 = 4 * sig, xs1 = x0 + sig + 0.5 * h, xs2 = xs1 + 15 * h, L = 56 * h;
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(pdem::Vec3d(0, -0.5 * W * h, -0.5 * W * h), pdem::Vec3d(L, 0.5 * W * h, 0.5 * W * h)),
                 pdem::Material{});
  const pdem::Horizon hz(h);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  pdem::Solver<pdem::Pmb<double>> s(scene, pdem::Pmb<double>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 1e6, hz.delta()),
                                    cfg);
  s.set_displacement([&](const pdem::Vec3d& X) { return pdem::Vec3d(pulse(X.x(), x0, sig), 0, 0); });
  s.set_velocity([&](const pdem::Vec3d& X) {
    return pdem::Vec3d(c0 * (X.x() - x0) / (sig * sig) * pulse(X.x(), x0, sig), 0, 0);
  });
  // Stations: the nodes on the axis (y = z = h/2) at xs1 and xs2.
  auto node_at = [&](double x) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i)
      if ((s.state().X.get(i) - pdem::Vec3d(x, 0.5 * h, 0.5 * h)).norm() <
          (s.state().X.get(best) - pdem::Vec3d(x, 0.5 * h, 0.5 * h)).norm())
        best = i;
    return best;
  };
  const std::size_t n1 = node_at(xs1), n2 = node_at(xs2);
  REQUIRE(std::abs(s.state().X.x[n1] - xs1) < 1e-9);
  REQUIRE(std::abs(s.state().X.x[n2] - xs2) < 1e-9);
  std::vector<double> u1{s.state().u.x[n1]}, u2{s.state().u.x[n2]};
  const double t_end = (xs2 - x0 + 1.5 * sig) / c0;
  const auto steps = (long long)std::ceil(t_end / s.dt());
  for (long long k = 0; k < steps; ++k) {
    s.step();
    u1.push_back(s.state().u.x[n1]);
    u2.push_back(s.state().u.x[n2]);
  }
  const double t1 = peak_time(u1, s.dt()), t2 = peak_time(u2, s.dt());
  REQUIRE(t1 > 0);
  REQUIRE(t2 > t1);
  const double c = (xs2 - xs1) / (t2 - t1);
  // The lateral relief has not reached the axis when the peak passes.
  CHECK(t2 < 0.5 * W * h / c0);

  double xmin = 1e300;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) xmin = std::min(xmin, double(s.state().X.x[i]));
  const Chain chain;
  const auto [c1, c2] = chain.run(xmin, int(std::lround(L / h)), x0, sig, xs1, xs2, s.dt(), steps);
  const double cc = (xs2 - xs1) / (c2 - c1);
  // The chain's long-wave limit, to show the remaining gap is dispersion.
  const double sl = 20 * h;
  const auto [l1, l2] = chain.run(0.5 * h, 400, 4 * sl, sl, 4 * sl + sl + 0.5 * h, 4 * sl + sl + 60.5 * h, s.dt(),
                                  (long long)std::ceil((61 * h + 2.5 * sl) / c0 / s.dt()));
  const double cl = 60 * h / (l2 - l1);
  MESSAGE("sqrt(1.2 E/rho) = " << c0 << " m/s; block: " << c << " m/s (" << 100 * (c / c0 - 1)
                               << " %); lattice plane wave, same pulse: " << cc << " m/s (" << 100 * (cc / c0 - 1)
                               << " %); block vs plane wave " << 100 * (c / cc - 1)
                               << " %; plane wave with sigma = 20 h: " << 100 * (cl / c0 - 1) << " %; "
                               << s.num_nodes() << " nodes, " << steps << " steps");
  CHECK(std::abs(c / c0 - 1) < 0.03);
  CHECK(std::abs(c / cc - 1) < 0.005);
  // Dispersion of PD scales as (delta / sigma)^2: the long-wave limit is c0.
  CHECK(std::abs(cl / c0 - 1) < 0.003);
}

TEST_SUITE_END();
