#pragma once
/// The compile-time PD(-DEM) solver: one bond law, one contact law, one
/// neighbour search and one integrator combined into one type.

#include <pdem/bond/kinematics.hpp>
#include <pdem/bond/micromodulus.hpp>
#include <pdem/concepts.hpp>
#include <pdem/contact/contact_engine.hpp>
#include <pdem/contact/no_contact.hpp>
#include <pdem/contact/wall.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/detail/bond_runs.hpp>
#include <pdem/energy/energy_account.hpp>
#include <pdem/errors.hpp>
#include <pdem/integrate/node_state.hpp>
#include <pdem/integrate/velocity_verlet.hpp>
#include <pdem/observe/observables.hpp>
#include <pdem/parallel/communicator.hpp>
#include <pdem/parallel/halo.hpp>
#include <pdem/scene/scene.hpp>
#include <pdem/search/cell_list.hpp>
#include <pdem/search/families.hpp>
#include <pdem/solver/config.hpp>
#include <pdem/stable_step.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

namespace pdem {

/// Bond-based peridynamics (docs/model.md 2) on a Scene, advanced by explicit
/// time integration, optionally coupled to DEM contact (docs/model.md 3).
///
/// @tparam Law     bond force law (pdem::BondLaw): Pmb, BilinearSoftening
/// @tparam Contact contact law; NoContact compiles the contact stage out
/// @tparam Search  neighbour search (pdem::NeighborSearch) for the families
/// @tparam Integ   time integrator (pdem::Integrator)
///
/// The scalar type (float or double) of every state array is the bond
/// law's `scalar_type`. Every node loop runs under OpenMP and writes only to
/// its own node, so results are bitwise identical for any thread count.
template <BondLaw Law, class Contact = NoContact, NeighborSearch Search = CellListSearch,
          class Integ = VelocityVerlet>
  requires Integrator<Integ, NodeState<typename Law::scalar_type>>
class Solver {
public:
  using scalar_type = typename Law::scalar_type;
  using T = scalar_type;
  using law_type = Law;
  using history_type = typename Law::history_type;
  using state_type = NodeState<T>;
  using contact_type = Contact;

  static_assert(ContactLaw<Contact>, "pdem::Solver: the contact policy must satisfy pdem::ContactLaw "
                                     "(NoContact, or a law such as HertzMindlin<T>)");
  static_assert(detail::contact_scalar_matches<Contact, T>(),
                "pdem::Solver: the contact law's scalar type must be the bond law's (e.g. "
                "Solver<BilinearSoftening<double>, HertzMindlin<double>>)");

  /// One bond law for every body; a default-constructed contact law.
  Solver(const Scene& scene, const Law& law, const SolverConfig& cfg = {}, Search search = {}, Integ integ = {})
      : Solver(scene, std::vector<Law>(scene.bodies().size(), law), Contact{}, cfg, std::move(search),
               std::move(integ)) {}

  /// One bond law per body (`laws[b]` for body id b); a default-constructed
  /// contact law.
  Solver(const Scene& scene, std::vector<Law> laws, const SolverConfig& cfg = {}, Search search = {},
         Integ integ = {})
      : Solver(scene, std::move(laws), Contact{}, cfg, std::move(search), std::move(integ)) {}

  /// One bond law for every body and the contact law `contact` (an object
  /// with its own parameters, concepts.hpp: EnabledContactLaw), which the
  /// solver keeps a copy of.
  Solver(const Scene& scene, const Law& law, const Contact& contact, const SolverConfig& cfg = {},
         Search search = {}, Integ integ = {})
      : Solver(scene, std::vector<Law>(scene.bodies().size(), law), contact, cfg, std::move(search),
               std::move(integ)) {}

  /// One bond law per body (`laws[b]` for body id b) and the contact law
  /// `contact`.
  Solver(const Scene& scene, std::vector<Law> laws, const Contact& contact, const SolverConfig& cfg = {},
         Search search = {}, Integ integ = {})
      : m_cfg(cfg), m_bodies(scene.bodies()), m_laws(std::move(laws)), m_search(std::move(search)),
        m_integ(std::move(integ)), m_h(scene.h()),
        m_horizon(scene.h(), cfg.m_ratio, cfg.partial_volume), m_contact(contact) {
    detail::require(scene.num_nodes() > 0, "Scene.num_nodes()", 0, "the scene is empty: add a body first");
    detail::require(m_laws.size() == m_bodies.size(), "laws.size()", m_laws.size(),
                    "need one bond law per body");
    detail::require(scene.num_nodes() < std::size_t(std::numeric_limits<index_t>::max()), "Scene.num_nodes()",
                    scene.num_nodes(), "too many nodes for 32-bit indices");
    for (std::size_t b = 0; b < m_laws.size(); ++b) {
      const double d = m_horizon.delta();
      detail::require(std::abs(m_laws[b].horizon() - d) <= 1e-9 * d, "bond law horizon",
                      detail::to_text(m_laws[b].horizon()) + " m for body '" + m_bodies[b].name + "'",
                      ("the law was calibrated for another horizon than the solver's m_ratio * h = " +
                       detail::to_text(d) + " m")
                          .c_str());
    }
    detail::require(std::isfinite(cfg.dt) && cfg.dt >= 0.0, "SolverConfig.dt", cfg.dt, "must be >= 0 (0 = automatic)");
    detail::require(std::isfinite(cfg.dt_safety) && cfg.dt_safety > 0.0 && cfg.dt_safety <= 1.0,
                    "SolverConfig.dt_safety", cfg.dt_safety, "must lie in (0, 1]");
    detail::require(std::isfinite(cfg.max_speed) && cfg.max_speed >= 0.0, "SolverConfig.max_speed", cfg.max_speed,
                    "must be >= 0 (0 = automatic)");
    init_state(scene);
    // The radii live in one place: the engine's, or here without contact.
    if constexpr (Contact::enabled)
      m_contact.init(m_state, m_bodies, m_h, m_horizon.interior_bonds(), m_cfg.contact, scene.radius());
    else
      m_radius = scene.radius();
    build_bonds(scene);
    set_time_step(cfg.dt);
    // Optional integrator capability: integrators that need the model (e.g.
    // a stiffness estimate for dynamic relaxation) see the solver once.
    if constexpr (requires { m_integ.prepare(*this); }) m_integ.prepare(*this);
  }

  // ---------------------------------------------------------------- stepping

  /// Advances one time step.
  void step() {
    step_with([] {});
  }

  /// step(), calling `before_forces()` before each force evaluation, once
  /// the displacements are those the forces are evaluated at (after the
  /// drift): a distributed run refreshes its ghosts' displacements there
  /// (pdem::mpi, set_owned_nodes()). An empty callable costs nothing.
  template <class F>
  void step_with(F&& before_forces) {
    const bool refreshed = m_forces_stale;
    if (m_forces_stale) {
      before_forces();
      compute_forces();
    }
    if (m_cfg.energy_account) m_energy.begin_step(*this, refreshed);
    // The integrator turns the free nodes (its rotation hooks, or Velocity
    // Verlet's half kicks), around the drift as the translation.
    if constexpr (Contact::enabled) {
      FreeRotations<T> rot = m_contact.rotations(m_state, m_intact);
      detail::rotate_before_force(m_integ, rot, T(m_dt));
    }
    m_integ.before_force(m_state, T(m_dt));
    if constexpr (Contact::enabled) {
      m_contact.advance_walls(m_time + m_dt, m_dt);
      m_contact.set_history_dt(m_dt);  // only this evaluation advances the tangential history
    }
    before_forces();
    compute_forces();
    if constexpr (Contact::enabled) m_contact.set_history_dt(0.0);
    if (m_cfg.energy_account) m_energy.after_force(std::as_const(*this));
    m_integ.after_force(m_state, T(m_dt));
    if constexpr (Contact::enabled) {
      FreeRotations<T> rot = m_contact.rotations(m_state, m_intact);
      detail::rotate_after_force(m_integ, rot, T(m_dt));
    }
    ++m_step;
    m_time += m_dt;
    watchdog();
  }

  /// Advances `n` steps.
  void run(long long n) {
    for (long long k = 0; k < n; ++k) step();
  }

  /// The bond stage of a distributed run, with the exchange left to the
  /// caller (distribute() does it all, contact included; docs/scaling.md):
  /// this solver holds every node but
  /// evaluates the bond forces only where they are read, for the nodes
  /// with `own[i] != 0` (on the lattice, the whole bond rows that hold
  /// one; the others' results are not read), and the watchdog checks only
  /// those. Their forces, histories and intact counts are then bitwise the
  /// serial run's as long as the displacements of their bond neighbours
  /// are (refreshed in step_with()'s callable): each node sums its own
  /// row in row order. The other nodes' state is left unspecified. Empty
  /// (the default): every node. Refused, with the reason, for contact
  /// laws (use distribute()), the energy account and integrators other
  /// than VelocityVerlet, which need the other ranks' nodes (not yet
  /// distributed).
  void set_owned_nodes(std::span<const std::uint8_t> own) {
    if (!own.empty()) {
      if (own.size() != m_state.size())
        throw InvalidArgument("set_owned_nodes flags", std::to_string(own.size()),
                              "needs one flag per node (" + std::to_string(m_state.size()) + ")");
      if constexpr (Contact::enabled)
        throw InvalidArgument("set_owned_nodes contact law", "enabled",
                              "contact across ranks needs Solver::distribute (it sends the pairs' nodes)");
      refuse_undistributed("set_owned_nodes", true);
    }
    own_nodes(own);
  }

