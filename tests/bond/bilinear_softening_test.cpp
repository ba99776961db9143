// Bilinear softening bond law (docs/model.md 2.2): the force-stretch envelope
// against its closed form, secant unloading, irreversibility, intact
// compression, breakage beyond sc, and the calibration from the paper's
// material values.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

namespace {

// Closed-form envelope of docs/model.md 2.2, written independently of the law.
double envelope(double c, double s1, double sc, double s) {
  if (s <= s1) return c * s;
  if (s < sc) return c * s1 * (sc - s) / (sc - s1);
  return 0.0;
}

// History is one float per bond: d carries 6e-8 rounding, so f = (1 - d) c s
// carries up to ~1e-6 of c s1 on the softening branch (s up to 10 s1) even in
// double; float adds its own epsilon.
template <class T>
double tol() {
  return std::is_same_v<T, float> ? 3e-6 : 1e-6;
}

constexpr double c0 = 1.0e17, s1 = 0.004, sc = 0.04, delta = 3e-3;

}  // namespace

TEST_CASE_TEMPLATE("BilinearSoftening: monotonic loading follows the closed-form envelope of docs/model.md 2.2", T, float,
                   double) {
  const pdem::BilinearSoftening<T> law(c0, s1, sc, delta);
  double max_rel = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    const double s = -0.01 + 0.06 * k / 1000.0;  // compression, linear, softening and broken
    typename pdem::BilinearSoftening<T>::history_type d = law.intact_history();
    // Monotonic loading from 0 to s (a single update at s is the same thing:
    // damage depends on the maximum stretch only).
    const double f = double(law.update(T(s), d));
    const double ref = s < 0 ? c0 * s : envelope(c0, s1, sc, s);
    max_rel = std::max(max_rel, std::abs(f - ref) / (c0 * s1));
    CHECK(f == doctest::Approx(ref).epsilon(tol<T>()).scale(c0 * s1));
  }
  MESSAGE("max |f - f_env| / (c s1) over the envelope: " << max_rel);
  // Peak of the envelope sits at s1 with c s1.
  typename pdem::BilinearSoftening<T>::history_type d = 0.0f;
  CHECK(double(law.update(T(s1), d)) == doctest::Approx(c0 * s1).epsilon(tol<T>()));
  CHECK(d == 0.0f);
}

TEST_CASE_TEMPLATE("BilinearSoftening: unloading follows the secant to the origin, reloading retraces it to the "
                   "previous maximum (irreversible damage)",
                   T, float, double) {
  const pdem::BilinearSoftening<T> law(c0, s1, sc, delta);
  typename pdem::BilinearSoftening<T>::history_type d = law.intact_history();
  const double smax = 0.5 * (s1 + sc);
  for (int k = 0; k <= 100; ++k) law.update(T(smax * k / 100.0), d);
  const double fmax = envelope(c0, s1, sc, smax);
  // Damage is the closed form sc (s - s1) / (s (sc - s1)).
  CHECK(double(d) == doctest::Approx(sc * (smax - s1) / (smax * (sc - s1))).epsilon(1e-6));
  const double secant = fmax / smax;  // the secant stiffness (1 - d) c
  // Unload to zero and into compression, then reload to smax: on the secant
  // in tension, intact in compression, and the damage does not change.
  const float d_after_load = d;
  for (int k = 100; k >= -100; --k) {
    const double s = smax * k / 100.0;
    const double f = double(law.update(T(s), d));
    const double ref = s < 0 ? c0 * s : secant * s;
    CHECK(f == doctest::Approx(ref).epsilon(tol<T>()).scale(c0 * s1));
  }
  for (int k = -100; k <= 100; ++k) {
    const double s = smax * k / 100.0;
    const double f = double(law.update(T(s), d));
    const double ref = s < 0 ? c0 * s : secant * s;
    CHECK(f == doctest::Approx(ref).epsilon(tol<T>()).scale(c0 * s1));
  }
  CHECK(d == d_after_load);
  // Loading past the previous maximum rejoins the envelope.
  const double s2 = smax + 0.25 * (sc - smax);
  CHECK(double(law.update(T(s2), d)) == doctest::Approx(envelope(c0, s1, sc, s2)).epsilon(tol<T>()).scale(c0 * s1));
  CHECK(d > d_after_load);
}

