#pragma once
/// The energy account of a run (docs/model.md, "Energy account"): work put
/// in by walls, prescribed dofs and gravity; kinetic, bond and contact
/// energy; dissipation by bond damage, contact damping and Coulomb sliding;
/// and the residual that says how well the balance closes.

#include <pdem/bond/bilinear_softening.hpp>
#include <pdem/bond/kinematics.hpp>
#include <pdem/contact/hertz_mindlin.hpp>
#include <pdem/detail/parallel.hpp>
#include <pdem/integrate/node_state.hpp>
#include <pdem/types.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace pdem {

/// Energy balance of a solver run since its first step (or the last
/// Solver::reset_energy_account()), from Solver::energy_account() [J].
///
///     residual = work_in() - (stored() - stored_initial + dissipated())
///
/// Work is integrated consistently with velocity Verlet: the trapezoidal
/// rule over each step's drift, and the kinetic terms are the scheme's own
/// (shadow) kinetic energy 1/2 m v(n-1/2) . v(n+1/2) = 1/2 m (v^2 - (dt a / 2)^2),
/// for which the discrete work-energy identity is exact. The residual is
/// then the integration error of the bond and contact laws (zero to
/// rounding for forces linear along the step), or energy a term creates.
/// Exact for VelocityVerlet. An integrator that damps and says how much
/// (`kick_dissipation`, LocalDampingVerlet) has it in `local_damping`; the
/// damping of one that does not (dynamic relaxation) is in the residual.
struct EnergyAccount {
  double time = 0.0;                 ///< simulated time [s]
  long long steps = 0;               ///< steps accounted
  // ---- work put in, since the start [J]
  std::vector<double> wall_work;     ///< per wall: time integral of (force of the wall on the nodes) . (wall velocity)
  double prescribed_work = 0.0;      ///< prescribed-velocity dofs: integral of support reaction . prescribed velocity
  double gravity_work = 0.0;         ///< sum m g . (u - u_start)
  // ---- stored, now [J]
  double kinetic = 0.0;              ///< translational, Verlet's 1/2 m v(n-1/2).v(n+1/2) (plain 1/2 m v^2: Solver::diagnostics())
  double rotational = 0.0;           ///< rotation of free nodes, same form with I = 2/5 m R^2 and the contact torque
  double bond = 0.0;                 ///< recoverable bond energy (Solver::elastic_energy())
  double contact_normal = 0.0;       ///< Hertz: 2/5 Fn_elastic dn = 8/15 E* sqrt(R*) dn^(5/2) per contact
  double contact_tangential = 0.0;   ///< Mindlin spring |ft|^2 / (2 St) per contact
  double stored_initial = 0.0;       ///< kinetic + rotational + bond + contact at the start
  // ---- dissipated, since the start [J]
  double bond_damage = 0.0;          ///< bilinear: envelope area minus secant energy; PMB: bond energy at breakage
  double contact_normal_damping = 0.0;      ///< normal dashpot power
  double contact_tangential_damping = 0.0;  ///< tangential dashpot power while sticking
  /// Coulomb sliding: the work of the relative tangential motion against the
  /// tangential forces, minus what the Mindlin springs store and the
  /// tangential dashpots take (the slider of the spring-dashpot-slider).
  double friction = 0.0;
  /// The part of `friction` that is not -Ft . vt while sliding: the spring
  /// energy lost when a contact starts to slide, and the incremental law's
  /// stiffness-change term |ft|^2 dSt / (2 St^2) (> 0: lost; < 0: created).
  double friction_unstored = 0.0;
  double local_damping = 0.0;        ///< integrator damping, when the integrator reports it (0 otherwise)

  double wall_work_total() const noexcept {
    double w = 0.0;
    for (double x : wall_work) w += x;
    return w;
  }
  /// All work put in [J].
  double work_in() const noexcept { return wall_work_total() + prescribed_work + gravity_work; }
  /// Stored energy now [J].
  double stored() const noexcept { return kinetic + rotational + bond + contact_normal + contact_tangential; }
  /// Dissipated energy since the start [J].
  double dissipated() const noexcept {
    return bond_damage + contact_normal_damping + contact_tangential_damping + friction + local_damping;
  }
  /// work_in - (stored - stored_initial + dissipated) [J]; > 0: energy lost unaccounted, < 0: created.
  double residual() const noexcept { return work_in() - (stored() - stored_initial + dissipated()); }