  /// Distributed run over the ranks of `comm` (docs/scaling.md): this rank
  /// steps the nodes with `owner[i] == comm.rank()` (every rank passes the
  /// same `owner`, e.g. parallel::rcb_across_rows(solver, comm.size()).owner)
  /// and the solver exchanges what it needs itself: before each force
  /// evaluation the owners send their nodes' displacements to the ranks
  /// whose bond rows read them, and the contact stage (if any) gathers the
  /// ranks' breaks, new candidates and moved nodes, keeps the serial run's
  /// lists, sends the nodes of the pairs across ranks (u, v, omega) and
  /// sums the wall reactions exactly over the ranks. The owned nodes' state,
  /// the wall forces and num_contacts() are then bitwise the serial run's
  /// on any number of ranks; the other nodes' state here is unspecified.
  /// Every rank still holds the whole scene (memory is not divided yet).
  /// Call it on every rank, before the first step, with the same scene;
  /// every step() is then collective. Refused, naming why: an owner array
  /// of the wrong size or with ranks outside [0, size), a rank that owns
  /// no node, a lattice row split between ranks, ranks whose scenes or
  /// builds differ, the energy account and integrators other than
  /// VelocityVerlet.
  void distribute(std::span<const int> owner, parallel::Communicator& comm) {
    const int me = comm.rank(), P = comm.size();
    const std::size_t n = m_state.size();
    parallel::detail::check_owner(owner, n, P, "distribute");
    std::vector<std::size_t> count(std::size_t(P), 0);
    for (std::size_t i = 0; i < n; ++i) ++count[std::size_t(owner[i])];
    for (int q = 0; q < P; ++q)
      if (count[std::size_t(q)] == 0)
        throw InvalidArgument("distribute ranks", std::to_string(P),
                              "rank " + std::to_string(q) + " owns no node (" + std::to_string(n) +
                                  " nodes): run on fewer ranks or partition again");
    if (m_lattice)
      for (std::size_t r = 0; r < m_runs.num_rows(); ++r)
        for (index_t i = m_runs.row_begin[r] + 1; i < m_runs.row_begin[r + 1]; ++i)
          if (owner[std::size_t(i)] != owner[std::size_t(m_runs.row_begin[r])])
            throw InvalidArgument("distribute owner[" + std::to_string(i) + "]", std::to_string(owner[std::size_t(i)]),
                                  "splits a lattice row between ranks " + std::to_string(owner[std::size_t(i)]) +
                                      " and " + std::to_string(owner[std::size_t(m_runs.row_begin[r])]) +
                                      ": partition with parallel::rcb_across_rows");
    refuse_undistributed("distribute", false);
    check_same_run(owner, comm);
    std::vector<std::uint8_t> own(n);
    for (std::size_t i = 0; i < n; ++i) own[i] = owner[i] == me ? 1 : 0;
    own_nodes(own);
    const parallel::HaloPlan plan = parallel::bond_halo(m_fam, owner, P);
    m_dist.comm = &comm;
    m_dist.owner.assign(owner.begin(), owner.end());
    m_dist.send.assign(std::size_t(P), {});
    m_dist.recv.assign(std::size_t(P), {});
    m_dist.sbuf.assign(std::size_t(P), {});
    m_dist.rbuf.assign(std::size_t(P), {});
    for (int q = 0; q < P; ++q) {
      if (q == me) continue;
      m_dist.send[std::size_t(q)] = plan.send[std::size_t(me)][std::size_t(q)];
      m_dist.recv[std::size_t(q)] = plan.send[std::size_t(q)][std::size_t(me)];
    }
    // The rows that read a ghost wait for the exchange; the others not.
    auto reads_ghost = [&](index_t i) {
      const auto bonds = m_fam.row(std::size_t(i));
      return std::any_of(bonds.begin(), bonds.end(), [&](index_t j) { return owner[std::size_t(j)] != me; });
    };
    for (std::size_t r = 0; r < m_row_active.size(); ++r) {
      if (!m_row_active[r]) continue;
      bool ghost = false;
      for (index_t i = m_runs.row_begin[r]; i < m_runs.row_begin[r + 1] && !ghost; ++i) ghost = reads_ghost(i);
      if (ghost) m_row_active[r] = row_boundary;
    }
    if constexpr (Contact::enabled) {
      const history_type* hist = m_hist.data();
      m_contact.distribute(owner, comm, m_fam, m_intact,
                           [hist](offset_t k) { return !Law::is_broken(hist[std::size_t(k)]); });
    }
  }
  /// Makes this rank's whole state the run's (collective; distributed runs
  /// only, a no-op otherwise): every node's u, v, f, bond histories and
  /// intact count, and the contact state (angular velocities, contact
  /// forces and torques, every pair's and wall entry's tangential history),
  /// each from its owner. Then this rank holds what the serial run holds at
  /// this step, bit for bit: io::save_checkpoint on any rank writes the
  /// serial run's checkpoint (global node order), which resumes on any
  /// number of ranks (load it on every rank, then distribute()) or
  /// serially, bitwise as the uninterrupted run; and outputs read from the
  /// whole state are the serial ones. Cost: one allgather of the state,
  /// about (10 + bonds per node) doubles a node. The run goes on
  /// distributed afterwards. `histories = false` gathers the node fields
  /// alone (u, v, f, intact counts, angular velocities, contact forces and
  /// torques: 19 doubles a node), enough for observers that read no bond
  /// history (energies, damage from the intact counts, displacements); the
  /// other ranks' bond and pair histories here stay stale. `root` >= 0
  /// brings the state to that rank alone (a checkpoint that one rank
  /// writes: io::RunCheckpoint): the others only send theirs, and their
  /// copies of other ranks' nodes stay as stale as a distributed run
  /// keeps them, so a rank needs no room for the whole state twice over.
  void gather_state(bool histories = true, int root = -1) {
    if (!m_dist.comm) return;
    if (root >= m_dist.comm->size())
      throw InvalidArgument("Solver::gather_state root", std::to_string(root),
                            "must be a rank in [0, " + std::to_string(m_dist.comm->size()) + ") or -1 (every rank)");
    static_assert(std::is_arithmetic_v<history_type> && sizeof(history_type) <= 4,
                  "pdem::Solver::gather_state: the bond history must be a number that a double holds exactly");
    const std::size_t n = m_state.size();
    // Fresh buffers, released at the end: a whole state (about 10 + bonds
    // per node doubles) kept between gathers would add half the solver's
    // memory to every rank, and gathers are rare (checkpoints, new cuts;
    // the outputs read Solver::collect).
    std::vector<double> mine, all;
    std::vector<int> counts;
    const int me = m_dist.comm->rank();
    std::size_t size = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (m_dist.owner[i] == me)
        size += 10 + (histories ? std::size_t(m_fam.offsets[i + 1] - m_fam.offsets[i]) : 0);
    mine.clear();
    mine.reserve(size);
    for (std::size_t i = 0; i < n; ++i) {
      if (m_dist.owner[i] != me) continue;
      for (const auto* f : {&m_state.u, &m_state.v, &m_state.f}) {
        mine.push_back(double(f->x[i]));
        mine.push_back(double(f->y[i]));
        mine.push_back(double(f->z[i]));
      }
      mine.push_back(double(m_intact[i]));
      if (histories)
        for (offset_t k = m_fam.offsets[i]; k < m_fam.offsets[i + 1]; ++k) mine.push_back(double(m_hist[std::size_t(k)]));
    }
    // The ranks that receive the state: every one, or `root` alone.
    const bool receives = root < 0 || me == root;
    if (root < 0) m_dist.comm->allgather(mine, all, counts);
    else m_dist.comm->gather(mine, all, counts, root);
    if (receives) {
      std::vector<std::size_t> at(counts.size(), 0);
      for (std::size_t q = 1; q < counts.size(); ++q) at[q] = at[q - 1] + std::size_t(counts[q - 1]);
      for (std::size_t i = 0; i < n; ++i) {
        std::size_t& c = at[std::size_t(m_dist.owner[i])];
        for (auto* f : {&m_state.u, &m_state.v, &m_state.f}) {
          f->x[i] = T(all[c++]);
          f->y[i] = T(all[c++]);
          f->z[i] = T(all[c++]);
        }
        m_intact[i] = index_t(all[c++]);
        if (histories)
          for (offset_t k = m_fam.offsets[i]; k < m_fam.offsets[i + 1]; ++k) m_hist[std::size_t(k)] = history_type(all[c++]);
      }
    }
    if constexpr (Contact::enabled) m_contact.gather_state(histories, root);
    if (!histories || !receives) return;
    m_slots_stale = true;  // the lattice loop's copy of the histories
    std::fill(m_dead_row.begin(), m_dead_row.end(), std::uint8_t(0));
    m_energy.gathered(*this);
  }

  /// Values of the nodes `nodes` on rank `root`, each node's computed on
  /// its owner: how an output that one rank writes (a whole VTU frame, a
  /// section) reads a distributed run without gather_state().
  /// `fill(mine, out)` appends `width` values for each node of `mine` to
  /// `out`, node after node; `mine` is the sublist of `nodes` this rank
  /// owns, in their order (serially: `nodes` itself). Returns, on `root`,
  /// the table of nodes.size() rows of `width` values in the order of
  /// `nodes`; elsewhere an empty vector. Collective in a distributed run
  /// (one integer reduction and one gather of 1 + width doubles a node).
  /// The values travel as doubles, so a float, a double and an integer
  /// below 2^53 arrive as they left: the table is the one the serial run's
  /// fill(nodes, out) writes, bit for bit, whenever each value reads only
  /// what the step keeps current on the owner (its own state, and the
  /// bond ghosts' displacements: damage, stress, positions, velocities;
  /// docs/scaling.md, "Outputs by the owners").
  template <class Fill>
  std::vector<double> collect(std::span<const index_t> nodes, std::size_t width, Fill&& fill, int root = 0) const {
    const int P = m_dist.comm ? m_dist.comm->size() : 1;
    if (root < 0 || root >= P)
      throw InvalidArgument("Solver::collect root", std::to_string(root), "must be a rank in [0, " + std::to_string(P) + ")");
    const std::size_t n = m_state.size();
    for (std::size_t q = 0; q < nodes.size(); ++q)
      if (nodes[q] < 0 || std::size_t(nodes[q]) >= n)
        throw InvalidArgument("Solver::collect nodes[" + std::to_string(q) + "]", std::to_string(nodes[q]),
                              "must be a node in [0, " + std::to_string(n) + ")");
    std::vector<double> out;
    if (!m_dist.comm) {
      out.reserve(nodes.size() * width);
      fill(nodes, out);
      check_collected(out.size(), nodes.size(), width);
      return out;
    }
    parallel::Communicator& comm = *m_dist.comm;
    const int me = comm.rank();
    std::vector<index_t> mine;
    std::vector<std::size_t> at;  // positions in `nodes`
    for (std::size_t q = 0; q < nodes.size(); ++q)
      if (m_dist.owner[std::size_t(nodes[q])] == me) {
        mine.push_back(nodes[q]);
        at.push_back(q);
      }
    std::vector<double> vals;
    vals.reserve(mine.size() * width);
    fill(std::span<const index_t>(mine), vals);
    // A fill that wrote the wrong count stops every rank alike.
    std::int64_t bad[1] = {vals.size() != mine.size() * width ? std::int64_t(vals.size()) + 1 : 0};
    comm.allreduce_sum(bad);
    if (bad[0] != 0)
      throw InvalidArgument("Solver::collect fill", "a wrong number of values",
                            "must append width = " + std::to_string(width) + " values for each node of its list");
    std::vector<double> buf;
    buf.reserve(mine.size() * (width + 1));
    for (std::size_t k = 0; k < mine.size(); ++k) {
      buf.push_back(double(at[k]));
      buf.insert(buf.end(), vals.begin() + std::ptrdiff_t(k * width), vals.begin() + std::ptrdiff_t((k + 1) * width));
    }
    std::vector<double> all;
    std::vector<int> counts;
    comm.gather(buf, all, counts, root);
    if (me != root) return out;
    if (all.size() != nodes.size() * (width + 1))  // each listed node has one owner (distribute checks the owners)
      throw InvalidArgument("Solver::collect rows", std::to_string(all.size() / (width + 1)),
                            "must be one a listed node, " + std::to_string(nodes.size()) + " (the owners are inconsistent)");
    out.assign(nodes.size() * width, 0.0);
    for (std::size_t c = 0; c < all.size(); c += width + 1) {
      const std::size_t q = std::size_t(all[c]);
      std::copy(all.begin() + std::ptrdiff_t(c + 1), all.begin() + std::ptrdiff_t(c + 1 + width),
                out.begin() + std::ptrdiff_t(q * width));
    }
    return out;
  }

  /// Moves a distributed run to a new decomposition, mid-run (collective:
  /// every rank, the same `owner`, rules as for distribute()): the nodes
  /// that change rank take their state with them (u, v, f, bond histories
  /// and intact counts, angular velocity, contact forces, every pair's and
  /// wall entry's tangential history: a gather_state()), and the bond and
  /// contact ghosts are planned anew. The run goes on bitwise as it would
  /// have (the serial run's bits: tests/mpi/distributed_contact_mpi_test).
  /// Cost: one gather of the whole state and a new halo plan, about what
  /// a checkpoint costs. parallel::Balancer decides when.
  void redistribute(std::span<const int> owner) {
    if (!m_dist.comm)
      throw InvalidArgument("redistribute", "a serial run", "call distribute() first; a serial run has no ranks");
    gather_state(true);
    distribute(owner, *m_dist.comm);
  }

