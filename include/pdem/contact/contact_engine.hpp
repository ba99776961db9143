#pragma once
/// Contact detection and the contact stage of the solver (docs/model.md 3):
/// Verlet lists on a cell grid, candidate filtering, per-contact tangential
/// history that survives every rebuild, rigid walls, free-node rotation.

#include <pdem/concepts.hpp>
#include <pdem/contact/config.hpp>
#include <pdem/contact/no_contact.hpp>
#include <pdem/contact/wall.hpp>
#include <pdem/detail/dispatch.hpp>
#include <pdem/detail/env.hpp>
#include <pdem/detail/inline.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/errors.hpp>
#include <pdem/integrate/node_state.hpp>
#include <pdem/integrate/rotation.hpp>
#include <pdem/parallel/communicator.hpp>
#include <pdem/parallel/exact_sum.hpp>
#include <pdem/scene/scene.hpp>
#include <pdem/search/cell_grid.hpp>
#include <pdem/search/families.hpp>
#include <pdem/stable_step.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <stdexcept>
#include <tuple>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdem {

namespace detail {

/// Loops over fewer items than this run serially: the fork-join of an
/// OpenMP region costs more than a few thousand contacts, and much more on
/// a loaded machine.

/// What the solver stores for NoContact: nothing.
struct NoContactState {
  NoContactState() = default;
  explicit NoContactState(const NoContact&) {}
};
static_assert(std::is_empty_v<NoContactState>);

/// The solver's contact accessors: C (their template argument, defaulted
/// to the solver's contact law) is that law and is enabled.
template <class C, class Contact>
constexpr bool contact_enabled() {
  if constexpr (requires { C::enabled; }) return C::enabled && std::is_same_v<C, Contact>;
  else return false;
}

/// True unless C is an enabled contact law on another scalar type than T.
template <class C, class T>
constexpr bool contact_scalar_matches() {
  if constexpr (requires { C::enabled; }) {
    if constexpr (C::enabled) return std::is_same_v<typename C::scalar_type, T>;
  }
  return true;
}

/// The contact stage of a solver with contact law `Law` on scalars `T`.
/// Owned by pdem::Solver; every loop writes only to its own pair, wall
/// entry or node, and the per-node gathers run in a fixed order, so results
/// are bitwise independent of the thread count.
template <class T, class Law>
class ContactEngine {
public:
  using vec = Eigen::Matrix<T, 3, 1>;
  using pair_type = typename Law::pair_type;

  /// An engine evaluating contacts with (a copy of) `law`.
  explicit ContactEngine(const Law& law) : m_law(law) {}

  /// Contact radius of each node [m], as given to init().
  const std::vector<double>& radius() const noexcept { return m_radd; }

  /// Sets up material tables, the stable-step limits and the node arrays.
  /// `radius` [m] is each node's contact radius (h/2 on the lattice).
  void init(const NodeState<T>& s, const std::vector<Body>& bodies, double h, int interior_bonds,
            const ContactConfig& cfg, const std::vector<double>& radius) {
    cfg.validate();
    init_loads();
    m_cfg = cfg;
    m_h = h;
    m_R = 0.5 * h;
    detail::require(radius.size() == s.size(), "contact radii", radius.size(), "need one per node");
    m_radd = radius;
    m_rad.resize(radius.size());
    m_r2.resize(radius.size());
    m_rmax = m_R;
    m_uniform = true;
    for (std::size_t i = 0; i < radius.size(); ++i) {
      detail::require(std::isfinite(radius[i]) && radius[i] > 0.0, "contact radius", radius[i], "must be > 0");
      m_rad[i] = T(radius[i]);
      m_r2[i] = T(radius[i] * radius[i]);
      m_rmax = std::max(m_rmax, radius[i]);
      m_uniform = m_uniform && radius[i] == m_R;
    }
    m_interior = interior_bonds;
    const std::size_t n = s.size();
    // Bodies with equal contact materials share one class: the pair table is
    // classes x classes, not bodies x bodies (a packing of single-node bodies
    // would make the latter huge).
    m_body_class.assign(bodies.size(), 0);
    m_mats.clear();
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const Material& m = bodies[b].material;
      std::size_t c = 0;
      while (c < m_mats.size() && !same(m_mats[c], m)) ++c;
      if (c == m_mats.size()) m_mats.push_back(m);
      m_body_class[b] = int(c);
    }
    const std::size_t U = m_mats.size();
    m_pairs.resize(U * U);
    for (std::size_t a = 0; a < U; ++a)
      for (std::size_t b = 0; b < U; ++b) m_pairs[a * U + b] = m_law.pair(m_mats[a], m_mats[b]);
    m_class.resize(n);
    for (std::size_t i = 0; i < n; ++i) m_class[i] = m_body_class[std::size_t(s.body[i])];
    m_fc.resize(n);
    m_tq.resize(n);
    m_acc.assign(n, PairOut{});
    m_omega.resize(n);
    m_x0.resize(n);
    m_is_cand.assign(n, 0);
    m_is_fast.assign(n, 0);
    m_upd.assign(n, 0);
    m_fast.clear();
    m_slot.assign(n, -1);
    stable_limits(s);
    m_built = false;
  }

  // ------------------------------------------------------------ walls

  int add_wall(const Wall& w, double time = 0.0) {
    w.validate();
    WallData d;
    d.wall = w;
    d.wall.normal.normalize();
    if (d.wall.motion) {
      d.disp = d.wall.motion(time);
      detail::require(d.disp.allFinite(), "Wall.motion", d.disp.transpose(), "must return a finite displacement");
    }
    const std::size_t U = m_mats.size();
    d.pairs.resize(U);
    for (std::size_t c = 0; c < U; ++c) d.pairs[c] = m_law.wall(m_mats[c], w.friction);
    if (d.wall.name.empty()) d.wall.name = "wall" + std::to_string(m_walls.size());
    m_walls.push_back(std::move(d));
    m_built = false;  // the new wall needs its candidate list
    return int(m_walls.size()) - 1;
  }
  const Wall& wall(int id) const { return m_walls[check_wall(id)].wall; }
  Vec3d wall_force(int id) const { return m_walls[check_wall(id)].force; }
  Vec3d wall_position(int id) const {
    const WallData& w = m_walls[check_wall(id)];
    return w.wall.point + w.disp;
  }
  double wall_displacement(int id) const {
    const WallData& w = m_walls[check_wall(id)];
    return w.disp.dot(w.wall.normal);
  }
  void set_wall_velocity(int id, const Vec3d& v) {
    detail::require(v.allFinite(), "Wall.velocity", v.transpose(), "must be finite");
    m_walls[check_wall(id)].wall.velocity = v;
  }
  std::size_t num_walls() const noexcept { return m_walls.size(); }

  /// Moves every wall over the step dt [s] that ends at time t [s] (the
  /// drift of the step): by its velocity, or to point + motion(t).
  void advance_walls(double t, double dt) {
    for (WallData& w : m_walls) {
      if (w.wall.motion) {
        const Vec3d d = w.wall.motion(t);
        detail::require(d.allFinite(), "Wall.motion", d.transpose(), "must return a finite displacement");
        if (dt > 0.0) w.wall.velocity = (d - w.disp) / dt;
        w.disp = d;
      } else {
        w.disp += dt * w.wall.velocity;
      }
    }
  }

  // ------------------------------------------------------------ stepping

  /// Time step of the tangential displacement increment of the next
  /// evaluation: the step's dt inside Solver::step(), 0 otherwise, so that
  /// re-evaluating forces at an unchanged configuration leaves the history as
  /// it is.
  void set_history_dt(double dt) noexcept { m_hist_dt = T(dt); }

  /// Contact stage: (re)builds the lists when needed, evaluates every
  /// listed pair and wall entry, gathers per node and adds the contact
  /// forces to `s.f`. `bond_intact(k)` says whether directed bond k is intact.
  template <class BondIntact>
  void compute(NodeState<T>& s, const Families& fam, const std::vector<index_t>& intact, BondIntact&& bond_intact) {
    const Rebuild rb = m_dist.comm ? sync_ranks(s, fam, intact, bond_intact) : needs_rebuild(s, fam, intact);
    switch (rb) {
      case Rebuild::none: break;
      case Rebuild::rows: update_rows(s, fam); break;
      case Rebuild::full: rebuild(s, fam, intact); break;
    }
    // Distributed: the other ranks' nodes of this rank's pairs, current.
    if (m_dist.comm) {
      if (rb != Rebuild::none || m_dist.halo_stale) contact_halo();
      exchange_ghosts(s);
    }
    const T dt = m_hist_dt;
    auto evaluate = [&] {
      std::size_t active =
          m_dist.comm ? pair_loop<true>(s, fam, intact, bond_intact) : pair_loop<false>(s, fam, intact, bond_intact);
      for (WallData& w : m_walls) active += eval_wall(s, w, m_law, dt);
      m_active = active;
      gather(s);
    };
    // One of the walks' timed trials: the pairs and their sums per node
    // (which the blocks on one thread do as they go).
    if (!m_dist.comm && walk_on_trial(m_pi.size())) {
      const int band = walk_band(m_pi.size());
      const double t = detail::seconds(evaluate);
      time_walk(band, m_walked_blocks, t);
    } else {
      evaluate();
    }
    if (m_dist.comm) reduce_globals();
  }

