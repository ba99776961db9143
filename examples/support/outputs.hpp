#pragma once
/// Output helpers shared by the drivers: a snapshot with its damage
/// sections (pdem/io/section.hpp) and its summary entry, and a rolling VTU
/// snapshot.

#include "json.hpp"
#include "ranks.hpp"

#include <pdem/io/recorder.hpp>
#include <pdem/io/section.hpp>
#include <pdem/pdem.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace pdem::examples {

/// A snapshot of the drivers' series: `rec`'s VTU frame `tag`, and the
/// mid-plane damage and mean-bond-softening sections as damage_<tag>.png
/// and softening_<tag>.png (titled `title`, e.g. "damage at 10 mm ...").
/// Returns its summary.json entry (tag, time, step, file names) for the
/// driver to add its own quantities to. Under mpirun it is collective and
/// needs no gather: the owners compute their nodes' fields, rank 0 writes
/// the files (io::Recorder::snapshot, io::collect_section).
template <class S>
Json damage_snapshot(io::Recorder<S>& rec, const S& s, const std::filesystem::path& out, const std::string& tag,
                     const std::string& title, const std::vector<std::size_t>& nodes, const io::Window& frame, double h) {
  const bool writes = ranks().writes_images();  // under mpirun: rank 0 writes the files
  const auto png = out / ("damage_" + tag + ".png");
  const auto soft_png = out / ("softening_" + tag + ".png");
  Json e = Json::object();
  e["tag"] = tag;
  e["time_s"] = s.time();
  e["step"] = s.step_count();
  const auto vtu = rec.snapshot(tag);
  e["vtu"] = writes ? vtu.filename().string() : std::string();
  e["png"] = png.filename().string();
  e["png_softening"] = soft_png.filename().string();
  const auto phi = io::collect_section(s, nodes, [&](auto l) { return s.damage(l); }, frame);
  const auto soft = io::collect_section(s, nodes, [&](auto l) { return observe::mean_bond_damage(s, l); }, frame);
  if (!writes) return e;
  io::write_section_png(png, phi, title, "damage [-]", 0.0, 1.0, h);
  io::write_section_png(soft_png, soft, "mean bond softening d, " + title.substr(title.find(' ') + 1),
                        "mean bond damage d [-]", 0.0, 1.0, h);
  return e;
}

/// A snapshot series of one frame that is replaced each time: `name.pvd`
/// indexes exactly one `name_<tag>.vtu`, the latest written (e.g. the state
/// at the running peak, or the last state before a crack). Collective
/// under mpirun; rank 0 writes it.
template <class S>
std::filesystem::path replace_snapshot(const S& s, const std::filesystem::path& dir, const std::string& name,
                                       const std::string& tag) {
  io::Recorder<S> r(s, dir, name);  // starts name.pvd afresh (on rank 0)
  return r.snapshot(tag);
}

}  // namespace pdem::examples
