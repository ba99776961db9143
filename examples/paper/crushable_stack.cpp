/// crushable_stack: compressive failure of three crushable compacted-clay
/// discs stacked in lower, middle and upper layers, crushed by the upper
/// wall (docs/model.md 5.2; Fukumoto & Shimbo, PD-DEM for compacted clay,
/// section 4).
///
///   ./build/examples/crushable_stack --out out/stack
///   mpirun -np 2 ./build/examples/crushable_stack --out out/stack   # on 2 ranks, the same files
///
/// Three copies of the DC disc without its pre-crack (D = 50 mm, t = 25 mm,
/// axis along y) rest on each other, centred at z = 25, 75 and 125 mm. The
/// bottom wall (z = 0) is fixed; the top wall starts at z = 150 mm and moves
/// down at --rate (0.05 m/s) to z = 100 mm; both walls are frictionless, as
/// in the paper; gravity acts along -z.
///
/// "An object cracks" is defined here as: the broken-bond fraction of its
/// core (the directed bonds of its nodes within D/4 of its centre height,
/// i.e. the middle half of the disc, away from the contacts at its top and
/// bottom) first exceeds --crack-threshold (0.1 %). Bonds break early under
/// the contacts (local crushing, 0.6-2 % of a disc's bonds at resolutions
/// 20-12) in all three discs almost at once; that is reported separately
/// as "first damage". A crack reaching the core is a splitting crack.
///
/// Outputs in --out: wall_force.csv/.png (force and per-object damage
/// against wall displacement), stack.csv (energies, time series), stack.pvd
/// + stack_*.vtu (initial, 10..50 mm), damage_<tag>.png (mid-plane y = 0),
/// before_crack.pvd + before_crack_state.vtu (the last rolling snapshot
/// before the first crack) with sigma_xx/sigma_yy mid-plane PNGs, and
/// summary.json (which object cracks first, at what displacement).

#include "support/driver.hpp"
#include "support/energy_columns.hpp"
#include "support/outputs.hpp"
#include "support/phase_costs.hpp"
#include "support/progress.hpp"
#include "support/restart.hpp"
#include "paper/scenes.hpp"

#include <pdem/io/csv.hpp>
#include <pdem/io/plot.hpp>
#include <pdem/io/recorder.hpp>
#include <pdem/pdem.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace pdem;
using namespace pdem::examples;

/// Default resolution: 192 s of CPU on one thread of the 2-core Xeon
/// (docs/validation.md, section 2). The phase after fracture, when the
/// fragments are in contact, costs 1.2-1.4 times the intact one per
/// node-step (docs/performance.md, "After fracture").
constexpr int default_resolution = 20;

struct StackOptions {
  RunOptions run;
  double travel = 0.050;            ///< top wall travel [m] (paper: 150 -> 100 mm)
  double crack_threshold = 0.001;   ///< broken-bond fraction that defines "cracked" [-]
  double damping = 0.0;             ///< Cundall local damping coefficient of the Verlet kicks [-] (the paper: none)
  RestartOptions restart;           ///< checkpoints, --resume (support/restart.hpp)
};

/// The paper's snapshot displacements (Figure 7) [m].
constexpr double snapshot_displacements[] = {0.010, 0.020, 0.030, 0.040, 0.050};

/// Every option's effective value: stored in checkpoints, restored by --resume.
OptionValues stack_option_values(const StackOptions& o) {
  OptionValues v = common_option_values(o.run);
  v.insert(v.end(), {{"travel", format_number(o.travel)},
                     {"crack-threshold", format_number(o.crack_threshold)},
                     {"damping", format_number(o.damping)}});
  return v;
}