  /// The account as a CSV row [s, J], in the order of energy_columns():
  /// the time, each wall's work, then the other terms and the residual.
  std::vector<double> values() const {
    std::vector<double> v = {time};
    v.insert(v.end(), wall_work.begin(), wall_work.end());
    v.insert(v.end(), {prescribed_work, gravity_work, work_in(), kinetic, rotational, bond, contact_normal,
                       contact_tangential, bond_damage, contact_normal_damping, contact_tangential_damping, friction,
                       friction_unstored, local_damping, residual()});
    return v;
  }
};

/// CSV column names of EnergyAccount::values() for solver `s` (docs/outputs.md,
/// "Energy columns"): energy_time_s, one work_<wall>_wall_J per wall, then
/// the other terms and energy_residual_J.
template <class S>
std::vector<std::string> energy_columns(const S& s) {
  std::vector<std::string> c = {"energy_time_s"};
  if constexpr (S::contact_type::enabled)
    for (std::size_t w = 0; w < s.num_walls(); ++w) c.push_back("work_" + s.wall(int(w)).name + "_wall_J");
  c.insert(c.end(), {"work_prescribed_J", "work_gravity_J", "work_in_J", "kinetic_verlet_J", "rotational_J",
                     "bond_energy_J", "contact_normal_energy_J", "contact_tangential_energy_J", "dissipated_bonds_J",
                     "dissipated_normal_damping_J", "dissipated_tangential_damping_J", "dissipated_friction_J",
                     "friction_unstored_J", "dissipated_local_damping_J", "energy_residual_J"});
  return c;
}

namespace detail {

/// Energy dissipated by a bond of damage d, per unit reference length and
/// per V_i V_j [J/m^7]: the area under the envelope up to the largest
/// stretch s* (s* = s1 sc / (sc - d (sc - s1))) minus the secant energy
/// left at s*, c s1 sc (s* - s1) / (2 (sc - s1)); c s1 sc / 2 once broken.
/// With s* - s1 = s1 d (sc - s1) / (sc - d (sc - s1)) that is
/// c s1^2 sc d / (2 (sc - d (sc - s1))), evaluated so: the difference
/// s* - s1 of a barely damaged bond would cancel most of its digits (7 of
/// 16 at d = 1e-9).
template <class T>
double damage_dissipation(const BilinearSoftening<T>& law, float d) {
  if (!(d > 0.0f)) return 0.0;
  const double c = double(law.c), s1 = double(law.s1), sc = double(law.sc), dd = std::min(1.0, double(d));
  return c * s1 * s1 * sc * dd / (2.0 * (sc - dd * (sc - s1)));
}

/// True for bond laws whose history holds the dissipated energy
/// (damage_dissipation); the others (PMB) dissipate what a bond holds when it breaks.
template <class Law>
inline constexpr bool damage_history = requires(const Law& l, typename Law::history_type h) {
  { damage_dissipation(l, h) };
};

/// Energy a bond breaking between stretches s0 and s1 in one step
/// dissipates beyond what its history accounts for, per unit length and
/// V_i V_j [J/m^7] (EnergyLedger::detect_breaks).
template <class Law>
double break_dissipation(const Law& law, double s0, double s1) {
  using T = typename Law::scalar_type;
  if constexpr (damage_history<Law>) {
    const float d0 = s0 > double(law.s1) ? float(law.envelope_damage(T(s0))) : 0.0f;
    const double f0 = double(law.force(T(s0), d0));
    return 0.5 * f0 * s1 - (damage_dissipation(law, 1.0f) - damage_dissipation(law, d0));
  } else {
    return 0.5 * double(law.force(T(s0), Law::intact_history())) * s1;
  }
}

/// The running part of the energy account, owned by the solver: what must
/// be integrated step by step (wall and support work, contact dissipation,
/// energy of PMB bonds at breakage) and the values at the start. Every sum
/// is exact (detail::exact_sums), so it depends neither on the thread
/// count nor, in a distributed run (Solver::distribute), on the ranks:
/// each rank sums its own nodes and contact rows, and the sums are merged
/// over the ranks (collective: every rank steps and reports together). It
/// only reads the solver, so it never changes the run.
class EnergyLedger {
public:
  /// Forgets everything: the next step starts a new account.
  void reset() { *this = EnergyLedger{}; }
  bool started() const noexcept { return m_started; }

