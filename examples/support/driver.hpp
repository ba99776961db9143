#pragma once
/// What the two paper drivers (dc_test, crushable_stack) share: the common
/// options (resolution, time step, rate, precision, threads, output
/// directory, material overrides), the material and bond law they build,
/// the output directory check, and the main() skeleton that turns bad
/// options into a usage message and a non-zero exit.

#include "cli.hpp"
#include "json.hpp"
#include "ranks.hpp"

#include <pdem/pdem.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdem::examples {

/// Material parameters of the paper's compacted clay (docs/model.md 2.2, 5) and
/// the contact constants the paper leaves open (this library's defaults).
struct MaterialOptions {
  double E = 4.5e6;           ///< Young's modulus [Pa] (paper)
  double sigma_u = 18e3;      ///< bond-law tensile strength [Pa] (paper)
  double Gf = 12.0;           ///< fracture energy [J/m^2] (paper)
  double rho = 1900.0;        ///< density [kg/m^3] (not in the paper; docs/model.md 5)
  double nu = 0.25;           ///< contact Poisson ratio [-] (not in the paper)
  double restitution = 0.5;   ///< contact restitution [-] (not in the paper)
  double friction = 0.5;      ///< node-node Coulomb friction [-] (not in the paper)
  double wall_friction = 0.5; ///< wall-node friction [-] (DC: not in the paper; stack: 0)
  /// Micromodulus calibration: "continuum" c = 12 E / (pi delta^4), the
  /// value the paper's figures imply (c = 5.70e17 N/m^6 at h = D/64), or
  /// "lattice" (reproduces E on the cubic lattice, docs/model.md 2).
  std::string calibration = "continuum";
  /// How Gf sets the breaking stretch sc (SofteningRule): "paper" (sc =
  /// s0_PMB(Gf), the source paper's rule) or "energy-equivalent" (sc =
  /// s0_PMB(Gf)^2 / s1, the bonds dissipate Gf).
  std::string softening_rule = "paper";
};

/// Options every driver has.
struct RunOptions {
  int resolution = 24;          ///< nodes across the disc diameter [-]
  double dt = 0.0;              ///< time step [s]; 0 = dt_safety x stable estimate
  double dt_safety = 0.8;       ///< fraction of the stable time step [-]
  double rate = 0.0;            ///< wall speed [m/s]
  std::string precision = "double";
  int threads = 0;              ///< OpenMP threads; 0 = all
  double skin = 1.0;            ///< contact Verlet skin as a fraction of h (ContactConfig::skin) [-]; 1.0: fewest
                                ///< rebuilds after fracture (stack N = 16: 61 s CPU vs 71 s at 0.5), same results
  std::string contact_updates = "rows";  ///< ContactConfig::row_updates: "rows" (true) or "full" (false)
  std::string out;              ///< output directory
  int rebalance_every = 1000;   ///< under mpirun: steps between load-balance checks (0: never); a cost knob
  double rebalance_escape = 0.0;  ///< under mpirun: escape depth of those checks in spacings h (0: load only); a cost knob
  /// under mpirun: a triggered cut is made only if it pays for its ghosts at this many bond updates a ghost (0: always)
  double rebalance_ghost_weight = parallel::BalanceOptions{}.ghost_weight;
  std::string rebalance_cut = "auto";  ///< under mpirun: "auto" (the checks' triggers) or "always" (testing: every check cuts)
  MaterialOptions mat;
  bool dt_given = false, dt_safety_given = false;
};

inline bool positive(double v) { return v > 0.0; }
inline bool non_negative(double v) { return v >= 0.0; }