  /// The communicator of distribute() (null: a serial run).
  parallel::Communicator* communicator() const noexcept { return m_dist.comm; }
  /// The rank of each node in a distributed run (empty: serial).
  std::span<const int> node_owner() const noexcept { return m_dist.owner; }
  /// The node ranges [rows[r], rows[r + 1]) that a distributed run keeps
  /// on one rank (the lattice rows of the bond loop); empty when each node
  /// may go to any rank.
  std::span<const index_t> node_rows() const noexcept {
    if (!m_lattice) return {};
    return m_runs.row_begin;
  }
  /// Nodes whose displacements this rank receives for its bond rows each evaluation.
  std::size_t bond_ghosts() const noexcept {
    std::size_t g = 0;
    for (const auto& r : m_dist.recv) g += r.size();
    return g;
  }
  /// Nodes whose state this rank receives for its contact pairs (0 without contact).
  std::size_t contact_ghosts() const noexcept {
    if constexpr (Contact::enabled) return m_contact.contact_ghosts();
    else return 0;
  }
  /// The flags of set_owned_nodes() (empty: every node).
  const std::vector<std::uint8_t>& owned_nodes() const noexcept { return m_owned; }

  /// Evaluates the forces of the current configuration into `state().f`
  /// (bond forces, then contact). Called by step(); public for tests.
  void compute_forces() {
    m_forces_stale = false;
    if (m_dist.comm) {
      // The ghosts' displacements travel while the rows that read none
      // are evaluated (in a few chunks, letting the messages advance in
      // between); the rows that read a ghost follow. Each row is its own
      // sum, so the split changes no bit.
      start_bond_ghosts();
      if (m_lattice) {
        const std::size_t nrows = m_runs.num_rows(), chunks = 4;
        for (std::size_t c = 0; c < chunks; ++c) {
          bond_stage(row_interior, c * nrows / chunks, (c + 1) * nrows / chunks);
          m_dist.comm->progress();
        }
      }
      finish_bond_ghosts();
      bond_stage(row_boundary, 0, m_runs.num_rows());
    } else {
      bond_stage(row_any, 0, m_runs.num_rows());
    }
    // Contact stage: compiled out for NoContact.
    // It runs after the bond loop, so intact_bonds() is current.
    if constexpr (Contact::enabled) {
      const history_type* hist = m_hist.data();
      m_contact.compute(m_state, m_fam, m_intact,
                        [hist](offset_t k) { return !Law::is_broken(hist[std::size_t(k)]); });
      // The energy account's powers read the pairs' other nodes' forces,
      // torques and whether they are free.
      if (m_dist.comm && m_cfg.energy_account) m_contact.exchange_ghost_forces(m_state, m_intact);
    }
  }

  // ------------------------------------------------------ time step control

  /// Silling & Askari (2005) stable time step of the bond forces:
  /// min_i sqrt(2 rho_i / sum_j V_j c_ij / |xi_ij|) [s].
  /// With a contact law, the smallest of that, contact_stable_dt() and
  /// rayleigh_dt(); stable_dt_limit() says which governs.
  double stable_dt() const noexcept {
    if constexpr (Contact::enabled) return std::min({m_dt_crit, m_contact.contact_dt(), m_contact.rayleigh_dt()});
    else return m_dt_crit;
  }
  /// Bond limit alone (Silling & Askari 2005) [s].
  double bond_stable_dt() const noexcept { return m_dt_crit; }
  /// Contact limit [s]: 2/omega (sqrt(1 + zeta^2) - zeta) of the stiffest
  /// Hertz-Mindlin mode (normal, or tangential with rolling) of any material
  /// pair or material-wall contact at the overlap ContactConfig::dt_overlap R;
  /// infinity without contact.
  double contact_stable_dt() const noexcept {
    if constexpr (Contact::enabled) return m_contact.contact_dt();
    else return std::numeric_limits<double>::infinity();
  }
  /// Rayleigh time of the node spheres [s] (infinity without contact).
  double rayleigh_dt() const noexcept {
    if constexpr (Contact::enabled) return m_contact.rayleigh_dt();
    else return std::numeric_limits<double>::infinity();
  }
  /// The limit that governs stable_dt().
  DtLimit stable_dt_limit() const noexcept {
    const double b = bond_stable_dt(), c = contact_stable_dt(), r = rayleigh_dt();
    if (b <= c && b <= r) return DtLimit::bond;
    return c <= r ? DtLimit::contact : DtLimit::rayleigh;
  }
  /// Node that limits stable_dt() (local index).
  index_t stable_dt_node() const noexcept { return m_dt_crit_node; }
  /// Time step in use [s].
  double dt() const noexcept { return m_dt; }
  /// True when the integrator is stable for any dt (it declares
  /// `static constexpr bool unconditionally_stable = true`, e.g. dynamic
  /// relaxation, whose fictitious densities follow the stiffness): the
  /// explicit estimate stable_dt() then neither warns nor refuses.
  static constexpr bool integrator_unconditionally_stable = requires { requires Integ::unconditionally_stable; };

  /// Sets the time step [s] (0 = dt_safety * stable_dt()); warns (or throws
  /// with strict_dt) when it exceeds the stable estimate, unless the
  /// integrator is unconditionally stable.
  void set_time_step(double dt) {
    detail::require(std::isfinite(dt) && dt >= 0.0, "dt", dt, "must be finite and >= 0 (0 = automatic)");
    const double dt_stable = stable_dt();
    if (dt == 0.0) dt = m_cfg.dt_safety * dt_stable;
    if (!integrator_unconditionally_stable && dt > dt_stable) {
      std::ostringstream os;
      os << "pdem: dt = " << dt << " s is above the stable estimate " << dt_stable << " s (ratio "
         << dt / dt_stable << ", " << to_string(stable_dt_limit()) << " limit";
      if (stable_dt_limit() == DtLimit::bond) os << " of node " << m_state.gid[std::size_t(m_dt_crit_node)];
      os << "); explicit integration will probably diverge";
      if (m_cfg.strict_dt) throw InvalidArgument("dt", detail::to_text(dt), os.str());
      if (!m_cfg.quiet) std::clog << os.str() << "\n";
    }
    m_dt = dt;
    m_max_speed = m_cfg.max_speed > 0.0 ? m_cfg.max_speed : 0.5 * m_h / m_dt;
  }

  // ------------------------------------------------- boundary conditions

  /// Nodes whose reference position (and body id) satisfy `pred(X)` or
  /// `pred(X, body)`.
  template <class Pred>
  NodeSet select(Pred&& pred) const {
    NodeSet s;
    for (std::size_t i = 0; i < m_state.size(); ++i) {
      const Vec3d X = m_state.X.get(i);
      bool in;
      if constexpr (std::is_invocable_r_v<bool, Pred, const Vec3d&, int>) in = pred(X, m_state.body[i]);
      else in = pred(X);
      if (in) s.nodes.push_back(index_t(i));
    }
    return s;
  }
  /// All nodes of one body.
  NodeSet body_nodes(int body) const {
    return select([body](const Vec3d&, int b) { return b == body; });
  }

  /// Prescribes the velocity [m/s] of the dofs `mask` of every node in `set`
  /// (the displacement then follows v t).
  void prescribe_velocity(const NodeSet& set, const Vec3d& v, std::uint8_t mask = dof_all) {
    detail::require(!set.empty(), "prescribe_velocity(set)", 0, "the node set is empty");
    detail::require(v.allFinite(), "prescribed velocity", v.norm(), "must be finite");
    for (index_t i : set.nodes) {
      m_state.fix[i] |= mask;
      for (int c = 0; c < 3; ++c)
        if (mask & (1u << c)) {
          m_state.v_fix[c][i] = T(v[c]);
          m_state.v[c][i] = T(v[c]);
        }
    }
  }
  /// Prescribes the displacement [m] of the dofs `mask` of every node in
  /// `set`: the nodes are moved there now and held (zero velocity).
  void prescribe_displacement(const NodeSet& set, const Vec3d& u, std::uint8_t mask = dof_all) {
    detail::require(u.allFinite(), "prescribed displacement", u.norm(), "must be finite");
    prescribe_velocity(set, Vec3d::Zero(), mask);
    for (index_t i : set.nodes)
      for (int c = 0; c < 3; ++c)
        if (mask & (1u << c)) m_state.u[c][i] = T(u[c]);
    m_forces_stale = true;
  }
  /// Releases every prescribed dof of `set`.
  void release(const NodeSet& set) {
    for (index_t i : set.nodes) m_state.fix[i] = 0;
  }

  /// Sets the velocity of every node to `v(X)` [m/s] (initial conditions).
  template <class F>
  void set_velocity(F&& v) {
    for (std::size_t i = 0; i < m_state.size(); ++i) m_state.v.set(i, v(m_state.X.get(i)));
  }
  /// Sets the displacement of every node to `u(X)` [m].
  template <class F>
  void set_displacement(F&& u) {
    for (std::size_t i = 0; i < m_state.size(); ++i) m_state.u.set(i, u(m_state.X.get(i)));
    m_forces_stale = true;
  }

  /// Sum of the forces [N] on the nodes of `set` (bond + contact): with the
  /// set's dofs prescribed, minus this is the reaction the support provides.
  Vec3d total_force(const NodeSet& set) const {
    Vec3d r = Vec3d::Zero();
    for (index_t i : set.nodes) r += m_state.f.get(std::size_t(i));
    return r;
  }

  // ----------------------------------------------------------- observables

  /// Local damage phi_i = 1 - sum_j mu_ij V_j / sum_j V_j (docs/model.md 2.3).
  std::vector<T> damage() const { return damage_of(nullptr, m_state.size()); }
  /// The same of the listed nodes, in their order (e.g. a rank's own nodes).
  std::vector<T> damage(std::span<const index_t> nodes) const { return damage_of(nodes.data(), nodes.size()); }

  /// Node stress approximation sigma_i = 1/2 sum_j f_ij (x) xi_ij V_j [Pa]
  /// (docs/model.md 2.3), as 6 components xx, yy, zz, xy, yz, xz.
  std::array<std::vector<T>, 6> stress() const { return stress_of(nullptr, m_state.size()); }
  /// The same of the listed nodes, in their order.
  std::array<std::vector<T>, 6> stress(std::span<const index_t> nodes) const {
    return stress_of(nodes.data(), nodes.size());
  }

  /// Global diagnostics: energies and bond counts of the current state.
  /// The energies are exact sums over the nodes (parallel::ExactSum), the
  /// same bits for any thread count; in a distributed run each rank sums
  /// its own nodes and the ranks' sums are merged, so every rank gets the
  /// serial run's values without a gather_state() (collective).
  Diagnostics diagnostics() const {
    Diagnostics d;
    d.step = m_step;
    d.time = m_time;
    auto e = detail::exact_sums_in<2>(
        m_state.size(), observe::detail::own_spans(*this), [&](std::size_t i, std::array<double, 2>& acc) {
          const double vx = m_state.v.x[i], vy = m_state.v.y[i], vz = m_state.v.z[i];
          acc[0] = 0.5 * double(m_state.mass[i]) * (vx * vx + vy * vy + vz * vz);
          if constexpr (Contact::enabled) acc[1] = m_contact.rotational_energy_of(m_state, i);
        });
    const auto kr = detail::reduce_exact(e, m_dist.comm);
    d.kinetic = kr[0];
    d.rotational = kr[1];
    d.elastic = elastic_energy();
    d.bonds = (long long)m_fam.num_bonds();
    d.broken_bonds = observe::broken_bonds(*this);
    return d;
  }

