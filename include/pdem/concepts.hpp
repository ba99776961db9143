#pragma once
/// The policy concepts that combine into one compile-time solver type.

#include <concepts>
#include <cstddef>

namespace pdem {

struct PointSet;
struct Families;
struct Material;

/// A bond force law (docs/model.md 2): a pointwise function of the bond stretch
/// s [-] and of the bond's own history, evaluated by the solver's single
/// bond loop. Required:
/// - `L::scalar_type` (float or double) and `L::history_type` (trivial,
///   one per directed bond, e.g. a broken flag or a damage value);
/// - `law.update(s, h)`: force density [N/m^6] (positive in tension),
///   updating the history (breakage, damage) irreversibly;
/// - `law.force(s, h)` and `law.energy(s, h)`: the force density and the
///   recoverable bond energy per unit reference length and per V_i V_j
///   [J/m^7] with the history as it is (no update);
/// - `L::intact_history()`, `L::broken_history()`, `L::is_broken(h)`: a
///   broken bond stays broken and carries no force (`update` returns +0),
///   so the bond loops skip the rows of nodes whose bonds are all broken;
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
/// points of the same body within delta (1 + 1e-9) [m] (docs/model.md 1).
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

/// An enabled contact law: the pointwise force of one contact of two node
/// spheres, or of a node sphere and a rigid wall (docs/model.md 3). The solver
/// owns the detection, the per-contact history and the loops; the law only
/// says what one contact does. Required:
/// - `C::scalar_type` (float or double), `C::vec_type` (3-vector of it) and
///   `C::pair_type`, the constants of one kind of contact;
/// - `C::pair(mat_i, mat_j)` and `C::wall(mat_i, friction)`: those constants
///   from two bodies' pdem::Material, or a material and a wall's Coulomb
///   coefficient [-];
/// - `law.force(pair, R*, m*, dn, n, v_rel, dt, ft)`: the force [N] on the
///   node the unit normal n points to, from the effective radius [m] and
///   mass [kg], the overlap [m], the relative velocity of the contact point
///   [m/s] and the step [s], updating the contact's tangential history ft [N];
/// - `C::normal_stiffness(pair, R*, dn)`, `C::tangential_stiffness(pair, R*, dn)`
///   [N/m] and `C::damping_ratio(pair)` [-] of a contact at overlap dn, and
///   `C::rayleigh_dt(mat, R)` [s]: what the solver's stable-step estimate needs.
template <class C>
concept EnabledContactLaw =
    requires(const C& law, const typename C::pair_type& p, typename C::scalar_type x,
             const typename C::vec_type& v, typename C::vec_type& ft, const Material& m, double d) {
      requires std::floating_point<typename C::scalar_type>;
      { C::pair(m, m) } -> std::same_as<typename C::pair_type>;
      { C::wall(m, d) } -> std::same_as<typename C::pair_type>;
      { law.force(p, x, x, x, v, v, x, ft) } -> std::same_as<typename C::vec_type>;
      { C::normal_stiffness(p, d, d) } -> std::convertible_to<double>;
      { C::tangential_stiffness(p, d, d) } -> std::convertible_to<double>;
      { C::damping_ratio(p) } -> std::convertible_to<double>;
      { C::rayleigh_dt(m, d) } -> std::convertible_to<double>;
    };

/// A contact policy of the solver: `C::enabled` is a constant bool; when it
/// is false (pdem::NoContact) the solver compiles the contact stage out and
/// nothing else is required, otherwise C is an EnabledContactLaw.
template <class C>
concept ContactLaw = requires {
  { C::enabled } -> std::convertible_to<bool>;
} && (!C::enabled || EnabledContactLaw<C>);

}  // namespace pdem
