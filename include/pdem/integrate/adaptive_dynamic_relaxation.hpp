#pragma once
/// Adaptive dynamic relaxation (Kilic & Madenci 2010): the static solution
/// under fixed loads, reached by damped fictitious dynamics.

#include <pdem/concepts.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/errors.hpp>
#include <pdem/integrate/node_state.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pdem {

/// Adaptive dynamic relaxation (ADR) after Kilic & Madenci (2010), "An
/// adaptive dynamic relaxation method for quasi-static simulations using
/// the peridynamic theory", Theor. Appl. Fract. Mech. 53, eqs. 19-27
/// (docs/model.md 4). An integrator policy for pdem::Solver:
///
/// @code
/// pdem::Solver<pdem::Pmb<double>, pdem::NoContact, pdem::CellListSearch,
///              pdem::AdaptiveDynamicRelaxation> s(scene, law);
/// s.prescribe_displacement(end, {1e-5, 0, 0});
/// while (s.integrator().residual() > 1e-8 * scale || s.step_count() < 2) s.step();
/// @endcode
///
/// The dynamics is fictitious; only the displacement it converges to has a
/// meaning, the static equilibrium f + m g = 0 of the free dofs under the
/// prescribed ones. Each free dof gets a fictitious density from the
/// Gershgorin bound of its row of the stiffness matrix,
/// `lambda_ii = safety dt^2/4 sum_j |K_ij|`, which makes central
/// differences stable for any stiffness (eq. 22), and all dofs share one
/// damping coefficient from the Rayleigh quotient of a diagonal stiffness
/// estimate, `c_n = 2 sqrt(u^T K u / u^T u)` with
/// `K_ii = -(F_i^n - F_i^{n-1}) / (lambda_ii dt v_i^{n-1/2})`, 0 when that
/// is not positive (eqs. 25-27); then
/// `v^{n+1/2} = ((2 - c_n dt) v^{n-1/2} + 2 dt F^n / lambda) / (2 + c_n dt)`
/// and `u^{n+1} = u^n + dt v^{n+1/2}` (eq. 24), starting from
/// `v^{1/2} = dt F^0 / (2 lambda)` (eq. 28).
///
/// Time step. As in the paper, the fictitious step is 1: lambda, c_n and
/// the increments above are computed with dt = 1, so the iterates of the
/// free dofs do not depend on the solver's dt at all (bitwise). The
/// solver's dt is the pseudo-time of one iteration: prescribed dofs move
/// by `v_fix dt` per iteration (a loading rate is a load increment per
/// iteration), the clock advances by dt, and `state.v` holds the increment
/// divided by dt, so the watchdog limit h / (2 dt) means "no node moves more
/// than half a spacing per iteration". The explicit limit stable_dt() does
/// not apply (`unconditionally_stable`): the solver neither warns about nor
/// refuses (strict_dt) a dt above it.
///
/// Stiffness. K_ij is the linearised bond stiffness at the reference
/// configuration: a bond of node i adds `k = c_max V_i w_ij / |xi|` (c_max
/// = the law's max_stiffness(), w_ij = V_j times the partial-volume and
/// surface-correction weights) times `M M^T` to the diagonal block and
/// minus that to the ij block, so row (i, a) sums to at most
/// `2 sum_j k |M_a| (|M_x| + |M_y| + |M_z|)`. This bound is rigorous for
/// small strains; `safety` (default 1.25) covers geometric stiffness at
/// finite stretch. Contact and wall stiffness are not in it: with a contact
/// law, raise `safety` until the relaxation is stable. A node without bonds
/// gets the largest lambda of the scene.
///
/// Determinism. c_n is one global scalar: per-node contributions are summed
/// in fixed blocks of `block` nodes (each block serially, the blocks in
/// parallel), then the block sums serially, so the result is bitwise the
/// same for any number of threads.
///
/// Prescribed dofs (state.fix, v_fix) take their prescribed velocity and do
/// not enter c_n. Gravity enters the force as m g. The integrator keeps its
/// own state (increments, previous forces): restart() forgets it, e.g.
/// after a load increment. Checkpoints save it (save()/load(), called by
/// pdem::Solver's checkpoint hooks), so a resumed run continues bitwise.
struct AdaptiveDynamicRelaxation {
  static constexpr const char* name = "adaptive-dynamic-relaxation";
  /// The fictitious densities make the scheme stable for any solver dt.
  static constexpr bool unconditionally_stable = true;
  /// Nodes per block of the deterministic sums.
  static constexpr std::size_t block = 1024;

