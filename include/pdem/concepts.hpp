#pragma once
/// The policy concepts that combine into one compile-time solver type.

#include <concepts>
#include <cstddef>

namespace pdem {

struct PointSet;
struct Families;

/// A bond force law (MODEL.md 2): a pointwise function of the bond stretch
/// s [-] and of the bond's own history, evaluated by the solver's single
/// bond loop. Required:
/// - `L::scalar_type` (float or double) and `L::history_type` (trivial,
///   one per directed bond, e.g. a broken flag or a damage value);
/// - `law.update(s, h)`: force density [N/m^6] (positive in tension),
///   updating the history (breakage, damage) irreversibly;
/// - `law.force(s, h)` and `law.energy(s, h)`: the force density and the
///   recoverable bond energy per unit reference length and per V_i V_j
///   [J/m^7] with the history as it is (no update);
/// - `L::intact_history()`, `L::broken_history()`, `L::is_broken(h)`;
/// - `law.max_stiffness()`: largest tangent micromodulus [N/m^6], for the
///   stable time step; `law.horizon()`: the delta [m] it was calibrated for.
template <class L>
concept BondLaw = requires(const L& law, typename L::scalar_type s, typename L::history_type& h,
                           typename L::history_type hc) {
  typename L::scalar_type;
  typename L::history_type;
  requires std::floating_point<typename L::scalar_type>;
  { law.update(s, h) } -> std::same_as<typename L::scalar_type>;
  { law.force(s, hc) } -> std::same_as<typename L::scalar_type>;
  { law.energy(s, hc) } -> std::same_as<typename L::scalar_type>;
  { L::intact_history() } -> std::same_as<typename L::history_type>;
  { L::broken_history() } -> std::same_as<typename L::history_type>;
  { L::is_broken(hc) } -> std::same_as<bool>;
  { law.max_stiffness() } -> std::same_as<typename L::scalar_type>;
  { law.horizon() } -> std::convertible_to<double>;
};

/// A neighbour search: `s.build(points, delta)` returns the families
/// (compressed rows, sorted by neighbour index) of every point: all other
/// points of the same body within delta (1 + 1e-9) [m] (MODEL.md 1).
template <class S>
concept NeighborSearch = requires(const S& s, const PointSet& p, double delta) {
  { s.build(p, delta) } -> std::same_as<Families>;
};

/// A time integrator over the solver's node state `S`: `i.before_force(state, dt)`
/// advances positions (and whatever velocities it needs) before the forces are
/// evaluated; `i.after_force(state, dt)` completes the step with the new forces.
/// `I::name` names it in outputs.
template <class I, class S>
concept Integrator = requires(I& i, S& state, typename S::scalar_type dt) {
  { i.before_force(state, dt) };
  { i.after_force(state, dt) };
  { I::name } -> std::convertible_to<const char*>;
};

}  // namespace pdem
