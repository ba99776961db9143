// pdem's side of the LAMMPS speed comparison (bench/compare_lammps/README.md
// defines the cases and this interface):
//
//   pdem_peer --case pd  --nodes-per-side N --steps 200 --threads T [--contact on]
//   pdem_peer --case dem --positions FILE   --steps 200 --threads T
//
// Prints one line
//   pdem: bonds=<int> bond_updates_per_s=<float> particle_steps_per_s=<float> seconds=<float>
// where seconds is the wall time of the time-step loop only (set-up, family
// and neighbour construction excluded, as LAMMPS's "Loop time").
//
// pd:  simple cubic N^3 block, node (i,j,k) at ((i+1/2)h, (j+1/2)h, (k+1/2)h),
//      h = 7.8125e-4 m, delta = 3h (122 bonds inside), PMB with the
//      continuum micromodulus c = 12 E / (pi delta^4), E = 4.5 MPa,
//      rho = 1900 kg/m^3, no breakage (s0 = 1, as LAMMPS's s00), dt = 1e-6 s,
//      v_x = 1e-3 sin(2 pi x / Lx) m/s with x from the block's lower face
//      and Lx = N h, velocity Verlet. --contact on: the same block in
//      Solver<Pmb, HertzMindlin> (the full PD-DEM step of the DC driver:
//      contact detection, candidate filtering and the contact stage run,
//      no node of an intact block is a candidate), nu = 0.25, friction 0.5.
// dem: one free sphere of diameter 7.8125e-4 m per line of FILE ("x y z" [m]),
//      Hertz-Mindlin (pdem::HertzMindlin) with E = 4.5 MPa, nu = 0.3,
//      rho = 1900, friction 0.5, restitution 0.73 (about 10 % of critical
//      damping, as compare_lammps's gamma_n), dt = 1e-6 s, translation and
//      rotation by velocity Verlet; no walls, no gravity.
//
// Exit status: 0 on success, 1 on a usage error, 2 when the case cannot run.

#include <pdem/pdem.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

constexpr double kH = 7.8125e-4;  // lattice spacing and sphere diameter [m]
constexpr double kE = 4.5e6;      // Young's modulus [Pa]
constexpr double kRho = 1900.0;   // density [kg/m^3]
constexpr double kDt = 1.0e-6;    // time step [s]

struct Args {
  std::string kase;
  long long n = 0;
  long long steps = 200;
  int threads = 1;
  std::string positions;
  bool contact = false;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "pdem_peer: " << why << "\n"
            << "usage: pdem_peer --case pd  --nodes-per-side N [--steps S] [--threads T] [--contact on|off]\n"
            << "       pdem_peer --case dem --positions FILE   [--steps S] [--threads T]\n";
  std::exit(1);
}

long long to_int(const std::string& flag, const char* v, long long lo) {
  char* end = nullptr;
  const long long x = std::strtoll(v, &end, 10);
  if (end == v || *end != '\0' || x < lo) usage(flag + " needs an integer >= " + std::to_string(lo) + ", got '" + v + "'");
  return x;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int k = 1; k < argc; ++k) {
    const std::string f = argv[k];
    if (f == "-h" || f == "--help") usage("help");
    if (k + 1 >= argc) usage("missing value after " + f);
    const char* v = argv[++k];
    if (f == "--case") a.kase = v;
    else if (f == "--nodes-per-side") a.n = to_int(f, v, 1);
    else if (f == "--steps") a.steps = to_int(f, v, 0);
    else if (f == "--threads") a.threads = int(to_int(f, v, 1));
    else if (f == "--positions") a.positions = v;
    else if (f == "--contact") {
      if (std::string(v) != "on" && std::string(v) != "off") usage("--contact needs on or off, got '" + std::string(v) + "'");
      a.contact = std::string(v) == "on";
    }
    else usage("unknown flag " + f);
  }
  if (a.kase != "pd" && a.kase != "dem") usage("--case must be pd or dem");
  if (a.kase == "pd" && a.n == 0) usage("--case pd needs --nodes-per-side N");
  if (a.kase == "dem" && a.positions.empty()) usage("--case dem needs --positions FILE");
  return a;
}

void report(long long bonds, long long particles, long long steps, double seconds) {
  const double s = seconds > 0.0 ? seconds : 1e-300;
  std::printf("pdem: bonds=%lld bond_updates_per_s=%.6e particle_steps_per_s=%.6e seconds=%.6f\n", bonds,
              double(bonds) * double(steps) / s, double(particles) * double(steps) / s, seconds);
}

