// Horizon and micromodulus (docs/model.md 1, 2, 4a): the discrete family of an
// interior lattice node, counted and summed by brute force independently of
// pdem::Horizon.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

namespace {

struct Moments {
  int bonds = 0;
  double m4 = 0.0;   // sum xi_x^4 / |xi|^3 beta [h]
};

// Brute force over integer lattice offsets in units of h, with the
// PA-HHB weight written from docs/model.md 4a.
Moments brute(double m, bool pv) {
  Moments r;
  const int k = int(m) + 2;
  for (int a = -k; a <= k; ++a)
    for (int b = -k; b <= k; ++b)
      for (int c = -k; c <= k; ++c) {
        const double l2 = a * a + b * b + c * c;
        if (l2 == 0 || l2 > m * m * (1 + 1e-9) * (1 + 1e-9)) continue;
        const double l = std::sqrt(l2);
        double beta = 1.0;
        if (pv) beta = l <= m - 0.5 ? 1.0 : std::min(1.0, std::max(0.0, m + 0.5 - l));
        ++r.bonds;
        r.m4 += a * a * a * a / (l * l * l) * beta;
      }
  return r;
}

}  // namespace

TEST_CASE("Horizon: an interior node at m = 3 has 122 bonds (lattice points in a sphere, brute force)") {
  CHECK(brute(3.0, false).bonds == 122);
  CHECK(pdem::Horizon(1e-3, 3.0).interior_bonds() == 122);
  // Other ratios, same rule (points at exactly delta belong).
  for (double m : {1.0, 2.0, 2.5, 4.0}) CHECK(pdem::Horizon(2e-3, m).interior_bonds() == brute(m, false).bonds);
  CHECK(brute(1.0, false).bonds == 6);
  CHECK(brute(2.0, false).bonds == 32);
}

TEST_CASE("micromodulus: continuum c = 12 E / (pi delta^4); lattice c = 2.4 E / sum xi_x^4/|xi|^3 V is 5.6 % softer") {
  const double h = 1e-3, E = 4.5e6, d = 3 * h, V = h * h * h;
  const pdem::Horizon hz(h, 3.0);
  const double cc = pdem::micromodulus(E, hz, pdem::Calibration::continuum);
  const double cl = pdem::micromodulus(E, hz, pdem::Calibration::lattice);
  CHECK(cc == doctest::Approx(12 * E / (std::numbers::pi * d * d * d * d)).epsilon(1e-14));
  const Moments b = brute(3.0, false);
  const double m4 = b.m4 * h * V;  // sum xi_x^4/|xi|^3 V_j [m^4]
  CHECK(hz.lattice_moment() == doctest::Approx(m4).epsilon(1e-12));
  CHECK(cl == doctest::Approx(2.4 * E / m4).epsilon(1e-12));
  const double excess = b.m4 / (std::numbers::pi * 81.0 / 5.0) - 1.0;  // discrete vs pi delta^4 / 5
  MESSAGE("lattice excess of sum xi_x^4/|xi|^3 V over pi delta^4/5 at m = 3: " << 100 * excess << " %");
  CHECK(excess == doctest::Approx(0.056).epsilon(0.01));
  CHECK(cc / cl == doctest::Approx(1.0 + excess).epsilon(1e-12));
}

TEST_CASE("micromodulus: partial volume lowers the lattice moment; the lattice calibration absorbs it") {
  const double h = 1e-3, E = 4.5e6;
  const pdem::Horizon pv(h, 3.0, true), no(h, 3.0, false);
  const Moments bp = brute(3.0, true), bn = brute(3.0, false);
  CHECK(pv.interior_bonds() == 122);  // weights, not membership
  CHECK(pv.lattice_moment() / no.lattice_moment() == doctest::Approx(bp.m4 / bn.m4).epsilon(1e-12));
  MESSAGE("partial volume: lattice moment / pi delta^4/5 = " << bp.m4 / (std::numbers::pi * 81 / 5) << " (without: "
          << bn.m4 / (std::numbers::pi * 81 / 5) << ")");
  CHECK(pdem::micromodulus(E, pv, pdem::Calibration::lattice) / pdem::micromodulus(E, no, pdem::Calibration::lattice) ==
        doctest::Approx(bn.m4 / bp.m4).epsilon(1e-12));
  // Weights: 1 up to delta - h/2, linear to 0 at delta + h/2.
  CHECK(pv.weight(2.5e-3) == doctest::Approx(1.0));
  CHECK(pv.weight(3.0e-3) == doctest::Approx(0.5));
  CHECK(pv.weight(std::sqrt(8.0) * 1e-3) == doctest::Approx(3.5 - std::sqrt(8.0)));
  CHECK(no.weight(3.0e-3) == 1.0);
}

TEST_CASE("Pmb::from_material: s0 = sqrt(5 G0 / (9 K delta)) with the continuum micromodulus (Silling & Askari 2005)") {
  const double h = 7.8125e-4, E = 4.5e6, G0 = 12.0, d = 3 * h, K = E / (3 * (1 - 2 * 0.25));
  const pdem::Horizon hz(h, 3.0);
  const auto law = pdem::Pmb<double>::from_material(E, G0, hz, pdem::Calibration::continuum);
  CHECK(law.s0 == doctest::Approx(std::sqrt(5 * G0 / (9 * K * d))).epsilon(1e-12));
  CHECK(law.c == doctest::Approx(18 * K / (std::numbers::pi * d * d * d * d)).epsilon(1e-12));
  // G0 = pi c s0^2 delta^5 / 10 holds for either calibration.
  const auto lat = pdem::Pmb<double>::from_material(E, G0, hz, pdem::Calibration::lattice);
  CHECK(std::numbers::pi * lat.c * lat.s0 * lat.s0 * std::pow(d, 5) / 10 == doctest::Approx(G0).epsilon(1e-12));
}

TEST_CASE_TEMPLATE("Pmb: linear f = c s until the first s > s0, then zero for ever (irreversible)", T, float, double) {
  const pdem::Pmb<T> law(1e17, 0.01, 3e-3);
  typename pdem::Pmb<T>::history_type hist = law.intact_history();
  CHECK(double(law.update(T(0.005), hist)) == doctest::Approx(1e17 * 0.005).epsilon(1e-6));
  CHECK(double(law.update(T(-0.5), hist)) == doctest::Approx(-1e17 * 0.5).epsilon(1e-6));
  CHECK(double(law.update(T(0.01), hist)) == doctest::Approx(1e15).epsilon(1e-6));  // s = s0: still intact
  CHECK_FALSE(law.is_broken(hist));
  CHECK(double(law.update(T(0.0100001), hist)) == 0.0);
  CHECK(law.is_broken(hist));
  CHECK(double(law.update(T(0.001), hist)) == 0.0);
  CHECK(double(law.update(T(-0.001), hist)) == 0.0);
  CHECK(double(law.energy(T(0.001), hist)) == 0.0);
  CHECK(double(law.energy(T(0.001), law.intact_history())) == doctest::Approx(0.5 * 1e17 * 1e-6).epsilon(1e-6));
}
