#pragma once
/// Recorder: the solver's outputs a user looks at — a CSV time series and
/// a VTU + PVD snapshot series for ParaView — written as the run goes.

#include <pdem/errors.hpp>

#include <pdem/io/csv.hpp>
#include <pdem/io/pvd.hpp>
#include <pdem/io/vtu.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pdem::io {

/// Records a solver `S` (any pdem::Solver) into a directory:
/// - `<name>.csv`: one row per `record()` with step, time [s], kinetic and
///   elastic energy [J], broken directed bonds, broken fraction, then the
///   user columns added with `add_column` (reactions, wall forces, ...);
/// - `<name>_<step>.vtu` per `snapshot()` plus `<name>.pvd` indexing them,
///   with damage, displacement, velocity, stress, body and gid per node
///   (and, with contact, contact force magnitude and angular velocity), and
///   the contact radius (h/2 on the lattice, a DEM sphere's own).
/// Every file is flushed (CSV) or atomically replaced (VTU, PVD) as it is
/// written, so a killed run leaves valid outputs up to its last record.
///
/// @code
/// pdem::io::Recorder rec(solver, "out", "disc");
/// rec.add_column("wall_fz", [&] { return solver.wall_force(top).z(); });
/// for (...) { solver.run(100); rec.record(); }
/// rec.snapshot();
/// @endcode
template <class S>
class Recorder {
public:
  /// Opens (or with `append`, continues) the series in `dir`, creating it.
  /// Throws pdem::IoError naming the directory when it cannot be
  /// created or written.
  Recorder(const S& solver, std::filesystem::path dir, std::string name = "pdem", bool append = false)
      : m_solver(solver), m_dir(std::move(dir)), m_name(std::move(name)), m_append(append) {
    std::error_code ec;
    std::filesystem::create_directories(m_dir, ec);
    if (ec) throw IoError(m_dir, "pdem: cannot create output directory '" + m_dir.string() + "': " + ec.message());
    const auto probe = m_dir / (".pdem_write_test_" + m_name);
    if (std::FILE* f = std::fopen(probe.string().c_str(), "w")) {
      std::fclose(f);
      std::filesystem::remove(probe, ec);
    } else {
      throw IoError(m_dir, "pdem: output directory '" + m_dir.string() + "' is not writable");
    }
    // On resume, rows and frames written after the checkpoint belong to a
    // future that is about to be recomputed: drop them.
    if (append && std::filesystem::exists(m_dir / (m_name + ".csv")))
      truncate_after(m_dir / (m_name + ".csv"), double(solver.step_count()));
    if (append && std::filesystem::exists(m_dir / (m_name + ".pvd")))
      m_pvd.emplace(PvdSeries::resume(m_dir, m_name, solver.time()));
    else
      m_pvd.emplace(m_dir, m_name);
  }

  /// Adds a user column to the CSV time series (before the first record()).
  void add_column(std::string name, std::function<double()> value) {
    if (m_csv) throw InvalidArgument("io::Recorder.add_column", name, "add columns before the first record()");
    m_columns.push_back(std::move(name));
    m_values.push_back(std::move(value));
  }

  /// Appends one row of the time series (and flushes it).
  void record() {
    if (!m_csv) {
      std::vector<std::string> cols = {"step", "time", "kinetic", "elastic", "broken_bonds", "broken_fraction"};
      cols.insert(cols.end(), m_columns.begin(), m_columns.end());
      m_csv.emplace(m_dir / (m_name + ".csv"), cols, m_append ? CsvSeries::Mode::append : CsvSeries::Mode::truncate);
    }
    const auto d = m_solver.diagnostics();
    std::vector<double> row = {double(d.step), d.time, d.kinetic, d.elastic, double(d.broken_bonds),
                               d.bonds > 0 ? double(d.broken_bonds) / double(d.bonds) : 0.0};
    for (auto& v : m_values) row.push_back(v());
    m_csv->row(std::span<const double>(row));
  }

  /// Writes a VTU snapshot of the current state and adds it to the PVD
  /// series. `tag` replaces the step number in the file name when given.
  /// @return the path written
  std::filesystem::path snapshot(const std::string& tag = {}) {
    using T = typename S::scalar_type;
    const auto& st = m_solver.state();
    const std::size_t n = st.size();
    std::vector<T> px(n), py(n), pz(n);
    for (std::size_t i = 0; i < n; ++i) {
      px[i] = st.X.x[i] + st.u.x[i];
      py[i] = st.X.y[i] + st.u.y[i];
      pz[i] = st.X.z[i] + st.u.z[i];
    }
    const std::vector<T> phi = m_solver.damage();
    const auto sig = m_solver.stress();
    std::vector<std::int32_t> body(st.body.begin(), st.body.end());
    std::vector<std::int32_t> gid(n);
    for (std::size_t i = 0; i < n; ++i) gid[i] = std::int32_t(st.gid[i]);
    PointData<T> frame;
    frame.set_points(px, py, pz)
        .add_scalar("damage", phi)
        .add_vector("displacement", st.u.x, st.u.y, st.u.z)
        .add_vector("velocity", st.v.x, st.v.y, st.v.z)
        .add_tensor("stress", sig[0], sig[1], sig[2], sig[3], sig[4], sig[5])
        .add_int("body", body)
        .add_int("gid", gid);
    std::vector<T> fc;
    if constexpr (S::contact_type::enabled) {
      fc = m_solver.contact_force_magnitude();
      const auto& w = m_solver.angular_velocity();
      frame.add_scalar("contact_force", fc).add_vector("angular_velocity", w.x, w.y, w.z);
    }
    // Contact radius (h/2 on the lattice, a DEM sphere's own): ParaView's
    // Glyph filter draws the spheres to size with "Scale Array" radius.
    std::vector<T> radius(m_solver.radius().begin(), m_solver.radius().end());
    frame.add_scalar("radius", radius);
    char num[32];
    std::snprintf(num, sizeof num, "%09lld", (long long)m_solver.step_count());
    const auto file = m_dir / (m_name + "_" + (tag.empty() ? std::string(num) : tag) + ".vtu");
    write_vtu(file, frame);
    m_pvd->add(m_solver.time(), file);
    return file;
  }

  const std::filesystem::path& dir() const noexcept { return m_dir; }

private:
  const S& m_solver;
  std::filesystem::path m_dir;
  std::string m_name;
  bool m_append;
  std::vector<std::string> m_columns;
  std::vector<std::function<double()>> m_values;
  std::optional<CsvSeries> m_csv;
  std::optional<PvdSeries> m_pvd;
};

}  // namespace pdem::io
