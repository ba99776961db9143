/// dc_test: the diametral compression (Brazilian) test of a compacted-clay
/// disc with a 15 mm pre-crack at 45 degrees, as in the source paper
/// (docs/model.md 5.1; Fukumoto & Shimbo, PD-DEM for compacted clay, section 3).
///
///   ./build/examples/dc_test --out out/dc            # default resolution
///   ./build/examples/dc_test --resolution 64 --out out/dc64   # the paper's h
///   mpirun -np 4 ./build/examples/dc_test --resolution 64 --out out/dc64   # on 4 ranks, the same files
///
/// A disc (D = 50 mm, t = 25 mm, axis along y) lies between two rigid walls
/// tangent to its node spheres; the lower wall moves up at --rate, the upper
/// one is fixed; gravity acts along -z. Every parameter is the paper's
/// except the resolution and the duration (which stops just past the
/// paper's drop, at --strain-max). See docs/validation.md for the results.
///
/// Outputs in --out: stress_strain.csv/.png, dc.csv (energies, time series),
/// dc.pvd + dc_*.vtu (initial, onset of new damage, the paper's strains
/// 2.64/2.80/2.92/2.96 %, the drop below half the peak, final), dc_peak.pvd +
/// dc_peak_peak.vtu (state at the peak tensile stress), damage_<tag>.png and
/// softening_<tag>.png (mid-plane y = 0), summary.json.

#include "support/driver.hpp"
#include "support/energy_columns.hpp"
#include "support/outputs.hpp"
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
#include <numbers>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace pdem;
using namespace pdem::examples;

/// A resolution whose run finishes in about 10 minutes on the slowest
/// 2-core machine measured (an Intel Skylake-SP at 2.0 GHz) and whose peak
/// is within a few per cent of the paper's N = 64 under the paper's
/// softening rule (docs/validation.md, docs/tradeoffs.md).
constexpr int default_resolution = 40;
/// The default wall speed [m/s]: 10 times the paper's 0.001 m/s. The
/// trade-off study (docs/tradeoffs.md) measures what this costs against
/// 0.001 m/s at the default resolution; the run is 10 times shorter.
/// --rate 0.001 runs the paper's loading.
constexpr double default_rate = 0.01;

struct DcOptions {
  RunOptions run;
  /// Stop at this axial strain [-]: past the paper's last snapshot strain
  /// (2.96 %) and its drop (near 3 %), and past the peak and the drop at the
  /// default resolution under the paper's rule (peak at 1.96 %, stress gone
  /// by 2.16 %, measured). The energy-equivalent rule peaks later (3.8 %):
  /// give it --strain-max 0.042.
  double strain_max = 0.030;
  bool partial_volume = false;      ///< PA-HHB partial-volume bond weights (docs/model.md 4a)
  bool surface_correction = false;  ///< volume-method surface correction (docs/model.md 4a)
  std::string integrator = "verlet";  ///< verlet, or adr (adaptive dynamic relaxation, docs/model.md 4)
  double damping = 0.0;             ///< Cundall local damping coefficient of the Verlet kicks [-]
  RestartOptions restart;           ///< checkpoints, --resume (support/restart.hpp)
};

/// The paper's snapshot strains (Figure 5) [-].
constexpr double snapshot_strains[] = {0.0264, 0.0280, 0.0292, 0.0296};

std::string strain_tag(double strain) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "strain_%.2f", 100.0 * strain);
  return buf;
}

/// Every option's effective value: stored in checkpoints, restored by --resume.
OptionValues dc_option_values(const DcOptions& o) {
  OptionValues v = common_option_values(o.run);
  v.insert(v.end(), {{"strain-max", format_number(o.strain_max)},
                     {"partial-volume", o.partial_volume ? "on" : "off"},
                     {"surface-correction", o.surface_correction ? "on" : "off"},
                     {"integrator", o.integrator},
                     {"damping", format_number(o.damping)}});
  return v;
}