/// Registers the common options on `cli`.
inline void add_common_options(Cli& cli, RunOptions& o, const std::string& rate_help) {
  cli.integer("resolution", o.resolution, "nodes across the 50 mm diameter, even; h = D/N (the paper: 64)",
              [](int n) { return n >= 8 && n <= 400 && n % 2 == 0; },
              "must be an even integer in [8, 400] (so the 25 mm thickness holds a whole number of node layers)");
  cli.add("dt", "SECONDS", "time step [s]; default: dt-safety x the solver's stable estimate", "auto",
          [&o](std::string_view t) {
            o.dt = parse_double("dt", t);
            if (!(o.dt > 0.0)) throw UsageError("option --dt = " + std::string(t) + ": must be > 0");
            o.dt_given = true;
          });
  cli.add("dt-safety", "F", "time step as a fraction of the stable estimate, in (0, 1]", format_number(o.dt_safety),
          [&o](std::string_view t) {
            o.dt_safety = parse_double("dt-safety", t);
            if (!(o.dt_safety > 0.0 && o.dt_safety <= 1.0))
              throw UsageError("option --dt-safety = " + std::string(t) + ": must lie in (0, 1]");
            o.dt_safety_given = true;
          });
  cli.number("rate", o.rate, rate_help, positive, "must be > 0");
  cli.choice("precision", o.precision, "floating-point type of the solver state", {"float", "double"});
  cli.integer("threads", o.threads, "OpenMP threads (0: all available)", [](int n) { return n >= 0; },
              "must be >= 0");
  cli.number("contact-skin", o.skin,
             "Verlet skin of the contact lists as a fraction of h: lists hold pairs closer than h (1 + skin) and "
             "are rebuilt when a node has moved skin h / 2 (a cost knob: results do not depend on it)",
             [](double v) { return v > 0.0 && v <= 2.0; }, "must lie in (0, 2]");
  cli.choice("contact-updates", o.contact_updates,
             "how the contact lists follow a few fast nodes: rows = re-list only their rows, full = rebuild every "
             "list (a cost knob: results are bitwise the same)",
             {"rows", "full"});
  cli.integer("rebalance-every", o.rebalance_every,
              "under mpirun: check the ranks' load every N steps and move the run to a new cut when it drifted "
              "(0: never; a cost knob: results are bitwise the same)",
              [](int n) { return n >= 0; }, "must be >= 0");
  cli.number("rebalance-escape", o.rebalance_escape,
             "under mpirun: those checks also cut anew when more nodes than after the last cut lie deeper than this "
             "many spacings h inside another rank's box (0: never; a cost knob: results are bitwise the same)",
             non_negative, "must be >= 0");
  cli.number("rebalance-ghost-weight", o.rebalance_ghost_weight,
             "under mpirun: a cut those triggers call for is made only if it lowers the heaviest rank's work plus "
             "this many bond updates a ghost by 5 % (0: every triggered cut is made; a cost knob: results are "
             "bitwise the same)",
             non_negative, "must be >= 0");
  cli.choice("rebalance-cut", o.rebalance_cut,
             "under mpirun: auto = those checks cut when a trigger fires; always = (testing) every check cuts anew "
             "at the current positions and load (results are bitwise the same)",
             {"auto", "always"});
  cli.choice("out", o.out, "output directory (created if missing)", {});
  cli.number("E", o.mat.E, "Young's modulus [Pa]", positive, "must be > 0");
  cli.number("sigma-u", o.mat.sigma_u, "tensile strength of the bond law [Pa] (s1 = sigma_u / E)", positive,
             "must be > 0");
  cli.number("Gf", o.mat.Gf, "fracture energy [J/m^2] (sets the breaking stretch sc)", positive, "must be > 0");
  cli.number("rho", o.mat.rho, "density [kg/m^3] (the paper gives none)", positive, "must be > 0");
  cli.number("nu", o.mat.nu, "Poisson ratio of the Hertz-Mindlin contact [-]",
             [](double v) { return v > -1.0 && v < 0.5; }, "must lie in (-1, 0.5)");
  cli.number("restitution", o.mat.restitution, "contact coefficient of restitution [-]",
             [](double v) { return v > 0.0 && v <= 1.0; }, "must lie in (0, 1]");
  cli.number("friction", o.mat.friction, "Coulomb friction between nodes (fragments) [-]", non_negative,
             "must be >= 0");
  cli.number("wall-friction", o.mat.wall_friction, "Coulomb friction between nodes and walls [-]", non_negative,
             "must be >= 0");
  cli.choice("calibration", o.mat.calibration,
             "micromodulus: continuum 12E/(pi delta^4) as the paper, or lattice (exact E on the cubic lattice)",
             {"continuum", "lattice"});
  cli.choice("softening-rule", o.mat.softening_rule,
             "how Gf sets the breaking stretch: paper = the source paper's sc = s0_PMB(Gf) (bonds dissipate "
             "(s1/s0) Gf); energy-equivalent = sc = s0_PMB(Gf)^2 / s1 (bonds dissipate Gf)",
             {"paper", "energy-equivalent"});
}