  /// Start of a step, forces current. `refreshed`: they were re-evaluated
  /// (state changed between steps), so the previous-step values are taken anew.
  template <class S>
  void begin_step(const S& s, bool refreshed) {
    if (!m_started) {
      start(s);
    } else if (refreshed) {
      m_pres_prev = support_power(s);
      sync_walls(s, false);
    }
    kick_losses(s);  // the step's first half kick
  }

  /// After the step's force evaluation (forces, positions and walls at the
  /// end of the step, velocities at its middle, as the contact law saw them).
  template <class S>
  void after_force(const S& s) {
    const double dt = s.dt();
    sync_walls(s, true);
    const double P = support_power(s);
    m_pres += 0.5 * dt * (P + m_pres_prev);
    m_pres_prev = P;
    if constexpr (S::contact_type::enabled) {
      const auto d = contact_sums<true>(s);
      m_dn += dt * d[2];
      m_dt += dt * d[3];
      m_slide += dt * d[4];
      m_tw += dt * d[5];
    }
    detect_breaks(s);
    kick_losses(s);  // the step's second half kick
    ++m_steps;
  }

  /// The account now.
  template <class S>
  EnergyAccount report(const S& s) const {
    EnergyAccount a;
    a.time = s.time();
    a.steps = m_steps;
    const Stored st = stored(s);
    a.kinetic = st.kin;
    a.rotational = st.rot;
    a.bond = st.bond;
    a.contact_normal = st.cn;
    a.contact_tangential = st.ct;
    if (!m_started) {  // nothing integrated yet: the start is now
      a.wall_work.assign(wall_count(s), 0.0);
      a.stored_initial = a.stored();
      return a;
    }
    a.wall_work = m_wall_work;
    a.prescribed_work = m_pres;
    a.gravity_work = gravity_potential(s) - m_grav0;
    a.stored_initial = m_stored0;
    a.bond_damage = st.damage - m_damage0 + m_breaks;
    a.contact_normal_damping = m_dn;
    a.contact_tangential_damping = m_dt;
    a.friction = m_tw - (st.ct - m_ct0) - m_dt;
    a.friction_unstored = a.friction - m_slide;
    a.local_damping = m_local;
    return a;
  }

  /// Checkpoint: writer `o` with o.pod(x), o.vec(v) (pdem::io::detail::Out).
  template <class O>
  void save(O& o) const {
    o.pod(std::uint8_t(m_started));
    o.pod(m_steps);
    for (double x : {m_grav0, m_stored0, m_damage0, m_ct0, m_pres, m_pres_prev, m_dn, m_dt, m_slide, m_tw, m_breaks, m_local}) o.pod(x);
    for (const auto* v : {&m_wall_work, &m_wall_prev}) {
      o.pod(std::uint64_t(v->size()));
      o.vec(*v);
    }
    o.pod(std::uint64_t(m_prev_intact.size()));
    o.vec(m_prev_intact);
    o.pod(std::uint64_t(m_broken.size()));
    o.vec(m_broken);
  }
  /// Reads what save() wrote (reader `in`, pdem::io::detail::In).
  template <class I>
  void load(I& in) {
    m_started = in.template pod<std::uint8_t>() != 0;
    m_steps = in.template pod<long long>();
    for (double* x : {&m_grav0, &m_stored0, &m_damage0, &m_ct0, &m_pres, &m_pres_prev, &m_dn, &m_dt, &m_slide, &m_tw, &m_breaks, &m_local})
      *x = in.template pod<double>();
    // Each vector is preceded by its length (walls, nodes, bonds or 0).
    const auto n = [&](auto& v, const char* what) { in.vec(v, std::size_t(in.template pod<std::uint64_t>()), what); };
    n(m_wall_work, "the energy account's walls");
    n(m_wall_prev, "the energy account's walls");
    n(m_prev_intact, "the energy account's intact counts");
    n(m_broken, "the energy account's broken bonds");
  }

private:
  // What the integrator's next half kick dissipates, when it says
  // (LocalDampingVerlet::kick_dissipation); the state is the one the kick
  // will see (forces current, velocities before the kick).
  // Whether node i is this rank's (every node in a serial run).
  template <class S>
  static auto mine(const S& s) {
    const std::uint8_t* own = s.owned_nodes().empty() ? nullptr : s.owned_nodes().data();
    return [own](std::size_t i) { return !own || own[i] != 0; };
  }