  /// Recoverable bond energy W = 1/2 sum_i sum_j w(s) |xi| V_i V_j [J].
  double elastic_energy() const {
    return bond_sums<1>([&](std::size_t i, std::size_t k, double s, std::array<double, 1>& g) {
      g[0] = double(m_laws[std::size_t(m_state.body[i])].energy(T(s), m_hist[k]));
    })[0];
  }

  /// K sums 1/2 sum_i V_i sum_j g_c(i, k, s_ij) |xi_ij| w_ij [J] of per-bond
  /// densities [J/m^7] of node i, bond index k and stretch s, which
  /// g(i, k, s, std::array<double, K>& out) writes (w_ij: the bond weight in
  /// use, V_j with its corrections); each node's sum in double, then
  /// exactly over the nodes (parallel::ExactSum): independent of the thread
  /// count and, in a distributed run, of the ranks (each sums its own
  /// nodes; collective).
  template <int K, class G>
  std::array<double, K> bond_sums(G&& g) const {
    std::array<parallel::ExactSum, K> e{};
    // Each node's sum in double, straight into the exact sums (no array
    // of every node's terms): in a distributed run over this rank's nodes
    // (NodeState::spans) alone.
    auto body = [&](auto pv, auto sc) {
      auto& gi = g;  // (Clang 14 cannot name g itself inside the parallel region of a generic lambda)
      e = detail::exact_sums_in<K>(m_state.size(), m_state.spans, [&](std::size_t i, std::array<double, K>& acc) {
        for_each_bond<decltype(pv)::value, decltype(sc)::value>(
            i, [&](std::size_t k, index_t, const T*, const T*, T l0, T, T s, T w) {
              std::array<double, K> b{};
              gi(i, k, double(s), b);
              for (int c = 0; c < K; ++c) acc[std::size_t(c)] += b[std::size_t(c)] * double(l0) * double(w);
            });
        for (int c = 0; c < K; ++c) acc[std::size_t(c)] = 0.5 * acc[std::size_t(c)] * double(m_state.volume[i]);
      }, detail::omp_min_bond_nodes);
    };
    dispatch(body);
    return detail::reduce_exact(e, m_dist.comm);
  }

  /// Energy account of the run since its first step (or the last
  /// reset_energy_account()): work in, stored, dissipated, residual
  /// (pdem::EnergyAccount). Needs SolverConfig::energy_account (on by default).
  EnergyAccount energy_account() const { return m_energy.report(*this); }
  /// Starts a new account at the next step.
  void reset_energy_account() { m_energy.reset(); }

  /// Observer hook: rows of the contacts of the last evaluation
  /// (ContactEngine::visit_contact_row); 0 without contact.
  std::size_t num_contact_rows() const noexcept {
    if constexpr (Contact::enabled) return m_contact.num_contact_rows();
    else return 0;
  }
  /// Observer hook: the key of `row` for fixed-order sums (ContactEngine::contact_row_key).
  std::size_t contact_row_key(std::size_t row) const noexcept {
    if constexpr (Contact::enabled) return m_contact.contact_row_key(row, m_state.size());
    else return row;
  }
  /// Observer hook: visits the touching contacts of `row` (ContactEngine::visit_contact_row).
  template <class V>
  void visit_contact_row(std::size_t row, V&& v) const {
    if constexpr (Contact::enabled) m_contact.visit_contact_row(m_state, row, v);
  }

  // ------------------------------------------------ walls and contact
  // Available with an enabled contact law (Solver<Law, HertzMindlin<T>>).
  // Member templates, so that they are instantiated only when called: an
  // explicit instantiation of a NoContact solver compiles, and calling one
  // without contact stops at a readable static_assert.

  /// Contact radius of each node [m]: h/2 for lattice nodes, a DEM
  /// sphere's own (Scene::add_sphere).
  const std::vector<double>& radius() const noexcept {
    if constexpr (Contact::enabled)
      return m_contact.radius();
    else
      return m_radius;
  }

  /// The contact law the solver evaluates (a copy of the one it was given).
  template <class C = Contact>
  const C& contact_law() const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::contact_law: the solver has no contact law");
    return m_contact.law();
  }

  /// Adds a rigid wall (docs/model.md 3); throws pdem::InvalidArgument naming a
  /// bad field (zero normal: "Wall.normal"). @return the wall id (0, 1, ...)
  template <class C = Contact>
  int add_wall(const Wall& w) {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::add_wall: walls need a contact law, e.g. "
                                    "Solver<BilinearSoftening<double>, HertzMindlin<double>>");
    if constexpr (Contact::enabled) {
      const int id = m_contact.add_wall(w, m_time);
      m_forces_stale = true;
      return id;
    } else return -1;
  }
  /// Total force exerted by the nodes on wall `id` in the last force evaluation [N].
  template <class C = Contact>
  Vec3d wall_force(int id) const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::wall_force: walls need a contact law");
    if constexpr (Contact::enabled) return m_contact.wall_force(id);
    else return Vec3d::Zero();
  }
  /// Current position of wall `id`'s reference point [m].
  template <class C = Contact>
  Vec3d wall_position(int id) const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::wall_position: walls need a contact law");
    if constexpr (Contact::enabled) return m_contact.wall_position(id);
    else return Vec3d::Zero();
  }
  /// Displacement of wall `id` along its normal since t = 0 [m].
  template <class C = Contact>
  double wall_displacement(int id) const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::wall_displacement: walls need a contact law");
    if constexpr (Contact::enabled) return m_contact.wall_displacement(id);
    else return 0.0;
  }
  /// Prescribes the velocity of wall `id` from now on [m/s] (a wall with a
  /// `motion` history keeps following it).
  template <class C = Contact>
  void set_wall_velocity(int id, const Vec3d& v) {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::set_wall_velocity: walls need a contact law");
    if constexpr (Contact::enabled) m_contact.set_wall_velocity(id, v);
  }
  /// The wall as added (normal normalised, current velocity).
  template <class C = Contact>
  const Wall& wall(int id) const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::wall: walls need a contact law");
    if constexpr (Contact::enabled) return m_contact.wall(id);
    else { static const Wall none; return none; }
  }
  /// Number of walls.
  template <class C = Contact>
  std::size_t num_walls() const noexcept {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::num_walls: walls need a contact law");
    if constexpr (Contact::enabled) return m_contact.num_walls();
    else return 0;
  }
  /// Active contacts (node-node and node-wall) in the last force evaluation.
  template <class C = Contact>
  std::size_t num_contacts() const noexcept {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::num_contacts: needs a contact law");
    if constexpr (Contact::enabled) return m_contact.num_contacts();
    else return 0;
  }
  /// Per node |sum of its contact forces| (node-node and wall) [N].
  template <class C = Contact>
  std::vector<T> contact_force_magnitude() const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::contact_force_magnitude: needs a contact law");
    if constexpr (Contact::enabled) return m_contact.contact_force_magnitude();
    else return {};
  }
  /// Per node sum of its contact forces (node-node and wall) in the last
  /// force evaluation [N] (already included in state().f).
  template <class C = Contact>
  const Field3<T>& contact_force() const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::contact_force: needs a contact law");
    if constexpr (Contact::enabled) return m_contact.contact_force();
    else { static const Field3<T> none; return none; }
  }
  /// Per node contact torque about its centre [N m].
  template <class C = Contact>
  const Field3<T>& contact_torque() const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::contact_torque: needs a contact law");
    if constexpr (Contact::enabled) return m_contact.contact_torque();
    else { static const Field3<T> none; return none; }
  }
  /// Per node angular velocity [rad/s]; 0 for nodes with an intact bond.
  template <class C = Contact>
  const Field3<T>& angular_velocity() const {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::angular_velocity: needs a contact law");
    if constexpr (Contact::enabled) return m_contact.angular_velocity();
    else { static const Field3<T> none; return none; }
  }
  /// Mutable angular velocity (initial conditions; only free nodes keep it).
  template <class C = Contact>
  Field3<T>& angular_velocity() {
    static_assert(detail::contact_enabled<C, Contact>(), "pdem::Solver::angular_velocity: needs a contact law");
    if constexpr (Contact::enabled) return m_contact.angular_velocity();
    else { static Field3<T> none; return none; }
  }
  /// How the contact pair kernel loads its inputs: "gather", "scalar", or
  /// "none" (no contact law, or not chosen yet). Timed on the first
  /// evaluation with enough contacts, or forced by PDEM_CONTACT_LOADS
  /// (docs/performance.md).
  const char* contact_loads() const noexcept {
    if constexpr (Contact::enabled) return m_contact.loads();
    else return "none";
  }
  /// How the last contact evaluation walked its pair list: "blocks" (whole
  /// blocks of consecutive pairs, touching or not: granular packings),
  /// "rows" (the touching pairs queued row by row), or "none". Blocks may
  /// run where 1 in 8 listed pairs touch, and are kept in each eighth of
  /// the touching share where a timed trial finds them faster;
  /// PDEM_CONTACT_PAIRS forces one (docs/performance.md).
  /// The same bits either way.
  const char* contact_pair_walk() const noexcept {
    if constexpr (Contact::enabled) return m_contact.pair_walk();
    else return "none";
  }
  /// Detection statistics: candidate nodes, listed pairs, rebuilds so far.
  std::size_t num_contact_candidates() const noexcept {
    if constexpr (Contact::enabled) return m_contact.num_candidates();
    else return 0;
  }
  std::size_t num_listed_pairs() const noexcept {
    if constexpr (Contact::enabled) return m_contact.num_listed_pairs();
    else return 0;
  }
  /// The listed node-node pairs (i, j), i < j, ascending: their first
  /// and second nodes. Distributed: the serial run's pairs with a node of
  /// this rank's (every pair after gather_state()). Empty without contact.
  std::pair<std::span<const index_t>, std::span<const index_t>> listed_pairs() const noexcept {
    if constexpr (Contact::enabled) return {m_contact.listed_first(), m_contact.listed_second()};
    else return {};
  }
  long long contact_rebuilds() const noexcept {
    if constexpr (Contact::enabled) return m_contact.rebuilds();
    else return 0;
  }
  /// Why the contact lists were rebuilt (this process), by cause.
  RebuildCauses contact_rebuild_causes() const noexcept {
    if constexpr (Contact::enabled) return m_contact.rebuild_causes();
    else return {};
  }
  /// Rebuilds the contact lists at the next force evaluation (history kept).
  void rebuild_contacts() noexcept {
    if constexpr (Contact::enabled) m_contact.request_rebuild();
  }

  /// Checkpoint hook (pdem::io::save_checkpoint): the contact state, i.e.
  /// angular velocities, last contact forces and torques, walls and the
  /// tangential history of every contact; then the integrator's own state
  /// when it has one (Integ::save, e.g. AdaptiveDynamicRelaxation); then
  /// the energy account.
  template <class O>
  void save_extra(O& out) const {
    if constexpr (Contact::enabled) m_contact.save(out);
    if constexpr (requires { m_integ.save(out); }) m_integ.save(out);
    m_energy.save(out);
  }
  /// Checkpoint hook (pdem::io::load_checkpoint), after the bond history has
  /// been restored: the intact-bond counts follow from it, then the contact
  /// state is read and the lists rebuilt, then the integrator's state, so
  /// the run resumes bitwise.
  template <class I>
  void load_extra(I& in) {
    std::fill(m_dead_row.begin(), m_dead_row.end(), std::uint8_t(0));
    if constexpr (Contact::enabled) {
      for (std::size_t i = 0; i < m_state.size(); ++i) {
        index_t ni = 0;
        for (offset_t k = m_fam.offsets[i]; k < m_fam.offsets[i + 1]; ++k)
          ni += Law::is_broken(m_hist[std::size_t(k)]) ? 0 : 1;
        m_intact[i] = ni;
      }
      m_contact.load(in, m_state, m_fam, m_intact);
    }
    if constexpr (requires { m_integ.load(in); }) m_integ.load(in);
    m_energy.load(in);
  }

  // --------------------------------------------------------------- access

  const state_type& state() const noexcept { return m_state; }
  /// Mutable state (initial conditions, tests): forces are re-evaluated
  /// before the next step. Changing X does not rebuild the families.
  state_type& state() noexcept {
    m_forces_stale = true;
    return m_state;
  }
  const Families& families() const noexcept { return m_fam; }
  const std::vector<history_type>& bond_history() const noexcept { return m_hist; }
  std::vector<history_type>& bond_history() noexcept {
    std::fill(m_dead_row.begin(), m_dead_row.end(), std::uint8_t(0));  // a caller may revive bonds
    m_slots_stale = true;
    return m_hist;
  }
  /// Intact bonds of each node after the last force evaluation.
  const std::vector<index_t>& intact_bonds() const noexcept { return m_intact; }
  const std::vector<Body>& bodies() const noexcept { return m_bodies; }
  const std::vector<Law>& laws() const noexcept { return m_laws; }
  const SolverConfig& config() const noexcept { return m_cfg; }
  const Integ& integrator() const noexcept { return m_integ; }
  Integ& integrator() noexcept { return m_integ; }
  const Horizon& horizon() const noexcept { return m_horizon; }
  double h() const noexcept { return m_h; }
  std::size_t num_nodes() const noexcept { return m_state.size(); }
  std::size_t num_bonds() const noexcept { return m_fam.num_bonds(); }
  long long step_count() const noexcept { return m_step; }
  double time() const noexcept { return m_time; }
  /// Declares the forces in `state().f` to belong to the current state
  /// (checkpoint restart: the saved forces are reused, not re-evaluated,
  /// so a resumed run is bitwise identical to an uninterrupted one).
  void mark_forces_current() noexcept { m_forces_stale = false; }
  /// Restores the clock (checkpoint restart).
  void set_clock(long long step, double time) {
    m_step = step;
    m_time = time;
  }
  /// Reference weight of bond `k` (an index into families().neighbors) of
  /// node `i`: V_j times the partial-volume weight beta(|xi|) and the
  /// surface-correction factor in use [m^3]. The bond's force on i is
  /// V_i f(s) M times this; integrators use it for stiffness estimates.
  double reference_bond_weight(std::size_t i, std::size_t k) const {
    const index_t j = m_fam.neighbors[k];
    return double(m_state.volume[std::size_t(j)]) * m_horizon.weight(ref_length(i, j)) *
           surface_factor(i, std::size_t(j));
  }
  /// Bytes of bond storage per directed bond (neighbour index + history +
  /// packed lattice offset, plus the row offsets and the stencil table
  /// amortised).
  double bond_bytes_per_bond() const noexcept {
    const double nb = double(std::max<std::size_t>(1, m_fam.num_bonds()));
    return double(sizeof(index_t) + sizeof(history_type)) +
           double(sizeof(stencil_t) * m_sid.size() + sizeof(history_type) * m_khist.size() + m_runs.bytes()) / nb +
           double(sizeof(offset_t) * m_fam.offsets.size() + sizeof(T) * 5 * m_stencil.l0.size()) /
               nb;
  }
  /// Which bond loop runs: "runs" (every body on the lattice: the loop over
  /// bond runs, detail/bond_runs.hpp) or "general" (a point set off the
  /// lattice: a loop over the CSR rows that reads X_j).
  const char* bond_loop() const noexcept { return m_lattice ? "runs" : "general"; }
  /// Whether the loop over bond runs walks each run in whole blocks of 16
  /// lanes, the lanes past a run's end adding nothing (true), or exactly,
  /// with the compiler's remainder loops (false): the same bits either way,
  /// at different speeds (docs/performance.md, "Runs in whole blocks").
  /// Blocks are for laws with a trial (BondLawWithTrial: the bilinear
  /// law), under the build's PDEM_BOND_BLOCKS by default, or as
  /// PDEM_BOND_LOOP=blocks|exact in the environment says when the solver
  /// is built.
  bool bond_blocks() const noexcept { return BondLawWithTrial<Law> && m_bond_blocks; }

