#pragma once
/// Recorder: the solver's outputs a user looks at — a CSV time series and
/// a VTU + PVD snapshot series for ParaView — written as the run goes.

#include <pdem/errors.hpp>

#include <pdem/io/csv.hpp>
#include <pdem/io/pvd.hpp>
#include <pdem/io/vtu.hpp>
#include <pdem/parallel/communicator.hpp>
#include <pdem/types.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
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
/// How a distributed run's snapshots are written (Recorder).
enum class VtuLayout {
  whole,   ///< one VTU of every node, written by rank 0 from the owners' values (Solver::collect)
  pieces,  ///< one VTU piece per rank (its own nodes) and a .pvtu from rank 0
};

template <class S>
class Recorder {
public:
  /// Opens (or with `append`, continues) the series in `dir`, creating it.
  /// In a distributed run (Solver::distribute) every rank builds its
  /// Recorder, on the same `dir` or not, and rank 0 alone writes the CSV,
  /// the PVD and, with VtuLayout::whole, each snapshot's VTU; with
  /// VtuLayout::pieces every rank writes its own nodes as one piece of
  /// each snapshot and rank 0 the `.pvtu` (snapshot()). Throws
  /// pdem::IoError naming the directory when it cannot be created or
  /// written.
  Recorder(const S& solver, std::filesystem::path dir, std::string name = "pdem", bool append = false,
           VtuLayout layout = VtuLayout::whole)
      : m_solver(solver), m_dir(std::move(dir)), m_name(std::move(name)), m_append(append),
        m_pieces(layout == VtuLayout::pieces) {
    std::error_code ec;
    std::filesystem::create_directories(m_dir, ec);
    if (ec) throw IoError(m_dir, "pdem: cannot create output directory '" + m_dir.string() + "': " + ec.message());
    const auto* comm = solver.communicator();
    const auto probe =
        m_dir / (".pdem_write_test_" + m_name + (comm ? "_" + std::to_string(comm->rank()) : std::string()));
    if (std::FILE* f = std::fopen(probe.string().c_str(), "w")) {
      std::fclose(f);
      std::filesystem::remove(probe, ec);
    } else {
      throw IoError(m_dir, "pdem: output directory '" + m_dir.string() + "' is not writable");
    }
    if (!writes_series()) return;  // another rank of a distributed run: rank 0 writes the series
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
    // Every rank evaluates the row: diagnostics() and a column may be
    // collective sums in a distributed run.
    const auto d = m_solver.diagnostics();
    std::vector<double> row = {double(d.step), d.time, d.kinetic, d.elastic, double(d.broken_bonds),
                               d.bonds > 0 ? double(d.broken_bonds) / double(d.bonds) : 0.0};
    for (auto& v : m_values) row.push_back(v());
    if (!writes_series()) return;  // another rank of a distributed run: rank 0 writes the series
    if (!m_csv) {
      std::vector<std::string> cols = {"step", "time", "kinetic", "elastic", "broken_bonds", "broken_fraction"};
      cols.insert(cols.end(), m_columns.begin(), m_columns.end());
      m_csv.emplace(m_dir / (m_name + ".csv"), cols, m_append ? CsvSeries::Mode::append : CsvSeries::Mode::truncate);
    }
    m_csv->row(std::span<const double>(row));
  }