  /// Distributed runs (Solver::distribute, docs/scaling.md): from now on
  /// this rank evaluates the pairs with a node it owns (`owner[i] ==
  /// comm.rank()`), with those nodes as first or second node, and the wall
  /// entries of its nodes, and gathers the forces of its nodes only. Every
  /// rank holds the serial run's candidates and the serial list's pairs
  /// with a node of its own, in the serial order: each evaluation the ranks
  /// gather, from each other, the bonds their rows have just broken, their
  /// new candidates and their nodes that moved off their listing position
  /// (with those nodes' displacements), and so take the serial run's
  /// rebuild decisions; a full rebuild lists each candidate's row at its
  /// owner, which sends the pairs naming another rank's node second to that
  /// rank (exchange_rows); the pairs' other nodes (u, v, omega) are sent by
  /// their owners. Lists built before (a run that stepped, a checkpoint
  /// loaded, a run distributed anew) are kept, as the serial run keeps
  /// them. The wall reactions and the contact count are exact sums
  /// over the ranks. `bond_intact(k)` must be right for every bond here:
  /// call this where every rank holds the same state (before the first
  /// step). Every later compute() is collective.
  template <class BondIntact>
  void distribute(std::span<const int> owner, parallel::Communicator& comm, const Families& fam,
                  const std::vector<index_t>& intact, BondIntact&& bond_intact) {
    const int me = comm.rank(), P = comm.size();
    m_dist.comm = &comm;
    m_dist.owner.assign(owner.begin(), owner.end());
    m_dist.owned.resize(owner.size());
    for (std::size_t i = 0; i < owner.size(); ++i) m_dist.owned[i] = owner[i] == me ? 1 : 0;
    m_dist.broken.resize(fam.num_bonds());
    for (std::size_t k = 0; k < m_dist.broken.size(); ++k) m_dist.broken[k] = bond_intact(offset_t(k)) ? 0 : 1;
    m_dist.seen_intact = intact;
    for (auto* l : {&m_dist.send, &m_dist.recv}) l->assign(std::size_t(P), {});
    for (auto* b : {&m_dist.sbuf, &m_dist.rbuf}) b->assign(std::size_t(P), {});
    m_dist.halo_stale = true;
    m_dist.own_cand_of = std::size_t(-1);  // made afresh at the next use
    // Lists already built stay, as the serial run keeps them (a run
    // distributed anew, Solver::redistribute, has gathered them whole
    // first): listing afresh here would only add rebuilds the serial run
    // does not make, and move the listing positions its later rebuild
    // decisions start from. The rank keeps their pairs with a node of its
    // own. The ownership's other structures (the pairs' ghosts, this rank's
    // rows and candidates) are made afresh at the next evaluation.
    keep_own_pairs();
  }
  /// Solver::gather_state's contact part (collective): every node's
  /// angular velocity, contact force and torque from its owner, the whole
  /// pair list (each pair with its tangential history, touch flag and last
  /// force and torque) from the pairs' first nodes' owners,
  /// every wall entry's history from its node's owner (`histories`
  /// false: the node fields alone); to rank `root` alone when >= 0.
  void gather_state(bool histories, int root = -1) {
    Dist& d = m_dist;
    const int me = d.comm->rank();
    const std::size_t n = d.owner.size();
    std::vector<double>& mine = d.mine;
    mine.clear();
    auto put = [&](const Field3<T>& f, std::size_t k) {
      mine.push_back(double(f.x[k]));
      mine.push_back(double(f.y[k]));
      mine.push_back(double(f.z[k]));
    };
    for (std::size_t i = 0; i < n; ++i)
      if (d.owner[i] == me) {
        put(m_omega, i);
        put(m_tq, i);
        put(m_fc, i);
      }
    // A pair: i, j, its two bond indices, history, touch flag and last
    // force and torque.
    constexpr std::size_t pair_width = 14;
    if (histories) {
      const std::size_t c0 = mine.size();
      mine.push_back(0.0);
      for (std::size_t p = 0; p < m_pi.size(); ++p)
        if (d.owner[std::size_t(m_pi[p])] == me) {
          mine.push_back(double(m_pi[p]));
          mine.push_back(double(m_pj[p]));
          mine.push_back(double(m_kij[p]));
          mine.push_back(double(m_kji[p]));
          put(m_pft, p);
          mine.push_back(double(m_ptouch[p]));
          for (const vec* o : {&m_pout[p].F, &m_pout[p].t})
            for (int c = 0; c < 3; ++c) mine.push_back(double((*o)[c]));
        }
      mine[c0] = double((mine.size() - c0 - 1) / pair_width);
      for (const WallData& w : m_walls)
        for (std::size_t a = 0; a < w.nodes.size(); ++a)
          if (d.owner[std::size_t(w.nodes[a])] == me) put(w.ft, a);
    }
    if (root < 0) {
      d.comm->allgather(mine, d.all, d.counts);
    } else {
      d.comm->gather(mine, d.all, d.counts, root);
      if (me != root) return;
    }
    std::vector<std::size_t> at(d.counts.size(), 0);
    for (std::size_t q = 1; q < d.counts.size(); ++q) at[q] = at[q - 1] + std::size_t(d.counts[q - 1]);
    auto get = [&](Field3<T>& f, std::size_t k, std::size_t& c) {
      f.x[k] = T(d.all[c++]);
      f.y[k] = T(d.all[c++]);
      f.z[k] = T(d.all[c++]);
    };
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t& c = at[std::size_t(d.owner[i])];
      get(m_omega, i, c);
      get(m_tq, i, c);
      get(m_fc, i, c);
    }
    if (!histories) return;
    // Each rank holds its nodes' pairs alone (exchange_rows): the whole
    // list from every rank's pairs with its node first, in (i, j) order.
    std::vector<std::size_t> start;  // of each pair in d.all
    for (std::size_t q = 0; q < at.size(); ++q) {
      std::size_t& c = at[q];
      const std::size_t m = std::size_t(d.all[c++]);
      for (std::size_t k = 0; k < m; ++k, c += pair_width) start.push_back(c);
    }
    std::sort(start.begin(), start.end(), [&](std::size_t x, std::size_t y) {
      return d.all[x] < d.all[y] || (d.all[x] == d.all[y] && d.all[x + 1] < d.all[y + 1]);
    });
    const std::size_t np = start.size();
    PairBlock nw;
    nw.reserve(np);
    Field3<T> ft;
    ft.resize(np);
    std::vector<std::uint8_t> touch(np);
    std::vector<PairOut> out(np);
    for (std::size_t p = 0; p < np; ++p) {
      std::size_t c = start[p];
      nw.i.push_back(index_t(d.all[c]));
      nw.j.push_back(index_t(d.all[c + 1]));
      nw.kij.push_back(offset_t(d.all[c + 2]));
      nw.kji.push_back(offset_t(d.all[c + 3]));
      c += 4;
      get(ft, p, c);
      touch[p] = std::uint8_t(d.all[c++]);
      for (vec* o : {&out[p].F, &out[p].t})
        for (int e = 0; e < 3; ++e) (*o)[e] = T(d.all[c++]);
    }
    set_pairs(std::move(nw), std::move(ft), std::move(touch), std::move(out));
    for (WallData& w : m_walls)
      for (std::size_t a = 0; a < w.nodes.size(); ++a) get(w.ft, a, at[std::size_t(d.owner[std::size_t(w.nodes[a])])]);
  }

  /// After an evaluation of a distributed run, for the energy account:
  /// the pairs' other-rank nodes' forces, contact torques and intact
  /// counts from their owners (collective over the neighbours).
  void exchange_ghost_forces(NodeState<T>& s, std::vector<index_t>& intact) {
    ghost_fields({&s.f, &m_tq}, &intact);
  }

  /// Whether distribute() was called.
  bool distributed() const noexcept { return m_dist.comm != nullptr; }
  /// Nodes whose state this rank received for its pairs at the last exchange.
  std::size_t contact_ghosts() const noexcept {
    std::size_t g = 0;
    for (const auto& r : m_dist.recv) g += r.size();
    return g;
  }

  /// The free nodes' rotations for the integrator's rotation hooks
  /// (pdem::FreeRotations): the candidates with no intact bond rotate.
  /// Distributed: this rank's candidates (another rank's node gets its
  /// angular velocity from its owner where a pair here reads it).
  FreeRotations<T> rotations(const NodeState<T>& s, const std::vector<index_t>& intact) {
    return FreeRotations<T>{m_omega, m_tq, s.mass, m_dist.comm ? own_candidates() : m_cand, intact, m_r2};
  }

  /// The contact law (a copy of the one the solver was given).
  const Law& law() const noexcept { return m_law; }

  /// Forces the next evaluation to rebuild the lists (history is kept).
  void request_rebuild() noexcept { m_built = false; }

  /// Rebuilds the candidate set, the node-node list and the wall lists now,
  /// from the current positions (detection alone; for benchmarks).
  void rebuild(const NodeState<T>& s, const Families& fam, const std::vector<index_t>& intact) {
    ++m_rebuilds;
    const std::size_t n = s.size();
    m_cand.clear();
    if (m_dist.comm) {
      // Distributed: another rank's intact counts are stale here; the
      // candidates are those known so far and the ones every rank has just
      // reported (sync_ranks), which is the set the serial test finds
      // (a candidate stays one: bonds do not heal).
      for (index_t i : m_added) m_is_cand[std::size_t(i)] = 1;
      for (std::size_t i = 0; i < n; ++i)
        if (m_is_cand[i]) m_cand.push_back(index_t(i));
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        m_is_cand[i] = candidate(fam, intact, i) ? 1 : 0;
        if (m_is_cand[i]) m_cand.push_back(index_t(i));
      }
    }
    const std::size_t nc = m_cand.size();
    std::fill(m_slot.begin(), m_slot.end(), -1);
    for (std::size_t a = 0; a < nc; ++a) {
      const std::size_t i = std::size_t(m_cand[a]);
      m_slot[i] = index_t(a);
      set3(m_x0, i, pos(s, i));
    }
    build_pairs(s, fam);
    for (WallData& w : m_walls) build_wall(w, true);
    m_built = true;
  }

  // ------------------------------------------------------------ checkpoint

  /// Writes the contact state (angular velocities, last contact forces and
  /// torques, walls, per-contact tangential history) to a checkpoint writer
  /// `o` with `o.pod(x)` and `o.vec(std::vector)` (pdem::io::detail::Out).
  template <class O>
  void save(O& o) const {
    for (const Field3<T>* f : {&m_omega, &m_tq, &m_fc}) {
      o.vec(f->x);
      o.vec(f->y);
      o.vec(f->z);
    }
    o.pod(std::uint64_t(m_active));
    o.pod(std::uint64_t(m_walls.size()));
    for (const WallData& w : m_walls) {
      for (const Vec3d* v : {&w.disp, &w.wall.velocity, &w.force})
        for (int c = 0; c < 3; ++c) o.pod((*v)[c]);
      save_list(o, w.nodes, w.ft, nullptr);
    }
    o.pod(std::uint64_t(m_pi.size()));
    o.vec(m_pi);
    save_list(o, m_pj, m_pft, &m_ptouch);
  }

  /// Reads what save() wrote (reader `in` with `in.pod<V>()` and
  /// `in.vec(v, n, what)`, pdem::io::detail::In), then rebuilds the lists at
  /// the restored positions, carrying the restored history: the run goes on
  /// bitwise as if uninterrupted. The walls must have been added already.
  template <class I>
  void load(I& in, const NodeState<T>& s, const Families& fam, const std::vector<index_t>& intact) {
    const std::size_t n = s.size();
    for (Field3<T>* f : {&m_omega, &m_tq, &m_fc}) {
      in.vec(f->x, n, "a contact node field");
      in.vec(f->y, n, "a contact node field");
      in.vec(f->z, n, "a contact node field");
    }
    m_active = std::size_t(in.template pod<std::uint64_t>());
    const auto nw = in.template pod<std::uint64_t>();
    detail::require(nw == m_walls.size(), "checkpoint walls", nw,
                    ("the solver has " + std::to_string(m_walls.size()) +
                     " walls: add the same walls, in the same order, before loading")
                        .c_str());
    for (WallData& w : m_walls) {
      for (Vec3d* v : {&w.disp, &w.wall.velocity, &w.force})
        for (int c = 0; c < 3; ++c) (*v)[c] = in.template pod<double>();
      load_list(in, w.nodes, w.ft, nullptr);
    }
    const auto np = in.template pod<std::uint64_t>();
    in.vec(m_pi, np, "the contact pair list");
    load_list(in, m_pj, m_pft, &m_ptouch);
    rebuild(s, fam, intact);
  }

  // ------------------------------------------------------------ outputs

  std::size_t num_contacts() const noexcept { return m_active; }
  std::size_t num_candidates() const noexcept { return m_cand.size(); }
  std::size_t num_listed_pairs() const noexcept { return m_pi.size(); }
  /// The listed pairs' first and second nodes, ascending by (first,
  /// second). Distributed: the serial list's pairs with a node of this
  /// rank's (the whole list after gather_state()).
  std::span<const index_t> listed_first() const noexcept { return m_pi; }
  std::span<const index_t> listed_second() const noexcept { return m_pj; }
  long long rebuilds() const noexcept { return m_rebuilds + m_causes.row_updates; }
  /// Why the lists were rebuilt, counted by cause (rebuilds of compute()).
  const RebuildCauses& rebuild_causes() const noexcept { return m_causes; }
  const Field3<T>& contact_force() const noexcept { return m_fc; }
  const Field3<T>& contact_torque() const noexcept { return m_tq; }
  const Field3<T>& angular_velocity() const noexcept { return m_omega; }
  Field3<T>& angular_velocity() noexcept { return m_omega; }
  std::vector<T> contact_force_magnitude() const {
    const std::size_t n = m_fc.size();
    std::vector<T> m(n);
    for (std::size_t i = 0; i < n; ++i)
      m[i] = std::sqrt(m_fc.x[i] * m_fc.x[i] + m_fc.y[i] * m_fc.y[i] + m_fc.z[i] * m_fc.z[i]);
    return m;
  }
  /// Rotational kinetic energy sum 1/2 I |omega|^2 [J].
  /// Node i's rotational kinetic energy, 1/2 (2/5 m r^2) |omega|^2 [J].
  double rotational_energy_of(const NodeState<T>& s, std::size_t i) const noexcept {
    if (i >= m_omega.size()) return 0.0;
    const double w2 = double(m_omega.x[i]) * double(m_omega.x[i]) + double(m_omega.y[i]) * double(m_omega.y[i]) +
                      double(m_omega.z[i]) * double(m_omega.z[i]);
    return 0.5 * 0.4 * double(s.mass[i]) * m_radd[i] * m_radd[i] * w2;
  }

  // ------------------------------------------------------------ observers

  /// Rows of visit_contact_row(): one per candidate slot (its node-node
  /// pairs as first node), then one per wall-list entry, walls in order.
  std::size_t num_contact_rows() const noexcept {
    std::size_t r = m_cand.size();
    for (const WallData& w : m_walls) r += w.nodes.size();
    return r;
  }
  /// Key of `row` for sums in a fixed order: ascending along the rows, and
  /// the same for a node's row whichever other rows are listed (an open
  /// pair or a far wall entry more or less must not regroup a sum): pair
  /// rows: the node; rows of wall w: (w + 1) n + the node.
  std::size_t contact_row_key(std::size_t row, std::size_t n) const noexcept {
    if (row < m_cand.size()) return std::size_t(m_cand[row]);
    std::size_t a = row - m_cand.size(), w = 0;
    while (a >= m_walls[w].nodes.size()) a -= m_walls[w++].nodes.size();
    return (w + 1) * n + std::size_t(m_walls[w].nodes[a]);
  }
  /// Calls v(pair constants, R* [m], overlap [m], unit normal, relative
  /// velocity of the contact points [m/s], force on the node [N], spring
  /// force [N], node i, node j or -1 for a wall) for each touching contact
  /// of `row`, with the geometry and
  /// velocities of `s` computed as the evaluation does; the force and spring
  /// are the last evaluation's. Reads only (observers: pdem::EnergyAccount).
  template <class V>
  void visit_contact_row(const NodeState<T>& s, std::size_t row, V&& v) const {
    const T R = T(m_R);
    if (row < m_cand.size()) {
      const std::size_t U = m_mats.size();
      for (offset_t q = m_poff[row]; q < m_poff[row + 1]; ++q) {
        const std::size_t p = std::size_t(q);
        if (!m_ptouch[p]) continue;
        const std::size_t i = std::size_t(m_pi[p]), j = std::size_t(m_pj[p]);
        const vec d((s.X.x[i] - s.X.x[j]) + (s.u.x[i] - s.u.x[j]), (s.X.y[i] - s.X.y[j]) + (s.u.y[i] - s.u.y[j]),
                    (s.X.z[i] - s.X.z[j]) + (s.u.z[i] - s.u.z[j]));
        const T r = d.norm();
        const vec n = d / r;
        const vec vij = vec(s.v.x[i] - s.v.x[j], s.v.y[i] - s.v.y[j], s.v.z[i] - s.v.z[j]);
        const pair_type& pc = m_pairs[std::size_t(m_class[i]) * U + std::size_t(m_class[j])];
        if (m_uniform) {
          const vec w = get3(m_omega, i) + get3(m_omega, j);
          v(pc, T(0.5) * R, T(2) * R - r, n, vec(vij - R * w.cross(n)), m_pout[p].F, get3(m_pft, p), index_t(i),
            index_t(j));
        } else {
          const T ri = m_rad[i], rj = m_rad[j];
          const vec w = ri * get3(m_omega, i) + rj * get3(m_omega, j);
          v(pc, ri * rj / (ri + rj), (ri + rj) - r, n, vec(vij - w.cross(n)), m_pout[p].F, get3(m_pft, p),
            index_t(i), index_t(j));
        }
      }
      return;
    }
    std::size_t a = row - m_cand.size();
    for (const WallData& w : m_walls) {
      if (a >= w.nodes.size()) {
        a -= w.nodes.size();
        continue;
      }
      const std::size_t i = std::size_t(w.nodes[a]);
      const double gap = (s.X.get(i) + s.u.get(i) - (w.wall.point + w.disp)).dot(w.wall.normal);
      const T dn = T(m_radd[i] - gap), Ri = m_rad[i];
      if (!(dn > T(0))) return;
      const vec nrm = w.wall.normal.template cast<T>();
      const vec vrel = vec(s.v.x[i], s.v.y[i], s.v.z[i]) - w.wall.velocity.template cast<T>() -
                       Ri * get3(m_omega, i).cross(nrm);
      v(w.pairs[std::size_t(m_class[i])], Ri, dn, nrm, vrel, get3(w.F, a), get3(w.ft, a), index_t(i), index_t(-1));
      return;
    }
  }

  /// Stable step of the contacts [s]: Hertz-Mindlin at the reference overlap.
  double contact_dt() const noexcept { return m_dt_contact; }
  /// Rayleigh time of the node spheres [s].
  double rayleigh_dt() const noexcept { return m_dt_rayleigh; }
  const ContactConfig& config() const noexcept { return m_cfg; }
  /// How the pair kernel loads its inputs: "gather", "scalar", or "none"
  /// while not yet chosen (see Loads).
  const char* loads() const noexcept {
    return m_loads == Loads::gather ? "gather" : m_loads == Loads::scalar ? "scalar" : "none";
  }
  /// How the last evaluation walked the pair list: "blocks" (eval_blocks),
  /// "rows", or "none" before the first (see Walk).
  const char* pair_walk() const noexcept {
    return !m_evaluated ? "none" : m_walked_blocks ? "blocks" : "rows";
  }