  template <class S>
  void kick_losses(const S& s) {
    using T = typename S::scalar_type;
    if constexpr (requires { s.integrator().kick_dissipation(s.state(), T(0)); })
      m_local += s.integrator().kick_dissipation(s.state(), T(0.5 * s.dt()));
  }

  struct Stored {
    double kin = 0, rot = 0, bond = 0, cn = 0, ct = 0, damage = 0;
  };

  template <class S>
  void start(const S& s) {
    m_started = true;
    m_steps = 0;
    m_grav0 = gravity_potential(s);
    const Stored st = stored(s);
    m_stored0 = st.kin + st.rot + st.bond + st.cn + st.ct;
    m_damage0 = st.damage;
    m_ct0 = st.ct;
    m_pres = 0.0;
    m_pres_prev = support_power(s);
    m_dn = m_dt = m_slide = m_tw = m_breaks = m_local = 0.0;
    m_wall_work.clear();
    m_wall_prev.clear();
    sync_walls(s, false);
    {
      const auto& in = s.intact_bonds();
      m_prev_intact.assign(in.begin(), in.end());
      const auto& h = s.bond_history();
      m_broken.resize(h.size());
      for (std::size_t k = 0; k < h.size(); ++k) m_broken[k] = S::law_type::is_broken(h[k]) ? 1 : 0;
    }
  }

  template <class S>
  static std::size_t wall_count(const S& s) {
    if constexpr (S::contact_type::enabled) return s.num_walls();
    else return 0;
  }

  // Per wall: force by the nodes on the wall and displacement (6 doubles);
  // the step's work is the trapezoid -(F_prev + F) / 2 . (d - d_prev).
  template <class S>
  void sync_walls(const S& s, bool integrate) {
    if constexpr (S::contact_type::enabled) {
      const std::size_t nw = s.num_walls();
      while (m_wall_work.size() < nw) {  // a wall added after the start works from then on
        const int id = int(m_wall_work.size());
        m_wall_work.push_back(0.0);
        const Vec3d F = s.wall_force(id), d = s.wall_position(id) - s.wall(id).point;
        for (int c = 0; c < 3; ++c) m_wall_prev.push_back(F[c]);
        for (int c = 0; c < 3; ++c) m_wall_prev.push_back(d[c]);
      }
      for (std::size_t w = 0; w < nw; ++w) {
        const Vec3d F = s.wall_force(int(w)), d = s.wall_position(int(w)) - s.wall(int(w)).point;
        double* prev = m_wall_prev.data() + 6 * w;
        if (integrate) {
          const Vec3d Fp(prev[0], prev[1], prev[2]), dp(prev[3], prev[4], prev[5]);
          m_wall_work[w] += -0.5 * (F + Fp).dot(d - dp);
        }
        for (int c = 0; c < 3; ++c) {
          prev[c] = F[c];
          prev[3 + c] = d[c];
        }
      }
    }
  }

  // Power of the supports of the prescribed dofs [W]: each holds its dof at
  // constant velocity against the force f + m g on it.
  template <class S>
  static double support_power(const S& s) {
    const auto& st = s.state();
    auto e = exact_sums_in<1>(st.size(), st.spans, [&](std::size_t i, std::array<double, 1>& acc) {
      if (!st.fix[i]) return;
      for (int c = 0; c < 3; ++c)
        if (st.fix[i] & (1u << c))
          acc[0] -= (double(st.f[c][i]) + double(st.mass[i]) * double(st.gravity[c])) * double(st.v_fix[c][i]);
    });
    return reduce_exact(e, s.communicator())[0];
  }

  template <class S>
  static double gravity_potential(const S& s) {
    const auto& st = s.state();
    const double g[3] = {double(st.gravity[0]), double(st.gravity[1]), double(st.gravity[2])};
    if (g[0] == 0.0 && g[1] == 0.0 && g[2] == 0.0) return 0.0;
    auto e = exact_sums_in<1>(st.size(), st.spans, [&](std::size_t i, std::array<double, 1>& acc) {
      acc[0] += double(st.mass[i]) * (g[0] * double(st.u.x[i]) + g[1] * double(st.u.y[i]) + g[2] * double(st.u.z[i]));
    });
    return reduce_exact(e, s.communicator())[0];
  }

