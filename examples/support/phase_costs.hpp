#pragma once
/// Cost of a run by phase (issue 10, item 4): the wall and CPU time of the
/// solver's steps, the steps and the contact-list rebuilds, binned by the
/// phase the scene is in: a driver says which phase each step belongs to.
/// The cost per node-step of each phase is what compares an intact body
/// with the rubble it becomes: the same nodes, other work (contact lists,
/// free-node rotation, broken bonds skipped).
///
///   PhaseCosts pc({"intact", "cracking", "rubble"});
///   pc.step(phase, s.num_nodes(), s.contact_rebuilds(), [&] { s.step(); });
///   summary["phase_costs"] = pc.json();
///
/// Its counters go into a checkpoint (numbers(), restore()) so that a
/// resumed run reports the whole run's figures.

#include "json.hpp"

#include <chrono>
#include <cstddef>
#include <ctime>
#include <string>
#include <utility>
#include <vector>

namespace pdem::examples {

class PhaseCosts {
public:
  explicit PhaseCosts(std::vector<std::string> names) : m_names(std::move(names)), m_bins(m_names.size()) {}

  /// Runs `step` (one solver step) and charges its time to phase `phase`;
  /// `rebuilds_before` / `rebuilds` are the solver's contact-rebuild counter.
  template <class Step, class Rebuilds>
  void step(std::size_t phase, std::size_t nodes, Rebuilds&& rebuilds, Step&& one_step) {
    Bin& b = m_bins.at(phase);
    const long long r0 = rebuilds();
    const std::clock_t c0 = std::clock();
    const auto t0 = std::chrono::steady_clock::now();
    one_step();
    b.wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    b.cpu += double(std::clock() - c0) / CLOCKS_PER_SEC;
    b.rebuilds += double(rebuilds() - r0);
    b.steps += 1.0;
    b.node_steps += double(nodes);
  }

  /// Per phase: steps, rebuilds, wall and CPU seconds, and ns per node-step.
  Json json() const {
    Json j = Json::object();
    for (std::size_t p = 0; p < m_bins.size(); ++p) {
      const Bin& b = m_bins[p];
      Json e = Json::object();
      e["steps"] = (long long)b.steps;
      e["contact_rebuilds"] = (long long)b.rebuilds;
      e["wall_s"] = b.wall;
      e["cpu_s"] = b.cpu;
      e["wall_ns_per_node_step"] = b.node_steps > 0 ? 1e9 * b.wall / b.node_steps : 0.0;
      e["cpu_ns_per_node_step"] = b.node_steps > 0 ? 1e9 * b.cpu / b.node_steps : 0.0;
      j[m_names[p]] = e;
    }
    return j;
  }

  /// One line: "intact 412 ns, cracking 455 ns, rubble 398 ns per node-step (CPU)".
  std::string line() const {
    std::string s;
    char buf[96];
    for (std::size_t p = 0; p < m_bins.size(); ++p) {
      const Bin& b = m_bins[p];
      std::snprintf(buf, sizeof buf, "%s%s %.0f ns (%lld steps, %lld rebuilds)", p ? ", " : "", m_names[p].c_str(),
                    b.node_steps > 0 ? 1e9 * b.cpu / b.node_steps : 0.0, (long long)b.steps, (long long)b.rebuilds);
      s += buf;
    }
    return s + " CPU per node-step";
  }

  std::vector<double> numbers() const {
    std::vector<double> v;
    for (const Bin& b : m_bins) v.insert(v.end(), {b.steps, b.rebuilds, b.wall, b.cpu, b.node_steps});
    return v;
  }
  void restore(const std::vector<double>& v) {
    if (v.size() != 5 * m_bins.size()) return;  // an older checkpoint: start counting at the resume
    for (std::size_t p = 0; p < m_bins.size(); ++p) {
      const double* q = v.data() + 5 * p;
      m_bins[p] = Bin{q[0], q[1], q[2], q[3], q[4]};
    }
  }

private:
  struct Bin {
    double steps = 0, rebuilds = 0, wall = 0, cpu = 0, node_steps = 0;
  };
  std::vector<std::string> m_names;
  std::vector<Bin> m_bins;
};

}  // namespace pdem::examples