/// Checks option combinations the table cannot.
inline void check_common(const RunOptions& o) {
  if (o.dt_given && o.dt_safety_given) throw UsageError("give --dt or --dt-safety, not both");
}

/// The disc material (density and contact constants).
inline Material make_material(const MaterialOptions& m) {
  Material mat;
  mat.E = m.E;
  mat.rho = m.rho;
  mat.nu = m.nu;
  mat.restitution = m.restitution;
  mat.friction = m.friction;
  return mat;
}

/// The rule --softening-rule names.
inline SofteningRule softening_rule(const MaterialOptions& m) {
  return m.softening_rule == "energy-equivalent" ? SofteningRule::energy_equivalent : SofteningRule::paper;
}

/// The paper's bond law: bilinear softening from (E, sigma_u, Gf) with
/// delta = 3h, under the rule of --softening-rule (docs/model.md).
template <class T>
BilinearSoftening<T> make_law(const MaterialOptions& m, double h) {
  const Horizon hz(h, 3.0);
  return BilinearSoftening<T>::from_material(m.E, m.sigma_u, m.Gf, hz, softening_rule(m),
                                             m.calibration == "lattice" ? Calibration::lattice
                                                                        : Calibration::continuum);
}

/// Sets the OpenMP thread count (0 = leave the default). Returns the count in use.
inline int set_threads(int n) {
#ifdef _OPENMP
  if (n > 0) omp_set_num_threads(n);
#else
  (void)n;
#endif
  return pdem::detail::max_threads();
}

/// Creates `dir` and checks that a file can be written in it. Throws
/// pdem::IoError naming the directory otherwise.
inline std::filesystem::path prepare_output_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path p(dir);
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec || !fs::is_directory(p))
    throw IoError(p, "cannot create the output directory '" + dir + "'" +
                             (ec ? ": " + ec.message() : std::string(": a file of that name exists")));
  const fs::path probe = p / ".pdem_write_probe";
  std::FILE* f = std::fopen(probe.string().c_str(), "w");
  if (!f) throw IoError(p, "the output directory '" + dir + "' is not writable");
  std::fclose(f);
  fs::remove(probe, ec);
  return p;
}

/// Every parameter of a run, for summary.json: the options, and the bond
/// law's constants as the solver holds them (`law`, in the run's precision).
template <class Law>
Json parameters_json(const RunOptions& o, const Law& law, double h, double dt, double stable_dt, int threads) {
  Json p = Json::object();
  p["resolution"] = o.resolution;
  p["h_m"] = h;
  p["horizon_m"] = 3.0 * h;
  p["m_ratio"] = 3.0;
  p["dt_s"] = dt;
  p["stable_dt_s"] = stable_dt;
  p["dt_safety"] = o.dt_given ? dt / stable_dt : o.dt_safety;
  p["rate_m_per_s"] = o.rate;
  p["precision"] = o.precision;
  p["threads"] = threads;
  p["ranks"] = ranks().size();  // MPI ranks (mpirun -np; 1 without)
  p["rebalance_every"] = o.rebalance_every;
  p["rebalance_escape_h"] = o.rebalance_escape;
  p["rebalance_ghost_weight"] = o.rebalance_ghost_weight;
  p["rebalance_cut"] = o.rebalance_cut;
  p["contact_skin"] = o.skin;
  p["contact_updates"] = o.contact_updates;
  p["E_Pa"] = o.mat.E;
  p["sigma_u_Pa"] = o.mat.sigma_u;
  p["Gf_J_per_m2"] = o.mat.Gf;
  p["rho_kg_per_m3"] = o.mat.rho;
  p["nu"] = o.mat.nu;
  p["restitution"] = o.mat.restitution;
  p["friction"] = o.mat.friction;
  p["wall_friction"] = o.mat.wall_friction;
  p["calibration"] = o.mat.calibration;
  p["softening_rule"] = o.mat.softening_rule;
  p["s1"] = double(law.s1);
  p["sc"] = double(law.sc);
  p["sc_over_s1"] = double(law.sc) / double(law.s1);
  p["micromodulus_N_per_m6"] = double(law.c);
  p["bond_fracture_energy_J_per_m2"] = law.fracture_energy();
  p["gravity_m_per_s2"] = -9.81;
  return p;
}