  /// Factor (>= 1) on the Gershgorin bound of the fictitious density [-].
  double safety = 1.25;

  AdaptiveDynamicRelaxation() = default;
  explicit AdaptiveDynamicRelaxation(double safety_factor) : safety(safety_factor) { check_safety(); }

  /// Computes the fictitious densities from the solver's families, laws
  /// and bond weights. Called once by pdem::Solver's constructor. `S` needs
  /// state(), families(), laws() and reference_bond_weight(i, k).
  template <class S>
  void prepare(const S& solver) {
    check_safety();
    const auto& st = solver.state();
    const auto& fam = solver.families();
    const std::size_t n = st.size();
    for (auto& l : m_lambda) l.assign(n, 0.0);
    double largest = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double c = double(solver.laws()[std::size_t(st.body[i])].max_stiffness());
      const double vi = double(st.volume[i]);
      double row[3] = {0.0, 0.0, 0.0};
      for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k) {
        const auto j = std::size_t(fam.neighbors[std::size_t(k)]);
        const double e[3] = {double(st.X.x[j]) - double(st.X.x[i]), double(st.X.y[j]) - double(st.X.y[i]),
                             double(st.X.z[j]) - double(st.X.z[i])};
        const double l = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        const double kb = c * vi * solver.reference_bond_weight(i, std::size_t(k)) / l;
        const double m1 = (std::abs(e[0]) + std::abs(e[1]) + std::abs(e[2])) / l;
        for (int a = 0; a < 3; ++a) row[a] += 2.0 * kb * std::abs(e[a]) / l * m1;
      }
      for (int a = 0; a < 3; ++a) {
        m_lambda[std::size_t(a)][i] = safety * 0.25 * row[a];  // dt = 1
        largest = std::max(largest, m_lambda[std::size_t(a)][i]);
      }
    }
    detail::require(largest > 0.0, "AdaptiveDynamicRelaxation", "no bonds",
                    "dynamic relaxation needs bond stiffness: a scene without bonds has no static equilibrium "
                    "to relax to (use VelocityVerlet)");
    for (auto& l : m_lambda)
      for (double& x : l)
        if (x <= 0.0) x = largest;  // bond-free node (or a dof no bond spans)
    for (auto& d : m_du) d.assign(n, 0.0);
    for (auto& f : m_fprev) f.assign(n, 0.0);
    m_partial.assign((n + block - 1) / block, {0.0, 0.0, 0.0});
    restart();
  }

  /// One ADR iteration: damping from the last two force evaluations, new
  /// increments, displacements. The forces of the new displacements are
  /// then evaluated by the solver.
  template <class T>
  void before_force(NodeState<T>& s, T dt) {
    const std::size_t n = s.size();
    detail::require(m_lambda[0].size() == n, "AdaptiveDynamicRelaxation", n,
                    "prepare(solver) was not called for this state (use it through pdem::Solver)");
    reduce(s);
    const double cn = m_damping;
    const bool first = m_iterations == 0;
    const double ddt = double(dt);
    const std::uint8_t* __restrict fix = s.fix.data();
    const T* __restrict m = s.mass.data();
#pragma omp parallel for if (n > detail::omp_min_items) schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        const std::size_t c = std::size_t(a);
        const double F = double(s.f[a][i]) + double(m[i]) * double(s.gravity[a]);
        const bool fixed = fix[i] & (1u << a);
        double d;
        if (fixed) d = ddt * double(s.v_fix[a][i]);
        else if (first) d = 0.5 * F / m_lambda[c][i];
        else d = ((2.0 - cn) * m_du[c][i] + 2.0 * F / m_lambda[c][i]) / (2.0 + cn);
        m_du[c][i] = d;
        m_fprev[c][i] = F;
        s.u[a][i] = T(double(s.u[a][i]) + d);
        s.v[a][i] = fixed ? s.v_fix[a][i] : T(d / ddt);
      }
    ++m_iterations;
  }

  /// Nothing: the whole iteration happens before the force evaluation.
  template <class T>
  void after_force(NodeState<T>&, T) const noexcept {}

  /// Forgets the fictitious dynamics (increments and previous forces): the
  /// next iteration starts from rest, as at the first step.
  void restart() noexcept {
    for (auto& d : m_du) std::fill(d.begin(), d.end(), 0.0);
    m_iterations = 0;
    m_damping = 0.0;
    m_residual = 0.0;
  }

  /// Damping c_n of the last iteration (per fictitious unit time) [-].
  double damping() const noexcept { return m_damping; }
  /// Euclidean norm of the out-of-balance force f + m g of the free dofs
  /// at the start of the last iteration [N].
  double residual() const noexcept { return m_residual; }
  /// Iterations since prepare() or restart().
  long long iterations() const noexcept { return m_iterations; }
  /// Fictitious density lambda_ii of dof `a` (0, 1, 2 = x, y, z), for a
  /// fictitious step of 1 [N/m].
  const std::vector<double>& density(int a) const { return m_lambda[std::size_t(a)]; }

  /// Checkpoint: the state of the fictitious dynamics (last increments,
  /// previous forces, iteration count, damping, residual). The densities
  /// are not saved: prepare() recomputes them from the model.
  template <class O>
  void save(O& out) const {
    for (const auto& d : m_du) out.vec(d);
    for (const auto& f : m_fprev) out.vec(f);
    out.pod(std::int64_t(m_iterations));
    out.pod(m_damping);
    out.pod(m_residual);
  }
  /// Reads what save() wrote, for a prepared integrator of the same model.
  template <class I>
  void load(I& in) {
    const std::size_t n = m_lambda[0].size();
    for (auto& d : m_du) in.vec(d, n, "the ADR increments");
    for (auto& f : m_fprev) in.vec(f, n, "the ADR previous forces");
    m_iterations = (long long)in.template pod<std::int64_t>();
    m_damping = in.template pod<double>();
    m_residual = in.template pod<double>();
  }