TEST_CASE_TEMPLATE("BilinearSoftening: the energy dissipated by a bond broken slowly is the area under the envelope "
                   "c s1 sc / 2",
                   T, float, double) {
  // Work done on one bond loaded quasi-statically from 0 to beyond sc
  // (trapezoidal rule on the force the law returns), docs/model.md 2.2: the work to
  // break a bond per unit length and per V_i V_j is c s1 sc / 2.
  const pdem::BilinearSoftening<T> law(c0, s1, sc, delta);
  typename pdem::BilinearSoftening<T>::history_type d = law.intact_history();
  const int n = 200000;
  double work = 0.0, fprev = 0.0, sprev = 0.0;
  for (int k = 1; k <= n; ++k) {
    const double s = 1.2 * sc * k / n;
    const double f = double(law.update(T(s), d));
    work += 0.5 * (f + fprev) * (s - sprev);
    fprev = f;
    sprev = s;
  }
  CHECK(law.is_broken(d));
  CHECK(work == doctest::Approx(0.5 * c0 * s1 * sc).epsilon(1e-3));
}

TEST_CASE_TEMPLATE("BilinearSoftening: compression never softens, d = 1 beyond sc is final", T, float, double) {
  const pdem::BilinearSoftening<T> law(c0, s1, sc, delta);
  typename pdem::BilinearSoftening<T>::history_type d = law.intact_history();
  // Deep compression: intact linear response, no damage.
  for (double s : {-0.001, -0.01, -0.1, -0.5}) {
    CHECK(double(law.update(T(s), d)) == doctest::Approx(c0 * s).epsilon(tol<T>()));
    CHECK(d == 0.0f);
  }
  // Damaged bond in compression: still the intact stiffness.
  law.update(T(0.5 * (s1 + sc)), d);
  REQUIRE(d > 0.0f);
  CHECK(double(law.update(T(-0.01), d)) == doctest::Approx(c0 * -0.01).epsilon(tol<T>()));
  // Beyond sc: broken (d = 1), zero force for ever, in tension and compression.
  law.update(T(sc * 1.0001), d);
  CHECK(d == 1.0f);
  CHECK(law.is_broken(d));
  for (double s : {2 * sc, sc, 0.5 * s1, 0.0, -0.01}) {
    CHECK(double(law.update(T(s), d)) == 0.0);
    CHECK(double(law.energy(T(s), d)) == 0.0);
    CHECK(d == 1.0f);
  }
}

TEST_CASE_TEMPLATE("BilinearSoftening: recoverable energy is the secant energy (1 - d) c s^2 / 2", T, float, double) {
  const pdem::BilinearSoftening<T> law(c0, s1, sc, delta);
  typename pdem::BilinearSoftening<T>::history_type d = law.intact_history();
  CHECK(double(law.energy(T(0.002), d)) == doctest::Approx(0.5 * c0 * 0.002 * 0.002).epsilon(tol<T>()));
  const double s = 0.02;
  law.update(T(s), d);
  const double dd = sc * (s - s1) / (s * (sc - s1));
  CHECK(double(law.energy(T(s), d)) == doctest::Approx(0.5 * (1 - dd) * c0 * s * s).epsilon(1e-5));
  CHECK(double(law.energy(T(-s), d)) == doctest::Approx(0.5 * c0 * s * s).epsilon(tol<T>()));
}

namespace {

// The paper's values (docs/model.md): E = 4.5 MPa, sigma_u = 18 kPa,
// Gf = 12 J/m^2, h = 7.8125e-4 m, delta = 3 h, Poisson ratio 1/4 (K = E / (3
// (1 - 2 nu)) = 3 MPa). Hand-computed:
//   c  = 12 E / (pi delta^4)                 = 5.6963e17 N/m^6 (continuum)
//   s1 = sigma_u / E                         = 0.004
//   s0 = sqrt(5 Gf / (9 K delta))            = sqrt(60 / 63281.25) = 0.030792
//   paper's rule:       sc = s0              = 0.030792, sc / s1 = 7.698
//   energy-equivalent:  sc = s0^2 / s1       = 0.237037, sc / s1 = 59.26
constexpr double E_p = 4.5e6, su_p = 18e3, Gf_p = 12.0, h_p = 7.8125e-4;
const double d_p = 3 * h_p;
const double s0_p = std::sqrt(60.0 / 63281.25);

}  // namespace

