#pragma once
/// What the energy account (energy/energy_account.hpp) reads of one
/// contact: the energy it stores and the power it dissipates. A contact law
/// provides them with the optional `law.energy_terms(...)` (concepts.hpp).

#include <pdem/types.hpp>

#include <Eigen/Core>

#include <cmath>

namespace pdem {

/// What the energy account reads of one contact [J] and [W].
struct ContactTerms {
  double normal = 0.0, tangential = 0.0;                 // stored energies [J]
  double p_normal = 0.0, p_tangential = 0.0, p_slide = 0.0;  // dissipated power [W]
  double p_tangential_work = 0.0;  // -Ft . vt: power the relative motion puts into the tangential element [W]
};

/// Terms of one Hertz-Mindlin contact (HertzMindlin::force_xyz): pair
/// constants p (E*, G*, mu), R* [m], overlap dn [m], unit normal n,
/// relative velocity vrel [m/s], the force F it gave [N] and its spring
/// force ft [N].
template <class T, class Pair>
ContactTerms hertz_mindlin_terms(const Pair& p, T Rs, T dn, const Eigen::Matrix<T, 3, 1>& n,
                                 const Eigen::Matrix<T, 3, 1>& vrel, const Eigen::Matrix<T, 3, 1>& F,
                                 const Eigen::Matrix<T, 3, 1>& ft) {
  ContactTerms c;
  const double a = std::sqrt(double(Rs) * double(dn));
  const double Fe = 4.0 / 3.0 * double(p.Estar) * a * double(dn), St = 8.0 * double(p.Gstar) * a;
  c.normal = 0.4 * Fe * double(dn);
  const Vec3d nd = n.template cast<double>(), v = vrel.template cast<double>(), Fd = F.template cast<double>(),
              fs = ft.template cast<double>();
  if (St > 0.0) c.tangential = fs.squaredNorm() / (2.0 * St);
  const double Fn = Fd.dot(nd), vn = v.dot(nd);
  const Vec3d vt = v - vn * nd, Ft = Fd - Fn * nd;
  c.p_tangential_work = -Ft.dot(vt);
  // The force works on the contact points' relative motion at F . vrel:
  // Fe vn is the Hertz spring's, (Fn - Fe) vn the dashpot's, Ft . vt the
  // tangential spring's and dashpot's, or Coulomb's while it slides.
  c.p_normal = -(Fn - Fe) * vn;
  const double lim = double(p.mu) * Fn;
  if (Ft.squaredNorm() >= lim * lim * (1.0 - 1e-5)) c.p_slide = -Ft.dot(vt);
  else c.p_tangential = -(Ft - fs).dot(vt);
  return c;
}

/// The terms of a contact law that has `energy_terms`, else none (what
/// its contacts store and dissipate is then in the account's residual).
template <class Law, class T>
ContactTerms contact_terms_of(const Law& law, const typename Law::pair_type& p, T Rs, T dn,
                              const Eigen::Matrix<T, 3, 1>& n, const Eigen::Matrix<T, 3, 1>& vrel,
                              const Eigen::Matrix<T, 3, 1>& F, const Eigen::Matrix<T, 3, 1>& ft) {
  if constexpr (requires { law.energy_terms(p, Rs, dn, n, vrel, F, ft); })
    return law.energy_terms(p, Rs, dn, n, vrel, F, ft);
  else return ContactTerms{};
}

}  // namespace pdem
