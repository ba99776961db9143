#pragma once
/// The stable time step of explicit integration, in one place (docs/model.md
/// 4): the Silling & Askari (2005) bond limit and the DEM contact limits
/// (the stiffest contact mode and the Rayleigh time). pdem::Solver takes
/// the smallest (Solver::stable_dt(), Solver::stable_dt_limit()).

#include <pdem/scene/material.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

namespace pdem::detail {

/// Silling & Askari (2005): dt_i = sqrt(2 rho_i / k_i) with the bond
/// stiffness sum k_i = sum_j V_j c_ij w_ij / |xi_ij| (the weights in use)
/// of node i from `stiffness(i)` and its density from `density(i)`; a node
/// without bonds (k_i = 0) has no bond limit. Returns the smallest dt [s]
/// and its node, or (1 s, 0) when no node has a bond (only the contact
/// limits then bound dt).
template <class K, class Rho>
std::pair<double, index_t> bond_stable_dt(std::size_t n, K&& stiffness, Rho&& density) {
  double best = std::numeric_limits<double>::infinity();
  index_t node = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double k = stiffness(i);
    if (k <= 0.0) continue;
    const double dt = std::sqrt(2.0 * density(i) / k);
    if (dt < best) {
      best = dt;
      node = index_t(i);
    }
  }
  if (!std::isfinite(best)) return {1.0, 0};
  return {best, node};
}

/// One kind of contact node for contact_stable_dt: material class, contact
/// radius [m] and mass [kg].
struct ContactKind {
  int cls = 0;
  double radius = 0.0, mass = 0.0;
  friend bool operator<(const ContactKind& a, const ContactKind& b) {
    return std::tie(a.cls, a.radius, a.mass) < std::tie(b.cls, b.radius, b.mass);
  }
  friend bool operator==(const ContactKind& a, const ContactKind& b) {
    return a.cls == b.cls && a.radius == b.radius && a.mass == b.mass;
  }
};

/// Contact limit of the time step: the stiffest mode of a node of class a
/// in a simple cubic packing of nodes of class b (the worst b) that touches
/// a rigid wall, all contacts at the reference overlap. Row-sum bounds of
/// stiffness over mass, per mode (R^2 / I = 2.5 / m):
///   normal, along an axis:  bulk (2 + 2) Sn_ab / m_a, at the wall (Sn_w + 2 Sn_ab) / m_a;
///   tangential translation: bulk 4 St_ab / m_a,       at the wall (St_w + 2 St_ab) / m_a;
///   uniform spin (the 4 contacts in the plane of rotation slip by 2 R theta,
///   the highest mode of a chain: omega^2 = (St/m)(7 + 3 cos q), largest at q = 0):
///                           bulk 8 St_ab R^2 / I_a,   at the wall (St_w + 6 St_ab) R^2 / I_a.
/// dt = 2/omega (sqrt(1 + zeta^2) - zeta) with the largest damping ratio.
/// An isolated pair is less stiff (omega^2 = Sn/m*, or 7 St/m with
/// rolling); estimating from it lets a frictional packing run at
/// 2.4 / omega for its spin mode at 0.8 of the estimate (unstable).
/// Spheres of their own radii: the same bounds for every distinct (class,
/// radius, mass) of a node against the largest sphere of each class (the
/// stiffest pair: R* grows with the partner's radius), at the reference
/// overlap dt_overlap r of the node's own radius r. On a lattice there is
/// one such node per class and the partner is its equal (R* = R / 2).
/// Returns (contact limit, Rayleigh time) [s] over `kinds` (deduplicated
/// here) for the contact law `law`, the class materials `mats`, the pair
/// constants `pairs` (classes x classes) and the largest radius of each
/// class `rmax_of`, at the overlap `dt_overlap` r; `uniform`: every radius
/// is the lattice's h/2 (R* = R/2 exactly).
template <class Law, class Pair>
std::pair<double, double> contact_stable_dt(const Law& law, const std::vector<Material>& mats,
                                            const std::vector<Pair>& pairs, std::vector<ContactKind> kinds,
                                            const std::vector<double>& rmax_of, double dt_overlap, bool uniform) {
  double dt_contact = std::numeric_limits<double>::infinity(), dt_rayleigh = dt_contact;
  const std::size_t U = mats.size();
  std::sort(kinds.begin(), kinds.end());
  kinds.erase(std::unique(kinds.begin(), kinds.end()), kinds.end());
  for (const ContactKind& kd : kinds) {
    const double R = kd.radius, ma = kd.mass, dn = dt_overlap * R, Ia = 0.4 * ma * R * R;
    const Material& mat = mats[std::size_t(kd.cls)];
    dt_rayleigh = std::min(dt_rayleigh, double(law.rayleigh_dt(mat, R)));
    const Pair w = law.wall(mat, 0.0);
    const double Snw = double(law.normal_stiffness(w, R, dn)), Stw = double(law.tangential_stiffness(w, R, dn));
    for (std::size_t b = 0; b < U; ++b) {
      if (rmax_of[b] <= 0.0) continue;  // a class without nodes
      const Pair& p = pairs[std::size_t(kd.cls) * U + b];
      const double Rb = rmax_of[b], Rs = uniform ? 0.5 * R : R * Rb / (R + Rb);
      const double Sn = double(law.normal_stiffness(p, Rs, dn)), St = double(law.tangential_stiffness(p, Rs, dn));
      const double w2 = std::max({4.0 * Sn / ma, (Snw + 2.0 * Sn) / ma, 4.0 * St / ma, (Stw + 2.0 * St) / ma,
                                  8.0 * St * R * R / Ia, (Stw + 6.0 * St) * R * R / Ia});
      const double z = std::max(double(law.damping_ratio(p, 0.5 * ma)), double(law.damping_ratio(w, ma)));
      dt_contact = std::min(dt_contact, 2.0 / std::sqrt(w2) * (std::sqrt(1.0 + z * z) - z));
    }
  }
  return {dt_contact, dt_rayleigh};
}

}  // namespace pdem::detail