TEST_CASE("BilinearSoftening::from_material, paper's rule: s1 = 0.004, c = 5.70e17, sc = s0_PMB = 0.0308 at the "
          "paper's h") {
  const pdem::Horizon hz(h_p, 3.0);
  const auto law =
      pdem::BilinearSoftening<double>::from_material(E_p, su_p, Gf_p, hz, pdem::SofteningRule::paper,
                                                     pdem::Calibration::continuum);
  CHECK(law.s1 == doctest::Approx(0.004).epsilon(1e-12));
  CHECK(law.c == doctest::Approx(12 * E_p / (std::numbers::pi * d_p * d_p * d_p * d_p)).epsilon(1e-12));
  CHECK(law.c == doctest::Approx(5.6963e17).epsilon(1e-4));
  CHECK(law.sc == doctest::Approx(s0_p).epsilon(1e-12));
  CHECK(law.sc == doctest::Approx(0.030792).epsilon(1e-4));
  CHECK(law.sc / law.s1 == doctest::Approx(7.698).epsilon(1e-3));
  CHECK(law.horizon() == doctest::Approx(d_p));
  // The PMB law of the same Gf has this very critical stretch.
  const auto pmb = pdem::Pmb<double>::from_material(E_p, Gf_p, hz, pdem::Calibration::continuum);
  CHECK(law.sc == doctest::Approx(pmb.s0).epsilon(1e-12));
  // Dissipated per unit crack area: (s1 / s0) Gf = 1.5588 J/m^2.
  CHECK(law.fracture_energy() == doctest::Approx(0.004 / s0_p * Gf_p).epsilon(1e-12));
  CHECK(law.fracture_energy() == doctest::Approx(1.5588).epsilon(1e-4));
  MESSAGE("paper's rule: s1 = " << law.s1 << ", sc = " << law.sc << ", sc/s1 = " << law.sc / law.s1
                                << ", G = " << law.fracture_energy() << " J/m^2");
}

TEST_CASE("BilinearSoftening::from_material, energy-equivalent rule: sc = s0_PMB^2 / s1 = 0.237, the bonds "
          "dissipate Gf") {
  const pdem::Horizon hz(h_p, 3.0);
  const auto law = pdem::BilinearSoftening<double>::from_material(
      E_p, su_p, Gf_p, hz, pdem::SofteningRule::energy_equivalent, pdem::Calibration::continuum);
  CHECK(law.s1 == doctest::Approx(0.004).epsilon(1e-12));
  CHECK(law.c == doctest::Approx(5.6963e17).epsilon(1e-4));
  CHECK(law.sc == doctest::Approx(s0_p * s0_p / 0.004).epsilon(1e-12));
  CHECK(law.sc == doctest::Approx(0.237037).epsilon(1e-5));
  CHECK(law.sc / law.s1 == doctest::Approx(59.26).epsilon(1e-3));
  CHECK(law.fracture_energy() == doctest::Approx(Gf_p).epsilon(1e-12));
  // The lattice calibration gives a c lower by the 5.6 % lattice excess and
  // a correspondingly larger sc (same energy per broken bond).
  const auto lat = pdem::BilinearSoftening<double>::from_material(E_p, su_p, Gf_p, hz,
                                                                  pdem::SofteningRule::energy_equivalent,
                                                                  pdem::Calibration::lattice);
  CHECK(lat.s1 == doctest::Approx(0.004));
  CHECK(law.c / lat.c == doctest::Approx(1.0564).epsilon(1e-3));
  CHECK(lat.c * lat.sc == doctest::Approx(law.c * law.sc).epsilon(1e-12));
  // ... and under the paper's rule sc scales as 1 / sqrt(c).
  const auto lat_p = pdem::BilinearSoftening<double>::from_material(E_p, su_p, Gf_p, hz, pdem::SofteningRule::paper,
                                                                    pdem::Calibration::lattice);
  CHECK(lat_p.sc == doctest::Approx(s0_p * std::sqrt(law.c / lat.c)).epsilon(1e-12));
}

TEST_CASE_TEMPLATE("BilinearSoftening::from_material: the work to break one bond is c s1 sc |xi| / 2 under both "
                   "rules",
                   T, float, double) {
  const pdem::Horizon hz(h_p, 3.0);
  for (auto rule : {pdem::SofteningRule::paper, pdem::SofteningRule::energy_equivalent}) {
    CAPTURE(pdem::to_string(rule));
    const auto law = pdem::BilinearSoftening<T>::from_material(E_p, su_p, Gf_p, hz, rule, pdem::Calibration::continuum);
    const double xi = 2 * h_p;  // a bond of two spacings; the force is per unit volume^2, the work per V_i V_j
    typename pdem::BilinearSoftening<T>::history_type d = law.intact_history();
    const int n = 400000;
    const double umax = 1.05 * double(law.sc) * xi;
    double work = 0.0, fprev = 0.0, uprev = 0.0;
    for (int k = 1; k <= n; ++k) {
      const double u = umax * k / n;  // bond elongation [m]
      const double f = double(law.update(T(u / xi), d));
      work += 0.5 * (f + fprev) * (u - uprev);
      fprev = f;
      uprev = u;
    }
    CHECK(law.is_broken(d));
    const double c = 12 * E_p / (std::numbers::pi * d_p * d_p * d_p * d_p);
    const double sc = rule == pdem::SofteningRule::paper ? s0_p : s0_p * s0_p / 0.004;
    CHECK(work == doctest::Approx(0.5 * c * 0.004 * sc * xi).epsilon(1e-3));
  }
}