private:
  void check_safety() const {
    detail::require(std::isfinite(safety) && safety >= 1.0, "AdaptiveDynamicRelaxation.safety", safety,
                    "must be >= 1: below 1 the fictitious density no longer bounds the stiffness and the "
                    "relaxation may diverge");
  }

  // Residual and damping c_n = 2 sqrt(u^T K u / u^T u) over the free dofs,
  // in a fixed summation order (blocks of `block` nodes, then the blocks).
  template <class T>
  void reduce(const NodeState<T>& s) {
    const std::size_t n = s.size(), nb = m_partial.size();
    const bool have_prev = m_iterations > 0;
#pragma omp parallel for if (n > detail::omp_min_items) schedule(static)
    for (std::size_t b = 0; b < nb; ++b) {
      double num = 0.0, den = 0.0, res = 0.0;
      const std::size_t end = std::min(n, (b + 1) * block);
      for (std::size_t i = b * block; i < end; ++i)
        for (int a = 0; a < 3; ++a) {
          if (s.fix[i] & (1u << a)) continue;
          const std::size_t c = std::size_t(a);
          const double F = double(s.f[a][i]) + double(s.mass[i]) * double(s.gravity[a]);
          const double u = double(s.u[a][i]);
          res += F * F;
          den += u * u;
          // Local stiffness estimate from the last increment (eq. 27).
          if (have_prev && m_du[c][i] != 0.0) {
            const double k = -(F - m_fprev[c][i]) / (m_lambda[c][i] * m_du[c][i]);
            if (k > 0.0) num += k * u * u;
          }
        }
      m_partial[b] = {num, den, res};
    }
    double num = 0.0, den = 0.0, res = 0.0;
    for (const auto& p : m_partial) {
      num += p[0];
      den += p[1];
      res += p[2];
    }
    m_residual = std::sqrt(res);
    m_damping = (have_prev && den > 0.0) ? 2.0 * std::sqrt(num / den) : 0.0;
  }

  std::array<std::vector<double>, 3> m_lambda;  // fictitious density, dt = 1 [N/m]
  std::array<std::vector<double>, 3> m_du;      // last increment dt v^{n-1/2} [m]
  std::array<std::vector<double>, 3> m_fprev;   // F^{n-1} [N]
  std::vector<std::array<double, 3>> m_partial;  // per-block sums (num, den, res)
  long long m_iterations = 0;
  double m_damping = 0.0;
  double m_residual = 0.0;
};

static_assert(Integrator<AdaptiveDynamicRelaxation, NodeState<double>>);
static_assert(Integrator<AdaptiveDynamicRelaxation, NodeState<float>>);

}  // namespace pdem