private:
  // What the gather reads of a touching pair, in one record: its force on
  // the first node [N] and its torque per unit branch length [N].
  struct PairOut {
    vec F = vec::Zero(), t = vec::Zero();
  };

  // Touching pairs waiting for evaluation, one lane each: the square roots
  // and divisions of kLanes pairs overlap (and vectorise) instead of
  // forming one long dependency chain per pair.
  static constexpr int kLanes = 8;
  struct Lanes {
    T dx[kLanes], dy[kLanes], dz[kLanes], r2[kLanes];  // i - j [m] and its square [m^2]
    index_t i[kLanes], j[kLanes];
    std::size_t p[kLanes];
    const pair_type* pc[kLanes];
  };
  // What the lanes read by node (i, j) or pair (p) index.
  struct LaneSource {
    const T *vx, *vy, *vz, *wx, *wy, *wz, *mass, *ftx, *fty, *ftz, *rad;
  };

  // How eval_lanes loads the nodes' velocities, angular velocities and
  // masses and the pairs' histories: the vector loop's own loads (gathers
  // where the compiler's tuning allows them), or scalar loads into lane
  // buffers. Gathers are fast on some cores and slow on others, so the
  // first 1024 batches of 8 pairs alternate between the two (which give
  // bitwise the same results), each timed, and the faster is kept;
  // PDEM_CONTACT_LOADS=gather|scalar in the environment forces one.
  enum class Loads { unset, gather, scalar };
  Loads m_loads = Loads::unset;

  void init_loads() {
    const std::string forced =
        detail::env_choice("PDEM_CONTACT_LOADS", {"gather", "scalar"}, "the faster in a timed trial");
    m_loads = forced == "gather" ? Loads::gather : forced == "scalar" ? Loads::scalar : Loads::unset;
    const std::string walk =
        detail::env_choice("PDEM_CONTACT_PAIRS", {"blocks", "rows"}, "the faster in a timed trial where 1 in 8 listed pairs touch");
    m_walk = walk == "blocks" ? Walk::blocks : walk == "rows" ? Walk::rows : Walk::unset;
  }
  // How the pair loop walks the list: by rows, queuing the touching pairs
  // for eval_lanes, or in whole blocks of consecutive pairs (eval_blocks).
  // unset: by the share of listed pairs that touched at the last
  // evaluation, in eighths (walk_band()). Below 1 in 8 the rows walk (the
  // blocks would evaluate open pairs for nothing: a PD scene's list). In
  // each higher band, where the list allows the blocks, the first 16
  // evaluations alternate between the two walks, each timed, and the
  // blocks are kept there unless the rows were faster: what the blocks
  // cost does not depend on how many pairs touch, what the rows cost does,
  // and the vector loop's gathers are priced differently by each core. A
  // packing that opens (or closes) is timed again in each band it enters.
  // PDEM_CONTACT_PAIRS=blocks|rows forces one. The same bits either way.
  enum class Walk { unset, rows, blocks };
  static constexpr int kWalkBands = 8;
  struct WalkBand {
    int trials = 0;                  // timed evaluations so far (of 16)
    double t[2] = {0.0, 0.0};        // their seconds: blocks, rows
    bool blocks_faster = true;
  };
  Walk m_walk = Walk::unset;
  std::size_t m_pair_active = 0;  // touching pairs of the last evaluation
  bool m_walked_blocks = false;   // the last evaluation took eval_blocks
  bool m_evaluated = false;       // a pair loop has run
  bool m_bonded_pairs = false;    // whether a listed pair has a bond
  WalkBand m_bands[kWalkBands];
  // The band of the last evaluation's touching share: floor(8 active / np).
  int walk_band(std::size_t np) const {
    return np == 0 ? 0 : int(std::min<std::size_t>(kWalkBands - 1, kWalkBands * m_pair_active / np));
  }
  bool may_block(std::size_t np) const {
    return m_walk != Walk::rows && np >= std::size_t(kLanes) && block_pairs_ok() &&
           (m_walk == Walk::blocks || walk_band(np) > 0);
  }
  // Whether the next evaluation is one of its band's 16 timed ones.
  bool walk_on_trial(std::size_t np) const {
    return m_walk == Walk::unset && may_block(np) && m_bands[walk_band(np)].trials < 16;
  }
  bool blocks_now(std::size_t np) const {
    if (!may_block(np)) return false;
    if (m_walk == Walk::blocks) return true;
    const WalkBand& b = m_bands[walk_band(np)];
    return b.trials < 16 ? b.trials % 2 == 0 : b.blocks_faster;
  }
  // Counts a timed evaluation of band `band` (`blocks`: it took the blocks).
  void time_walk(int band, bool blocks, double t) {
    WalkBand& b = m_bands[band];
    b.t[blocks ? 0 : 1] += t;
    if (++b.trials == 16) b.blocks_faster = b.t[0] <= b.t[1];
  }
  double m_trial_gather = 0.0, m_trial_scalar = 0.0;  // seconds so far
  long long m_trials = 0;                              // batches so far
  void choose_loads(double t_gather, double t_scalar, long long trials) {
    m_trial_gather += t_gather;
    m_trial_scalar += t_scalar;
    m_trials += trials;
    if (m_trials < 1024) return;  // too few contacts yet to tell
    m_loads = m_trial_scalar < 0.95 * m_trial_gather ? Loads::scalar : Loads::gather;
  }

  // Evaluates the queued pairs and stores their history and outputs. Every
  // pair goes through the same kLanes-wide code (unused lanes repeat lane 0
  // and are discarded; one out-of-line body, so no call site is compiled
  // differently), so a pair's result depends neither on its lane nor on the
  // thread count.
  // Poly: spheres of their own radii r_i, r_j (R* = r_i r_j / (r_i + r_j),
  // contact points r_i and r_j from the centres); otherwise every radius is R.
  template <bool Poly>
  PDEM_NOINLINE void eval_lanes(Lanes& L, int n, const LaneSource& S, const Law& law, T R, T dt, bool gather) {
    for (int l = n; l < kLanes; ++l) {
      L.p[l] = L.p[0];
      L.i[l] = L.i[0];
      L.j[l] = L.j[0];
      L.pc[l] = L.pc[0];
      L.dx[l] = L.dx[0];
      L.dy[l] = L.dy[0];
      L.dz[l] = L.dz[0];
      L.r2[l] = L.r2[0];
    }
    T fx[kLanes], fy[kLanes], fz[kLanes];
    T Fx[kLanes], Fy[kLanes], Fz[kLanes], tx[kLanes], ty[kLanes], tz[kLanes];
    const T Rs = T(0.5) * R, D = T(2) * R;
    // Lane l from the velocities, angular velocities and masses of i and j
    // and the pair's tangential history: the same arithmetic whichever way
    // these were loaded.
    auto lane = [&](int l, T vix, T viy, T viz, T vjx, T vjy, T vjz, T wix, T wiy, T wiz, T wjx, T wjy, T wjz, T mi,
                    T mj, T ftx, T fty, T ftz, T ri, T rj) PDEM_INLINE_LAMBDA {
      const T r = std::sqrt(L.r2[l]);
      const T nx = L.dx[l] / r, ny = L.dy[l] / r, nz = L.dz[l] / r;  // from j to i
      // v_i - v_j - (r_i omega_i + r_j omega_j) x n: the contact points' relative velocity.
      T vx, vy, vz, Rsl, Dl;
      if constexpr (Poly) {
        const T wx = ri * wix + rj * wjx, wy = ri * wiy + rj * wjy, wz = ri * wiz + rj * wjz;
        vx = (vix - vjx) - (wy * nz - wz * ny);
        vy = (viy - vjy) - (wz * nx - wx * nz);
        vz = (viz - vjz) - (wx * ny - wy * nx);
        Dl = ri + rj;
        Rsl = ri * rj / Dl;
      } else {
        const T wx = wix + wjx, wy = wiy + wjy, wz = wiz + wjz;
        vx = (vix - vjx) - R * (wy * nz - wz * ny);
        vy = (viy - vjy) - R * (wz * nx - wx * nz);
        vz = (viz - vjz) - R * (wx * ny - wy * nx);
        Dl = D;
        Rsl = Rs;
      }
      const T ms = mi * mj / (mi + mj);
      fx[l] = ftx;
      fy[l] = fty;
      fz[l] = ftz;
      if constexpr (requires { Law::force_xyz; }) {
        law.force_xyz(*L.pc[l], Rsl, ms, Dl - r, nx, ny, nz, vx, vy, vz, dt, fx[l], fy[l], fz[l], Fx[l], Fy[l],
                      Fz[l]);
      } else {
        vec ft(fx[l], fy[l], fz[l]);
        const vec F = law.force(*L.pc[l], Rsl, ms, Dl - r, vec(nx, ny, nz), vec(vx, vy, vz), dt, ft);
        fx[l] = ft.x();
        fy[l] = ft.y();
        fz[l] = ft.z();
        Fx[l] = F.x();
        Fy[l] = F.y();
        Fz[l] = F.z();
      }
      // Torque per unit branch length, -n x F, the same on i and j.
      tx[l] = -(ny * Fz[l] - nz * Fy[l]);
      ty[l] = -(nz * Fx[l] - nx * Fz[l]);
      tz[l] = -(nx * Fy[l] - ny * Fx[l]);
    };
    if (gather) {
      // The vector loop's own loads (gathers where the tuning allows them).
#pragma omp simd
      for (int l = 0; l < kLanes; ++l) {
        const std::size_t i = std::size_t(L.i[l]), j = std::size_t(L.j[l]), p = L.p[l];
        lane(l, S.vx[i], S.vy[i], S.vz[i], S.vx[j], S.vy[j], S.vz[j], S.wx[i], S.wy[i], S.wz[i], S.wx[j], S.wy[j],
             S.wz[j], S.mass[i], S.mass[j], S.ftx[p], S.fty[p], S.ftz[p], Poly ? S.rad[i] : R, Poly ? S.rad[j] : R);
      }
    } else {
      // Scalar loads into lane buffers first (detail::opaque: never a
      // gather), then the same vector arithmetic on contiguous data.
      constexpr int nq = Poly ? 19 : 17;
      T q[nq][kLanes];
      for (int l = 0; l < kLanes; ++l) {
        std::size_t i = std::size_t(L.i[l]), j = std::size_t(L.j[l]), p = L.p[l];
        detail::opaque(i);
        detail::opaque(j);
        detail::opaque(p);
        const T* src[19] = {S.vx + i, S.vy + i, S.vz + i, S.vx + j, S.vy + j, S.vz + j, S.wx + i,
                            S.wy + i, S.wz + i, S.wx + j, S.wy + j, S.wz + j, S.mass + i, S.mass + j,
                            S.ftx + p, S.fty + p, S.ftz + p, S.rad + i, S.rad + j};
        for (int c = 0; c < nq; ++c) q[c][l] = *src[c];
      }
#pragma omp simd
      for (int l = 0; l < kLanes; ++l) {
        T ri = R, rj = R;
        if constexpr (Poly) ri = q[nq - 2][l], rj = q[nq - 1][l];
        lane(l, q[0][l], q[1][l], q[2][l], q[3][l], q[4][l], q[5][l], q[6][l], q[7][l], q[8][l], q[9][l], q[10][l],
             q[11][l], q[12][l], q[13][l], q[14][l], q[15][l], q[16][l], ri, rj);
      }
    }
    // All lanes: a padded lane rewrites lane 0's pair with lane 0's bits.
    for (int l = 0; l < kLanes; ++l) {
      const std::size_t p = L.p[l];
      m_pft.x[p] = fx[l];
      m_pft.y[p] = fy[l];
      m_pft.z[p] = fz[l];
      m_pout[p].F = vec(Fx[l], Fy[l], Fz[l]);
      m_pout[p].t = vec(tx[l], ty[l], tz[l]);
    }
  }

  // Listed pairs b .. b + nb kLanes - 1 in blocks of kLanes consecutive
  // pairs, each lane one pair whether it touches or not: the touch test is
  // a mask on the results (an open lane stores a zero history and a zero
  // force). For lists whose pairs mostly touch (granular packings) with
  // one material class and equal radii (block_pairs_ok()). A touching
  // pair's arithmetic is eval_lanes' own, written out again: the same
  // statements give the same bits (kernel_loads_test). One inline function
  // called by both was tried (session 17) and broke them, because GCC
  // fuses multiplies and adds into FMAs (-ffp-contract=fast, its default)
  // differently in each function it is inlined into. A block
  // with a pair that has a bond index asks `bonded(p)` first, as the row
  // loop does. Scatter (one thread, the whole list in one call): each
  // touching pair is also added to its two nodes' sums in m_acc, in
  // ascending pair order, as scatter_pair does, so gather() need not.
  template <bool Scatter, class Bonded>
  PDEM_NOINLINE std::size_t eval_blocks(const NodeState<T>& s, std::size_t b, std::size_t nb, T R, T dt,
                                        const Bonded& bonded) {
    const T *Xx = s.X.x.data(), *Xy = s.X.y.data(), *Xz = s.X.z.data();
    const T *ux = s.u.x.data(), *uy = s.u.y.data(), *uz = s.u.z.data();
    const T *Vx = s.v.x.data(), *Vy = s.v.y.data(), *Vz = s.v.z.data();
    const T *Wx = m_omega.x.data(), *Wy = m_omega.y.data(), *Wz = m_omega.z.data(), *mass = s.mass.data();
    T *ftx = m_pft.x.data(), *fty = m_pft.y.data(), *ftz = m_pft.z.data();
    const index_t *pi = m_pi.data(), *pj = m_pj.data();
    std::uint8_t* ptouch = m_ptouch.data();
    const std::uint8_t* pbond = m_pbond.data();
    PairOut* pout = m_pout.data();
    PairOut* acc = m_acc.data();
    const pair_type pc = m_pairs[0];
    const Law& law = m_law;
    const T Rs = T(0.5) * R, D = T(2) * R, d2 = D * D;
    std::size_t active = 0;
    // Scatter: the sums of the current first node, in registers while its
    // row runs (the pairs are sorted by first node), from its sums so far.
    std::size_t ci = std::size_t(-1);
    T si[6] = {};
    for (std::size_t k = 0; k < nb; ++k, b += kLanes) {
      T Fx[kLanes], Fy[kLanes], Fz[kLanes], tx[kLanes], ty[kLanes], tz[kLanes];
      T on[kLanes];  // 1 or 0 (a byte would set GCC's vector mode to 64 lanes)
      // Touch within d2, or never for a pair with an intact bond (0).
      T lim2[kLanes];
      for (int l = 0; l < kLanes; ++l) lim2[l] = d2;
      if (m_bonded_pairs)
        for (int l = 0; l < kLanes; ++l)
          if (pbond[b + std::size_t(l)] && bonded(b + std::size_t(l))) lim2[l] = T(0);
#pragma omp simd simdlen(8)
      for (int l = 0; l < kLanes; ++l) {
        const std::size_t p = b + std::size_t(l);
        const std::size_t i = std::size_t(pi[p]), j = std::size_t(pj[p]);
        const T dx = (Xx[i] - Xx[j]) + (ux[i] - ux[j]), dy = (Xy[i] - Xy[j]) + (uy[i] - uy[j]),
                dz = (Xz[i] - Xz[j]) + (uz[i] - uz[j]);
        const T r2 = dx * dx + dy * dy + dz * dz;
        const bool touch = r2 < lim2[l] && r2 > T(0);
        const T r = std::sqrt(r2);
        const T nx = dx / r, ny = dy / r, nz = dz / r;  // from j to i
        const T wx = Wx[i] + Wx[j], wy = Wy[i] + Wy[j], wz = Wz[i] + Wz[j];
        const T vx = (Vx[i] - Vx[j]) - R * (wy * nz - wz * ny);
        const T vy = (Vy[i] - Vy[j]) - R * (wz * nx - wx * nz);
        const T vz = (Vz[i] - Vz[j]) - R * (wx * ny - wy * nx);
        const T mi = mass[i], mj = mass[j];
        const T ms = mi * mj / (mi + mj);
        T fx = ftx[p], fy = fty[p], fz = ftz[p], Fxl, Fyl, Fzl;
        law.force_xyz(pc, Rs, ms, D - r, nx, ny, nz, vx, vy, vz, dt, fx, fy, fz, Fxl, Fyl, Fzl);
        ftx[p] = touch ? fx : T(0);
        fty[p] = touch ? fy : T(0);
        ftz[p] = touch ? fz : T(0);
        const T txl = -(ny * Fzl - nz * Fyl), tyl = -(nz * Fxl - nx * Fzl), tzl = -(nx * Fyl - ny * Fxl);
        Fx[l] = touch ? Fxl : T(0);
        Fy[l] = touch ? Fyl : T(0);
        Fz[l] = touch ? Fzl : T(0);
        tx[l] = touch ? txl : T(0);
        ty[l] = touch ? tyl : T(0);
        tz[l] = touch ? tzl : T(0);
        on[l] = touch ? T(1) : T(0);
      }
      for (int l = 0; l < kLanes; ++l) {
        const std::size_t p = b + std::size_t(l);
        const bool touch = on[l] != T(0);
        ptouch[p] = touch ? 1 : 0;
        active += touch ? 1 : 0;
        pout[p].F = vec(Fx[l], Fy[l], Fz[l]);
        pout[p].t = vec(tx[l], ty[l], tz[l]);
        if constexpr (Scatter) {
          if (!touch) continue;
          const std::size_t i = std::size_t(pi[p]), j = std::size_t(pj[p]);
          if (i != ci) {
            if (ci != std::size_t(-1)) store6(acc[ci], si);
            ci = i;
            load6(acc[i], si);
          }
          si[0] += Fx[l];
          si[1] += Fy[l];
          si[2] += Fz[l];
          si[3] += tx[l];
          si[4] += ty[l];
          si[5] += tz[l];
          PairOut& aj = acc[j];
          aj.F.x() -= Fx[l];
          aj.F.y() -= Fy[l];
          aj.F.z() -= Fz[l];
          aj.t.x() += tx[l];
          aj.t.y() += ty[l];
          aj.t.z() += tz[l];
        }
      }
    }
    if constexpr (Scatter)
      if (ci != std::size_t(-1)) store6(acc[ci], si);
    return active;
  }
  // One walk of the whole list in ascending pair order adds each touching
  // pair's record to its two nodes' sums (m_acc): node k then sees the
  // pairs (i, k), i < k, ascending, then its own pairs (k, j), which is the
  // order gather() sums them in, so the same bits. Serial only.
  PDEM_ALWAYS_INLINE void scatter_pair(PairOut* acc, std::size_t p) const {
    const PairOut& o = m_pout[p];
    PairOut& a = acc[std::size_t(m_pi[p])];
    PairOut& b = acc[std::size_t(m_pj[p])];
    a.F += o.F;
    a.t += o.t;
    b.F -= o.F;
    b.t += o.t;
  }

  static void load6(const PairOut& o, T* v) {
    v[0] = o.F.x(), v[1] = o.F.y(), v[2] = o.F.z(), v[3] = o.t.x(), v[4] = o.t.y(), v[5] = o.t.z();
  }
  static void store6(PairOut& o, const T* v) {
    o.F = vec(v[0], v[1], v[2]);
    o.t = vec(v[3], v[4], v[5]);
  }

  // Whether eval_blocks may take this list: one material class, equal
  // radii, a law with force_xyz.
  bool block_pairs_ok() const {
    if constexpr (!requires { Law::force_xyz; }) {
      return false;
    } else {
      return m_mats.size() == 1 && m_uniform;
    }
  }

  struct WallData {
    Wall wall;
    Vec3d disp = Vec3d::Zero();      // displacement since t = 0 [m]
    Vec3d disp_build = Vec3d::Zero();
    Vec3d force = Vec3d::Zero();     // force by the nodes on the wall [N]
    std::vector<pair_type> pairs;    // per material class
    std::vector<index_t> nodes;      // listed nodes, ascending
    Field3<T> ft, F, tq;             // per listed node
    parallel::ExactSum sum[3];       // of force's components (this rank's nodes)
  };

  template <class O>
  static void save_list(O& o, const std::vector<index_t>& idx, const Field3<T>& ft, const std::vector<std::uint8_t>* t) {
    o.pod(std::uint64_t(idx.size()));
    o.vec(idx);
    o.vec(ft.x);
    o.vec(ft.y);
    o.vec(ft.z);
    if (t) o.vec(*t);
  }
  template <class I>
  static void load_list(I& in, std::vector<index_t>& idx, Field3<T>& ft, std::vector<std::uint8_t>* t) {
    const auto m = std::size_t(in.template pod<std::uint64_t>());
    in.vec(idx, m, "a contact list");
    in.vec(ft.x, m, "a contact history");
    in.vec(ft.y, m, "a contact history");
    in.vec(ft.z, m, "a contact history");
    if (t) in.vec(*t, m, "a contact list");
  }

  static bool same(const Material& a, const Material& b) {
    return a.E == b.E && a.nu == b.nu && a.rho == b.rho && a.restitution == b.restitution &&
           a.friction == b.friction && a.group == b.group;
  }
  std::size_t check_wall(int id) const {
    detail::require(id >= 0 && std::size_t(id) < m_walls.size(), "wall id", id,
                    ("no such wall (the solver has " + std::to_string(m_walls.size()) + ")").c_str());
    return std::size_t(id);
  }
  static vec get3(const Field3<T>& f, std::size_t k) { return vec(f.x[k], f.y[k], f.z[k]); }
  static void set3(Field3<T>& f, std::size_t k, const vec& v) {
    f.x[k] = v.x();
    f.y[k] = v.y();
    f.z[k] = v.z();
  }
  static vec pos(const NodeState<T>& s, std::size_t i) {
    return vec(s.X.x[i] + s.u.x[i], s.X.y[i] + s.u.y[i], s.X.z[i] + s.u.z[i]);
  }

  // The contact limits (detail::contact_stable_dt, stable_step.hpp) over
  // every distinct (class, radius, mass) of a node.
  void stable_limits(const NodeState<T>& s) {
    const std::size_t U = m_mats.size();
    std::vector<double> rmax_of(U, 0.0);
    std::vector<ContactKind> kinds;
    for (std::size_t i = 0; i < m_radd.size(); ++i) {
      const std::size_t c = std::size_t(m_class[i]);
      rmax_of[c] = std::max(rmax_of[c], m_radd[i]);
      // On the lattice the mass in double, rho h^3, not its rounding to T.
      kinds.push_back({int(c), m_radd[i], m_uniform ? m_mats[c].rho * (m_h * m_h * m_h) : double(s.mass[i])});
    }
    const auto [dt_c, dt_r] = contact_stable_dt(m_law, m_mats, m_pairs, std::move(kinds), rmax_of,
                                                m_cfg.dt_overlap, m_uniform);
    m_dt_contact = dt_c;
    m_dt_rayleigh = dt_r;
  }

  // ------------------------------------------------------------ detection

  bool candidate(const Families& fam, const std::vector<index_t>& intact, std::size_t i) const {
    if (!m_cfg.filter_candidates) return true;
    const offset_t len = fam.offsets[i + 1] - fam.offsets[i];
    return len < offset_t(m_interior) || offset_t(intact[i]) < len;
  }

  // The lists are valid while every node is within skin h / 2 of its
  // position at its last listing, x0, and every wall within skin h / 2 of
  // its position at the last full build: a pair is listed when its nodes'
  // x0 are closer than cut = h (1 + skin), so an unlisted pair is at least
  // cut - skin h = h apart, and cannot touch. The nodes that break this
  // (a node thrown off a fragment, a node that has just lost its first bond
  // and become a candidate) are usually a handful among many thousands:
  // their rows alone are re-listed at their new x0 (update_rows), against
  // every other node's x0. The result is the same list of touching pairs,
  // in the same order, as a full rebuild gives: forces, histories and the
  // run are bitwise the same (contact_engine_test); only the open pairs
  // listed differ. Full rebuilds happen when a wall has moved, at the first
  // evaluation, or when the nodes re-listed since the last one exceed
  // max(256, candidates / 32).
  enum class Rebuild { none, rows, full };

  Rebuild needs_rebuild(const NodeState<T>& s, const Families& fam, const std::vector<index_t>& intact) {
    if (!m_built) return ++m_causes.requested, Rebuild::full;
    const double half = 0.5 * m_cfg.skin * m_h;
    for (const WallData& w : m_walls)
      if ((w.disp - w.disp_build).squaredNorm() > half * half) return ++m_causes.wall, Rebuild::full;
    const std::size_t n = s.size();
    // One parallel pass each, collecting in node order: the nodes that have
    // just lost a bond (new candidates), and the candidates past half of
    // skin h / 2. A list is due when a node is new or one of the latter has
    // gone past skin h / 2; the others past half of it are then re-listed
    // too (the fast nodes are the same from one update to the next, and
    // this halves the updates).
    m_added.clear();
    if (m_cfg.filter_candidates)
      detail::collect_if(n, [&](std::size_t i) { return !m_is_cand[i] && candidate(fam, intact, i); }, m_added,
                         m_collect);
    const std::size_t nc = m_cand.size();
    const T h2 = T(half * half);
    detail::collect_if(nc, [&](std::size_t a) { return moved_off(s, std::size_t(m_cand[a]), T(0.25) * h2); },
                       m_moved, m_collect);
    bool moved = false;
    for (index_t& a : m_moved) {
      moved = moved || moved_off(s, std::size_t(m_cand[std::size_t(a)]), h2);
      a = m_cand[std::size_t(a)];
    }
    const bool grow = !m_added.empty();
    if (!grow && !moved) return Rebuild::none;
    grow ? ++m_causes.new_candidate : ++m_causes.moved;
    if (!moved) m_moved.clear();
    const std::size_t limit = std::max<std::size_t>(256, (nc + m_added.size()) / 32);
    if (!m_cfg.row_updates) return Rebuild::full;
    return m_fast.size() + m_added.size() + m_moved.size() > limit ? Rebuild::full : Rebuild::rows;
  }

  // Every listed pair (Dist: those with a node of this rank) evaluated,
  // the touching ones in lanes; returns the touching pairs counted.
  template <bool Dist, class BondIntact>
  std::size_t pair_loop(NodeState<T>& s, const Families& fam, const std::vector<index_t>& intact,
                        BondIntact& bond_intact) {
    // Distributed: only the pairs with a node of this rank (own), and the
    // bonds' state from every rank's breaks (the other rows' histories
    // here are stale).
    const std::uint8_t* own = m_dist.owned.data();
    const std::uint8_t* dbroken = m_dist.broken.data();
    const std::size_t np = m_pi.size();
    const T R = T(m_R), dt = m_hist_dt;
    const Law& law = m_law;
    const std::size_t U = m_mats.size();
    const offset_t* off = fam.offsets.data();
    const index_t* ni = intact.data();
    // A pair with an intact bond (either direction) never gets a contact
    // force. The per-node intact counts of the last bond loop settle the two
    // common cases without touching the bond histories (a cache miss each):
    // a node with every bond intact, and a node with none.
    auto bonded = [&](offset_t k, std::size_t a) {
      if constexpr (Dist) {
        return k >= 0 && dbroken[std::size_t(k)] == 0;
      } else {
        if (k < 0 || ni[a] == 0) return false;
        return offset_t(ni[a]) == off[a + 1] - off[a] || bond_intact(k);
      }
    };
    std::size_t active = 0;
    const std::size_t nc = m_cand.size();
    // Row by row: the pairs (i, j) of candidate i are contiguous, so i's
    // state is read once per row. Touching pairs are queued in lanes and
    // evaluated kLanes at a time (eval_lanes).
    // Raw pointers: the lane stores could alias the vectors' own pointers,
    // which the compiler would then reload for every pair.
    const T *Xx = s.X.x.data(), *Xy = s.X.y.data(), *Xz = s.X.z.data();
    const T *ux = s.u.x.data(), *uy = s.u.y.data(), *uz = s.u.z.data();
    const LaneSource src{s.v.x.data(), s.v.y.data(), s.v.z.data(), m_omega.x.data(), m_omega.y.data(),
                         m_omega.z.data(), s.mass.data(), m_pft.x.data(), m_pft.y.data(), m_pft.z.data(),
                         m_rad.data()};
    const bool uniform = m_uniform;
    const T* rad = m_rad.data();
    const index_t* pj = m_pj.data();
    const int* cls = m_class.data();
    const std::uint8_t* pbond = m_pbond.data();
    std::uint8_t* ptouch = m_ptouch.data();
    // Until the lane loads are chosen (choose_loads), batches alternate
    // between the two variants and each is timed.
    const bool trial = m_loads == Loads::unset;
    const bool use_gather = m_loads == Loads::gather;
    double t_gather = 0.0, t_scalar = 0.0;
    long long trials = 0;
    // A list whose pairs mostly touch: its pairs in whole blocks
    // (eval_blocks, in chunks of 64 blocks), the last np % kLanes by the
    // rows below. (Distributed runs take the rows: a rank evaluates only
    // the pairs with a node of its own.)
    std::size_t pstart = 0;
    m_scattered = false;
    if constexpr (!Dist && requires { Law::force_xyz; }) {
      if (blocks_now(np)) {
        const index_t* pi = m_pi.data();
        const offset_t *kij = m_kij.data(), *kji = m_kji.data();
        auto bonded_pair = [&](std::size_t p) {
          return bonded(kij[p], std::size_t(pi[p])) || bonded(kji[p], std::size_t(pj[p]));
        };
        const std::size_t nb = np / kLanes, chunk = 64, nchunks = (nb + chunk - 1) / chunk;
        // On one thread the blocks add their pairs to the nodes' sums as
        // they go (eval_blocks<true>), and gather() has nothing to walk.
        m_scattered = detail::max_threads() == 1;
        if (m_scattered) {
          active = eval_blocks<true>(s, 0, nb, R, dt, bonded_pair);
        } else {
#pragma omp parallel for if (np > detail::omp_min_items) schedule(static) reduction(+ : active)
          for (std::size_t c = 0; c < nchunks; ++c)
            active += eval_blocks<false>(s, c * chunk * kLanes, std::min(chunk, nb - c * chunk), R, dt, bonded_pair);
        }
        pstart = nb * kLanes;
      }
    }
    m_walked_blocks = pstart > 0;
    m_evaluated = true;
#pragma omp parallel if (np > detail::omp_min_items) reduction(+ : active, t_gather, t_scalar, trials)
    {
      Lanes L;
      int n = 0;  // queued lanes (a local: no store-load chain through L)
      // Equal spheres (every lattice scene) or spheres of their own radii.
      auto lanes = [&](bool g) {
        if (uniform) eval_lanes<false>(L, n, src, law, R, dt, g);
        else eval_lanes<true>(L, n, src, law, R, dt, g);
      };
      auto eval = [&] {
        if (!trial) return lanes(use_gather);
        const bool g = (trials++ & 1) == 0;
        // A batch takes 0.1-1 us; a longer one was preempted: not counted.
        const double t = std::min(1e-5, detail::seconds([&] { lanes(g); }));
        (g ? t_gather : t_scalar) += t;
      };
      // Distributed: the rows with a pair of this rank's (contact_halo).
      const std::size_t nrow = Dist ? m_dist.rows.size() : nc;
      const index_t* rows = m_dist.rows.data();
#pragma omp for schedule(static) nowait
      for (std::size_t q = 0; q < nrow; ++q) {
        const std::size_t a = Dist ? std::size_t(rows[q]) : q;
        const std::size_t i = std::size_t(m_cand[a]);
        const T xi = Xx[i], yi = Xy[i], zi = Xz[i], uxi = ux[i], uyi = uy[i], uzi = uz[i], ri = rad[i];
        const pair_type* pt = m_pairs.data() + std::size_t(cls[i]) * U;
        const std::size_t p1 = std::size_t(m_poff[a + 1]);
        const bool own_i = !Dist || own[i];
        if (p1 <= pstart) continue;
        for (std::size_t p = std::max(pstart, std::size_t(m_poff[a])); p < p1; ++p) {
          const std::size_t j = std::size_t(pj[p]);
          if constexpr (Dist)
            if (!own_i && !own[j]) continue;  // another rank's pair
          const T dx = (xi - Xx[j]) + (uxi - ux[j]), dy = (yi - Xy[j]) + (uyi - uy[j]),
                  dz = (zi - Xz[j]) + (uzi - uz[j]);
          const T r2 = dx * dx + dy * dy + dz * dz;
          // Spheres of their own radii touch within r_i + r_j.
          // (Equal spheres: (R + R)^2 = 4 R R exactly, the same bits as d2max.)
          const T D = ri + rad[j], d2 = D * D;
          const bool touch =
              r2 < d2 && r2 > T(0) && !(pbond[p] && (bonded(m_kij[p], i) || bonded(m_kji[p], j)));
          if (!touch) {
            if (ptouch[p]) {
              ptouch[p] = 0;
              set3(m_pft, p, vec::Zero());  // an open contact forgets its history
            }
            continue;
          }
          ptouch[p] = 1;
          const int l = n;
          L.p[l] = p;
          L.i[l] = index_t(i);
          L.j[l] = index_t(j);
          L.pc[l] = pt + cls[j];
          L.dx[l] = dx;
          L.dy[l] = dy;
          L.dz[l] = dz;
          L.r2[l] = r2;
          if (++n == kLanes) {
            eval();
            n = 0;
          }
          if (own_i) ++active;  // each pair counted by its first node's rank
        }
      }
      if (n > 0) lanes(trial || use_gather);
    }
    if (m_scattered)  // the last np % kLanes pairs, after the blocks'
      for (std::size_t p = pstart; p < np; ++p)
        if (ptouch[p]) scatter_pair(m_acc.data(), p);
    if (trial) choose_loads(t_gather, t_scalar, trials);
    m_pair_active = active;
    return active;
  }
  // needs_rebuild() of a distributed run: each rank finds what the serial
  // test finds among its own nodes (new candidates, nodes moved off their
  // x0, and, for the pairs' bond test, the bonds its rows have just
  // broken), every rank gathers all of it with the displacements of the
  // nodes concerned, and all take the serial decision on the union. One
  // allgather per evaluation; a full rebuild that the re-listing count
  // alone calls for takes a second one for every candidate's displacement.
  template <class BondIntact>
  Rebuild sync_ranks(NodeState<T>& s, const Families& fam, const std::vector<index_t>& intact,
                     BondIntact&& bond_intact) {
    Dist& d = m_dist;
    const std::size_t n = s.size();
    const std::uint8_t* own = d.owned.data();
    const double half = 0.5 * m_cfg.skin * m_h;
    const bool first = !m_built;
    bool wall = false;
    for (const WallData& w : m_walls) wall = wall || (w.disp - w.disp_build).squaredNorm() > half * half;
    const bool full = first || wall;
    std::vector<double>& mine = d.mine;
    mine.clear();
    // This rank's nodes in ascending order: the integrator's spans, which
    // are the owned nodes (set with the ownership), else a scan of all.
    auto for_own = [&](auto&& f) {
      if (s.spans.empty()) {
        for (std::size_t i = 0; i < n; ++i)
          if (own[i]) f(i);
        return;
      }
      for (std::size_t k = 0; k + 1 < s.spans.size(); k += 2)
        for (std::size_t i = std::size_t(s.spans[k]); i < std::size_t(s.spans[k + 1]); ++i)
          if (own[i]) f(i);
    };
    // The bonds this rank's rows broke since the last evaluation.
    const std::size_t e0 = mine.size();
    mine.push_back(0.0);
    for_own([&](std::size_t i) {
      if (intact[i] == d.seen_intact[i]) return;
      d.seen_intact[i] = intact[i];
      for (offset_t k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k)
        if (!d.broken[std::size_t(k)] && !bond_intact(k)) mine.push_back(double(k));
    });
    mine[e0] = double(mine.size() - e0 - 1);
    // New candidates, then (unless everything is re-listed anyway) moved
    // nodes with a flag: past skin h / 2 (1) or past half of it (0).
    const std::size_t a0 = mine.size();
    mine.push_back(0.0);
    if (m_cfg.filter_candidates || first)
      for_own([&](std::size_t i) {
        if (!m_is_cand[i] && candidate(fam, intact, i)) mine.push_back(double(i));
      });
    mine[a0] = double(mine.size() - a0 - 1);
    const std::size_t m0 = mine.size();
    mine.push_back(0.0);
    const T h2 = T(half * half);
    // This rank's candidates, ascending (m_is_cand is m_cand's membership
    // here: the new ones above join both at the next rebuild).
    const std::vector<index_t>& cands = own_candidates();
    if (!full)
      for (index_t c : cands) {
        const std::size_t i = std::size_t(c);
        if (moved_off(s, i, T(0.25) * h2)) {
          mine.push_back(double(i));
          mine.push_back(moved_off(s, i, h2) ? 1.0 : 0.0);
        }
      }
    mine[m0] = double((mine.size() - m0 - 1) / 2);
    // Displacements: of every candidate of this rank for a full rebuild,
    // else of the new and the moved ones.
    auto add_u = [&](std::size_t i) {
      mine.push_back(double(i));
      mine.push_back(double(s.u.x[i]));
      mine.push_back(double(s.u.y[i]));
      mine.push_back(double(s.u.z[i]));
    };
    const std::size_t u0 = mine.size();
    mine.push_back(0.0);
    if (full) {
      for (index_t c : cands) add_u(std::size_t(c));
    } else {
      for (std::size_t q = m0 + 1; q < u0; q += 2) add_u(std::size_t(mine[q]));
    }
    for (std::size_t q = a0 + 1; q < m0; ++q) add_u(std::size_t(mine[q]));
    mine[u0] = double((mine.size() - u0 - 1) / 4);

    d.comm->allgather(mine, d.all, d.counts);
    m_added.clear();
    m_moved.clear();
    bool moved = false;
    for (std::size_t q = 0, b = 0; q < d.counts.size(); b += std::size_t(d.counts[q]), ++q) {
      const double* r = d.all.data() + b;
      std::size_t c = 0;
      for (std::size_t m = std::size_t(r[c++]); m > 0; --m) d.broken[std::size_t(r[c++])] = 1;
      for (std::size_t m = std::size_t(r[c++]); m > 0; --m) m_added.push_back(index_t(r[c++]));
      for (std::size_t m = std::size_t(r[c++]); m > 0; --m, c += 2) {
        m_moved.push_back(index_t(r[c]));
        moved = moved || r[c + 1] != 0.0;
      }
      for (std::size_t m = std::size_t(r[c++]); m > 0; --m, c += 4) {
        const std::size_t i = std::size_t(r[c]);
        s.u.x[i] = T(r[c + 1]);
        s.u.y[i] = T(r[c + 2]);
        s.u.z[i] = T(r[c + 3]);
      }
    }
    std::sort(m_added.begin(), m_added.end());
    std::sort(m_moved.begin(), m_moved.end());
    // The serial decision (needs_rebuild) on the union.
    if (first) return ++m_causes.requested, Rebuild::full;
    if (wall) return ++m_causes.wall, Rebuild::full;
    const bool grow = !m_added.empty();
    if (!grow && !moved) return m_moved.clear(), Rebuild::none;
    grow ? ++m_causes.new_candidate : ++m_causes.moved;
    if (!moved) m_moved.clear();
    const std::size_t limit = std::max<std::size_t>(256, (m_cand.size() + m_added.size()) / 32);
    if (m_cfg.row_updates && m_fast.size() + m_added.size() + m_moved.size() <= limit) return Rebuild::rows;
    // A full rebuild lists every candidate at its current position.
    mine.clear();
    for (index_t c : cands) add_u(std::size_t(c));
    d.comm->allgather(mine, d.all, d.counts);
    for (std::size_t c = 0; c < d.all.size(); c += 4) {
      const std::size_t i = std::size_t(d.all[c]);
      s.u.x[i] = T(d.all[c + 1]);
      s.u.y[i] = T(d.all[c + 2]);
      s.u.z[i] = T(d.all[c + 3]);
    }
    return Rebuild::full;
  }

  // Who sends whom which nodes for the pairs: both ranks of a pair of
  // nodes of two ranks hold it, so each rank finds its sends and receives
  // alone: each needs the other's node. Only this rank's
  // candidates' pairs are walked: their rows (as first node) and the pairs
  // that name them second (m_gj), not every listed pair.
  void contact_halo() {
    Dist& d = m_dist;
    for (auto* l : {&d.send, &d.recv})
      for (auto& v : *l) v.clear();
    // The candidate rows holding a pair of this rank's: its nodes' rows,
    // and the rows of other nodes with a pair to one of its nodes.
    d.rows.clear();
    // A pair of node `mine` (this rank's) with `them`: if `them` is another
    // rank's, each sends the other its node, and `them`'s row (when the pair
    // is in it) holds a pair of this rank's.
    auto other = [&](index_t mine, index_t them, offset_t row_of_them) {
      if (d.owned[std::size_t(them)]) return;
      const std::size_t q = std::size_t(d.owner[std::size_t(them)]);
      d.send[q].push_back(mine);
      d.recv[q].push_back(them);
      if (row_of_them >= 0) d.rows.push_back(index_t(row_of_them));
    };
    for (index_t i : own_candidates()) {
      const std::size_t a = std::size_t(m_slot[std::size_t(i)]);
      d.rows.push_back(index_t(a));
      for (offset_t p = m_poff[a]; p < m_poff[a + 1]; ++p) other(i, m_pj[std::size_t(p)], -1);
      for (offset_t e = m_gjoff[a]; e < m_gjoff[a + 1]; ++e) {
        const index_t k = m_pi[std::size_t(m_gj[std::size_t(e)])];
        other(i, k, offset_t(m_slot[std::size_t(k)]));
      }
    }
    auto sorted_set = [](std::vector<index_t>& v) {
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
    };
    for (auto* l : {&d.send, &d.recv})
      for (auto& v : *l) sorted_set(v);
    sorted_set(d.rows);
    d.halo_stale = false;
  }

  // The pairs' other-rank nodes: u, v and omega from their owners.
  void exchange_ghosts(NodeState<T>& s) { ghost_fields({&s.u, &s.v, &m_omega}, nullptr); }

  // The pairs' other-rank nodes' `fields` (and `counts`, if given) from
  // their owners, one message per neighbour.
  void ghost_fields(std::initializer_list<Field3<T>*> fields, std::vector<index_t>* counts) {
    Dist& d = m_dist;
    const std::size_t W = 3 * fields.size() + (counts ? 1 : 0), P = d.send.size();
    for (std::size_t q = 0; q < P; ++q) {
      std::vector<double>& b = d.sbuf[q];
      b.resize(d.send[q].size() * W);
      std::size_t c = 0;
      for (index_t g : d.send[q]) {
        const std::size_t i = std::size_t(g);
        for (const Field3<T>* f : fields) {
          b[c++] = double(f->x[i]);
          b[c++] = double(f->y[i]);
          b[c++] = double(f->z[i]);
        }
        if (counts) b[c++] = double((*counts)[i]);
      }
      d.rbuf[q].resize(d.recv[q].size() * W);
    }
    d.comm->exchange(d.sbuf, d.rbuf);
    for (std::size_t q = 0; q < P; ++q) {
      const std::vector<double>& b = d.rbuf[q];
      std::size_t c = 0;
      for (index_t g : d.recv[q]) {
        const std::size_t i = std::size_t(g);
        for (Field3<T>* f : fields) {
          f->x[i] = T(b[c++]);
          f->y[i] = T(b[c++]);
          f->z[i] = T(b[c++]);
        }
        if (counts) (*counts)[i] = index_t(b[c++]);
      }
    }
  }

  // The global sums of an evaluation: the contact count and the walls'
  // reactions, in one integer reduction (exact: any order).
  void reduce_globals() {
    constexpr std::size_t S = parallel::ExactSum::state_size;
    std::vector<std::int64_t>& v = m_dist.sums;
    v.assign(1 + m_walls.size() * 3 * S, 0);
    v[0] = std::int64_t(m_active);
    std::size_t c = 1;
    for (const WallData& w : m_walls)
      for (const parallel::ExactSum& e : w.sum) {
        const auto st = e.state();
        std::copy(st.begin(), st.end(), v.begin() + std::ptrdiff_t(c));
        c += S;
      }
    m_dist.comm->allreduce_sum(v);
    m_active = std::size_t(v[0]);
    c = 1;
    for (WallData& w : m_walls) {
      for (parallel::ExactSum& e : w.sum) {
        std::array<std::int64_t, S> st{};
        std::copy(v.begin() + std::ptrdiff_t(c), v.begin() + std::ptrdiff_t(c + S), st.begin());
        e = parallel::ExactSum::from_state(st);
        c += S;
      }
      w.force = Vec3d(w.sum[0].value(), w.sum[1].value(), w.sum[2].value());
    }
  }

  // Distributed: this rank's candidates, ascending. A distributed run's
  // candidates only grow (bonds do not heal; rebuild() and update_rows()
  // add to them), so the list is made afresh when their count has changed,
  // or the ownership (distribute()).
  const std::vector<index_t>& own_candidates() {
    Dist& d = m_dist;
    if (d.own_cand_of != m_cand.size()) {
      d.own_cand.clear();
      for (index_t i : m_cand)
        if (d.owned[std::size_t(i)]) d.own_cand.push_back(i);
      d.own_cand_of = m_cand.size();
    }
    return d.own_cand;
  }
  bool moved_off(const NodeState<T>& s, std::size_t i, T h2) const {
    const T dx = s.X.x[i] + s.u.x[i] - m_x0.x[i], dy = s.X.y[i] + s.u.y[i] - m_x0.y[i],
            dz = s.X.z[i] + s.u.z[i] - m_x0.z[i];
    return !(dx * dx + dy * dy + dz * dz <= h2);
  }

  // A pair is listed within r_i + r_j + skin h of each other (h (1 + skin)
  // for two lattice nodes); the grid's edge holds the largest such reach.
  double list_cut2(double uniform_cut2, index_t i, index_t j) const {
    if (m_uniform) return uniform_cut2;
    const double c = m_radd[std::size_t(i)] + m_radd[std::size_t(j)] + m_cfg.skin * m_h;
    return c * c;
  }
  double grid_edge() const { return m_uniform ? m_h * (1.0 + m_cfg.skin) : 2.0 * m_rmax + m_cfg.skin * m_h; }

  std::array<double, 3> x0d(index_t i) const {
    const std::size_t k = std::size_t(i);
    return {double(m_x0.x[k]), double(m_x0.y[k]), double(m_x0.z[k])};
  }

  // Node-node Verlet list: every pair of candidates closer than h (1 + skin)
  // at their x0 (here: their current positions), each pair once (i < j),
  // sorted by (i, j); the per-contact history of the previous list is
  // carried over by merging on (i, j).
  void build_pairs(const NodeState<T>& s, const Families& fam) {
    const double cut = m_h * (1.0 + m_cfg.skin), cut2 = cut * cut;
    auto x0 = [&](index_t i) { return x0d(i); };
    m_grid.build(m_cand, x0, grid_edge(), false, nullptr);
    for (index_t i : m_fast) m_is_fast[std::size_t(i)] = 0;
    m_fast.clear();

    // Distributed: each rank lists the rows of its own candidates, and the
    // ranks send each other the pairs that name a node of theirs second
    // (exchange_rows).
    const std::vector<index_t>& rows = m_dist.comm ? own_candidates() : m_cand;
    const std::size_t nr = rows.size();
    const int nt = nr > omp_min_items ? detail::max_threads() : 1;
    std::vector<PairBlock> blk(static_cast<std::size_t>(nt));
#pragma omp parallel num_threads(nt)
    {
      const int t = detail::thread_num();
      const std::size_t b0 = nr * std::size_t(t) / std::size_t(nt), b1 = nr * std::size_t(t + 1) / std::size_t(nt);
      PairBlock& out = blk[std::size_t(t)];
      std::vector<index_t> row;
      for (std::size_t a = b0; a < b1; ++a) {
        const index_t i = rows[a];
        const auto xi = x0d(i);
        row.clear();
        m_grid.visit(xi.data(), [&](index_t j) {
          if (j <= i) return;
          const auto xj = x0d(j);
          const double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
          if (dx * dx + dy * dy + dz * dz < list_cut2(cut2, i, j)) row.push_back(j);
        });
        std::sort(row.begin(), row.end());
        for (index_t j : row) out.add(s, fam, i, j);
      }
    }
    std::size_t np = 0;
    for (const PairBlock& b : blk) np += b.i.size();
    PairBlock all;
    all.reserve(np);
    for (const PairBlock& b : blk) all.append(b);
    install_pairs(m_dist.comm ? exchange_rows(std::move(all)) : std::move(all));
  }

  // Re-lists the rows of the nodes in m_moved (moved skin h / 2 off their x0)
  // and m_added (new candidates) at their current positions; every other
  // pair stays as listed. See needs_rebuild().
  void update_rows(const NodeState<T>& s, const Families& fam) {
    ++m_causes.row_updates;
    const double cut = m_h * (1.0 + m_cfg.skin), cut2 = cut * cut;
    if (!m_added.empty()) {
      std::vector<index_t> cand;
      cand.reserve(m_cand.size() + m_added.size());
      std::merge(m_cand.begin(), m_cand.end(), m_added.begin(), m_added.end(), std::back_inserter(cand));
      m_cand = std::move(cand);
      for (index_t i : m_added) m_is_cand[std::size_t(i)] = 1;
      for (std::size_t a = 0; a < m_cand.size(); ++a) m_slot[std::size_t(m_cand[a])] = index_t(a);
    }
    std::vector<index_t> upd;
    upd.reserve(m_moved.size() + m_added.size());
    std::merge(m_moved.begin(), m_moved.end(), m_added.begin(), m_added.end(), std::back_inserter(upd));
    for (index_t i : upd) {
      const std::size_t k = std::size_t(i);
      set3(m_x0, k, pos(s, k));
      m_upd[k] = 1;
      if (!m_is_fast[k]) m_is_fast[k] = 1, m_fast.push_back(i);
    }
    // Nodes whose x0 is not where the main grid has them: their own grid.
    std::sort(m_fast.begin(), m_fast.end());
    auto x0 = [&](index_t i) { return x0d(i); };
    m_fast_grid.build(m_fast, x0, grid_edge(), true, &m_grid);
    // The updated rows: pairs (i, j) with i or j updated, each once.
    std::vector<std::pair<index_t, index_t>> found;
    for (index_t i : upd) {
      const auto xi = x0d(i);
      auto take = [&](index_t j) {
        if (j == i || (m_upd[std::size_t(j)] && j < i)) return;  // an updated pair: from its first node
        const auto xj = x0d(j);
        const double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
        if (dx * dx + dy * dy + dz * dz < list_cut2(cut2, i, j)) found.emplace_back(std::min(i, j), std::max(i, j));
      };
      m_grid.visit(xi.data(), [&](index_t j) {
        if (!m_is_fast[std::size_t(j)]) take(j);  // a fast node's entry here is stale
      });
      m_fast_grid.visit(xi.data(), take);
    }
    // Distributed: the pairs with a node of this rank's (every rank finds
    // every updated row: the updated nodes are every rank's).
    const bool dist = m_dist.comm != nullptr;
    if (dist)
      found.erase(std::remove_if(found.begin(), found.end(),
                                 [&](const auto& f) { return !held_here(f.first, f.second); }),
                  found.end());
    std::sort(found.begin(), found.end());
    // Merge the kept pairs (neither node updated; sorted) with the found ones.
    PairBlock all;
    const std::size_t np = m_pi.size();
    all.reserve(np + found.size());
    std::size_t q = 0;
    for (std::size_t p = 0; p <= np; ++p) {
      const bool end = p == np;
      if (!end && (m_upd[std::size_t(m_pi[p])] || m_upd[std::size_t(m_pj[p])])) continue;
      if (!end && dist && !held_here(m_pi[p], m_pj[p])) continue;
      while (q < found.size() && (end || found[q] < std::pair(m_pi[p], m_pj[p]))) {
        all.add(s, fam, found[q].first, found[q].second);
        ++q;
      }
      if (end) break;
      all.i.push_back(m_pi[p]);
      all.j.push_back(m_pj[p]);
      all.kij.push_back(m_kij[p]);
      all.kji.push_back(m_kji[p]);
    }
    for (index_t i : upd) m_upd[std::size_t(i)] = 0;
    install_pairs(std::move(all));
    for (WallData& w : m_walls) update_wall(w, upd);
  }

  struct PairBlock {
    std::vector<index_t> i, j;
    std::vector<offset_t> kij, kji;
    void reserve(std::size_t n) {
      i.reserve(n);
      j.reserve(n);
      kij.reserve(n);
      kji.reserve(n);
    }
    void append(const PairBlock& b) {
      i.insert(i.end(), b.i.begin(), b.i.end());
      j.insert(j.end(), b.j.begin(), b.j.end());
      kij.insert(kij.end(), b.kij.begin(), b.kij.end());
      kji.insert(kji.end(), b.kji.begin(), b.kji.end());
    }
    // Pair (a, b), a < b; bonds of a node are a sorted CSR row: binary
    // search for b in a's row (and a in b's).
    void add(const NodeState<T>& s, const Families& fam, index_t a, index_t b) {
      i.push_back(a);
      j.push_back(b);
      offset_t kab = -1, kba = -1;
      if (s.body[std::size_t(a)] == s.body[std::size_t(b)]) {
        kab = find_bond(fam, std::size_t(a), b);
        kba = find_bond(fam, std::size_t(b), a);
      }
      kij.push_back(kab);
      kji.push_back(kba);
    }
  };

  // A distributed full build: `mine` holds this rank's candidates' rows
  // (sorted by (i, j)). The rank keeps them, and receives the pairs of the
  // other ranks' rows that name one of its nodes second, from the rows'
  // owners (4 values a pair, a message to each rank that gets some, sized
  // by one all-to-all of the counts): its list is the serial run's pairs
  // with a node of its own, in the serial order. A pair of two other ranks'
  // nodes is not held here. Until session 23 every rank gathered every
  // rank's rows (an allgather of the whole list) and joined them.
  PairBlock exchange_rows(PairBlock&& mine) {
    Dist& d = m_dist;
    const std::size_t P = d.sbuf.size();
    for (auto& b : d.sbuf) b.clear();
    for (std::size_t p = 0; p < mine.i.size(); ++p) {
      const std::size_t j = std::size_t(mine.j[p]);
      if (d.owned[j]) continue;
      std::vector<double>& b = d.sbuf[std::size_t(d.owner[j])];
      b.push_back(double(mine.i[p]));
      b.push_back(double(j));
      b.push_back(double(mine.kij[p]));
      b.push_back(double(mine.kji[p]));
    }
    std::vector<std::int64_t> ns(P), nr(P);
    for (std::size_t q = 0; q < P; ++q) ns[q] = std::int64_t(d.sbuf[q].size());
    d.comm->alltoall(ns, nr);
    std::size_t total = mine.i.size();
    for (std::size_t q = 0; q < P; ++q) {
      d.rbuf[q].resize(std::size_t(nr[q]));
      total += std::size_t(nr[q]) / 4;
    }
    d.comm->exchange(d.sbuf, d.rbuf);
    if (total == mine.i.size()) return std::move(mine);
    // Each block is sorted; the pairs are distinct (a pair is in its first
    // node's row, listed by that node's owner alone).
    struct Entry {
      index_t i, j;
      offset_t kij, kji;
    };
    auto before = [](const Entry& x, const Entry& y) { return x.i < y.i || (x.i == y.i && x.j < y.j); };
    std::vector<Entry> e;
    e.reserve(total);
    for (std::size_t p = 0; p < mine.i.size(); ++p) e.push_back({mine.i[p], mine.j[p], mine.kij[p], mine.kji[p]});
    for (std::size_t q = 0; q < P; ++q) {
      if (d.rbuf[q].empty()) continue;
      const std::size_t mid = e.size();
      for (std::size_t c = 0; c + 3 < d.rbuf[q].size(); c += 4) {
        const double* r = d.rbuf[q].data() + c;
        e.push_back({index_t(r[0]), index_t(r[1]), offset_t(r[2]), offset_t(r[3])});
      }
      std::inplace_merge(e.begin(), e.begin() + std::ptrdiff_t(mid), e.end(), before);  // a merge a sender
    }
    PairBlock all;
    all.reserve(total);
    for (const Entry& x : e) {
      all.i.push_back(x.i);
      all.j.push_back(x.j);
      all.kij.push_back(x.kij);
      all.kji.push_back(x.kji);
    }
    return all;
  }

  // Distributed: whether this rank holds pair (i, j), a pair with a node
  // of its own.
  bool held_here(index_t i, index_t j) const noexcept {
    return m_dist.owned[std::size_t(i)] || m_dist.owned[std::size_t(j)];
  }

  // Distributed: drops the pairs of two other ranks' nodes (a list held
  // whole: loaded, gathered, or built before the ownership).
  void keep_own_pairs() {
    PairBlock mine;
    mine.reserve(m_pi.size());
    for (std::size_t p = 0; p < m_pi.size(); ++p)
      if (held_here(m_pi[p], m_pj[p])) {
        mine.i.push_back(m_pi[p]);
        mine.j.push_back(m_pj[p]);
        mine.kij.push_back(m_kij[p]);
        mine.kji.push_back(m_kji[p]);
      }
    if (mine.i.size() < m_pi.size()) install_pairs(std::move(mine), true);
  }

  // Makes `nw` (sorted by (i, j)) the pair list, carrying the tangential
  // history of pairs present in both lists, and builds the rows.
  // `outputs`: the pairs' last forces and torques too (else they are
  // valid again after the next evaluation, which follows a rebuild).
  void install_pairs(PairBlock&& nw, bool outputs = false) {
    const std::size_t np = nw.i.size();
    Field3<T> ft;
    ft.resize(np);
    std::vector<std::uint8_t> touch(np, 0);
    std::vector<PairOut> out;
    if (!outputs) out = std::move(m_pout);  // its storage, as it was
    out.resize(np);
    for (std::size_t p = 0, q = 0; p < np && q < m_pi.size(); ++p) {
      while (q < m_pi.size() && (m_pi[q] < nw.i[p] || (m_pi[q] == nw.i[p] && m_pj[q] < nw.j[p]))) ++q;
      if (q < m_pi.size() && m_pi[q] == nw.i[p] && m_pj[q] == nw.j[p]) {
        set3(ft, p, get3(m_pft, q));
        touch[p] = m_ptouch[q];
        if (outputs) out[p] = m_pout[q];
      }
    }
    set_pairs(std::move(nw), std::move(ft), std::move(touch), std::move(out));
  }
  // Makes `nw` (sorted by (i, j)) the pair list with these tangential
  // histories, touch flags and last outputs, and builds the rows.
  void set_pairs(PairBlock&& nw, Field3<T>&& ft, std::vector<std::uint8_t>&& touch, std::vector<PairOut>&& out) {
    const std::size_t np = nw.i.size(), nc = m_cand.size();
    m_pi = std::move(nw.i);
    m_pj = std::move(nw.j);
    m_kij = std::move(nw.kij);
    m_kji = std::move(nw.kji);
    m_pft = std::move(ft);
    m_ptouch = std::move(touch);
    m_pout = std::move(out);  // valid while the pair touches
    m_pbond.resize(np);
    m_bonded_pairs = false;
    for (std::size_t p = 0; p < np; ++p) {
      m_pbond[p] = (m_kij[p] >= 0 || m_kji[p] >= 0) ? 1 : 0;
      m_bonded_pairs = m_bonded_pairs || m_pbond[p];
    }
    // Rows: the pairs (i, j) of candidate slot a (node i) are m_poff[a] ..
    // m_poff[a + 1], ascending; the pairs (k, i), k < i, where i is the
    // second node are listed in m_gj[m_gjoff[a] .. m_gjoff[a + 1]], ascending.
    // In ascending pair order node i sees all of the latter, then the former.
    m_poff.assign(nc + 1, 0);
    m_gjoff.assign(nc + 1, 0);
    for (std::size_t p = 0; p < np; ++p) {
      ++m_poff[std::size_t(m_slot[std::size_t(m_pi[p])]) + 1];
      ++m_gjoff[std::size_t(m_slot[std::size_t(m_pj[p])]) + 1];
    }
    for (std::size_t a = 0; a < nc; ++a) {
      m_poff[a + 1] += m_poff[a];
      m_gjoff[a + 1] += m_gjoff[a];
    }
    m_gj.resize(np);
    std::vector<offset_t> fill(m_gjoff.begin(), m_gjoff.end() - 1);
    for (std::size_t p = 0; p < np; ++p) m_gj[std::size_t(fill[std::size_t(m_slot[std::size_t(m_pj[p])])]++)] = offset_t(p);
  }

  static offset_t find_bond(const Families& fam, std::size_t i, index_t j) {
    const auto row = fam.row(i);
    const auto it = std::lower_bound(row.begin(), row.end(), j);
    return (it != row.end() && *it == j) ? fam.offsets[i] + offset_t(it - row.begin()) : offset_t(-1);
  }

  // Wall list: candidates whose x0 is closer to the plane (at its position
  // of the last full build) than R + skin h, ascending, with the history of
  // nodes already listed carried over. `full`: the wall's build position is
  // its current one.
  // Whether node i (at its x0) is within reach of wall w's list: closer to
  // the plane at its build position than its radius plus the skin.
  bool within_wall_reach(const WallData& w, index_t i) const {
    const auto x = x0d(i);
    return (Vec3d(x[0], x[1], x[2]) - (w.wall.point + w.disp_build)).dot(w.wall.normal) <
           m_radd[std::size_t(i)] + m_cfg.skin * m_h;
  }

  void build_wall(WallData& w, bool full) {
    if (full) w.disp_build = w.disp;
    std::vector<index_t> nodes;
    for (index_t i : m_cand)
      if (within_wall_reach(w, i)) nodes.push_back(i);
    Field3<T> ft;
    ft.resize(nodes.size());
    for (std::size_t a = 0, q = 0; a < nodes.size() && q < w.nodes.size(); ++a) {
      while (q < w.nodes.size() && w.nodes[q] < nodes[a]) ++q;
      if (q < w.nodes.size() && w.nodes[q] == nodes[a]) set3(ft, a, get3(w.ft, q));
    }
    w.nodes = std::move(nodes);
    w.ft = std::move(ft);
    w.F.resize(w.nodes.size());
    w.tq.resize(w.nodes.size());
  }

  // A row update's wall list: only the updated nodes' entries can change
  // (every other candidate's x0 and the wall's build position are as they
  // were), so they alone are re-tested and merged in: the list and
  // histories build_wall(w, false) would give, without a pass over every
  // candidate.
  void update_wall(WallData& w, const std::vector<index_t>& upd) {
    auto near = [&](index_t i) { return within_wall_reach(w, i); };
    const std::size_t m = w.nodes.size();
    std::vector<index_t> nodes;
    Field3<T> ft;
    nodes.reserve(m + upd.size());
    for (std::vector<T>* c : {&ft.x, &ft.y, &ft.z}) c->reserve(m + upd.size());
    auto keep = [&](index_t i, const vec& f) {
      nodes.push_back(i);
      ft.x.push_back(f.x());
      ft.y.push_back(f.y());
      ft.z.push_back(f.z());
    };
    std::size_t q = 0, u = 0;
    while (q < m || u < upd.size()) {
      if (u < upd.size() && (q >= m || upd[u] <= w.nodes[q])) {
        const index_t i = upd[u++];
        const bool listed = q < m && w.nodes[q] == i;
        const vec f = listed ? get3(w.ft, q) : vec::Zero();
        if (listed) ++q;
        if (near(i)) keep(i, f);
      } else {
        keep(w.nodes[q], get3(w.ft, q));
        ++q;
      }
    }
    w.nodes = std::move(nodes);
    w.ft = std::move(ft);
    w.F.resize(w.nodes.size());
    w.tq.resize(w.nodes.size());
  }

  // ------------------------------------------------------------ evaluation

  std::size_t eval_wall(const NodeState<T>& s, WallData& w, const Law& law, T dt) {
    const Vec3d p = w.wall.point + w.disp;
    const vec nrm = w.wall.normal.template cast<T>(), vw = w.wall.velocity.template cast<T>();
    const std::size_t m = w.nodes.size();
    const std::uint8_t* own = m_dist.comm ? m_dist.owned.data() : nullptr;
    std::size_t active = 0;
#pragma omp parallel for if (m > detail::omp_min_items) schedule(static) reduction(+ : active)
    for (std::size_t a = 0; a < m; ++a) {
      const std::size_t i = std::size_t(w.nodes[a]);
      if (own && !own[i]) continue;  // another rank's node
      // Distance in double: the wall point is absolute, far from the node's
      // reference position in float.
      const double gap = (Vec3d(double(s.X.x[i]) + double(s.u.x[i]), double(s.X.y[i]) + double(s.u.y[i]),
                                double(s.X.z[i]) + double(s.u.z[i])) -
                          p)
                             .dot(w.wall.normal);
      const T dn = T(m_radd[i] - gap), R = m_rad[i];
      if (!(dn > T(0))) {
        set3(w.ft, a, vec::Zero());
        set3(w.F, a, vec::Zero());
        set3(w.tq, a, vec::Zero());
        continue;
      }
      const vec om(m_omega.x[i], m_omega.y[i], m_omega.z[i]);
      const vec vrel = vec(s.v.x[i], s.v.y[i], s.v.z[i]) - vw - R * om.cross(nrm);
      vec ft = get3(w.ft, a);
      const vec F = law.force(w.pairs[std::size_t(m_class[i])], R, s.mass[i], dn, nrm, vrel, dt, ft);
      set3(w.ft, a, ft);
      set3(w.F, a, F);
      set3(w.tq, a, vec(-nrm.cross(F)));
      ++active;
    }
    return active;
  }

  // Per-node sums in a fixed order (pairs ascending, then walls in order),
  // then the contact forces are added to the node forces.
  void gather(NodeState<T>& s) {
    const std::size_t nc = m_cand.size();
    const std::uint8_t* own = m_dist.comm ? m_dist.owned.data() : nullptr;
    // Without walls, the node forces at once.
    const bool added = m_scattered && m_walls.empty();
    if (m_scattered) {
      // The pair loop has summed them already (eval_blocks<true>), and the
      // sums are cleared for the next evaluation.
      for (std::size_t a = 0; a < nc; ++a) {
        const std::size_t i = std::size_t(m_cand[a]);
        PairOut& o = m_acc[i];
        set3(m_fc, i, o.F);
        set3(m_tq, i, vec(m_rad[i] * o.t));
        if (added) {
          s.f.x[i] += o.F.x();
          s.f.y[i] += o.F.y();
          s.f.z[i] += o.F.z();
        }
        o = PairOut{};
      }
    } else {
      // Distributed: this rank's candidates only.
      const std::vector<index_t>& nodes = own ? own_candidates() : m_cand;
      const std::size_t m = nodes.size();
#pragma omp parallel for if (m > detail::omp_min_items) schedule(static)
      for (std::size_t q = 0; q < m; ++q) {
        const std::size_t i = std::size_t(nodes[q]);
        const std::size_t a = own ? std::size_t(m_slot[i]) : q;
        // The touch flags (a byte per pair) spare the records of open pairs:
        // most listed pairs of an intact PD body are open.
        vec F = vec::Zero(), t = vec::Zero();
        for (offset_t e = m_gjoff[a]; e < m_gjoff[a + 1]; ++e) {
          const std::size_t p = std::size_t(m_gj[std::size_t(e)]);
          if (!m_ptouch[p]) continue;
          F -= m_pout[p].F;
          t += m_pout[p].t;
        }
        for (offset_t p = m_poff[a]; p < m_poff[a + 1]; ++p) {
          if (!m_ptouch[std::size_t(p)]) continue;
          F += m_pout[std::size_t(p)].F;
          t += m_pout[std::size_t(p)].t;
        }
        set3(m_fc, i, F);
        set3(m_tq, i, vec(m_rad[i] * t));
      }
    }
    for (WallData& w : m_walls) {
      const std::size_t m = w.nodes.size();
#pragma omp parallel for if (m > detail::omp_min_items) schedule(static)
      for (std::size_t a = 0; a < m; ++a) {
        const std::size_t i = std::size_t(w.nodes[a]);
        if (own && !own[i]) continue;
        set3(m_fc, i, vec(get3(m_fc, i) + get3(w.F, a)));
        set3(m_tq, i, vec(get3(m_tq, i) + m_rad[i] * get3(w.tq, a)));
      }
      // The reaction: an exact sum (parallel::ExactSum), the same bits
      // whichever ranks hold which nodes (reduce_globals merges them).
      for (parallel::ExactSum& e : w.sum) e.clear();
      for (std::size_t a = 0; a < m; ++a) {
        if (own && !own[std::size_t(w.nodes[a])]) continue;
        if (w.F.x[a] == T(0) && w.F.y[a] == T(0) && w.F.z[a] == T(0)) continue;  // open: adds nothing
        w.sum[0].add(-double(w.F.x[a]));
        w.sum[1].add(-double(w.F.y[a]));
        w.sum[2].add(-double(w.F.z[a]));
      }
      w.force = Vec3d(w.sum[0].value(), w.sum[1].value(), w.sum[2].value());
    }
    if (added) return;
    const std::vector<index_t>& nodes = own ? own_candidates() : m_cand;
    const std::size_t m = nodes.size();
#pragma omp parallel for if (m > detail::omp_min_items) schedule(static)
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t i = std::size_t(nodes[q]);
      s.f.x[i] += m_fc.x[i];
      s.f.y[i] += m_fc.y[i];
      s.f.z[i] += m_fc.z[i];
    }
  }

  ContactConfig m_cfg;
  Law m_law;
  double m_h = 0.0, m_R = 0.0;
  // Contact radius per node [m] (double and T), its square in T, the
  // largest; uniform: every radius is m_R (the lattice-only fast path).
  std::vector<double> m_radd;
  std::vector<T> m_rad, m_r2;
  double m_rmax = 0.0;
  bool m_uniform = true;
  int m_interior = 0;
  std::vector<Material> m_mats;
  std::vector<int> m_body_class;
  std::vector<int> m_class;
  std::vector<pair_type> m_pairs;
  std::vector<WallData> m_walls;
  // candidates
  std::vector<std::uint8_t> m_is_cand;
  std::vector<index_t> m_cand;
  std::vector<index_t> m_slot;
  Field3<T> m_x0;
  bool m_built = false;
  long long m_rebuilds = 0;
  RebuildCauses m_causes;
  CellGrid m_grid;                    // candidates at their x0 of the last full build
  CellGrid m_fast_grid;               // m_fast at their x0
  std::vector<index_t> m_fast;        // nodes re-listed since the last full build (x0 not in m_grid)
  std::vector<std::uint8_t> m_is_fast, m_upd;
  std::vector<index_t> m_moved, m_added;  // of the pending update_rows
  std::vector<std::vector<index_t>> m_collect;  // detail::collect_if's per-block lists
  // node-node pairs
  std::vector<index_t> m_pi, m_pj;
  std::vector<offset_t> m_kij, m_kji;
  Field3<T> m_pft;
  std::vector<std::uint8_t> m_ptouch;  // 1 while the pair is a contact (m_pout valid)
  std::vector<std::uint8_t> m_pbond;   // 1 if the pair has a bond index (m_kij or m_kji >= 0)
  std::vector<PairOut> m_pout;
  std::vector<PairOut> m_acc;          // per node: scatter_pair's sums (zero between evaluations)
  bool m_scattered = false;            // the last pair loop summed into m_acc
  std::vector<offset_t> m_poff;        // per candidate slot: its pairs as the first node
  std::vector<offset_t> m_gjoff;       // per candidate slot: rows of m_gj
  std::vector<offset_t> m_gj;          // pairs whose second node is the slot's node
  // distributed runs (distribute())
  struct Dist {
    parallel::Communicator* comm = nullptr;     // null: serial
    std::vector<int> owner;                     // per node
    std::vector<std::uint8_t> owned;            // per node: owner == this rank
    std::vector<std::uint8_t> broken;           // per directed bond, from every rank's reports
    std::vector<index_t> seen_intact;           // per node: intact count at its last scan for breaks
    std::vector<std::vector<index_t>> send, recv;  // per rank: the pairs' nodes sent, received
    std::vector<index_t> rows;                  // candidate slots whose row holds a pair of this rank
    std::vector<index_t> own_cand;              // this rank's candidates, ascending (own_candidates())
    std::size_t own_cand_of = std::size_t(-1);  // the candidate count it was made from
    std::vector<std::vector<double>> sbuf, rbuf;
    std::vector<double> mine, all;
    std::vector<int> counts;
    std::vector<std::int64_t> sums;
    bool halo_stale = true;
  };
  Dist m_dist;
  // per node
  Field3<T> m_fc, m_tq, m_omega;
  std::size_t m_active = 0;
  T m_hist_dt = T(0);
  double m_dt_contact = 0.0, m_dt_rayleigh = 0.0;
};

}  // namespace detail
}  // namespace pdem