template <class T, class Integ>
int run_stack(const StackOptions& o, Integ integ, int argc, const char* const* argv) {
  using S = Solver<BilinearSoftening<T>, HertzMindlin<T>, CellListSearch, Integ>;
  WallClock clock;
  const int threads = set_threads(o.run.threads);
  const auto out = ranks().output_dir(o.run.out, !o.restart.resume.empty(), prepare_output_dir);

  DiscGeometry g;
  g.resolution = o.run.resolution;
  const Material mat = make_material(o.run.mat);
  const StackScene st = make_stack_scene(g, mat);
  const double h = g.h(), D = g.diameter;
  const auto law = make_law<T>(o.run.mat, h);

  const SolverConfig cfg = solver_config(o.run);
  S s(st.scene, law, cfg, {}, integ);
  const int bottom = s.add_wall(Wall{.point = Vec3d(0.0, 0.0, st.lower_wall_z()),
                                     .normal = Vec3d(0.0, 0.0, 1.0),
                                     .velocity = Vec3d::Zero(),
                                     .friction = o.run.mat.wall_friction,
                                     .name = "bottom"});
  const int top = s.add_wall(Wall{.point = Vec3d(0.0, 0.0, st.upper_wall_z()),
                                  .normal = Vec3d(0.0, 0.0, -1.0),
                                  .velocity = Vec3d(0.0, 0.0, -o.run.rate),
                                  .friction = o.run.mat.wall_friction,
                                  .name = "top"});
  s.set_time_step(cfg.dt);

  const double dt = s.dt();
  const long long n_steps = (long long)std::ceil(o.travel / (o.run.rate * dt));
  const long long rec_every = std::max<long long>(1, n_steps / 2000);
  const long long series_every = std::max<long long>(1, n_steps / 400);
  const long long roll_every = std::max<long long>(rec_every, n_steps / 400);  // rolling pre-crack snapshot

  const auto& bodies = s.bodies();
  const std::size_t nb = bodies.size();
  std::vector<long long> body_bonds(nb), body_broken(nb, 0), core_bonds(nb), core_broken(nb, 0);
  std::vector<std::vector<index_t>> core(nb);  // nodes within D/4 of the disc's centre height
  for (std::size_t b = 0; b < nb; ++b) {
    body_bonds[b] = observe::bond_count(s, std::size_t(bodies[b].first), std::size_t(bodies[b].count));
    for (index_t i = bodies[b].first; i < bodies[b].first + bodies[b].count; ++i)
      if (std::abs(double(s.state().X.z[std::size_t(i)]) - st.centres[b].z()) <= 0.25 * D) core[b].push_back(i);
    core_bonds[b] = observe::bond_count_of(s, core[b]);
  }

  auto top_force = [&] { return -s.wall_force(top).dot(Vec3d(0.0, 0.0, -1.0)); };
  auto bottom_force = [&] { return -s.wall_force(bottom).dot(Vec3d(0.0, 0.0, 1.0)); };
  auto displacement = [&] { return s.wall_displacement(top); };
  auto count_broken = [&] {
    for (std::size_t b = 0; b < nb; ++b) {
      body_broken[b] = observe::broken_bonds(s, std::size_t(bodies[b].first), std::size_t(bodies[b].count));
      core_broken[b] = observe::broken_bonds_of(s, core[b]);
    }
  };
  auto fraction = [&](std::size_t b) { return double(body_broken[b]) / double(std::max<long long>(1, body_bonds[b])); };
  auto core_fraction = [&](std::size_t b) {
    return double(core_broken[b]) / double(std::max<long long>(1, core_bonds[b]));
  };

  std::printf("crushable_stack: 3 discs D = %g mm, t = %g mm, resolution %d (h = %.4g mm), %s, %d thread(s)\n", 1e3 * D,
              1e3 * g.thickness, g.resolution, 1e3 * h, o.run.precision.c_str(), threads);
  std::printf("crushable_stack: %zu nodes, %zu bonds; walls at z = %.4g and %.4g mm\n", s.num_nodes(), s.num_bonds(),
              1e3 * st.lower_wall_z(), 1e3 * st.upper_wall_z());
  std::printf("crushable_stack: dt = %.4g s (stable estimate %.4g s), %lld steps for %.1f mm at %g m/s -> %s\n", dt,
              s.stable_dt(), n_steps, 1e3 * o.travel, o.run.rate, out.string().c_str());
  std::fflush(stdout);

  // Checkpoints (the solver state, the counters below, the size of
  // wall_force.csv) and --resume, which appends to the outputs.
  Checkpointer ck("crushable_stack", o.restart, out, stack_option_values(o), argv[0]);
  ck.track_file(out / "wall_force.csv");
  if (ck.resuming()) ck.resume(s);
  ranks().distribute(s);     // under mpirun (support/ranks.hpp); after a resume

  io::Recorder<S> rec(s, out, "stack", ck.resuming());
  rec.add_column("wall_displacement_m", displacement);
  rec.add_column("top_wall_force_N", top_force);
  rec.add_column("bottom_wall_force_N", bottom_force);
  rec.add_column("contacts", [&] { return double(s.num_contacts()); });
  std::vector<std::string> cols = {"wall_displacement_m", "top_wall_force_N", "bottom_wall_force_N"};
  for (const auto& b : bodies) cols.push_back("broken_fraction_" + b.name);
  for (const auto& b : bodies) cols.push_back("core_broken_fraction_" + b.name);
  cols.insert(cols.end(), {"kinetic_energy_J", "time_s", "contacts"});
  // Every variable the loop below carries from one step to the next is
  // kept in the checkpoints (ck.keep), or a resumed run would differ.
  EnergyWatch energy;
  // Phases of the run: no disc cracked yet, some cracked, all three cracked.
  PhaseCosts phases({"intact", "cracking", "rubble"});
  ck.keep("energy_watch", energy);
  ck.keep("phase_costs", phases);
  io::CsvSeries curve(out / "wall_force.csv", with_energy_columns(s, cols),
                      ck.resuming() ? io::CsvSeries::Mode::append : io::CsvSeries::Mode::truncate);
  auto curve_row = [&](bool energy_now) {
    std::vector<double> r = {displacement(), top_force(), bottom_force()};
    for (std::size_t b = 0; b < nb; ++b) r.push_back(fraction(b));
    for (std::size_t b = 0; b < nb; ++b) r.push_back(core_fraction(b));
    r.insert(r.end(), {observe::kinetic_energy(s), s.time(), double(s.num_contacts())});
    curve.row(std::span<const double>(energy.row(s, r, energy_now)));
  };

  const auto section_nodes = io::mid_plane_nodes(s, 0.0);
  const io::Window frame{-1.6 * D, 1.6 * D, -0.1 * D, 3.1 * D};  // section images: the stack and its surroundings
  std::vector<Json> snap_list;
  keep_jsons(ck, "snapshots", snap_list);
  auto snapshot = [&](const std::string& tag, const std::string& title) {  // collective under mpirun
    Json e = damage_snapshot(rec, s, out, tag, title, section_nodes, frame, h);
    e["wall_displacement_m"] = displacement();
    e["top_wall_force_N"] = top_force();
    snap_list.push_back(e);
  };

  // Crack bookkeeping.
  std::vector<double> crack_disp(nb, NAN), first_break_disp(nb, NAN), damage_disp(nb, NAN);
  int first_cracked = -1, first_damaged = -1;
  // Rolling snapshot before the first crack: written every roll_every steps
  // while no disc has cracked; the last one is the state "just before".
  io::Section before_xx, before_yy, before_phi;
  double before_disp = NAN, before_time = NAN;
  long long before_step = -1;
  ck.keep("crack_disp", crack_disp);
  ck.keep("first_break_disp", first_break_disp);
  ck.keep("damage_disp", damage_disp);
  ck.keep("first_cracked", first_cracked);
  ck.keep("first_damaged", first_damaged);
  keep_section(ck, "before_xx", before_xx);
  keep_section(ck, "before_yy", before_yy);
  keep_section(ck, "before_phi", before_phi);
  ck.keep("before_disp", before_disp);
  ck.keep("before_time", before_time);
  ck.keep("before_step", before_step);
  auto roll = [&] {  // collective under mpirun; the sections are rank 0's
    replace_snapshot(s, out, "before_crack", "state");
    before_xx = io::collect_section(s, section_nodes, [&](auto l) { return s.stress(l)[0]; }, frame);
    before_yy = io::collect_section(s, section_nodes, [&](auto l) { return s.stress(l)[1]; }, frame);
    before_phi = io::collect_section(s, section_nodes, [&](auto l) { return s.damage(l); }, frame);
    before_disp = displacement();
    before_time = s.time();
    before_step = s.step_count();
  };

  clock.setup_done();
  double peak_force = 0.0, peak_force_disp = 0.0;
  ck.keep("peak_force", peak_force);
  ck.keep("peak_force_disp", peak_force_disp);

  auto write_summary = [&](const std::string& status) {
    Json p = parameters_json(o.run, law, h, dt, s.stable_dt(), threads);
    p["travel_m"] = o.travel;
    p["damping"] = o.damping;
    Json j = run_summary("crushable_stack", status, argc, argv, g.resolution, s, n_steps, clock, p,
                         energy.json(s, s.energy_account()));
    Json crack = Json::object();
    crack["definition"] = "an object cracks when the broken-bond fraction of its core (nodes within D/4 of its "
                            "centre height, away from the contacts) first exceeds crack_threshold";
    crack["crack_threshold"] = o.crack_threshold;
    crack["first_object"] = first_cracked >= 0 ? Json(bodies[std::size_t(first_cracked)].name) : Json();
    crack["first_crack_wall_displacement_m"] = first_cracked >= 0 ? crack_disp[std::size_t(first_cracked)] : NAN;
    crack["first_damage_definition"] = "the broken-bond fraction of the whole object first exceeds crack_threshold "
                                         "(includes local crushing under the contacts)";
    crack["first_damaged_object"] = first_damaged >= 0 ? Json(bodies[std::size_t(first_damaged)].name) : Json();
    crack["first_damage_wall_displacement_m"] = first_damaged >= 0 ? damage_disp[std::size_t(first_damaged)] : NAN;
    Json per = Json::object();
    Json order = Json::array();
    std::vector<std::size_t> idx;
    for (std::size_t b = 0; b < nb; ++b) {
      Json e = Json::object();
      e["crack_wall_displacement_m"] = crack_disp[b];
      e["first_broken_bond_wall_displacement_m"] = first_break_disp[b];
      e["damage_wall_displacement_m"] = damage_disp[b];
      e["broken_fraction"] = fraction(b);
      e["core_broken_fraction"] = core_fraction(b);
      e["core_bonds"] = core_bonds[b];
      e["bonds"] = body_bonds[b];
      e["nodes"] = bodies[b].count;
      per[bodies[b].name] = e;
      if (std::isfinite(crack_disp[b])) idx.push_back(b);
    }
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return crack_disp[a] < crack_disp[b]; });
    Json ord = Json::array();
    for (std::size_t b : idx) ord.push_back(bodies[b].name);
    crack["order"] = ord;
    crack["objects"] = per;
    j["crack"] = crack;
    Json before = Json::object();
    before["wall_displacement_m"] = before_disp;
    before["time_s"] = before_time;
    before["step"] = before_step;
    before["vtu"] = "before_crack_state.vtu";
    before["png_sigma_xx"] = "sigma_xx_before_crack.png";
    before["png_sigma_yy"] = "sigma_yy_before_crack.png";
    before["note"] = "the paper's sigma_y (Fig. 8) is most likely our sigma_xx: the horizontal in-plane stress "
                       "(its disc axis is along x; ours is along y)";
    j["before_first_crack"] = before;
    j["peak_wall_force_N"] = peak_force;
    j["wall_displacement_at_peak_force_m"] = peak_force_disp;
    j["phase_costs"] = phases.json();
    Json geo = Json::object();
    geo["diameter_m"] = D;
    geo["thickness_m"] = g.thickness;
    geo["disc_volume_m3"] = g.volume();
    Json cz = Json::array();
    for (const auto& c : st.centres) cz.push_back(c.z());
    geo["disc_centres_z_m"] = cz;
    geo["bottom_wall_z_m"] = st.lower_wall_z();
    geo["top_wall_z_start_m"] = st.upper_wall_z();
    // as_const: the mutable state() marks the forces stale, and the next step
    // would re-evaluate them (with the end-of-step velocities): writing the
    // summary must not change the run.
    geo["mid_plane_y_m"] = section_nodes.empty() ? 0.0 : double(std::as_const(s).state().X.y[section_nodes.front()]);
    j["geometry"] = geo;
    j["snapshots"] = Json(snap_list);
    j["paper"] = Json{{"crack_order", Json::array({"lower", "upper", "middle"})},
                      {"middle_cracks_from_wall_displacement_m", 0.040}};
    save_json(j, out / "summary.json");
  };

  write_summary("running");
  count_broken();
  if (!ck.resuming()) {
    rec.record();
    curve_row(true);
    snapshot("initial", "damage at the start");
    roll();
  }

  std::size_t next_target = 0;
  ck.keep("next_target", next_target);
  Progress progress(5.0, 60.0);
  progress.restart(double(s.step_count()) / double(n_steps));
  const bool cut_always = o.run.rebalance_cut == "always";  // --rebalance-cut (testing)
  for (long long k = s.step_count() + 1; k <= n_steps; ++k) {
    if (ck.before_step(s)) {  // SIGINT/SIGTERM, --stop-after-steps
      write_summary("stopped");
      return ck.stopped(s);
    }
    const auto cracked = std::count_if(crack_disp.begin(), crack_disp.end(), [](double d) { return std::isfinite(d); });
    phases.step(cracked == 0 ? 0 : std::size_t(cracked) < nb ? 1 : 2, s.num_nodes(), [&] { return s.contact_rebuilds(); },
                [&] { s.step(); });
    ranks().balance(s, k, o.run.rebalance_every, {.escape = o.run.rebalance_escape * h,
                                                    .ghost_weight = o.run.rebalance_ghost_weight}, cut_always);
    const double u = displacement();
    if (next_target < std::size(snapshot_displacements) && snapshot_displacements[next_target] <= o.travel + 1e-12 &&
        u >= snapshot_displacements[next_target] - 1e-12) {
      char tag[32], title[96];
      std::snprintf(tag, sizeof tag, "disp_%02.0fmm", 1e3 * snapshot_displacements[next_target]);
      std::snprintf(title, sizeof title, "damage at %.0f mm wall displacement (paper Fig. 7)",
                    1e3 * snapshot_displacements[next_target]);
      snapshot(tag, title);
      ++next_target;
      write_summary("running");
    }
    if (k % rec_every != 0 && k != n_steps) continue;

    count_broken();
    curve_row(k % (energy_row_stride * rec_every) == 0 || k == n_steps);
    if (k % series_every == 0 || k == n_steps) {
      rec.record();  // collective sums, no gather under mpirun
    }
    const double F = top_force();
    if (F > peak_force) {
      peak_force = F;
      peak_force_disp = u;
    }
    bool newly = false;
    for (std::size_t b = 0; b < nb; ++b) {
      if (body_broken[b] > 0 && !std::isfinite(first_break_disp[b])) first_break_disp[b] = u;
      if (fraction(b) > o.crack_threshold && !std::isfinite(damage_disp[b])) {
        damage_disp[b] = u;
        newly = true;
        if (first_damaged < 0) first_damaged = int(b);
      }
      if (core_fraction(b) > o.crack_threshold && !std::isfinite(crack_disp[b])) {
        crack_disp[b] = u;
        newly = true;
        if (first_cracked < 0) first_cracked = int(b);
        std::printf("crushable_stack: the %s disc cracks at %.2f mm wall displacement (core broken-bond fraction "
                    "%.3f %%, whole disc %.3f %%)\n",
                    bodies[b].name.c_str(), 1e3 * u, 100.0 * core_fraction(b), 100.0 * fraction(b));
      }
    }
    if (newly) write_summary("running");
    if (first_cracked < 0 && k % roll_every == 0) roll();

    char extra[200];
    std::snprintf(extra, sizeof extra,
                  "disp %5.2f mm  force %8.2f N  broken %.2f/%.2f/%.2f %% (core %.2f/%.2f/%.2f %%)  contacts %zu", 1e3 * u,
                  F, 100.0 * fraction(0), 100.0 * fraction(1), 100.0 * fraction(2), 100.0 * core_fraction(0),
                  100.0 * core_fraction(1), 100.0 * core_fraction(2), s.num_contacts());
    progress.update(double(k) / double(n_steps), extra);
  }
  snapshot("final", "damage at the end of the run");

  if (ranks().writes_images()) {  // under mpirun: rank 0 draws the images
    // The state just before the first crack: the paper's Figure 8.
    const double su = o.run.mat.sigma_u;
    char t1[128];
    std::snprintf(t1, sizeof t1, "sigma_xx before the first crack (%.2f mm; the paper's sigma_y) [kPa]", 1e3 * before_disp);
    auto kpa = [](io::Section sec) {
      for (double& v : sec.value) v *= 1e-3;
      return sec;
    };
    io::write_section_png(out / "sigma_xx_before_crack.png", kpa(before_xx), t1, "sigma_xx [kPa]", -1e-3 * su, 1e-3 * su, h);
    std::snprintf(t1, sizeof t1, "sigma_yy (along the disc axis) before the first crack (%.2f mm) [kPa]", 1e3 * before_disp);
    io::write_section_png(out / "sigma_yy_before_crack.png", kpa(before_yy), t1, "sigma_yy [kPa]", -1e-3 * su, 1e-3 * su, h);
    std::snprintf(t1, sizeof t1, "damage before the first crack (%.2f mm)", 1e3 * before_disp);
    io::write_section_png(out / "damage_before_crack.png", before_phi, t1, "damage [-]", 0.0, 1.0, h);

    io::PlotOptions po;
    char title[160];
    std::snprintf(title, sizeof title, "Three crushable discs, resolution %d (h = %.3g mm)", g.resolution, 1e3 * h);
    po.title = title;
    po.x_label = "top wall displacement [mm]";
    po.x_scale = 1e3;
    po.y_label = "wall force [N]";
    io::plot_png(out / "wall_force.csv",
                 std::vector<io::CsvCurve>{{"wall_displacement_m", "top_wall_force_N", "top wall", "lines", {}},
                                           {"wall_displacement_m", "bottom_wall_force_N", "bottom wall", "lines", {}}},
                 out / "wall_force.png", po);
    io::PlotOptions pd;
    pd.title = "Broken-bond fraction of each disc (whole disc, and its core: the middle half, dashed)";
    pd.x_label = "top wall displacement [mm]";
    pd.x_scale = 1e3;
    pd.y_label = "broken bonds [%]";
    pd.y_scale = 100.0;
    std::vector<io::CsvCurve> dc;
    for (std::size_t b = 0; b < nb; ++b)  // one colour per disc: solid whole disc, dashed core
      dc.push_back({"wall_displacement_m", "broken_fraction_" + bodies[b].name, bodies[b].name,
                    "lines lc " + std::to_string(b + 1), {}});
    for (std::size_t b = 0; b < nb; ++b)
      dc.push_back({"wall_displacement_m", "core_broken_fraction_" + bodies[b].name, bodies[b].name + " (core)",
                    "lines dt 2 lc " + std::to_string(b + 1), {}});
    io::plot_png(out / "wall_force.csv", dc, out / "damage_per_object.png", pd);
  }

  write_summary("completed");
  std::printf("crushable_stack: first crack: %s disc at %.2f mm; order:",
              first_cracked >= 0 ? bodies[std::size_t(first_cracked)].name.c_str() : "none",
              first_cracked >= 0 ? 1e3 * crack_disp[std::size_t(first_cracked)] : NAN);
  for (std::size_t b = 0; b < nb; ++b)
    if (std::isfinite(crack_disp[b])) std::printf(" %s %.2f mm", bodies[b].name.c_str(), 1e3 * crack_disp[b]);
  std::printf(" (paper: lower, then upper, middle from about 40 mm); %s\n", format_duration(clock.now()).c_str());
  std::printf("crushable_stack: phase costs: %s\n", phases.line().c_str());
  std::printf("crushable_stack: outputs in %s (wall_force.png, stack.pvd, summary.json)\n", out.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Ranks::init(argc, argv);  // MPI under mpirun
  StackOptions o;
  o.run.resolution = default_resolution;
  o.run.rate = 0.05;
  o.run.out = "out/stack";
  o.run.mat.wall_friction = 0.0;
  Cli cli("crushable_stack",
          "Compressive failure of three crushable compacted-clay discs (D = 50 mm, t = 25 mm) stacked between a\n"
          "fixed bottom wall and a top wall moving down from z = 150 mm to 100 mm (docs/model.md 5.2). Writes the wall\n"
          "force and per-object damage against displacement (CSV + PNG), VTU/PVD damage snapshots at 10..50 mm,\n"
          "the stress field just before the first crack, and summary.json into --out.");
  add_common_options(cli, o.run, "speed of the top wall, moving down [m/s] (the paper: 0.05)");
  cli.number("travel", o.travel, "top wall travel [m] (the paper: 0.05, from 150 to 100 mm)",
             [](double v) { return v > 0.0 && v <= 0.1; }, "must lie in (0, 0.1]");
  cli.number("crack-threshold", o.crack_threshold, "broken-bond fraction of a disc that counts as a crack [-]",
             [](double v) { return v > 0.0 && v < 1.0; }, "must lie in (0, 1)");
  cli.number("damping", o.damping,
             "Cundall local damping coefficient of the Verlet kicks, in [0, 1) [-] (the paper: none; a sensitivity knob)",
             [](double v) { return v >= 0.0 && v < 1.0; }, "must lie in [0, 1)");
  add_restart_options(cli, o.restart);
  return driver_main(
      cli, argc, argv, [&] { check_common(o.run); },
      [&] {
        resume_options(cli, "crushable_stack", o.restart, o.run.out, [&] { return stack_option_values(o); });
        auto run = [&]<class T>() {
          if (o.damping > 0.0) return run_stack<T>(o, LocalDampingVerlet(o.damping), argc, argv);
          return run_stack<T>(o, VelocityVerlet{}, argc, argv);
        };
        return o.run.precision == "float" ? run.template operator()<float>() : run.template operator()<double>();
      });
}
