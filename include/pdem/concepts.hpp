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
///   so the general bond loop skips the rows of nodes whose bonds are all broken;
/// - `law.max_stiffness()`: largest tangent micromodulus [N/m^6], for the
///   stable time step; `law.horizon()`: the delta [m] it was calibrated for.
///
/// Optional: `law.parameters()`, a range of doubles (its constants): they
/// enter the checkpoint's model fingerprint, so that a run is not resumed
/// under other constants (io/checkpoint.hpp). A contact law may have it too.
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

/// What a bond law's optional `trial(s, h)` returns: the force density
/// `update(s, h)` would return [N/m^6], whether `update` would change h,
/// and whether the bond is broken after it.
template <class T>
struct BondTrial {
  T force;
  bool changes;
  bool broken;
};

/// A bond law that also splits `update` into `law.trial(s, h)` (a
/// BondTrial, h untouched) and `law.commit(s, h)` (the change `update`
/// makes where trial says it changes), so that `update(s, h)` equals
/// "trial, then commit if it changes". The lattice bond loop then evaluates
/// trial in its vector lanes and commit only for the rare bonds that break
/// or soften: a law whose history update is costly (a division, say) pays
/// for it only there. BilinearSoftening has both; Pmb, whose update is one
/// OR, does not (the split's buffers cost it 5 % in double). Where runs go
/// in whole blocks (Solver::bond_blocks), trial also runs on the lanes past
/// a run's end, on other bonds' stretches and histories, and its result is
/// discarded: it must give a finite force for any finite stretch and
/// stored history.
template <class L>
concept BondLawWithTrial = BondLaw<L> && requires(const L& law, typename L::scalar_type s,
                                                  typename L::history_type& h, typename L::history_type hc) {
  { law.trial(s, hc) } -> std::same_as<BondTrial<typename L::scalar_type>>;
  { law.commit(s, h) } -> std::same_as<void>;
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
///
/// Optional members, each used when present (pdem::Solver checks with
/// `requires`, so an integrator without them costs nothing):
/// - `i.before_force_rotation(rot, dt)`, `i.after_force_rotation(rot, dt)`:
///   the free DEM nodes' rotations (pdem::FreeRotations: angular velocity,
///   contact torque, moment of inertia), called just before before_force()
///   and just after after_force() by a solver with contact. Without them
///   the nodes turn by Velocity Verlet's half kicks omega += dt/2 tau / I;
/// - `i.prepare(solver)`: called once by the solver's constructor, for an
///   integrator that needs the model (AdaptiveDynamicRelaxation's stiffness);
/// - `i.save(out)`, `i.load(in)`: its own state in checkpoints (io/checkpoint.hpp);
/// - `static constexpr bool unconditionally_stable = true`: the solver then
///   does not hold `dt` to the explicit stable limit;
/// - `i.kick_dissipation(state, h)` [J]: the energy a kick of length h takes
///   out (damping), for the energy account (LocalDampingVerlet).
template <class I, class S>
concept Integrator = requires(I& i, S& state, typename S::scalar_type dt) {
  { i.before_force(state, dt) };
  { i.after_force(state, dt) };
  { I::name } -> std::convertible_to<const char*>;
};

/// An enabled contact law: the pointwise force of one contact of two node
/// spheres, or of a node sphere and a rigid wall (docs/model.md 3). The solver
/// owns the detection, the per-contact history and the loops; the law only
/// says what one contact does. It is an object with its own parameters: the
/// solver keeps a copy of the one it is given (`Solver(scene, bond_law,
/// contact_law, cfg)`; default-constructed otherwise) and asks it, once at
/// set-up, for the constants of every kind of contact. Required:
/// - `C::scalar_type` (float or double), `C::vec_type` (3-vector of it) and
///   `C::pair_type`, the constants of one kind of contact;
/// - `law.pair(mat_i, mat_j)` and `law.wall(mat_i, friction)`: those constants
///   for two bodies' pdem::Material, or a material and a wall's Coulomb
///   coefficient [-]. A law may take them from the materials (HertzMindlin)
///   or from its own parameters, per pair of `Material::group` where it
///   needs a table (tests/concepts_test.cpp, LinearSpringDashpot);
/// - `law.force(pair, R*, m*, dn, n, v_rel, dt, ft)`: the force [N] on the
///   node the unit normal n points to, from the effective radius [m] and
///   mass [kg], the overlap [m], the relative velocity of the contact point
///   [m/s] and the step [s], updating the contact's tangential history ft [N];
/// - `law.normal_stiffness(pair, R*, dn)`, `law.tangential_stiffness(pair, R*, dn)`
///   [N/m] and `law.damping_ratio(pair, m*)` [-] of a contact at overlap dn
///   between bodies of effective mass m*, and `law.rayleigh_dt(mat, R)` [s]
///   (infinity where the law has no surface-wave limit): what the solver's
///   stable-step estimate needs.
/// Optional: a static `C::force_xyz(pair, R*, m*, dn, nx, ny, nz, vx, vy, vz,
/// dt, fx, fy, fz, Fx, Fy, Fz)`, force() on components, which the pair loop
/// then uses instead (no Eigen temporaries; HertzMindlin has one); and
/// `law.energy_terms(pair, R*, dn, n, v_rel, F, ft)` -> pdem::ContactTerms
/// (contact/contact_terms.hpp), the energy a contact stores and the power it
/// dissipates, for the energy account (without it, contact energy ends up
/// in the account's residual).
template <class C>
concept EnabledContactLaw =
    std::copy_constructible<C> &&
    requires(const C& law, const typename C::pair_type& p, typename C::scalar_type x,
             const typename C::vec_type& v, typename C::vec_type& ft, const Material& m, double d) {
      requires std::floating_point<typename C::scalar_type>;
      { law.pair(m, m) } -> std::same_as<typename C::pair_type>;
      { law.wall(m, d) } -> std::same_as<typename C::pair_type>;
      { law.force(p, x, x, x, v, v, x, ft) } -> std::same_as<typename C::vec_type>;
      { law.normal_stiffness(p, d, d) } -> std::convertible_to<double>;
      { law.tangential_stiffness(p, d, d) } -> std::convertible_to<double>;
      { law.damping_ratio(p, d) } -> std::convertible_to<double>;
      { law.rayleigh_dt(m, d) } -> std::convertible_to<double>;
    };

/// A contact policy of the solver: `C::enabled` is a constant bool; when it
/// is false (pdem::NoContact) the solver compiles the contact stage out and
/// nothing else is required, otherwise C is an EnabledContactLaw.
template <class C>
concept ContactLaw = requires {
  { C::enabled } -> std::convertible_to<bool>;
} && (!C::enabled || EnabledContactLaw<C>);

}  // namespace pdem
