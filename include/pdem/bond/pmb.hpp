#pragma once
/// Prototype microelastic brittle (PMB) bond law (Silling & Askari 2005).

#include <pdem/bond/micromodulus.hpp>
#include <pdem/concepts.hpp>

#include <array>
#include <cstdint>

namespace pdem {

/// PMB: force density f = c s while the bond is intact; the bond breaks,
/// for ever, the first time s > s0. History: a 32-bit flag per bond (0
/// intact, 1 broken). One byte would do, but the solver's bond loop then
/// mixes 1-byte and 8-byte lanes and GCC picks a 64-lane vector factor for
/// rows of ~122 bonds; 4 bytes keep the loop at the width of its 32-bit
/// neighbour index (docs/performance.md: 2.8e8 -> 3.6e8 bond updates/s in
/// double on one core).
template <class T>
struct Pmb {
  using scalar_type = T;
  using history_type = std::uint32_t;

  T c;           ///< micromodulus [N/m^6]
  T s0;          ///< critical stretch [-]
  double delta;  ///< horizon the law was calibrated for [m]

  /// From raw parameters. Throws pdem::InvalidArgument naming a bad one.
  Pmb(double c_, double s0_, double delta_) : c(T(c_)), s0(T(s0_)), delta(delta_) {
    detail::require_positive("Pmb.c (micromodulus)", c_);
    detail::require_positive("Pmb.s0 (critical stretch)", s0_);
    detail::require_positive("Pmb.delta (horizon)", delta_);
  }

  /// From Young's modulus E [Pa] and critical energy release rate G0
  /// [J/m^2]: s0 from G0 = pi c s0^2 delta^5 / 10 (Silling & Askari 2005).
  static Pmb from_material(double E, double G0, const Horizon& hz, Calibration cal = Calibration::lattice) {
    detail::require_positive("G0 (critical energy release rate)", G0);
    const double c = micromodulus(E, hz, cal);
    const double d = hz.delta();
    return Pmb(c, std::sqrt(10.0 * G0 / (std::numbers::pi * c * d * d * d * d * d)), d);
  }

  static constexpr history_type intact_history() noexcept { return 0; }
  static constexpr history_type broken_history() noexcept { return 1; }
  static constexpr bool is_broken(history_type h) noexcept { return h != 0; }

  /// Force density [N/m^6] at stretch s; breaks the bond when s > s0.
  T update(T s, history_type& h) const noexcept {
    h = history_type(h | history_type(s > s0));
    return h ? T(0) : c * s;
  }
  /// Force density at stretch s with the current history (no update).
  T force(T s, history_type h) const noexcept { return h ? T(0) : c * s; }
  /// Recoverable energy per bond, per unit reference length and per V_i V_j [J/m^7].
  T energy(T s, history_type h) const noexcept { return h ? T(0) : T(0.5) * c * s * s; }
  /// Largest tangent micromodulus [N/m^6] (for the stable time step).
  T max_stiffness() const noexcept { return c; }
  double horizon() const noexcept { return delta; }
  /// The law's constants, for the checkpoint's model fingerprint.
  std::array<double, 3> parameters() const noexcept { return {double(c), double(s0), delta}; }
};

static_assert(BondLaw<Pmb<double>>);
static_assert(BondLaw<Pmb<float>>);

}  // namespace pdem