template <class T, class Integ>
int run_dc(const DcOptions& o, Integ integ, int argc, const char* const* argv) {
  using S = Solver<BilinearSoftening<T>, HertzMindlin<T>, CellListSearch, Integ>;
  WallClock clock;
  const int threads = set_threads(o.run.threads);
  const auto out = ranks().output_dir(o.run.out, !o.restart.resume.empty(), prepare_output_dir);

  DiscGeometry g;
  g.resolution = o.run.resolution;
  const PrecrackGeometry crack;
  const Material mat = make_material(o.run.mat);
  const DcScene dc = make_dc_scene(g, mat, crack);
  const double h = g.h(), D = g.diameter, t = g.thickness;
  const auto law = make_law<T>(o.run.mat, h);

  SolverConfig cfg = solver_config(o.run);
  cfg.partial_volume = o.partial_volume;
  cfg.surface_correction = o.surface_correction;
  S s(dc.scene, law, cfg, {}, integ);
  const int lower = s.add_wall(Wall{.point = Vec3d(0.0, 0.0, dc.lower_wall_z()),
                                    .normal = Vec3d(0.0, 0.0, 1.0),
                                    .velocity = Vec3d(0.0, 0.0, o.run.rate),
                                    .friction = o.run.mat.wall_friction,
                                    .name = "lower"});
  const int upper = s.add_wall(Wall{.point = Vec3d(0.0, 0.0, dc.upper_wall_z()),
                                    .normal = Vec3d(0.0, 0.0, -1.0),
                                    .velocity = Vec3d::Zero(),
                                    .friction = o.run.mat.wall_friction,
                                    .name = "upper"});
  s.set_time_step(cfg.dt);  // re-evaluate with the walls' contact limit

  const double dt = s.dt();
  const double wall_travel = o.strain_max * D;
  const long long n_steps = (long long)std::ceil(wall_travel / (o.run.rate * dt));
  const long long rec_every = std::max<long long>(1, n_steps / 2000);
  const long long series_every = std::max<long long>(1, n_steps / 400);
  const long long peak_gap = std::max<long long>(1, n_steps / 100);

  const auto d0 = s.diagnostics();
  const long long precrack_broken = d0.broken_bonds;
  const double area = std::numbers::pi * D * t / 2.0;  // sigma_t = 2P/(pi D t) = P / area

  // P: the reaction of the fixed upper wall (the load cell); the lower wall
  // carries P plus the disc's weight.
  auto load = [&] { return -s.wall_force(upper).dot(Vec3d(0.0, 0.0, -1.0)); };
  auto load_lower = [&] { return -s.wall_force(lower).dot(Vec3d(0.0, 0.0, 1.0)); };
  auto strain = [&] { return s.wall_displacement(lower) / D; };

  std::printf("dc_test: D = %g mm, t = %g mm, resolution %d (h = %.4g mm, delta = %.4g mm), %s, %d thread(s)\n",
              1e3 * D, 1e3 * t, g.resolution, 1e3 * h, 3e3 * h, o.run.precision.c_str(), threads);
  std::printf("dc_test: %zu nodes (node volume / disc volume = %.4f), %zu bonds (%lld cut by the pre-crack)\n",
              s.num_nodes(), double(s.num_nodes()) * h * h * h / g.volume(), s.num_bonds(), precrack_broken);
  std::printf("dc_test: bilinear softening c = %.4g N/m^6 (%s), s1 = %.4g, sc = %.4g\n", double(law.c),
              o.run.mat.calibration.c_str(), double(law.s1), double(law.sc));
  std::printf("dc_test: dt = %.4g s (stable estimate %.4g s), %lld steps to %.2f %% axial strain at %g m/s -> %s\n",
              dt, s.stable_dt(), n_steps, 100.0 * o.strain_max, o.run.rate, out.string().c_str());
  std::fflush(stdout);

  // Checkpoints (the solver state, the counters below, the size of
  // stress_strain.csv) and --resume, which appends to the outputs.
  Checkpointer ck("dc_test", o.restart, out, dc_option_values(o), argv[0]);
  ck.track_file(out / "stress_strain.csv");
  if (ck.resuming()) ck.resume(s);
  ranks().distribute(s);  // under mpirun (support/ranks.hpp); after a resume

  io::Recorder<S> rec(s, out, "dc", ck.resuming());
  rec.add_column("axial_strain", strain);
  rec.add_column("tensile_stress_Pa", [&] { return load() / area; });
  rec.add_column("upper_wall_force_N", load);
  rec.add_column("lower_wall_force_N", load_lower);
  rec.add_column("contacts", [&] { return double(s.num_contacts()); });
  // The wall displacement split into the disc's own shortening (the mean
  // z-displacement of its lowest node row minus that of its highest, the
  // rows the walls touch) and the compliance of the two wall contacts (node
  // spheres on a plane, Hertz with the clay's E): docs/validation.md,
  // "Initial slope".
  const auto& X0 = std::as_const(s).state().X;
  double zlo = 1e30, zhi = -1e30;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    zlo = std::min(zlo, double(X0.z[i]));
    zhi = std::max(zhi, double(X0.z[i]));
  }
  const NodeSet bottom_row = s.select([&](const Vec3d& X) { return X.z() < zlo + 0.5 * h; });
  const NodeSet top_row = s.select([&](const Vec3d& X) { return X.z() > zhi - 0.5 * h; });
  auto mean_uz = [&](const NodeSet& ns) {  // collective under mpirun
    const auto& uz = std::as_const(s).state().u.z;
    return observe::sum_over(s, ns.nodes, [&](std::size_t i) { return uz[i]; }) / double(ns.size());
  };
  auto disc_shortening = [&] { return mean_uz(bottom_row) - mean_uz(top_row); };
  rec.add_column("disc_shortening_m", disc_shortening);
  rec.add_column("wall_contact_compliance_m", [&] { return s.wall_displacement(lower) - disc_shortening(); });
  io::CsvSeries curve(out / "stress_strain.csv",
                       with_energy_columns(s, {"axial_strain", "tensile_stress_Pa", "wall_force_N", "broken_fraction",
                                               "kinetic_energy_J", "time_s", "lower_wall_force_N"}),
                       ck.resuming() ? io::CsvSeries::Mode::append : io::CsvSeries::Mode::truncate);

  const auto section_nodes = io::mid_plane_nodes(s, 0.0);
  const io::Window frame{-0.8 * D, 0.8 * D, -0.6 * D, 0.6 * D};  // section images: the disc and its surroundings
  // Every variable the loop below carries from one step to the next is
  // kept in the checkpoints (ck.keep), or a resumed run would differ.
  EnergyWatch energy;
  std::vector<Json> snap_list;
  ck.keep("energy_watch", energy);
  keep_jsons(ck, "snapshots", snap_list);
  clock.setup_done();

  auto snapshot = [&](const std::string& tag, const std::string& title) {  // collective under mpirun
    Json e = damage_snapshot(rec, s, out, tag, title, section_nodes, frame, h);
    e["axial_strain"] = strain();
    e["tensile_stress_Pa"] = load() / area;
    snap_list.push_back(e);
  };

  // State at the peak: the peak is only known after the fact, so the frame
  // is rewritten at each new running maximum (at most every 1 % of the run);
  // a maximum skipped by that rate limit is written at the next record that
  // is not a new maximum (within one record interval after it).
  double peak = -1.0, peak_strain = 0.0, peak_time = 0.0, peak_force = 0.0, last_sigma = 0.0;
  double peak_snap_strain = NAN, peak_snap_stress = NAN;
  long long peak_step = 0, last_peak_write = -peak_gap;
  bool peak_pending = false;
  io::Section peak_section, peak_softening;  // the PNGs are drawn once at the end (gnuplot is slow)
  for (auto [key, v] : {std::pair{"peak", &peak}, {"peak_strain", &peak_strain}, {"peak_time", &peak_time},
                        {"peak_force", &peak_force}, {"last_sigma", &last_sigma}, {"peak_snap_strain", &peak_snap_strain},
                        {"peak_snap_stress", &peak_snap_stress}})
    ck.keep(key, *v);
  ck.keep("peak_step", peak_step);
  ck.keep("last_peak_write", last_peak_write);
  ck.keep("peak_pending", peak_pending);
  keep_section(ck, "peak_section", peak_section);
  keep_section(ck, "peak_softening", peak_softening);
  auto write_peak = [&] {  // collective under mpirun; the sections are rank 0's
    replace_snapshot(s, out, "dc_peak", "peak");
    peak_section = io::collect_section(s, section_nodes, [&](auto l) { return s.damage(l); }, frame);
    peak_softening =
        io::collect_section(s, section_nodes, [&](auto l) { return observe::mean_bond_damage(s, l); }, frame);
    peak_snap_strain = strain();
    peak_snap_stress = load() / area;
    last_peak_write = s.step_count();
    peak_pending = false;
  };

  // Onset: the first record with more broken bonds than the pre-crack cut.
  Json onset = nullptr;
  bool onset_seen = false;
  // Drop: the first record, after new bonds broke, with the stress below
  // half the peak: the crack pattern of the paper's Figure 5 (c, d), which
  // the paper shows during its drop (2.92, 2.96 %).
  bool drop_seen = false;
  keep_json(ck, "onset", onset);
  ck.keep("onset_seen", onset_seen);
  ck.keep("drop_seen", drop_seen);

  auto write_summary = [&](const std::string& status) {
    Json p = parameters_json(o.run, law, h, dt, s.stable_dt(), threads);
    p["strain_max"] = o.strain_max;
    p["partial_volume"] = o.partial_volume;
    p["surface_correction"] = o.surface_correction;
    p["integrator"] = Integ::name;
    p["damping"] = o.damping;
    Json j = run_summary("dc_test", status, argc, argv, g.resolution, s, n_steps, clock, p,
                         energy.json(s, s.energy_account()));
    const bool has_peak = peak > 0;
    j["peak_tensile_stress_Pa"] = has_peak ? peak : NAN;
    j["peak_tensile_stress_kPa"] = has_peak ? 1e-3 * peak : NAN;
    j["axial_strain_at_peak"] = has_peak ? peak_strain : NAN;
    j["axial_strain_at_peak_percent"] = has_peak ? 100.0 * peak_strain : NAN;
    j["peak_wall_force_N"] = has_peak ? peak_force : NAN;
    j["time_at_peak_s"] = has_peak ? peak_time : NAN;
    j["step_at_peak"] = peak_step;
    // A peak is only a peak if the stress fell after it; otherwise the run
    // stopped on the rising branch (raise --strain-max).
    j["peak_detected"] = has_peak && last_sigma < 0.9 * peak;
    j["peak_snapshot"] = Json{{"axial_strain", peak_snap_strain}, {"tensile_stress_Pa", peak_snap_stress},
                              {"vtu", "dc_peak_peak.vtu"}, {"png", "damage_peak.png"}};
    j["onset_of_new_damage"] = onset;
    j["precrack_broken_bonds"] = precrack_broken;
    Json geo = Json::object();
    geo["diameter_m"] = D;
    geo["thickness_m"] = t;
    geo["disc_volume_m3"] = g.volume();
    geo["node_volume_total_m3"] = double(s.num_nodes()) * h * h * h;
    geo["lower_wall_z_m"] = dc.lower_wall_z();
    geo["upper_wall_z_m"] = dc.upper_wall_z();
    geo["precrack_length_m"] = crack.length;
    geo["precrack_angle_deg"] = crack.angle_deg;
    Json tips = Json::array();
    for (int w = 0; w < 2; ++w) tips.push_back({crack.tip(dc.centre, w).x(), crack.tip(dc.centre, w).y(), crack.tip(dc.centre, w).z()});
    geo["precrack_tips_m"] = tips;
    // as_const: the mutable state() marks the forces stale, and the next step
    // would re-evaluate them (with the end-of-step velocities): writing the
    // summary must not change the run.
    geo["mid_plane_y_m"] = section_nodes.empty() ? 0.0 : double(std::as_const(s).state().X.y[section_nodes.front()]);
    j["geometry"] = geo;
    j["snapshots"] = Json(snap_list);
    j["paper"] = Json{{"experimental_tensile_strength_kPa", Json::array({12.0, 15.0})},
                      {"peak_axial_strain_percent_approx", 2.6}, {"h_m", 7.8125e-4}, {"dt_s", 1e-6}};
    save_json(j, out / "summary.json");
  };

  write_summary("running");
  if (!ck.resuming()) {
    rec.record();
    curve.row(energy.row(s, {0.0, load() / area, load(), double(precrack_broken) / double(s.num_bonds()),
                             observe::kinetic_energy(s), 0.0, load_lower()},
                          true));
    snapshot("initial", "damage at the start (the pre-crack)");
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
    s.step();
    ranks().balance(s, k, o.run.rebalance_every, {.escape = o.run.rebalance_escape * h,
                                                    .ghost_weight = o.run.rebalance_ghost_weight}, cut_always);
    const double eps = strain();
    if (next_target < std::size(snapshot_strains) && snapshot_strains[next_target] <= o.strain_max &&
        eps >= snapshot_strains[next_target]) {
      char title[96];
      std::snprintf(title, sizeof title, "damage at %.2f %% axial strain (paper Fig. 5)", 100.0 * snapshot_strains[next_target]);
      snapshot(strain_tag(snapshot_strains[next_target]), title);
      ++next_target;
      write_summary("running");
    }
    if (k % rec_every != 0 && k != n_steps) continue;

    const double P = load(), sig = P / area;
    last_sigma = sig;
    const long long broken = observe::broken_bonds(s, 0, s.num_nodes());
    curve.row(energy.row(s, {eps, sig, P, double(broken) / double(s.num_bonds()), observe::kinetic_energy(s), s.time(),
                             load_lower()},
                          k % (energy_row_stride * rec_every) == 0 || k == n_steps));
    if (k % series_every == 0 || k == n_steps) {
      rec.record();  // collective sums, no gather under mpirun
    }

    if (sig > peak) {
      peak = sig;
      peak_strain = eps;
      peak_time = s.time();
      peak_force = P;
      peak_step = k;
      if (k - last_peak_write >= peak_gap) write_peak();
      else peak_pending = true;
    } else if (peak_pending) {
      write_peak();
    }
    if (onset_seen && !drop_seen && sig < 0.5 * peak) {
      drop_seen = true;
      snapshot("drop", "damage after the drop (stress below half the peak)");
      write_summary("running");
    }
    if (!onset_seen && broken > precrack_broken) {
      onset_seen = true;
      onset = Json::object();
      onset["axial_strain"] = eps;
      onset["tensile_stress_Pa"] = sig;
      onset["new_broken_bonds"] = broken - precrack_broken;
      snapshot("onset", "damage at the onset of new bond breakage");
      write_summary("running");
    }

    char extra[160];
    std::snprintf(extra, sizeof extra, "strain %.3f %%  sigma_t %6.2f kPa  broken %.3f %%  contacts %zu", 100.0 * eps,
                  1e-3 * sig, 100.0 * double(broken) / double(s.num_bonds()), s.num_contacts());
    progress.update(double(k) / double(n_steps), extra);
  }
  if (peak_pending) write_peak();
  snapshot("final", "damage at the end of the run");
  if (ranks().writes_images()) {  // under mpirun: rank 0 draws the images
    char t[96];
    std::snprintf(t, sizeof t, "damage at the peak (%.3f %% axial strain)", 100.0 * peak_snap_strain);
    io::write_section_png(out / "damage_peak.png", peak_section, t, "damage [-]", 0.0, 1.0, h);
    std::snprintf(t, sizeof t, "mean bond softening d at the peak (%.3f %% axial strain)", 100.0 * peak_snap_strain);
    io::write_section_png(out / "softening_peak.png", peak_softening, t, "mean bond damage d [-]", 0.0, 1.0, h);

    io::PlotOptions po;
    char title[160];
    std::snprintf(title, sizeof title, "DC test, resolution %d (h = %.3g mm): peak %.2f kPa at %.2f %%", g.resolution,
                  1e3 * h, 1e-3 * peak, 100.0 * peak_strain);
    po.title = title;
    po.x_label = "axial strain [%]";
    po.x_scale = 100.0;
    po.y_label = "tensile stress 2P/(pi D t) [kPa]";
    po.y_scale = 1e-3;
    po.band = io::HorizontalBand{12.0, 15.0, "experiments: tensile strength 12-15 kPa (paper)"};
    io::plot_png(out / "stress_strain.csv",
                 std::vector<io::CsvCurve>{{"axial_strain", "tensile_stress_Pa", "pdem PD-DEM", "lines", {}}},
                 out / "stress_strain.png", po);
  }

  const double wall_s = clock.now();
  write_summary("completed");
  std::printf("dc_test: peak tensile stress %.3f kPa at %.3f %% axial strain (paper: 12-15 kPa, near 2.6 %%); "
              "%lld steps in %s\n",
              1e-3 * peak, 100.0 * peak_strain, s.step_count(), format_duration(wall_s).c_str());
  if (!(last_sigma < 0.9 * peak))
    std::printf("dc_test: note: the stress had not fallen below 90 %% of its maximum by --strain-max = %g: no peak "
                "yet, the maximum reported is the last value (raise --strain-max)\n",
                o.strain_max);
  std::printf("dc_test: outputs in %s (stress_strain.png, dc.pvd, summary.json)\n", out.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Ranks::init(argc, argv);  // MPI under mpirun
  DcOptions o;
  o.run.resolution = default_resolution;
  o.run.rate = default_rate;
  o.run.out = "out/dc";
  o.run.mat.wall_friction = 0.5;
  Cli cli("dc_test",
          "Diametral compression (Brazilian) test of a compacted-clay disc (D = 50 mm, t = 25 mm) with a 15 mm\n"
          "pre-crack at 45 degrees, between two rigid walls; PD-DEM with bilinear bond softening, as in the\n"
          "source paper (docs/model.md 5.1). Writes stress_strain.csv/.png, VTU/PVD damage snapshots, mid-plane\n"
          "damage PNGs and summary.json into --out.");
  add_common_options(cli, o.run, "speed of the lower wall, moving up [m/s] (the paper: 0.001; the default is 10x faster, docs/tradeoffs.md)");
  cli.number("strain-max", o.strain_max, "stop at this axial strain (wall displacement / D) [-]",
             [](double v) { return v > 0.0 && v < 0.5; }, "must lie in (0, 0.5)");
  cli.on_off("partial-volume", o.partial_volume,
             "partial-volume (PA-HHB) weights of the bonds near the horizon (docs/model.md 4a)");
  cli.on_off("surface-correction", o.surface_correction,
             "volume-method surface correction of the bonds (docs/model.md 4a)");
  cli.choice("integrator", o.integrator,
             "verlet (explicit dynamics), or adr: adaptive dynamic relaxation, one pseudo-step per wall increment",
             {"verlet", "adr"});
  cli.number("damping", o.damping, "Cundall local damping coefficient of the Verlet kicks, in [0, 1) [-]",
             [](double v) { return v >= 0.0 && v < 1.0; }, "must lie in [0, 1)");
  add_restart_options(cli, o.restart);
  return driver_main(
      cli, argc, argv,
      [&] {
        check_common(o.run);
        if (o.integrator == "adr" && o.damping > 0.0)
          throw UsageError("--damping applies to --integrator verlet (ADR sets its own damping)");
      },
      [&] {
        resume_options(cli, "dc_test", o.restart, o.run.out, [&] { return dc_option_values(o); });
        auto run = [&]<class T>() {
          if (o.integrator == "adr") return run_dc<T>(o, AdaptiveDynamicRelaxation{}, argc, argv);
          if (o.damping > 0.0) return run_dc<T>(o, LocalDampingVerlet(o.damping), argc, argv);
          return run_dc<T>(o, VelocityVerlet{}, argc, argv);
        };
        return o.run.precision == "float" ? run.template operator()<float>() : run.template operator()<double>();
      });
}