/// The command line as one string (for summary.json).
inline std::string command_line(int argc, const char* const* argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) {
    if (k > 0) s.push_back(' ');
    s.append(argv[k]);
  }
  return s;
}

/// The solver configuration of the paper drivers: gravity along -z, the
/// time step and the contact lists as the options say.
inline SolverConfig solver_config(const RunOptions& o) {
  SolverConfig cfg;
  cfg.gravity = Vec3d(0.0, 0.0, -9.81);
  cfg.dt = o.dt_given ? o.dt : 0.0;
  cfg.dt_safety = o.dt_safety;
  cfg.contact.skin = o.skin;
  cfg.contact.row_updates = o.contact_updates == "rows";
  return cfg;
}

/// A driver's wall clock: the time since it started, and the set-up time.
struct WallClock {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double setup_s = 0.0;
  double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
  void setup_done() { setup_s = now(); }
};

/// The summary.json fields every driver writes: what ran (scene, status,
/// version, command, size) and what it cost (steps, contact rebuilds and
/// their causes, simulated, wall, set-up and CPU time), with the energy
/// account `energy` and the run's `parameters`.
template <class S>
Json run_summary(const std::string& scene, const std::string& status, int argc, const char* const* argv,
                 int resolution, const S& s, long long steps_planned, const WallClock& clock, Json parameters,
                 Json energy) {
  Json j = Json::object();
  j["scene"] = scene;
  j["status"] = status;
  j["pdem_version"] = version_string;
  j["command"] = command_line(argc, argv);
  j["resolution"] = resolution;
  j["nodes"] = s.num_nodes();
  j["bonds"] = s.num_bonds();
  j["steps"] = s.step_count();
  j["steps_planned"] = steps_planned;
  j["contact_rebuilds"] = s.contact_rebuilds();  // of this process (a resumed run counts from the resume)
  // Of this process, under mpirun (0 serially): the checks, the cuts that
  // moved nodes, the checks whose escape or load trigger fired, those whose
  // cut would not have paid for its ghosts, and their cost.
  const auto& bal = ranks().balance_counts();
  j["rebalance_cuts"] = bal.cuts;
  j["rebalance"] = Json{{"checks", bal.checks},       {"cuts", bal.cuts},
                        {"by_escape", bal.by_escape}, {"by_drift", bal.by_drift},
                        {"declined", bal.declined},   {"nodes_moved", bal.nodes_moved},
                        {"time_s", bal.seconds}};
  const RebuildCauses c = s.contact_rebuild_causes();
  j["contact_rebuild_causes"] = Json{{"requested", c.requested}, {"wall", c.wall}, {"new_candidate", c.new_candidate},
                                     {"moved", c.moved}, {"of_which_row_updates", c.row_updates}};
  j["simulated_time_s"] = s.time();
  j["wall_time_s"] = clock.now();
  j["setup_time_s"] = clock.setup_s;
  // All threads; wall time >> cpu time / threads means a shared machine.
  j["cpu_time_s"] = double(std::clock()) / CLOCKS_PER_SEC;
  j["parameters"] = std::move(parameters);
  j["energy"] = std::move(energy);
  return j;
}

/// main() of a driver: parses `cli` (usage + exit 2 on a bad option,
/// usage + exit 0 on --help), runs `check()` for option combinations, then
/// `run()`, turning an exception into a message and exit 1.
template <class Check, class Run>
int driver_main(Cli& cli, int argc, const char* const* argv, Check&& check, Run&& run) {
  try {
    if (!cli.parse(argc, argv)) {
      std::cout << cli.usage();
      return 0;
    }
    check();
  } catch (const UsageError& e) {
    std::cerr << cli.program() << ": " << e.what() << "\n\n" << cli.usage();
    return 2;
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::cerr << cli.program();
    if (ranks().distributed()) std::cerr << " (rank " << ranks().rank() << ")";
    std::cerr << ": error: " << e.what() << "\n";
    if (ranks().distributed()) ranks().abort(1);  // the other ranks would wait for this one
    return 1;
  }
}

}  // namespace pdem::examples