template <class Contact>
int run_pd(const Args& a) {
  const double L = double(a.n) * kH;
  pdem::Scene scene(kH);
  // A box [0, N h]^3 anchored at its centre: nodes at (k + 1/2) h, k = 0..N-1.
  scene.add_body(pdem::Box({0, 0, 0}, {L, L, L}),
                 pdem::Material{.E = kE, .rho = kRho, .nu = 0.25, .restitution = 0.5, .friction = 0.5}, "block");
  const pdem::Horizon hz(kH, 3.0);
  using Law = pdem::Pmb<double>;
  const double c = pdem::micromodulus(kE, hz, pdem::Calibration::continuum);
  pdem::SolverConfig cfg;
  cfg.dt = kDt;
  cfg.quiet = true;
  pdem::Solver<Law, Contact> s(scene, Law(c, 1.0, hz.delta()), cfg);
  if (s.num_nodes() != std::size_t(a.n * a.n * a.n)) {
    std::cerr << "pdem_peer: expected " << a.n * a.n * a.n << " nodes, the scene has " << s.num_nodes() << "\n";
    return 2;
  }
  const double k = 2.0 * std::numbers::pi / L;
  s.set_velocity([&](const pdem::Vec3d& X) { return pdem::Vec3d(1e-3 * std::sin(k * X.x()), 0, 0); });
  s.compute_forces();  // forces of the initial state, outside the timed loop (LAMMPS's setup does the same)
  const auto t0 = std::chrono::steady_clock::now();
  s.run(a.steps);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report((long long)s.num_bonds(), (long long)s.num_nodes(), a.steps, sec);
  return 0;
}

int run_dem(const Args& a) {
  using T = double;
  using Law = pdem::HertzMindlin<T>;
  std::ifstream in(a.positions);
  if (!in) {
    std::cerr << "pdem_peer: cannot open --positions " << a.positions << "\n";
    return 2;
  }
  std::vector<pdem::Vec3d> p;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    double x, y, z;
    if (ls >> x >> y >> z) p.emplace_back(x, y, z);
  }
  if (p.empty()) {
    std::cerr << "pdem_peer: no 'x y z' line in " << a.positions << "\n";
    return 2;
  }
  // A packing of free spheres is not a lattice Scene (its spheres overlap
  // by design), so the contact stage is driven directly: the solver's step
  // with no bonds (docs/model.md 3-4).
  const std::size_t n = p.size();
  const double V = kH * kH * kH;  // node volume; mass = rho pi d^3 / 6 as a sphere
  const double m = kRho * std::numbers::pi * kH * kH * kH / 6.0;
  pdem::NodeState<T> s;
  s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.X.set(i, p[i]);
    s.mass[i] = T(m);
    s.inv_mass[i] = T(1.0 / m);
    s.volume[i] = T(V);
    s.gid[i] = pdem::gid_t(i);
  }
  pdem::Body body;
  body.name = "packing";
  body.material = pdem::Material{.E = kE, .rho = kRho, .nu = 0.3, .restitution = 0.73, .friction = 0.5};
  body.count = pdem::index_t(n);
  const std::vector<pdem::Body> bodies{body};
  pdem::Families fam;
  fam.offsets.assign(n + 1, 0);
  const std::vector<pdem::index_t> intact(n, 0);
  pdem::detail::ContactEngine<T, Law> contact{Law{}};
  pdem::ContactConfig ccfg;
  ccfg.filter_candidates = false;  // every sphere is free: all take part in detection
  contact.init(s, bodies, kH, 0, ccfg, std::vector<double>(n, 0.5 * kH));
  const pdem::VelocityVerlet integ;
  const auto bond_intact = [](pdem::offset_t) { return false; };
  auto forces = [&] {
    for (int c = 0; c < 3; ++c) std::fill(s.f[c].begin(), s.f[c].end(), T(0));
    contact.compute(s, fam, intact, bond_intact);
  };
  forces();
  const auto t0 = std::chrono::steady_clock::now();
  for (long long k = 0; k < a.steps; ++k) {
    pdem::FreeRotations<T> rot = contact.rotations(s, intact);
    integ.before_force_rotation(rot, T(kDt));
    integ.before_force(s, T(kDt));
    contact.set_history_dt(kDt);
    forces();
    contact.set_history_dt(0.0);
    integ.after_force(s, T(kDt));
    pdem::FreeRotations<T> rot2 = contact.rotations(s, intact);
    integ.after_force_rotation(rot2, T(kDt));
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report(0, (long long)n, a.steps, sec);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
#ifdef _OPENMP
  omp_set_num_threads(a.threads);
#else
  if (a.threads != 1) std::cerr << "pdem_peer: built without OpenMP, --threads " << a.threads << " ignored\n";
#endif
  try {
    if (a.kase == "dem") return run_dem(a);
    return a.contact ? run_pd<pdem::HertzMindlin<double>>(a) : run_pd<pdem::NoContact>(a);
  } catch (const std::exception& e) {
    std::cerr << "pdem_peer: " << e.what() << "\n";
    return 2;
  }
}
