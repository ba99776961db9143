#pragma once
/// Bilinear softening bond law (Niazi et al. 2021, as used by the source
/// paper), with irreversible damage and secant unloading (docs/model.md 2.2,
/// "Bilinear softening").

#include <pdem/bond/micromodulus.hpp>
#include <pdem/concepts.hpp>

#include <array>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace pdem {

/// How BilinearSoftening::from_material turns a fracture energy Gf into the
/// breaking stretch sc (docs/model.md 2.2, "Bilinear softening: calibration").
enum class SofteningRule {
  /// The source paper's: sc = s0_PMB(Gf), the PMB model's own critical
  /// stretch, and s1 = sigma_u / E added. Dissipates (s1 / s0) Gf.
  paper,
  /// sc = s0_PMB(Gf)^2 / s1: the bonds dissipate the full Gf.
  energy_equivalent
};

/// "paper" or "energy-equivalent" (the drivers' --softening-rule values).
inline std::string to_string(SofteningRule r) { return r == SofteningRule::paper ? "paper" : "energy-equivalent"; }

/// Bilinear softening: linear up to s1, linear softening to zero force at
/// sc, broken beyond. Each bond keeps its damage
/// d = max over time of sc (s - s1) / (s (sc - s1)) in [0, 1], and the force
/// is f = (1 - d) c s in tension (so unloading follows the secant to the
/// origin and dissipates energy) and f = c s in compression.
template <class T>
struct BilinearSoftening {
  using scalar_type = T;
  using history_type = float;  // bond damage d

  T c;           ///< micromodulus [N/m^6]
  T s1;          ///< stretch at the end of the linear branch [-]
  T sc;          ///< stretch at which the bond breaks [-]
  double delta;  ///< horizon the law was calibrated for [m]

  /// From raw parameters. Throws pdem::InvalidArgument naming a bad one,
  /// including sc <= s1.
  BilinearSoftening(double c_, double s1_, double sc_, double delta_)
      : c(T(c_)), s1(T(s1_)), sc(T(sc_)), delta(delta_) {
    detail::require_positive("BilinearSoftening.c (micromodulus)", c_);
    detail::require_positive("BilinearSoftening.s1", s1_);
    detail::require_positive("BilinearSoftening.sc", sc_);
    detail::require_positive("BilinearSoftening.delta (horizon)", delta_);
    detail::require(sc_ > s1_, "BilinearSoftening.sc", detail::to_text(sc_) + " (s1 = " + detail::to_text(s1_) + ")",
                    "sc must be greater than s1");
  }

  /// From Young's modulus E [Pa], the tensile strength sigma_u [Pa] and
  /// the fracture energy Gf [J/m^2], under the named `rule` (docs/model.md,
  /// "Bilinear softening"). Both rules take the micromodulus c from E
  /// (`cal`), s1 = sigma_u / E, and the PMB critical stretch of Gf,
  /// s0 = sqrt(10 Gf / (pi c delta^5)):
  ///  - SofteningRule::paper: sc = s0. The PMB parameters stay, s1 is the one
  ///    added parameter (the source paper's wording). The bonds dissipate
  ///    G = pi c s1 sc delta^5 / 10 = (s1 / s0) Gf per unit crack area.
  ///  - SofteningRule::energy_equivalent: sc = s0^2 / s1, so that the bonds
  ///    dissipate G = Gf.
  /// Throws pdem::InvalidArgument naming the parameter, its value and the
  /// rule when the rule gives sc <= s1.
  static BilinearSoftening from_material(double E, double sigma_u, double Gf, const Horizon& hz, SofteningRule rule,
                                         Calibration cal = Calibration::lattice) {
    detail::require_positive("sigma_u (tensile strength)", sigma_u);
    detail::require_positive("Gf (fracture energy)", Gf);
    const double c = micromodulus(E, hz, cal);
    const double d = hz.delta();
    const double s1 = sigma_u / E;
    const double s0 = std::sqrt(10.0 * Gf / (std::numbers::pi * c * d * d * d * d * d));
    const bool paper = rule == SofteningRule::paper;
    const double sc = paper ? s0 : s0 * s0 / s1;
    detail::require(sc > s1, "Gf (fracture energy)",
                    detail::to_text(Gf) + " (rule " + to_string(rule) + ": sc = " + detail::to_text(sc) +
                        ", s1 = sigma_u / E = " + detail::to_text(s1) + ")",
                    paper ? "too small for sigma_u and E: the paper's rule sc = s0_PMB(Gf) gives sc <= s1 "
                            "(raise Gf, lower sigma_u, or use SofteningRule::energy_equivalent)"
                          : "too small for sigma_u and E: the energy-equivalent rule sc = s0_PMB(Gf)^2 / s1 gives "
                            "sc <= s1 (raise Gf or lower sigma_u)");
    return BilinearSoftening(c, s1, sc, d);
  }