  // Contact sums over the rows of the last evaluation: stored normal and
  // tangential energy, and (Power) the dissipated powers. A force evaluated
  // at step n+1 works in velocity Verlet's two kicks that use it by exactly
  // dt F . v(n+1) (the half-kicked velocity, v(n+1/2) + dt/2 a(n+1)), so the
  // powers take the contact points' relative velocity at n+1.
  template <bool Power, class S>
  static std::array<double, 6> contact_sums(const S& s) {
    using T = typename S::scalar_type;
    using vec = Eigen::Matrix<T, 3, 1>;
    const auto& st = s.state();
    const T hk = T(0.5 * s.dt());
    const auto& tq = s.contact_torque();
    const auto& in = s.intact_bonds();
    const auto& law = s.contact_law();
    const std::vector<double>& rad = s.radius();
    // Translational and angular acceleration of node i (0 on prescribed
    // dofs; only free nodes rotate).
    auto lin = [&](std::size_t i) {
      vec a;
      for (int c = 0; c < 3; ++c) a[c] = (st.fix[i] & (1u << c)) ? T(0) : st.f[c][i] * st.inv_mass[i] + st.gravity[c];
      return a;
    };
    auto rot = [&](std::size_t i) -> vec {
      if (in[i] != 0) return vec::Zero();
      const T r = T(rad[i]);
      return (T(2.5) * st.inv_mass[i] / (r * r)) * vec(tq.x[i], tq.y[i], tq.z[i]);
    };
    // A row is its node's (the first node of its pairs, or a wall's node).
    const auto own = mine(s);
    const std::size_t n = st.size();
    auto take = [&](std::size_t r) {
      const std::size_t key = s.contact_row_key(r);
      return own(key < n ? key : key % n);  // (no division for the pair rows)
    };
    auto e = exact_sums<6>(s.num_contact_rows(), take, [&](std::size_t r, std::array<double, 6>& acc) {
      s.visit_contact_row(r, [&](const auto& pc, T Rs, T dn, const vec& n, const vec& vrel, const vec& F, const vec& ft,
                                 index_t i, index_t j) {
        vec v = vrel;
        if constexpr (Power) {
          // vrel = v_i - v_j - (r_i omega_i + r_j omega_j) x n (v_j, omega_j: 0 for a wall).
          vec d = lin(std::size_t(i)), w = T(rad[std::size_t(i)]) * rot(std::size_t(i));
          if (j >= 0) {
            d -= lin(std::size_t(j));
            w += T(rad[std::size_t(j)]) * rot(std::size_t(j));
          }
          v += hk * (d - w.cross(n));
        }
        const ContactTerms c = contact_terms_of(law, pc, Rs, dn, n, v, F, ft);
        acc[0] += c.normal;
        acc[1] += c.tangential;
        if constexpr (Power) {
          acc[2] += c.p_normal;
          acc[3] += c.p_tangential;
          acc[4] += c.p_slide;
          acc[5] += c.p_tangential_work;
        }
      });
    });
    return reduce_exact(e, s.communicator());
  }

  template <class S>
  static Stored stored(const S& s) {
    Stored o;
    const auto& st = s.state();
    const double h = 0.5 * s.dt();
    auto k = exact_sums_in<1>(st.size(), st.spans, [&](std::size_t i, std::array<double, 1>& acc) {
      const double m = double(st.mass[i]);
      for (int c = 0; c < 3; ++c) {
        const double v = double(st.v[c][i]);
        const double a = (st.fix[i] & (1u << c)) ? 0.0 : double(st.f[c][i]) / m + double(st.gravity[c]);
        acc[0] += 0.5 * m * (v * v - h * h * a * a);
      }
    });
    o.kin = reduce_exact(k, s.communicator())[0];
    // Bond energy and, for damage laws, the dissipation: one pass over the bonds.
    using Law = typename S::law_type;
    const auto& laws = s.laws();
    const auto& hist = s.bond_history();
    const auto b = s.template bond_sums<2>([&](std::size_t i, std::size_t kk, double sb, std::array<double, 2>& g) {
      const Law& law = laws[std::size_t(st.body[i])];
      g[0] = double(law.energy(typename Law::scalar_type(sb), hist[kk]));
      if constexpr (damage_history<Law>) g[1] = hist[kk] > 0.0f ? damage_dissipation(law, hist[kk]) : 0.0;
    });
    o.bond = b[0];
    o.damage = b[1];
    if constexpr (S::contact_type::enabled) {
      const auto& w = s.angular_velocity();
      const auto& tq = s.contact_torque();
      const auto& in = s.intact_bonds();
      const std::vector<double>& rad = s.radius();
      auto r = exact_sums_in<1>(st.size(), st.spans, [&](std::size_t i, std::array<double, 1>& acc) {
        if (in[i] != 0) return;
        const double I = 0.4 * double(st.mass[i]) * rad[i] * rad[i];
        for (int c = 0; c < 3; ++c) {
          const double om = double(w[c][i]), al = double(tq[c][i]) / I;
          acc[0] += 0.5 * I * (om * om - h * h * al * al);
        }
      });
      o.rot = reduce_exact(r, s.communicator())[0];
      const auto c = contact_sums<false>(s);
      o.cn = c[0];
      o.ct = c[1];
    }
    return o;
  }