  /// Writes a VTU snapshot of the current state and adds it to the PVD
  /// series. `tag` replaces the step number in the file name when given.
  /// In a distributed run it is collective, and needs no
  /// Solver::gather_state: each node's fields are computed on its owner,
  /// where they are current (the bond ghosts the stress reads are
  /// refreshed by each step). With VtuLayout::whole they are brought to
  /// rank 0 (Solver::collect: 24 doubles a node with contact), which writes the
  /// VTU of every node, byte for byte the serial run's; with
  /// VtuLayout::pieces each rank writes its own nodes as
  /// `<stem>_<rank>.vtu` and rank 0 the `<stem>.pvtu` that joins them. Rank
  /// 0 adds the PVD entry.
  /// @return the path of the snapshot (the .vtu or .pvtu; with
  /// VtuLayout::pieces a rank's own piece off rank 0), which with
  /// VtuLayout::whole only rank 0 writes
  std::filesystem::path snapshot(const std::string& tag = {}) {
    char num[32];
    std::snprintf(num, sizeof num, "%09lld", (long long)m_solver.step_count());
    const std::string stem = m_name + "_" + (tag.empty() ? std::string(num) : tag);
    parallel::Communicator* comm = m_solver.communicator();
    if (!comm) {
      const auto file = m_dir / (stem + ".vtu");
      write_nodes(file, nullptr);
      m_pvd->add(m_solver.time(), file);
      return file;
    }
    if (!m_pieces) {
      const auto file = m_dir / (stem + ".vtu");
      if (collect_frame()) {
        write_frame(file);
        m_pvd->add(m_solver.time(), file);
      }
      return file;
    }
    const int me = comm->rank();
    std::vector<index_t> mine;
    const auto owner = m_solver.node_owner();
    for (std::size_t i = 0; i < owner.size(); ++i)
      if (owner[i] == me) mine.push_back(index_t(i));
    std::vector<std::filesystem::path> pieces;
    for (int q = 0; q < comm->size(); ++q) pieces.push_back(m_dir / (stem + "_" + std::to_string(q) + ".vtu"));
    const auto& frame = write_nodes(pieces[std::size_t(me)], &mine);
    if (me != 0) return pieces[std::size_t(me)];
    const auto index = m_dir / (stem + ".pvtu");
    write_pvtu(index, frame, pieces);
    m_pvd->add(m_solver.time(), index);
    return index;
  }

  /// The VTU of the nodes `nodes` (all when null) of the current state,
  /// in their order: what snapshot() writes, and the file a rank's piece
  /// equals in the serial run (tests/mpi/distributed_contact_mpi_test.cpp).
  const PointData<typename S::scalar_type>& write_nodes(const std::filesystem::path& file,
                                                        const std::vector<index_t>* nodes) {
    fill_frame(nodes);
    return write_frame(file);
  }

