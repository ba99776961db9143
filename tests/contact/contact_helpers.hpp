#pragma once
// Shared scaffolding of the contact tests: free nodes, material scales and
// the Hertz (1882) closed forms every impact test compares against.

#include <pdem/pdem.hpp>

#include <cmath>
#include <string>

namespace pdem::test {

using Law = Pmb<double>;
using DemSolver = Solver<Law, HertzMindlin<double>>;

/// A body made of the single lattice node at `p` (a free DEM sphere of
/// diameter h: it has no bonds). The lattice of a shape is anchored at the
/// centre of its box and cell-centred (a box spanning an odd number of
/// spacings has a node at its centre), so the box [p - h/2, p + h/2] puts a
/// node exactly on p; the predicate keeps only that one.
inline int add_free_node(Scene& s, const Vec3d& p, const Material& m, std::string name = {}) {
  const double h = s.h();
  auto near_p = [p, h](const Vec3d& x) { return (x - p).norm() < 0.25 * h; };
  return s.add_body(PredicateShape(near_p, Aabb{p - Vec3d::Constant(0.5 * h), p + Vec3d::Constant(0.5 * h)}), m,
                    std::move(name));
}

/// A PMB law that never breaks in these tests (huge fracture energy).
inline Law unbreakable(double E, double h) {
  return Law::from_material(E, 1e9, Horizon(h));
}

/// Two material scales four orders of magnitude apart in stiffness and one
/// in size: the paper's clay at its h, and steel spheres of 10 mm.
struct Scale {
  const char* name;
  double E, nu, rho, h, v;  // modulus [Pa], Poisson [-], density [kg/m^3], spacing [m], impact speed [m/s]
};
inline constexpr Scale clay{"clay", 4.5e6, 0.25, 1900.0, 7.8125e-4, 0.05};
inline constexpr Scale steel{"steel", 2.0e11, 0.30, 7800.0, 1.0e-2, 1.0};

inline Material material(const Scale& s, double restitution, double friction = 0.0) {
  Material m;
  m.E = s.E;
  m.nu = s.nu;
  m.rho = s.rho;
  m.restitution = restitution;
  m.friction = friction;
  return m;
}

/// Hertz theory of an elastic normal impact at relative speed v with
/// effective modulus, radius and mass E*, R*, m*.
struct HertzImpact {
  double dmax, fmax, tc;
  HertzImpact(double Es, double Rs, double ms, double v) {
    dmax = std::pow(15.0 * ms * v * v / (16.0 * Es * std::sqrt(Rs)), 0.4);
    fmax = 4.0 / 3.0 * Es * std::sqrt(Rs) * std::pow(dmax, 1.5);
    tc = 2.8683 * std::pow(ms * ms / (Rs * Es * Es * v), 0.2);
  }
};

inline double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

}  // namespace pdem::test