  // A bond that broke in this step dissipates 1/2 f(s_prev) s_now per unit
  // length and V_i V_j: the trapezoid of its last force over the step (the
  // stretches at the start and the end of the step, u_prev = u - dt v(n+1/2)),
  // so that the balance closes. For PMB that is all it dissipates; for a
  // damage law (damage_dissipation) it is the difference from the continuous
  // envelope's D(1) - D(d_prev), which a bond that overshoots sc within a step
  // exceeds (d_prev: the envelope's damage at s_prev, monotonic loading).
  template <class S>
  void detect_breaks(const S& s) {
    using Law = typename S::law_type;
    const auto& st = s.state();
    const auto& in = s.intact_bonds();
    const auto& fam = s.families();
    const auto& hist = s.bond_history();
    const auto& laws = s.laws();
    const double dt = s.dt();
    auto e = exact_sums_in<1>(st.size(), st.spans, [&](std::size_t i, std::array<double, 1>& acc) {
      if (in[i] == m_prev_intact[i]) return;
      m_prev_intact[i] = in[i];
      const Law& law = laws[std::size_t(st.body[i])];
      for (offset_t kk = fam.offsets[i]; kk < fam.offsets[i + 1]; ++kk) {
        const std::size_t k = std::size_t(kk);
        if (m_broken[k] || !Law::is_broken(hist[k])) continue;
        m_broken[k] = 1;
        const std::size_t j = std::size_t(fam.neighbors[k]);
        const Vec3d xi = st.X.get(j) - st.X.get(i), du = st.u.get(j) - st.u.get(i), dv = st.v.get(j) - st.v.get(i);
        const double l0 = xi.norm();
        const double s1 = detail::stretch((xi + du).norm(), l0), s0 = detail::stretch((xi + du - dt * dv).norm(), l0);
        acc[0] += 0.5 * break_dissipation(law, s0, s1) * l0 * s.reference_bond_weight(i, k) * double(st.volume[i]);
      }
    });
    m_breaks += reduce_exact(e, s.communicator())[0];
  }

public:
  /// After Solver::gather_state: the other ranks' nodes' intact counts and
  /// broken bonds as their owners accounted them at the end of the step
  /// (detect_breaks leaves both equal to the state's), so that a
  /// checkpoint holds the serial run's ledger.
  template <class S>
  void gathered(const S& s) {
    if (!m_started) return;
    const auto own = mine(s);
    const auto& in = s.intact_bonds();
    const auto& fam = s.families();
    const auto& h = s.bond_history();
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (own(i)) continue;
      m_prev_intact[i] = in[i];
      for (offset_t k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k)
        m_broken[std::size_t(k)] = S::law_type::is_broken(h[std::size_t(k)]) ? 1 : 0;
    }
  }

private:
  bool m_started = false;
  long long m_steps = 0;
  double m_grav0 = 0.0, m_stored0 = 0.0, m_damage0 = 0.0, m_ct0 = 0.0;
  double m_pres = 0.0, m_pres_prev = 0.0;
  double m_dn = 0.0, m_dt = 0.0, m_slide = 0.0, m_tw = 0.0, m_breaks = 0.0;
  double m_local = 0.0;  // integrator (local) damping, Integ::kick_dissipation
  std::vector<double> m_wall_work, m_wall_prev;  // m_wall_prev: per wall F (3) and displacement (3)
  std::vector<index_t> m_prev_intact;            // PMB: intact counts at the last step
  std::vector<std::uint8_t> m_broken;            // PMB: bonds already accounted as broken
};

}  // namespace detail
}  // namespace pdem