TEST_CASE("BilinearSoftening::from_material refuses sc <= s1 under either rule, naming Gf and the rule") {
  const pdem::Horizon hz(h_p, 3.0);
  // Paper's rule: s0 = 0.0308 at Gf = 12; sigma_u = 0.04 E puts s1 above it.
  auto bad_paper = [&] {
    (void)pdem::BilinearSoftening<double>::from_material(E_p, 0.04 * E_p, Gf_p, hz, pdem::SofteningRule::paper);
  };
  CHECK_THROWS_AS(bad_paper(), pdem::InvalidArgument);
  try {
    bad_paper();
  } catch (const pdem::InvalidArgument& e) {
    const std::string what = e.what();
    CHECK(what.find("Gf") != std::string::npos);
    CHECK(what.find("paper") != std::string::npos);
    CHECK(what.find("sc") != std::string::npos);
    CHECK(what.find("s1") != std::string::npos);
  }
  // Energy-equivalent: sc = s0^2 / s1 <= s1 exactly when s1 >= s0.
  auto bad_eq = [&] {
    (void)pdem::BilinearSoftening<double>::from_material(E_p, 0.04 * E_p, Gf_p, hz,
                                                         pdem::SofteningRule::energy_equivalent);
  };
  CHECK_THROWS_AS(bad_eq(), pdem::InvalidArgument);
  try {
    bad_eq();
  } catch (const pdem::InvalidArgument& e) {
    CHECK(std::string(e.what()).find("energy-equivalent") != std::string::npos);
  }
  // Raw parameters keep their own check.
  CHECK_THROWS_AS(pdem::BilinearSoftening<double>(1e17, 0.01, 0.01, 3e-3), pdem::InvalidArgument);
}

// The lattice bond loop evaluates trial() in its vector lanes and commit()
// only where trial() says the history changes (concepts.hpp,
// BondLawWithTrial). Oracles: update() is trial then commit, bit for bit,
// over a loading, unloading, compression and breaking path;
// trial() never touches the history; "changes" is exactly "update changed
// the history" and "broken" exactly is_broken() after it; a bilinear bond
// breaks exactly at s >= sc (the damage below sc stays under 1).
TEST_CASE_TEMPLATE("BilinearSoftening: update() is trial() then commit(), and trial() tells changes and breaks "
                   "exactly", T, float, double) {
  auto check_law = [](const auto& law, auto h) {
    using L = std::decay_t<decltype(law)>;
    // A stretch path that loads, unloads, compresses, reloads past the
    // envelope and breaks.
    for (int k = 0; k <= 4000; ++k) {
      const double x = k / 4000.0;
      const double s = 0.06 * x * std::sin(12.0 * x) + 0.002 * std::cos(40.0 * x);
      const auto h0 = h;
      const pdem::BondTrial<T> tr = law.trial(T(s), h);
      CHECK(std::memcmp(&h, &h0, sizeof h) == 0);
      auto hu = h;
      const T fu = law.update(T(s), hu);
      auto hc = h;
      if (tr.changes) law.commit(T(s), hc);
      CHECK(std::memcmp(&fu, &tr.force, sizeof fu) == 0);
      CHECK(std::memcmp(&hu, &hc, sizeof hu) == 0);
      CHECK(tr.changes == (std::memcmp(&hu, &h0, sizeof hu) != 0));
      CHECK(tr.broken == L::is_broken(hu));
      h = hu;
    }
    CHECK(L::is_broken(h));  // the path ends broken
  };
  const pdem::BilinearSoftening<T> law(c0, s1, sc, delta);
  check_law(law, law.intact_history());
  // Just below sc the damage is the largest float under 1, not 1.
  float d = 0.0f;
  const T below = std::nextafter(T(sc), T(0));
  law.update(below, d);
  CHECK(d < 1.0f);
  CHECK(!law.is_broken(d));
  law.update(T(sc), d);
  CHECK(law.is_broken(d));
}
