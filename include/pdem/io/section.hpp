#pragma once
/// A section through a body: the nodes of one lattice layer y = const (for
/// a disc with its axis along y, its mid-plane), a node field on it at the
/// deformed positions inside a fixed x-z window, and its image as a PNG
/// (io::write_field_png). The paper drivers draw damage, bond softening and
/// stress sections with it; a section kept in a checkpoint (its points and
/// window) is drawn at the end as it was.
///
/// @code
/// const auto layer = io::mid_plane_nodes(s, 0.0);
/// const io::Window frame{-0.04, 0.04, -0.03, 0.03};
/// io::write_section_png("damage.png", io::take_section(s, layer, s.damage(), frame), "damage", "damage [-]",
///                       0.0, 1.0, s.h());
/// @endcode

#include <pdem/io/plot.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace pdem::io {

/// The nodes of the lattice layer whose reference y is nearest to `y0`
/// (ties go to the positive side): the disc's mid-plane section.
template <class S>
std::vector<std::size_t> mid_plane_nodes(const S& s, double y0 = 0.0) {
  const auto& X = s.state().X;
  const double tol = 1e-6 * s.h();
  double dmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.num_nodes(); ++i) dmin = std::min(dmin, std::abs(double(X.y[i]) - y0));
  bool positive_side = false;
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    positive_side = positive_side || std::abs(double(X.y[i]) - y0 - dmin) <= tol;
  const double best = positive_side ? dmin : -dmin;
  std::vector<std::size_t> nodes;
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    if (std::abs(double(X.y[i]) - y0 - best) < 0.25 * s.h()) nodes.push_back(i);
  return nodes;
}

/// A field on the mid-plane section: deformed x and z [m] and the value.
struct Section {
  std::vector<double> x, z, value;
  double y = 0.0;           ///< reference y of the layer [m]
  std::size_t outside = 0;  ///< section nodes outside the window (fragments flown away), not drawn
  double x0 = NAN, x1 = NAN, z0 = NAN, z1 = NAN;  ///< the window it was taken in (the image's fixed frame) [m]
};

/// The part of the x-z plane a section image shows [m]: fixed, so that
/// frames compare and a few fragments thrown far away do not shrink the
/// specimen to a dot.
struct Window {
  double x0, x1, z0, z1;
  bool contains(double x, double z) const { return x >= x0 && x <= x1 && z >= z0 && z <= z1; }
};

namespace detail {
// A section in `window`, no point yet.
inline Section empty_section(const Window& window) {
  Section sec;
  sec.x0 = window.x0, sec.x1 = window.x1, sec.z0 = window.z0, sec.z1 = window.z1;
  return sec;
}
// Adds the node at deformed (x, z) with `value`, or counts it outside the window.
inline void add_point(Section& sec, const Window& window, double x, double z, double value) {
  if (!window.contains(x, z)) {
    ++sec.outside;
    return;
  }
  sec.x.push_back(x);
  sec.z.push_back(z);
  sec.value.push_back(value);
}
}  // namespace detail

/// Extracts `value` (one per node) on `nodes`, at the deformed positions
/// inside `window`.
template <class S, class V>
Section take_section(const S& s, const std::vector<std::size_t>& nodes, const V& value, const Window& window) {
  Section sec = detail::empty_section(window);
  const auto& st = s.state();
  for (std::size_t i : nodes)
    detail::add_point(sec, window, double(st.X.x[i]) + double(st.u.x[i]), double(st.X.z[i]) + double(st.u.z[i]),
                      double(value[i]));
  if (!nodes.empty()) sec.y = double(st.X.y[nodes.front()]);
  return sec;
}

/// take_section() in a distributed run too, without Solver::gather_state:
/// each node's deformed position and value are computed on its owner and
/// the section is assembled on rank 0 (Solver::collect); the other ranks
/// get an empty section. `values(list)` returns the values of the nodes of
/// `list` (a std::span<const index_t>) in its order, e.g.
/// `[&](auto l) { return s.damage(l); }`; it then reads no more than the
/// listed nodes need. Collective in a distributed run; serially (and on
/// rank 0) the section take_section() gives, bit for bit.
template <class S, class Values>
Section collect_section(const S& s, const std::vector<std::size_t>& nodes, Values&& values, const Window& window) {
  const std::vector<index_t> list(nodes.begin(), nodes.end());
  const std::vector<double> t = s.collect(list, 3, [&](std::span<const index_t> mine, std::vector<double>& out) {
    const auto v = values(mine);
    const auto& st = s.state();
    for (std::size_t k = 0; k < mine.size(); ++k) {
      const std::size_t i = std::size_t(mine[k]);
      out.push_back(double(st.X.x[i]) + double(st.u.x[i]));
      out.push_back(double(st.X.z[i]) + double(st.u.z[i]));
      out.push_back(double(v[k]));
    }
  });
  Section sec = detail::empty_section(window);
  if (t.size() != 3 * nodes.size()) return sec;  // not rank 0
  for (std::size_t q = 0; q < nodes.size(); ++q) detail::add_point(sec, window, t[3 * q], t[3 * q + 1], t[3 * q + 2]);
  if (!nodes.empty()) sec.y = double(s.state().X.y[nodes.front()]);
  return sec;
}

/// Writes a section as a PNG (with its gnuplot script and data beside it).
/// Returns false (and says why on stderr) when gnuplot is unavailable.
inline bool write_section_png(const std::filesystem::path& png, const Section& sec, const std::string& title,
                              const std::string& value_label, double vmin, double vmax, double h,
                              const std::string& palette = {}) {
  io::FieldPlotOptions o;
  o.title = sec.outside ? title + " (" + std::to_string(sec.outside) + " nodes outside the frame)" : title;
  o.a_label = "x [m]";
  o.b_label = "z [m]";
  o.value_label = value_label;
  o.value_min = vmin;
  o.value_max = vmax;
  o.cell_size = h;
  o.point_size = 0.0;
  o.a_min = sec.x0, o.a_max = sec.x1, o.b_min = sec.z0, o.b_max = sec.z1;
  if (!palette.empty()) o.palette = palette;
  return io::write_field_png(png, sec.x, sec.z, sec.value, o);
}

}  // namespace pdem::io
