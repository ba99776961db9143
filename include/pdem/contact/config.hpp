#pragma once
/// The contact stage's options and reports: ContactConfig (part of
/// SolverConfig), RebuildCauses, DtLimit.

#include <pdem/errors.hpp>

#include <cmath>

namespace pdem {

/// Options of the contact stage (used only with an enabled contact law).
struct ContactConfig {
  /// Verlet skin as a fraction of h [-]: pairs closer than r_i + r_j +
  /// skin h (h (1 + skin) for two lattice nodes) are listed; the lists are
  /// rebuilt when some node (or wall) has moved more than skin h / 2 since
  /// the last build.
  double skin = 0.2;
  /// Overlap, as a fraction of a node's contact radius (h/2 on the
  /// lattice), at which the Hertz stiffness of the stable-step estimate is
  /// taken [-].
  double dt_overlap = 0.05;
  /// Only nodes that can touch something take part in detection: nodes with
  /// fewer bonds than an interior node (within a horizon of a free
  /// surface), nodes with a broken bond, and free nodes. false = every node
  /// (same results, slower; for measuring the saving).
  bool filter_candidates = true;
  /// When a few nodes have moved skin h / 2 (or become candidates), re-list
  /// only their rows instead of rebuilding every list. false = always a
  /// full rebuild (same results, bitwise; for measuring the saving).
  bool row_updates = true;

  /// Throws pdem::InvalidArgument naming the first bad field.
  void validate() const {
    detail::require(std::isfinite(skin) && skin > 0.0 && skin <= 2.0, "ContactConfig.skin", skin,
                    "must lie in (0, 2] (a fraction of h)");
    detail::require(std::isfinite(dt_overlap) && dt_overlap > 0.0 && dt_overlap <= 1.0, "ContactConfig.dt_overlap",
                    dt_overlap, "must lie in (0, 1] (a fraction of R)");
  }
};

/// Why the contact lists were rebuilt, counted by cause.
struct RebuildCauses {
  long long requested = 0;      ///< first build, a new wall, Solver::rebuild_contacts()
  long long wall = 0;           ///< a wall moved skin h / 2
  long long new_candidate = 0;  ///< a node lost its first bond (it can now touch something)
  long long moved = 0;          ///< a candidate node moved skin h / 2
  /// Of all these, the rebuilds that re-listed only the rows of the nodes
  /// that moved or became candidates (ContactConfig::row_updates).
  long long row_updates = 0;
};

/// The limit that governs the solver's stable time step.
enum class DtLimit {
  bond,     ///< Silling & Askari (2005) bond limit
  contact,  ///< Hertz-Mindlin contact stiffness at ContactConfig::dt_overlap
  rayleigh  ///< Rayleigh time of a node sphere
};

/// Name of a DtLimit ("bond", "contact", "rayleigh").
inline const char* to_string(DtLimit l) noexcept {
  return l == DtLimit::bond ? "bond" : (l == DtLimit::contact ? "contact" : "rayleigh");
}

}  // namespace pdem