  const std::filesystem::path& dir() const noexcept { return m_dir; }

private:
  // The fields of the nodes `nodes` (all when null), in their order, into m_frame.
  void fill_frame(const std::vector<index_t>* nodes) {
    using T = typename S::scalar_type;
    const auto& st = m_solver.state();
    const std::size_t n = nodes ? nodes->size() : st.size();
    auto at = [&](std::size_t k) { return nodes ? std::size_t((*nodes)[k]) : k; };
    auto pick = [&](const auto& a) {
      std::vector<std::remove_cvref_t<decltype(a[0])>> v(n);
      for (std::size_t k = 0; k < n; ++k) v[k] = a[at(k)];
      return v;
    };
    Frame& f = m_frame;
    f = Frame{};
    f.px.resize(n), f.py.resize(n), f.pz.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = at(k);
      f.px[k] = st.X.x[i] + st.u.x[i];
      f.py[k] = st.X.y[i] + st.u.y[i];
      f.pz[k] = st.X.z[i] + st.u.z[i];
    }
    // Damage and stress of the listed nodes only (a piece: this rank's).
    f.phi = nodes ? m_solver.damage(*nodes) : m_solver.damage();
    for (int c = 0; c < 3; ++c) {
      f.u[std::size_t(c)] = pick(st.u[c]);
      f.v[std::size_t(c)] = pick(st.v[c]);
    }
    f.sig = nodes ? m_solver.stress(*nodes) : m_solver.stress();
    f.body.resize(n), f.gid.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      f.body[k] = std::int32_t(st.body[at(k)]);
      f.gid[k] = std::int32_t(st.gid[at(k)]);
    }
    if constexpr (S::contact_type::enabled) {
      f.fc = pick(m_solver.contact_force_magnitude());
      const auto& w = m_solver.angular_velocity();
      for (int c = 0; c < 3; ++c) f.w[std::size_t(c)] = pick(w[c]);
    }
    // Contact radius (h/2 on the lattice, a DEM sphere's own): ParaView's
    // Glyph filter draws the spheres to size with "Scale Array" radius.
    const auto& r = m_solver.radius();
    f.radius.resize(n);
    for (std::size_t k = 0; k < n; ++k) f.radius[k] = T(r[at(k)]);
  }

  // Visits m_frame's columns, one value a node each, in a fixed order.
  template <class F>
  void for_each_column(F&& g) {
    Frame& f = m_frame;
    g(f.px), g(f.py), g(f.pz), g(f.phi);
    for (auto& c : f.u) g(c);
    for (auto& c : f.v) g(c);
    for (auto& c : f.sig) g(c);
    g(f.body), g(f.gid);
    if constexpr (S::contact_type::enabled) {
      g(f.fc);
      for (auto& c : f.w) g(c);
    }
    g(f.radius);
  }

  // A distributed run's whole frame: every rank fills the columns of its
  // own nodes, rank 0 receives them (Solver::collect) and puts every
  // node's in global order. True on rank 0, which then holds in m_frame
  // the frame the serial run fills.
  bool collect_frame() {
    std::size_t width = 0;
    for_each_column([&](auto&) { ++width; });
    const std::size_t n = m_solver.num_nodes();
    std::vector<index_t> every(n);
    for (std::size_t i = 0; i < n; ++i) every[i] = index_t(i);
    const std::vector<double> table =
        m_solver.collect(every, width, [&](std::span<const index_t> mine, std::vector<double>& out) {
          const std::vector<index_t> list(mine.begin(), mine.end());
          fill_frame(&list);
          for (std::size_t k = 0; k < list.size(); ++k)
            for_each_column([&](auto& c) { out.push_back(double(c[k])); });
        });
    if (m_solver.communicator()->rank() != 0) return false;
    std::size_t col = 0;
    for_each_column([&](auto& c) {
      using V = typename std::remove_cvref_t<decltype(c)>::value_type;
      c.resize(n);
      for (std::size_t i = 0; i < n; ++i) c[i] = V(table[i * width + col]);
      ++col;
    });
    return true;
  }

  // Writes m_frame (what fill_frame or collect_frame put there) as a VTU.
  const PointData<typename S::scalar_type>& write_frame(const std::filesystem::path& file) {
    Frame& f = m_frame;
    PointData<typename S::scalar_type>& frame = f.data;
    frame = PointData<typename S::scalar_type>{};
    frame.set_points(f.px, f.py, f.pz)
        .add_scalar("damage", f.phi)
        .add_vector("displacement", f.u[0], f.u[1], f.u[2])
        .add_vector("velocity", f.v[0], f.v[1], f.v[2])
        .add_tensor("stress", f.sig[0], f.sig[1], f.sig[2], f.sig[3], f.sig[4], f.sig[5])
        .add_int("body", f.body)
        .add_int("gid", f.gid);
    if constexpr (S::contact_type::enabled)
      frame.add_scalar("contact_force", f.fc).add_vector("angular_velocity", f.w[0], f.w[1], f.w[2]);
    frame.add_scalar("radius", f.radius);
    write_vtu(file, frame);
    return frame;
  }
  const S& m_solver;
  std::filesystem::path m_dir;
  std::string m_name;
  bool m_append;
  std::vector<std::string> m_columns;
  std::vector<std::function<double()>> m_values;
  std::optional<CsvSeries> m_csv;
  std::optional<PvdSeries> m_pvd;
  bool m_pieces = false;
  bool writes_series() const { return !m_solver.communicator() || m_solver.communicator()->rank() == 0; }
  // The arrays of the last frame (PointData refers to them).
  struct Frame {
    std::vector<typename S::scalar_type> px, py, pz, phi, fc, radius;
    std::array<std::vector<typename S::scalar_type>, 3> u, v, w;
    std::array<std::vector<typename S::scalar_type>, 6> sig;
    std::vector<std::int32_t> body, gid;
    PointData<typename S::scalar_type> data;
  };
  Frame m_frame;
};

}  // namespace pdem::io
