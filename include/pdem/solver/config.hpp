#pragma once
/// What a pdem::Solver is configured with and reports, without the solver:
/// NodeSet, SolverConfig, Diagnostics.

#include <pdem/contact/config.hpp>
#include <pdem/types.hpp>

#include <cstddef>
#include <vector>

namespace pdem {

/// A set of nodes (local indices, ascending), for boundary conditions,
/// reactions and outputs.
struct NodeSet {
  std::vector<index_t> nodes;
  std::size_t size() const noexcept { return nodes.size(); }
  bool empty() const noexcept { return nodes.empty(); }
};

/// Run-time options of a solver.
struct SolverConfig {
  double m_ratio = 3.0;             ///< horizon delta = m_ratio h [-]
  bool partial_volume = false;      ///< PA-HHB partial-volume bond weights (docs/model.md 4a)
  bool surface_correction = false;  ///< volume-method surface correction (docs/model.md 4a)
  double dt = 0.0;                  ///< time step [s]; 0 = dt_safety times the stable estimate
  double dt_safety = 0.8;           ///< safety factor used when dt = 0 [-]
  bool strict_dt = false;           ///< throw instead of warning when dt exceeds the stable estimate
  Vec3d gravity = Vec3d::Zero();    ///< gravitational acceleration [m/s^2]
  /// Watchdog speed limit [m/s]: a node faster than this stops the run as
  /// unstable. 0 = h / (2 dt) (a node crossing half a spacing per step).
  double max_speed = 0.0;
  bool quiet = false;               ///< no warnings on std::clog
  /// Keep the energy account (Solver::energy_account()): it only observes,
  /// the run is the same bit for bit either way (docs/model.md, "Energy account").
  bool energy_account = true;
  ContactConfig contact;            ///< contact detection and contact time step (enabled contact laws only)
};

/// Global diagnostics of the current state.
struct Diagnostics {
  long long step = 0;          ///< steps taken
  double time = 0.0;           ///< simulated time [s]
  double kinetic = 0.0;        ///< translational kinetic energy [J]
  double rotational = 0.0;     ///< rotational kinetic energy of free nodes [J] (0 without contact)
  double elastic = 0.0;        ///< recoverable bond energy [J]
  long long broken_bonds = 0;  ///< broken directed bonds
  long long bonds = 0;         ///< all directed bonds
};

}  // namespace pdem