private:
  // ----------------------------------------------------------- set-up

  void init_state(const Scene& scene) {
    const std::size_t n = scene.num_nodes();
    m_state.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int b = scene.body_of()[i];
      const double V = scene.volume()[i];
      m_state.X.set(i, scene.position(i));
      m_state.volume[i] = T(V);
      m_state.mass[i] = T(V * m_bodies[std::size_t(b)].material.rho);
      m_state.inv_mass[i] = T(1.0 / (V * m_bodies[std::size_t(b)].material.rho));
      m_state.body[i] = b;
      m_state.gid[i] = gid_t(i);
    }
    detail::require(m_cfg.gravity.allFinite(), "SolverConfig.gravity", m_cfg.gravity.norm(), "must be finite");
    for (int c = 0; c < 3; ++c) m_state.gravity[c] = T(m_cfg.gravity[c]);
    m_intact.assign(n, 0);
    m_dead_row.assign(n, 0);
  }

  void build_bonds(const Scene& scene) {
    const PointSet pts{scene.x(), scene.y(), scene.z(), scene.body_of()};
    m_fam = m_search.build(pts, m_horizon.delta());
    m_hist.assign(m_fam.num_bonds(), Law::intact_history());
    build_stencil(scene);
    const std::size_t n = m_state.size();
    // Family volumes (surface correction, docs/model.md 4a) over the initial family.
    m_family_volume.assign(n, T(0));
    for (std::size_t i = 0; i < n; ++i) {
      double vh = 0.0;
      for (index_t j : m_fam.row(i)) vh += double(m_state.volume[std::size_t(j)]) * m_horizon.weight(ref_length(i, j));
      m_family_volume[i] = T(vh);
    }
    double vb = 0.0;
    m_horizon.for_each_interior_bond([&](double, double, double, double beta) { vb += beta; });
    m_bulk_volume = T(vb * scene.node_volume());
    apply_precracks(scene);
    // Stable time step (Silling & Askari 2005, stable_step.hpp), with the
    // bond weights in use.
    const auto [dt_crit, dt_node] = detail::bond_stable_dt(
        n,
        [&](std::size_t i) {
          double k = 0.0;
          const double c = double(m_laws[std::size_t(m_state.body[i])].max_stiffness());
          for (index_t j : m_fam.row(i)) {
            const double l = ref_length(i, j);
            k += double(m_state.volume[std::size_t(j)]) * c * m_horizon.weight(l) * surface_factor(i, std::size_t(j)) / l;
          }
          return k;
        },
        [&](std::size_t i) { return m_bodies[std::size_t(m_state.body[i])].material.rho; });
    m_dt_crit = dt_crit;
    m_dt_crit_node = dt_node;
    compute_forces();
  }

  // Every body lies on a cubic lattice of spacing h (docs/model.md 1), so each
  // reference bond is xi = h n with n an integer offset inside the horizon
  // ball (122 of them for m_ratio = 3). Each bond keeps the id of its offset
  // (16 bits), and the bond loops read xi, |xi| and 1/|xi| from the offsets'
  // table (a few hundred entries, in L1) instead of gathering X_j and taking
  // a second square root and division per bond. The table is exact (h n and
  // h |n| rounded once to T), which also removes the ULP(|X|)/h stretch
  // noise that differencing absolute positions costs in float; and as
  // loaded values they are never contracted into a multiply-add, so the bond
  // loop and for_each_bond form the same d = xi + (u_j - u_i). A point set
  // off the lattice, or a horizon of 16 h or more, keeps the general loop.
  void build_stencil(const Scene& scene) {
    m_lattice = false;
    m_sid.clear();
    m_stencil = {};
    m_runs = {};
    const double h = m_h, r = m_horizon.delta() * (1.0 + 1e-6) / h;
    const int K = int(std::floor(r));
    if (K > stencil_kmax) return;
    const std::size_t n = m_state.size();
    std::vector<std::uint16_t> code(m_fam.num_bonds());
    bool ok = true;
#pragma omp parallel for if (n > detail::omp_min_bond_nodes) schedule(static) reduction(&& : ok)
    for (std::size_t i = 0; i < n; ++i) {
      for (offset_t k = m_fam.offsets[i]; k < m_fam.offsets[i + 1]; ++k) {
        const std::size_t j = std::size_t(m_fam.neighbors[std::size_t(k)]);
        const double q[3] = {(scene.x()[j] - scene.x()[i]) / h, (scene.y()[j] - scene.y()[i]) / h,
                             (scene.z()[j] - scene.z()[i]) / h};
        unsigned c = 0;
        for (int a = 0; a < 3; ++a) {
          const long o = std::lround(q[a]);
          if (std::abs(q[a] - double(o)) > 1e-6 || std::abs(o) > K) ok = false;
          c |= unsigned(o + stencil_bias) << (5 * a);
        }
        if (!ok) break;
        code[std::size_t(k)] = std::uint16_t(c);
      }
    }
    if (!ok) return;
    // Dense ids for the offsets that occur, in ascending code order.
    std::vector<std::uint16_t> id(std::size_t(1) << 15, std::uint16_t(0xffff));
    for (const std::uint16_t c : code) id[c] = 0;
    for (std::size_t c = 0; c < id.size(); ++c) {
      if (id[c] != 0) continue;
      id[c] = std::uint16_t(m_stencil.ex.size());
      const int a = int(c & 31u) - stencil_bias, b = int((c >> 5) & 31u) - stencil_bias, e = int(c >> 10) - stencil_bias;
      const T hh = T(h);
      m_stencil.ex.push_back(T(a) * hh);
      m_stencil.ey.push_back(T(b) * hh);
      m_stencil.ez.push_back(T(e) * hh);
      const double l0 = h * std::sqrt(double(a * a + b * b + e * e));
      m_stencil.l0.push_back(T(l0));
      m_stencil.il0.push_back(T(1.0 / l0));
    }
    m_sid.resize(code.size());
    for (std::size_t k = 0; k < code.size(); ++k) m_sid[k] = id[code[k]];
    m_lattice = true;
    m_runs = detail::build_bond_runs(m_fam, m_sid.data());
    if (m_runs.num_rows() == 0 && n > 0) {  // families too large for the run table: the general loop
      m_lattice = false;
      m_sid.clear();
      m_stencil = {};
    }
    m_slots_stale = true;
  }

  double ref_length(std::size_t i, index_t j) const {
    const double dx = double(m_state.X.x[std::size_t(j)]) - double(m_state.X.x[i]);
    const double dy = double(m_state.X.y[std::size_t(j)]) - double(m_state.X.y[i]);
    const double dz = double(m_state.X.z[std::size_t(j)]) - double(m_state.X.z[i]);
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  }

  double surface_factor(std::size_t i, std::size_t j) const {
    if (!m_cfg.surface_correction) return 1.0;
    return 2.0 * double(m_bulk_volume) / (double(m_family_volume[i]) + double(m_family_volume[j]));
  }

  // Every bond whose reference segment crosses a pre-crack polygon is
  // broken, both directions at once so the pair stays consistent.
  void apply_precracks(const Scene& scene) {
    const double d = m_horizon.delta();
    for (const Polygon& p : scene.precracks()) {
      const Vec3d lo = p.box().first - Vec3d::Constant(d), hi = p.box().second + Vec3d::Constant(d);
      for (std::size_t i = 0; i < m_state.size(); ++i) {
        const Vec3d Xi = scene.position(i);
        if (!Aabb{lo, hi}.contains(Xi)) continue;
        for (offset_t k = m_fam.offsets[i]; k < m_fam.offsets[i + 1]; ++k) {
          const index_t j = m_fam.neighbors[std::size_t(k)];
          if (std::size_t(j) < i) continue;
          if (!p.crosses(Xi, scene.position(std::size_t(j)))) continue;
          m_hist[std::size_t(k)] = Law::broken_history();
          const auto row = m_fam.row(std::size_t(j));
          const auto it = std::lower_bound(row.begin(), row.end(), index_t(i));
          m_hist[std::size_t(m_fam.offsets[std::size_t(j)] + (it - row.begin()))] = Law::broken_history();
        }
      }
    }
  }

  // ----------------------------------------------------------- bond loop

  template <class F>
  void dispatch(F&& f) const {
    using tt = std::true_type;
    using ff = std::false_type;
    if (m_cfg.partial_volume) {
      if (m_cfg.surface_correction) f(tt{}, tt{}); else f(tt{}, ff{});
    } else {
      if (m_cfg.surface_correction) f(ff{}, tt{}); else f(ff{}, ff{});
    }
  }

  // Bond weight V_j beta(|xi|) (2 V_bulk / (V_H,i + V_H,j)).
  template <bool PV, bool SC>
  T bond_weight(std::size_t i, index_t j, T l0) const {
    return bond_weight<PV, SC>(m_state.volume[std::size_t(j)], m_family_volume[i], m_family_volume[std::size_t(j)], l0);
  }
  // The same from V_j, the family volumes V_H,i and V_H,j and |xi|.
  template <bool PV, bool SC>
  T bond_weight(T vj, T fvi, T fvj, T l0) const {
    T w = vj;
    if constexpr (PV) {
      const T d = T(m_horizon.delta()), hh = T(m_h);
      w *= std::clamp((d + T(0.5) * hh - l0) / hh, T(0), T(1));
    }
    if constexpr (SC) w *= T(2) * m_bulk_volume / (fvi + fvj);
    return w;
  }

  // Calls f(k, j, xi, eta+xi, |xi|, |eta+xi|, stretch, weight) for each
  // bond of i, with the bond loop's own kinematics (bond/kinematics.hpp):
  // the stretch an observable sees is the one the force was computed from.
  template <bool PV, bool SC, class F>
  void for_each_bond(std::size_t i, F&& f) const {
    const T Xi = m_state.X.x[i], Yi = m_state.X.y[i], Zi = m_state.X.z[i];
    const T ui = m_state.u.x[i], vi = m_state.u.y[i], wi = m_state.u.z[i];
    for (offset_t kk = m_fam.offsets[i]; kk < m_fam.offsets[i + 1]; ++kk) {
      const std::size_t k = std::size_t(kk);
      const index_t j = m_fam.neighbors[k];
      const std::size_t js = std::size_t(j);
      T e[3], l0, il0 = T(0);
      if (m_lattice) {  // the same xi as the bond loop (build_stencil)
        const std::size_t o = m_sid[k];
        e[0] = m_stencil.ex[o];
        e[1] = m_stencil.ey[o];
        e[2] = m_stencil.ez[o];
        l0 = m_stencil.l0[o];
        il0 = m_stencil.il0[o];
      } else {
        e[0] = m_state.X.x[js] - Xi;
        e[1] = m_state.X.y[js] - Yi;
        e[2] = m_state.X.z[js] - Zi;
        l0 = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
      }
      T d[3];
      const T l = detail::deformed_bond(e[0], e[1], e[2], ui, vi, wi, m_state.u.x[js], m_state.u.y[js],
                                        m_state.u.z[js], d[0], d[1], d[2]);
      const T s = m_lattice ? detail::lattice_stretch(l, il0) : detail::stretch(l, l0);
      f(k, j, e, d, l0, l, s, bond_weight<PV, SC>(i, j, l0));
    }
  }

  // The hot loop: force on node i = V_i sum_j f(s_ij) M_ij V_j (paper eq. 1).
  template <bool PV, bool SC>
  void bond_forces(std::uint8_t pass, std::size_t r0, std::size_t r1) {
    if (m_lattice) bond_forces_lattice<PV, SC>(pass, r0, r1);
    else bond_forces_general<PV, SC>();
  }
  // The bond loop over the lattice rows [r0, r1) of `pass` (row_any: every
  // row that is read; the other passes: m_row_active's kinds), or over
  // every node off the lattice.
  void bond_stage(std::uint8_t pass, std::size_t r0, std::size_t r1) {
    if (m_cfg.partial_volume) {
      if (m_cfg.surface_correction) bond_forces<true, true>(pass, r0, r1);
      else bond_forces<true, false>(pass, r0, r1);
    } else {
      if (m_cfg.surface_correction) bond_forces<false, true>(pass, r0, r1);
      else bond_forces<false, false>(pass, r0, r1);
    }
  }

  // Lattice bond loop over bond runs (detail/bond_runs.hpp): one row of the
  // lattice at a time, one run (a lattice offset n from a range of the row's
  // nodes to a range of consecutive neighbours) at a time, one node per
  // vector lane. Every load is contiguous: u_i and u_j are the same arrays
  // at a fixed distance D, xi = h n and 1/|xi| are constants of the run,
  // and the history is read from slots laid out run by run. No index is
  // read per bond, so the loop vectorises the same way under every target
  // and tuning (no gathers to price). Each node sums its bonds in the order
  // of its CSR row, sequentially in its own lane, so the force does not
  // depend on the thread count or the vector width. A run whose history
  // changed writes it back to the CSR history (bond_history()) at once.
  // Vector square roots need -fno-math-errno with GCC and Clang (pdem never
  // reads errno). docs/performance.md has the figures.
  template <bool PV, bool SC>
  void bond_forces_lattice(std::uint8_t pass, std::size_t r0, std::size_t r1) {
    if (m_slots_stale) gather_slot_history();
    const detail::BondRuns& R = m_runs;
    const index_t* __restrict rbeg = R.row_begin.data();
    const std::uint32_t* __restrict rrun = R.row_run.data();
    const detail::BondRuns::Run* __restrict runs = R.runs.data();
    const offset_t* __restrict rslot = R.run_slot.data();
    const std::uint16_t* __restrict spos = R.slot_pos.data();
    const offset_t* __restrict off = m_fam.offsets.data();
    history_type* __restrict hist = m_hist.data();
    history_type* __restrict khist = m_khist.data();
    const T* __restrict tex = m_stencil.ex.data();
    const T* __restrict tey = m_stencil.ey.data();
    const T* __restrict tez = m_stencil.ez.data();
    const T* __restrict tl0 = m_stencil.l0.data();
    const T* __restrict til0 = m_stencil.il0.data();
    const T* __restrict ux = m_state.u.x.data();
    const T* __restrict uy = m_state.u.y.data();
    const T* __restrict uz = m_state.u.z.data();
    const T* __restrict vol = m_state.volume.data();
    const T* __restrict fvol = m_family_volume.data();
    const int* __restrict body = m_state.body.data();
    T* __restrict fx = m_state.f.x.data();
    T* __restrict fy = m_state.f.y.data();
    T* __restrict fz = m_state.f.z.data();
    index_t* __restrict intact = m_intact.data();
    const Law* laws = m_laws.data();
    const std::uint8_t* active = m_row_active.empty() ? nullptr : m_row_active.data();
    constexpr int M = detail::BondRuns::max_row, W = kBlock;
    const std::size_t n = m_state.size(), nslots = m_khist.size();
    // Blocks pay for the laws with a trial (the bilinear law's longer
    // lane); PMB's short lane is faster exactly (docs/performance.md).
    const bool use_blocks = bond_blocks();
#pragma omp parallel for if (n > detail::omp_min_bond_nodes) schedule(static)
    for (std::size_t r = r0; r < r1; ++r) {
      // A row no one reads (set_owned_nodes), or one of another pass.
      if (active && (pass == row_any ? !active[r] : active[r] != pass)) continue;
      const std::size_t i0 = std::size_t(rbeg[r]);
      const int L = int(rbeg[r + 1] - rbeg[r]);
      const Law law = laws[body[i0]];
      // (W more: a run's last block of lanes may reach past the row.)
      alignas(64) T ax[M + W], ay[M + W], az[M + W];
      alignas(64) index_t ni[M + W];
      // Per run: updated histories (law.update), or stretches and change
      // flags (law.trial).
      alignas(64) history_type hb[M];
      alignas(64) T sb[M];
      alignas(64) index_t cb[M];
      for (int t = 0; t < L + W; ++t) {
        ax[t] = ay[t] = az[t] = T(0);
        ni[t] = 0;
      }
      for (std::uint32_t q = rrun[r]; q < rrun[r + 1]; ++q) {
        const detail::BondRuns::Run u = runs[q];
        const std::size_t o = u.code;  // the offset's id (build_stencil)
        const T ex = tex[o], ey = tey[o], ez = tez[o], il0 = til0[o], l0 = PV ? tl0[o] : T(0);
        // The run's first node a and its neighbour b: node a + t is bonded
        // to b + t, its history is slot rslot[q] + t, its sums are row
        // entry u.t0 + t.
        const std::size_t a = i0 + std::size_t(u.t0), b = std::size_t(std::ptrdiff_t(a) + u.D);
        const T* __restrict uxi = ux + a;
        const T* __restrict uyi = uy + a;
        const T* __restrict uzi = uz + a;
        const T* __restrict fvi = fvol + a;
        const T* __restrict uxj = ux + b;
        const T* __restrict uyj = uy + b;
        const T* __restrict uzj = uz + b;
        const T* __restrict vj = vol + b;
        const T* __restrict fvj = fvol + b;
        history_type* __restrict H = khist + rslot[q];
        T* __restrict rx = ax + u.t0;
        T* __restrict ry = ay + u.t0;
        T* __restrict rz = az + u.t0;
        index_t* __restrict rn = ni + u.t0;
        // A run whose last block of W lanes stays inside the arrays runs in
        // whole blocks (the lanes past its end read the next nodes and
        // slots and add nothing); the few at the arrays' ends run exactly
        // (run_bonds).
        const int len = u.len, padded = (len + W - 1) / W * W;
        const bool blocks = use_blocks && a + std::size_t(padded) <= n && b + std::size_t(padded) <= n &&
                            std::size_t(rslot[q]) + std::size_t(padded) <= nslots;
        const int changed =
            blocks ? run_bonds<PV, SC, true>(law, len, ex, ey, ez, il0, l0, uxi, uyi, uzi, uxj, uyj, uzj, vj, fvi,
                                             fvj, H, rx, ry, rz, rn, hb, sb, cb)
                   : run_bonds<PV, SC, false>(law, len, ex, ey, ez, il0, l0, uxi, uyi, uzi, uxj, uyj, uzj, vj, fvi,
                                              fvj, H, rx, ry, rz, rn, hb, sb, cb);
        if (changed) {  // the run's nodes are this row's own
          for (int t = 0; t < u.len; ++t) {
            if constexpr (BondLawWithTrial<Law>) {
              if (!cb[t]) continue;
              law.commit(sb[t], H[t]);
            } else {
              H[t] = hb[t];
            }
            hist[std::size_t(off[a + std::size_t(t)] + spos[rslot[q] + t])] = H[t];
          }
        }
      }
      for (int t = 0; t < L; ++t) {
        const std::size_t i = i0 + std::size_t(t);
        fx[i] = ax[t] * vol[i];
        fy[i] = ay[t] * vol[i];
        fz[i] = az[t] * vol[i];
        intact[i] = ni[t];
      }
    }
  }

  // Lanes of a block: 16 (two 512-bit vectors of double, one of float;
  // four or two 256-bit ones). Blocks of 8 doubles made GCC 12 use 256-bit
  // vectors, two a block, and ran 20-35 % slower.
  static constexpr int kBlock = 16;
  static_assert(detail::BondRuns::max_row % kBlock == 0, "a row's buffers hold whole blocks");

  // The bonds t in [0, len) of one run (bond_forces_lattice): their forces
  // added to rx, ry, rz and their intact count to rn; the histories changed
  // (law.update) go to hb, the stretches and change flags (law.trial) to sb
  // and cb. Returns whether a history changed. Blocks: in whole blocks of
  // kBlock lanes, the lanes t >= len computing on whatever follows the run
  // (the caller checked that it is inside the arrays) and adding exactly
  // nothing: the same bits for t < len as the exact loop, with no scalar
  // remainder (on Zen 5 the remainders were 45 % of the bilinear loop).
  // No `omp simd` on these loops: under it GCC 12 keeps the variables
  // passed by reference and the change flag in arrays on the stack, 15-30 %
  // slower than its own vectoriser, which keeps them in registers
  // (-fno-math-errno).
  template <bool PV, bool SC, bool Blocks>
  PDEM_ALWAYS_INLINE int run_bonds(const Law& law, int len, T ex, T ey, T ez, T il0, T l0, const T* __restrict uxi,
                                   const T* __restrict uyi, const T* __restrict uzi, const T* __restrict uxj,
                                   const T* __restrict uyj, const T* __restrict uzj, const T* __restrict vj,
                                   const T* __restrict fvi, const T* __restrict fvj, const history_type* __restrict H,
                                   T* __restrict rx, T* __restrict ry, T* __restrict rz, index_t* __restrict rn,
                                   history_type* __restrict hb, T* __restrict sb, index_t* __restrict cb) const {
    int changed = 0;
    // With law.trial (BondLawWithTrial) the lanes only read the history and
    // the law's commit runs, after the loop, for the bonds that break or
    // soften; with law.update the updated histories go to a buffer on the
    // stack, and to the slots only when one changed.
    // Blocks: whole blocks of kBlock lanes (a constant trip count for the
    // vectoriser); exact: one block of len lanes.
    const int nblocks = Blocks ? (len + kBlock - 1) / kBlock : 1, lanes = Blocks ? kBlock : len;
    for (int k = 0; k < nblocks; ++k) {
      for (int l = 0; l < lanes; ++l) {
        const int t = k * lanes + l;
        const bool in = !Blocks || t < len;
        T dx, dy, dz;
        const T l2 = detail::deformed_bond(ex, ey, ez, uxi[t], uyi[t], uzi[t], uxj[t], uyj[t], uzj[t], dx, dy, dz);
        const T st = detail::lattice_stretch(l2, il0);
        T fd;
        bool intact;
        if constexpr (BondLawWithTrial<Law>) {
          const BondTrial<T> tr = law.trial(st, H[t]);
          const bool ch = in & tr.changes;
          sb[t] = st;
          cb[t] = ch ? 1 : 0;
          changed |= ch ? 1 : 0;
          fd = tr.force;
          intact = !tr.broken;
        } else {
          const history_type h0 = H[t];
          history_type hk = h0;
          fd = law.update(st, hk);
          hb[t] = hk;
          changed |= (in & (hk != h0)) ? 1 : 0;
          intact = !Law::is_broken(hk);
        }
        T w;
        if constexpr (PV || SC) w = bond_weight<PV, SC>(vj[t], SC ? fvi[t] : T(0), SC ? fvj[t] : T(0), l0);
        else w = vj[t];
        // A lane past the run has weight 0 (and |d| + 1, never 0, under
        // the quotient) and adds 0 d = +-0, which changes no sum (a sum
        // from +0 is never -0): every lane runs the exact loop's fused
        // multiply-adds, so that the bits are the same either way. The
        // mask is a factor, not a select: around `rx + c dx` a select left
        // GCC 12 free to fuse two of the three components and not the
        // third, and on c or on the loads it moved work under a branch,
        // which it then did not vectorise.
        T c;
        if constexpr (Blocks) {
          const T m = in ? T(1) : T(0);
          c = fd * w * m / (l2 + (T(1) - m));
        } else {
          c = fd * w / l2;
        }
        rx[t] += c * dx;
        ry[t] += c * dy;
        rz[t] += c * dz;
        rn[t] += (in & intact) ? 1 : 0;
      }
    }
    return changed;
  }

  // The slot history (bond_runs.hpp) from the CSR history, after the CSR
  // history was set from outside (build, pre-cracks, bond_history(), a load).
  void gather_slot_history() {
    const detail::BondRuns& R = m_runs;
    m_khist.resize(m_hist.size());
#pragma omp parallel for if (m_state.size() > detail::omp_min_bond_nodes) schedule(static)
    for (std::size_t r = 0; r < R.num_rows(); ++r) {
      const std::size_t i0 = std::size_t(R.row_begin[r]);
      for (std::uint32_t q = R.row_run[r]; q < R.row_run[r + 1]; ++q) {
        const detail::BondRuns::Run u = R.runs[q];
        for (int t = 0; t < u.len; ++t) {
          const offset_t p = R.run_slot[q] + t;
          m_khist[std::size_t(p)] = m_hist[std::size_t(m_fam.offsets[i0 + std::size_t(u.t0 + t)] + R.slot_pos[std::size_t(p)])];
        }
      }
    }
    m_slots_stale = false;
  }
  // General bond loop: xi from the reference positions.
  template <bool PV, bool SC>
  void bond_forces_general() {
    const std::size_t n = m_state.size();
    const offset_t* __restrict off = m_fam.offsets.data();
    const index_t* __restrict nbr = m_fam.neighbors.data();
    history_type* __restrict hist = m_hist.data();
    const T* __restrict X = m_state.X.x.data();
    const T* __restrict Y = m_state.X.y.data();
    const T* __restrict Z = m_state.X.z.data();
    const T* __restrict ux = m_state.u.x.data();
    const T* __restrict uy = m_state.u.y.data();
    const T* __restrict uz = m_state.u.z.data();
    const T* __restrict vol = m_state.volume.data();
    const int* __restrict body = m_state.body.data();
    T* __restrict fx = m_state.f.x.data();
    T* __restrict fy = m_state.f.y.data();
    T* __restrict fz = m_state.f.z.data();
    index_t* __restrict intact = m_intact.data();
    std::uint8_t* __restrict dead = m_dead_row.data();
    const Law* laws = m_laws.data();
    const std::uint8_t* own = m_owned.empty() ? nullptr : m_owned.data();
#pragma omp parallel for if (n > detail::omp_min_bond_nodes) schedule(dynamic, 512)
    for (std::size_t i = 0; i < n; ++i) {
      if (own && !own[i]) continue;  // not read (set_owned_nodes)
      if (dead[i]) {
        fx[i] = fy[i] = fz[i] = T(0);
        intact[i] = 0;
        continue;
      }
      const Law law = laws[body[i]];
      const T Xi = X[i], Yi = Y[i], Zi = Z[i], uxi = ux[i], uyi = uy[i], uzi = uz[i];
      T ax = T(0), ay = T(0), az = T(0);
      index_t ni = 0;
      for (offset_t k = off[i]; k < off[i + 1]; ++k) {
        const index_t j = nbr[k];
        const T ex = X[j] - Xi, ey = Y[j] - Yi, ez = Z[j] - Zi;
        T dx, dy, dz;
        const T l = detail::deformed_bond(ex, ey, ez, uxi, uyi, uzi, ux[j], uy[j], uz[j], dx, dy, dz);
        const T l0 = std::sqrt(ex * ex + ey * ey + ez * ez);
        const T fd = law.update(detail::stretch(l, l0), hist[k]);
        T w;
        if constexpr (PV || SC) w = bond_weight<PV, SC>(i, j, l0);
        else w = vol[j];
        const T c = fd * w / l;
        ax += c * dx;
        ay += c * dy;
        az += c * dz;
        ni += Law::is_broken(hist[k]) ? 0 : 1;
      }
      fx[i] = ax * vol[i];
      fy[i] = ay * vol[i];
      fz[i] = az * vol[i];
      intact[i] = ni;
      dead[i] = ni == 0 && off[i + 1] > off[i];
    }
  }

  // ----------------------------------------------------------- watchdog

  void refuse_undistributed(const char* who, bool energy) const {
    if constexpr (!std::is_same_v<Integ, VelocityVerlet>)
      throw InvalidArgument(std::string(who) + " integrator", "not VelocityVerlet",
                            "only VelocityVerlet is distributed yet (the others use sums over every node)");
    if (energy && m_cfg.energy_account)
      throw InvalidArgument("SolverConfig::energy_account", "true",
                            std::string("the energy account needs Solver::distribute, not ") + who +
                                ": set it to false");
  }

  void own_nodes(std::span<const std::uint8_t> own) {
    m_owned.assign(own.begin(), own.end());
    m_row_active.clear();
    if (!m_owned.empty() && m_lattice) {
      const detail::BondRuns& R = m_runs;
      m_row_active.assign(R.num_rows(), 0);
      for (std::size_t r = 0; r < R.num_rows(); ++r)
        for (index_t i = R.row_begin[r]; i < R.row_begin[r + 1]; ++i)
          if (m_owned[std::size_t(i)]) m_row_active[r] = 1;
    }
    // The integrator advances the owned nodes alone (NodeState::spans):
    // the others' state here is refreshed from their owners where it is
    // read (the ghosts before each force evaluation, every node in
    // gather_state()), so integrating them would be wasted work that grows
    // with the whole scene instead of this rank's part.
    m_state.spans.clear();
    for (std::size_t i = 0; i < m_owned.size(); ++i) {
      if (!m_owned[i]) continue;
      if (!m_state.spans.empty() && m_state.spans.back() == index_t(i)) m_state.spans.back() = index_t(i + 1);
      else m_state.spans.insert(m_state.spans.end(), {index_t(i), index_t(i + 1)});
    }
    // The forces already evaluated stay valid for the owned nodes (a run
    // resumed from a checkpoint goes on with its saved forces, bitwise).
  }

  // A bad launch stops on every rank alike instead of hanging or running
  // apart: ranks of different builds (scalar, laws, compiler) or scenes
  // (nodes, bonds, positions, the partition) or step. FNV-1a hashes,
  // gathered and compared with rank 0's.
  void check_same_run(std::span<const int> owner, parallel::Communicator& comm) const {
    std::uint64_t hb = 1469598103934665603ull, hs = hb;
    auto mix = [](std::uint64_t& h, const void* p, std::size_t bytes) {
      const auto* c = static_cast<const unsigned char*>(p);
      for (std::size_t k = 0; k < bytes; ++k) h = (h ^ c[k]) * 1099511628211ull;
    };
    const std::string build = std::string(__VERSION__) + " " + typeid(Solver).name();
    mix(hb, build.data(), build.size());
    for (const auto* f : {&m_state.X.x, &m_state.X.y, &m_state.X.z}) mix(hs, f->data(), f->size() * sizeof(T));
    mix(hs, m_fam.offsets.data(), m_fam.offsets.size() * sizeof(offset_t));
    mix(hs, owner.data(), owner.size() * sizeof(int));
    mix(hs, &m_dt, sizeof m_dt);
    mix(hs, &m_step, sizeof m_step);
    // 32-bit halves: exact in the doubles of the gather.
    const double mine[5] = {double(hb >> 32), double(hb & 0xffffffffu), double(hs >> 32), double(hs & 0xffffffffu),
                            double(m_state.size())};
    std::vector<double> all;
    std::vector<int> counts;
    comm.allgather(mine, all, counts);
    for (int q = 1; q < comm.size(); ++q) {
      const double* r = all.data() + 5 * q;
      if (r[0] != all[0] || r[1] != all[1])
        throw InvalidArgument("distribute build", "rank " + std::to_string(q),
                              "was built differently from rank 0 (compiler, scalar type or laws): launch one executable");
      if (r[2] != all[2] || r[3] != all[3] || r[4] != all[4])
        throw InvalidArgument("distribute scene", "rank " + std::to_string(q),
                              "holds another scene, partition, time step or step than rank 0 (" +
                                  std::to_string(std::size_t(r[4])) + " nodes, rank 0: " +
                                  std::to_string(std::size_t(all[4])) + "): give every rank the same input");
    }
  }

  // Before each force evaluation of a distributed run: the displacements
  // that this rank's bond rows read from other ranks' nodes.
  // (With the energy account, their velocities too: its breakage terms
  // read both ends' velocities.)
  // The bond ghosts' displacements (and velocities, for the energy
  // account) from their owners: start_bond_ghosts packs and posts the
  // messages, finish_bond_ghosts waits and unpacks.
  void start_bond_ghosts() {
    DistBonds& d = m_dist;
    const std::size_t P = d.send.size(), W = m_cfg.energy_account ? 6 : 3;
    for (std::size_t q = 0; q < P; ++q) {
      std::vector<double>& b = d.sbuf[q];
      b.resize(W * d.send[q].size());
      std::size_t c = 0;
      for (index_t g : d.send[q])
        for (std::size_t f = 0; f < W; ++f) b[c++] = double((f < 3 ? m_state.u : m_state.v)[int(f % 3)][std::size_t(g)]);
      d.rbuf[q].resize(W * d.recv[q].size());
    }
    d.comm->start_exchange(d.sbuf, d.rbuf);
  }
  void finish_bond_ghosts() {
    DistBonds& d = m_dist;
    d.comm->finish_exchange();
    const std::size_t P = d.send.size(), W = m_cfg.energy_account ? 6 : 3;
    for (std::size_t q = 0; q < P; ++q) {
      std::size_t c = 0;
      for (index_t g : d.recv[q])
        for (std::size_t f = 0; f < W; ++f) (f < 3 ? m_state.u : m_state.v)[int(f % 3)][std::size_t(g)] = T(d.rbuf[q][c++]);
    }
  }

  static void check_collected(std::size_t got, std::size_t nodes, std::size_t width) {
    if (got != nodes * width)
      throw InvalidArgument("Solver::collect fill", std::to_string(got) + " values for " + std::to_string(nodes) + " nodes",
                            "must append width = " + std::to_string(width) + " values for each node of its list");
  }

  // damage() and stress() of the nodes list[0..m) (every node when null).
  std::vector<T> damage_of(const index_t* list, std::size_t m) const {
    std::vector<T> phi(m, T(0));
#pragma omp parallel for if (m > detail::omp_min_bond_nodes) schedule(static)
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t i = list ? std::size_t(list[q]) : q;
      double all = 0.0, intact = 0.0;
      for (offset_t k = m_fam.offsets[i]; k < m_fam.offsets[i + 1]; ++k) {
        const double vj = double(m_state.volume[std::size_t(m_fam.neighbors[std::size_t(k)])]);
        all += vj;
        if (!Law::is_broken(m_hist[std::size_t(k)])) intact += vj;
      }
      phi[q] = all > 0.0 ? T(1.0 - intact / all) : T(0);
    }
    return phi;
  }
  std::array<std::vector<T>, 6> stress_of(const index_t* list, std::size_t m) const {
    std::array<std::vector<T>, 6> sig;
    for (auto& s : sig) s.assign(m, T(0));
    auto body = [&](auto pv, auto sc) {
#pragma omp parallel for if (m > detail::omp_min_bond_nodes) schedule(static)
      for (std::size_t q = 0; q < m; ++q) {
        const std::size_t i = list ? std::size_t(list[q]) : q;
        double a[6] = {0, 0, 0, 0, 0, 0};
        for_each_bond<decltype(pv)::value, decltype(sc)::value>(i, [&](std::size_t k, index_t, const T e[3],
                                                                          const T d[3], T, T l, T s, T w) {
          const T fd = m_laws[std::size_t(m_state.body[i])].force(s, m_hist[k]) * w / l;
          a[0] += double(fd * d[0] * e[0]);
          a[1] += double(fd * d[1] * e[1]);
          a[2] += double(fd * d[2] * e[2]);
          a[3] += double(fd * d[0] * e[1]);
          a[4] += double(fd * d[1] * e[2]);
          a[5] += double(fd * d[0] * e[2]);
        });
        for (int c = 0; c < 6; ++c) sig[std::size_t(c)][q] = T(0.5 * a[c]);
      }
    };
    dispatch(body);
    return sig;
  }

  // Stops the run when a node's velocity or displacement is non-finite or a
  // node moves faster than max_speed: explicit integration has diverged.
  // In a distributed run it is collective (one integer summed over the
  // ranks a step): every rank throws, naming the node that the serial run
  // names (the first in global order); its owner says what went wrong.
  void watchdog() const {
    const std::size_t n = m_state.size();
    int bad = 0;
#pragma omp parallel for if (n > detail::omp_min_items) reduction(| : bad) schedule(static)
    for (std::size_t i = 0; i < n; ++i) bad |= diverged(i) ? 1 : 0;
    std::size_t first = n;
    if (bad)
      for (std::size_t i = 0; i < n && first == n; ++i)
        if (diverged(i)) first = i;
    if (m_dist.comm) {
      parallel::Communicator& comm = *m_dist.comm;
      std::int64_t any[1] = {bad};
      comm.allreduce_sum(any);
      if (any[0] == 0) return;
      std::vector<std::int64_t> firsts(std::size_t(comm.size()), 0);  // node + 1 per rank, 0: none
      if (first < n) firsts[std::size_t(comm.rank())] = std::int64_t(first) + 1;
      comm.allreduce_sum(firsts);
      std::size_t g = n;
      int at = 0;
      for (int q = 0; q < comm.size(); ++q)
        if (firsts[std::size_t(q)] > 0 && std::size_t(firsts[std::size_t(q)] - 1) < g)
          g = std::size_t(firsts[std::size_t(q)] - 1), at = q;
      if (at != comm.rank()) {
        std::ostringstream os;
        os << "pdem: run stopped at step " << m_step << " (t = " << m_time << " s): node " << m_state.gid[g]
           << " diverged on rank " << at << " (its message there says how)";
        throw NonFiniteError(m_step, m_state.gid[g], os.str());
      }
      first = g;
    }
    if (first == n) return;
    const Vec3d v = m_state.v.get(first), u = m_state.u.get(first);
    const bool finite = v.allFinite() && u.allFinite();
    std::ostringstream os;
    os << "pdem: run stopped at step " << m_step << " (t = " << m_time << " s): node " << m_state.gid[first]
       << " of body '" << m_bodies[std::size_t(m_state.body[first])].name << "' at X = ("
       << m_state.X.get(first).transpose() << ") m has "
       << (finite ? "speed " + detail::to_text(v.norm()) + " m/s above the watchdog limit " +
                        detail::to_text(m_max_speed) + " m/s"
                  : std::string("a non-finite velocity or displacement"))
       << "; dt = " << m_dt << " s, stable estimate " << stable_dt() << " s (ratio " << m_dt / stable_dt()
       << "). Reduce dt or check the loading.";
    throw NonFiniteError(m_step, m_state.gid[first], os.str());
  }
  // Node i (one this rank steps) is non-finite or faster than max_speed.
  bool diverged(std::size_t i) const noexcept {
    if (!m_owned.empty() && !m_owned[i]) return false;
    const T vmax2 = T(m_max_speed * m_max_speed);
    const T v2 = m_state.v.x[i] * m_state.v.x[i] + m_state.v.y[i] * m_state.v.y[i] + m_state.v.z[i] * m_state.v.z[i];
    const T u = m_state.u.x[i] + m_state.u.y[i] + m_state.u.z[i];
    return !(v2 <= vmax2) || !std::isfinite(u);
  }

  SolverConfig m_cfg;
  std::vector<Body> m_bodies;
  std::vector<Law> m_laws;
  Search m_search;
  Integ m_integ;
  double m_h;
  Horizon m_horizon;
  state_type m_state;
  Families m_fam;
  std::vector<history_type> m_hist;
  std::vector<index_t> m_intact;
  // Rows whose bonds are all broken (set by the general bond loop, which
  // then skips them: a broken bond stays broken, BondLaw); cleared whenever
  // the history may have been changed from outside (bond_history(), a load).
  std::vector<std::uint8_t> m_dead_row;
  std::vector<std::uint8_t> m_owned;       // set_owned_nodes(): evaluated nodes (empty: all)
  // Per run-table row: 0 no owned node (not evaluated here), else
  // row_interior (reads no ghost) or row_boundary (reads one: distribute).
  std::vector<std::uint8_t> m_row_active;
  static constexpr std::uint8_t row_any = 0, row_interior = 1, row_boundary = 2;
  // distribute(): the transport and the bond ghosts' lists per rank.
  struct DistBonds {
    parallel::Communicator* comm = nullptr;
    std::vector<int> owner;  // per node
    std::vector<std::vector<index_t>> send, recv;
    std::vector<std::vector<double>> sbuf, rbuf;
  };
  DistBonds m_dist;
  // Lattice stencil (build_stencil): the offset id of each bond (m_sid) and
  // the offsets' table; codes pack n in 5 bits per component while building.
  using stencil_t = std::uint16_t;
  static constexpr int stencil_bias = 15;  // offset components in [-15, 15], 5 bits each
  static constexpr int stencil_kmax = 15;
  // By offset id: xi = h n [m], |xi| [m] and 1/|xi| [1/m].
  struct StencilTable {
    std::vector<T> ex, ey, ez, l0, il0;
  };
  bool m_lattice = false;
  std::vector<stencil_t> m_sid;
  StencilTable m_stencil;
  // The lattice loop's bond runs and its history in slot order (a
  // permutation of m_hist, kept equal to it: written back run by run when
  // the loop changes it, gathered anew when m_slots_stale).
  detail::BondRuns m_runs;
  std::vector<history_type> m_khist;
  bool m_slots_stale = true;
  bool m_bond_blocks = detail::bond_blocks_chosen();  // bond_blocks()
  std::vector<T> m_family_volume;
  T m_bulk_volume = T(0);
  double m_dt = 0.0, m_dt_crit = 0.0, m_max_speed = 0.0;
  index_t m_dt_crit_node = 0;
  long long m_step = 0;
  double m_time = 0.0;
  bool m_forces_stale = true;
  detail::EnergyLedger m_energy;
  // Contact stage state; an empty member (no storage) for NoContact.
  std::vector<double> m_radius;  // contact radius per node [m] without contact (else the engine's)
  [[no_unique_address]] std::conditional_t<Contact::enabled, detail::ContactEngine<T, Contact>,
                                           detail::NoContactState> m_contact;
};

}  // namespace pdem