  /// Energy the bonds dissipate per unit area of a crack that breaks every
  /// bond crossing it [J/m^2]: the continuum family integral of the work to
  /// break one bond, c s1 sc |xi| / 2 (the area under the envelope per unit
  /// reference length), G = pi c s1 sc delta^5 / 10. On the lattice the
  /// crack-plane bonds alone hold about 0.9 G (tests/solver/fracture_energy_test.cpp).
  double fracture_energy() const noexcept {
    const double d = delta;
    return std::numbers::pi * double(c) * double(s1) * double(sc) * d * d * d * d * d / 10.0;
  }

  static constexpr history_type below_one = 0.99999994f;  // the float before 1
  static constexpr history_type intact_history() noexcept { return 0.0f; }
  static constexpr history_type broken_history() noexcept { return 1.0f; }
  static constexpr bool is_broken(history_type d) noexcept { return d >= 1.0f; }

  /// Damage the envelope implies at stretch s > s1.
  T envelope_damage(T s) const noexcept {
    if (s >= sc) return T(1);
    return std::clamp(sc * (s - s1) / (s * (sc - s1)), T(0), T(1));
  }

  /// Force density [N/m^6] at stretch s; updates the damage when s
  /// passes the envelope (trial, then commit).
  T update(T s, history_type& d) const noexcept {
    const BondTrial<T> t = trial(s, d);
    if (t.changes) commit(s, d);
    return t.force;
  }
  /// update() in two parts (BondLawWithTrial), selects only, so that the
  /// bond loop vectorises it. The damage grows when s passes the envelope,
  /// env(s) > d, tested without a division: sc (s - s1) > d s (sc - s1)
  /// (s > s1 > 0). On the envelope the force is (1 - env) c s =
  /// c s1 (sc - s) / (sc - s1), exact; off it the secant (1 - d) c s in
  /// tension, c s in compression; 0 once broken (d = 1, or s >= sc).
  BondTrial<T> trial(T s, history_type d) const noexcept {
    const T d0 = T(d);
    // (& and |, not && and ||: no branch for the vectoriser to if-convert.)
    const bool was = d >= 1.0f;
    const bool grows = !was & (s > s1) & ((s >= sc) | (sc * (s - s1) > d0 * s * (sc - s1)));
    const bool broken = was | (s >= sc);
    const T cs = c * s, secant = s < T(0) ? cs : (T(1) - d0) * cs;
    const T f = grows ? (c * s1 / (sc - s1)) * (sc - s) : secant;  // (the quotient: a constant of the loop)
    return {broken ? T(0) : f, grows, broken};
  }
  /// The damage where trial() says it grows: the envelope's,
  /// sc (s - s1) / (s (sc - s1)), rounded to float, and 1 (broken) only
  /// for s >= sc (below it at most the float before 1, so that the bond
  /// breaks exactly where trial() says).
  void commit(T s, history_type& d) const noexcept {
    if (s >= sc) {
      d = 1.0f;
      return;
    }
    const history_type e = history_type(std::clamp(sc * (s - s1) / (s * (sc - s1)), T(0), T(1)));
    d = std::min(std::max(d, e), below_one);
  }
  /// Force density at stretch s with the current damage (no update).
  T force(T s, history_type d) const noexcept { return force_of(s, T(d)); }
  /// Recoverable energy per bond, per unit reference length and per V_i V_j [J/m^7].
  T energy(T s, history_type d) const noexcept {
    if (d >= 1.0f) return T(0);
    return T(0.5) * (s < T(0) ? c : (T(1) - T(d)) * c) * s * s;
  }
  T max_stiffness() const noexcept { return c; }

private:
  // f = c s in compression, (1 - d) c s in tension, 0 once broken (d = 1).
  T force_of(T s, T d) const noexcept {
    const T cs = c * s, ft = (T(1) - d) * cs;
    const T f = s < T(0) ? cs : ft;
    return d >= T(1) ? T(0) : f;
  }

public:
  double horizon() const noexcept { return delta; }
  /// The law's constants, for the checkpoint's model fingerprint.
  std::array<double, 4> parameters() const noexcept { return {double(c), double(s1), double(sc), delta}; }
};

static_assert(BondLawWithTrial<BilinearSoftening<double>>);
static_assert(BondLawWithTrial<BilinearSoftening<float>>);

}  // namespace pdem
