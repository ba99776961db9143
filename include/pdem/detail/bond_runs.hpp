#pragma once
/// Bond runs: the lattice bond loop's layout (docs/performance.md, "Bond
/// runs"). On a lattice filled row by row, node i + 1 is usually node i's
/// neighbour along the row, and the bond of offset n from node i + t goes
/// to node i + t + D with the same D for a whole stretch of the row. A
/// *run* is such a stretch: the bonds of one lattice offset from a range
/// of consecutive nodes of one row to a range of consecutive neighbours.
/// The bond loop then walks each run with contiguous loads of u_i and u_j
/// (no index, no gather), one node per vector lane, and keeps each bond's
/// history in *slots* laid out run by run, so that it is contiguous too.
///
/// The runs of a row are sorted by D, so each node meets its bonds in the
/// order of its CSR row (neighbours by ascending index): its force is the
/// same sequential sum a plain loop over its row gives, whatever the
/// thread count. The table is a permutation of the families: every CSR
/// bond is in exactly one slot (slot_pos), so any point set gets a table;
/// off a row-by-row lattice the runs are just short. Rows of 65,536 bonds
/// or more (a horizon of some 25 h) get no table (an empty one).

#include <pdem/detail/env.hpp>
#include <pdem/errors.hpp>
#include <pdem/search/families.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

/// Whether the lattice bond loop walks each run in whole blocks of 16
/// lanes (1) or exactly, with the compiler's remainder loops (0); see
/// Solver::bond_blocks(). Blocks pay where the vectors are 512 bits wide
/// and lose where they are 256 (docs/performance.md, "Runs in whole
/// blocks"), so the default is 1 for GCC with AVX-512 and a tuning that
/// uses 512-bit vectors (every one but GCC's Intel tunings, which prefer
/// 256 bits), and 0 otherwise (Clang's choice of width is not visible to
/// the preprocessor). Define it to 0 or 1 to choose; PDEM_BOND_LOOP in the
/// environment overrides it at run time.
#ifndef PDEM_BOND_BLOCKS
#if defined(__GNUC__) && !defined(__clang__) && defined(__AVX512F__) && !defined(__tune_skylake_avx512__) &&   \
    !defined(__tune_cannonlake__) && !defined(__tune_icelake_client__) && !defined(__tune_icelake_server__) && \
    !defined(__tune_cascadelake__) && !defined(__tune_cooperlake__) && !defined(__tune_tigerlake__) &&         \
    !defined(__tune_rocketlake__) && !defined(__tune_sapphirerapids__)
#define PDEM_BOND_BLOCKS 1
#else
#define PDEM_BOND_BLOCKS 0
#endif
#endif

namespace pdem::detail {

struct BondRuns {
  /// One run: the nodes row_begin[r] + t for t in [t0, t0 + len), bonded
  /// to node + D by the lattice offset `code` (Solver's packed stencil code).
  struct Run {
    std::int32_t t0, len, D;
    std::uint32_t code;
  };
  /// Longest row: rows are cut at this length so that a row's accumulators
  /// fit in a small fixed buffer on the stack.
  static constexpr int max_row = 128;

  std::vector<index_t> row_begin{0};     ///< rows' node ranges, size rows + 1
  std::vector<std::uint32_t> row_run{0};  ///< runs of row r: [row_run[r], row_run[r + 1])
  std::vector<Run> runs;
  std::vector<offset_t> run_slot{0};  ///< slots of run q: [run_slot[q], run_slot[q + 1])
  /// The CSR bond of each slot as its place in its node's row: slot p of
  /// run q holds bond offsets[i] + slot_pos[p] of its node i (2 bytes a bond).
  std::vector<std::uint16_t> slot_pos;

  std::size_t num_rows() const noexcept { return row_begin.size() - 1; }
  std::size_t num_runs() const noexcept { return runs.size(); }
  std::size_t bytes() const noexcept {
    return sizeof(index_t) * row_begin.size() + sizeof(std::uint32_t) * row_run.size() + sizeof(Run) * runs.size() +
           sizeof(offset_t) * run_slot.size() + sizeof(std::uint16_t) * slot_pos.size();
  }
};

/// The runs of families `fam` whose bonds carry the packed offsets
/// `code[k]`. A row is a range of consecutive nodes each bonded to the next
/// by the same offset (the one of the row's first step), at most
/// BondRuns::max_row long. Empty (no rows) when a family has 65,536 bonds
/// or more.
template <class Code>
BondRuns build_bond_runs(const Families& fam, const Code* code) {
  BondRuns R;
  const std::size_t n = fam.num_nodes();
  for (std::size_t i = 0; i < n; ++i)
    if (fam.offsets[i + 1] - fam.offsets[i] > 65535) return R;
  // The offset code of i's bond to i + 1, or no value.
  auto step_code = [&](std::size_t i, std::uint32_t& c) {
    if (i + 1 >= n) return false;
    const auto row = fam.row(i);
    const auto it = std::lower_bound(row.begin(), row.end(), index_t(i + 1));
    if (it == row.end() || *it != index_t(i + 1)) return false;
    c = std::uint32_t(code[std::size_t(fam.offsets[i] + (it - row.begin()))]);
    return true;
  };
  std::vector<index_t> begins;
  for (std::size_t i = 0; i < n;) {
    begins.push_back(index_t(i));
    std::size_t e = i + 1;
    std::uint32_t c0 = 0, c = 0;
    if (step_code(i, c0))
      while (e < n && e - i < std::size_t(BondRuns::max_row) && step_code(e - 1, c) && c == c0) ++e;
    i = e;
  }
  begins.push_back(index_t(n));
  const std::size_t nrows = begins.size() - 1;
  // Per row, its runs (in row-local slot order), built in parallel.
  struct Key {
    std::int32_t D;
    std::uint32_t code;
    std::int32_t t;
    std::uint16_t pos;
  };
  std::vector<std::vector<BondRuns::Run>> row_runs(nrows);
  std::vector<std::vector<std::uint16_t>> row_slots(nrows);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::size_t r = 0; r < nrows; ++r) {
    const std::size_t i0 = std::size_t(begins[r]), i1 = std::size_t(begins[r + 1]);
    std::vector<Key> keys;
    keys.reserve(std::size_t(fam.offsets[i1] - fam.offsets[i0]));
    for (std::size_t i = i0; i < i1; ++i)
      for (offset_t k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k)
        keys.push_back({std::int32_t(fam.neighbors[std::size_t(k)] - index_t(i)), std::uint32_t(code[std::size_t(k)]),
                        std::int32_t(i - i0), std::uint16_t(k - fam.offsets[i])});
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      if (a.D != b.D) return a.D < b.D;
      if (a.code != b.code) return a.code < b.code;
      return a.t < b.t;
    });
    auto& out = row_runs[r];
    auto& slots = row_slots[r];
    slots.reserve(keys.size());
    for (std::size_t a = 0; a < keys.size();) {
      std::size_t b = a + 1;
      while (b < keys.size() && keys[b].D == keys[a].D && keys[b].code == keys[a].code && keys[b].t == keys[b - 1].t + 1)
        ++b;
      out.push_back({keys[a].t, std::int32_t(b - a), keys[a].D, keys[a].code});
      for (std::size_t q = a; q < b; ++q) slots.push_back(keys[q].pos);
      a = b;
    }
  }
  R.row_begin = std::move(begins);
  R.row_run.assign(nrows + 1, 0);
  std::size_t nruns = 0;
  for (std::size_t r = 0; r < nrows; ++r) {
    nruns += row_runs[r].size();
    R.row_run[r + 1] = std::uint32_t(nruns);
  }
  R.runs.reserve(nruns);
  R.run_slot.reserve(nruns + 1);
  R.slot_pos.reserve(fam.num_bonds());
  for (std::size_t r = 0; r < nrows; ++r) {
    for (const auto& u : row_runs[r]) {
      R.runs.push_back(u);
      R.run_slot.push_back(R.run_slot.back() + u.len);
    }
    R.slot_pos.insert(R.slot_pos.end(), row_slots[r].begin(), row_slots[r].end());
    std::vector<BondRuns::Run>().swap(row_runs[r]);
    std::vector<std::uint16_t>().swap(row_slots[r]);
  }
  return R;
}

/// The lattice bond loop's choice (Solver::bond_blocks()): PDEM_BOND_LOOP
/// = blocks or exact in the environment, else PDEM_BOND_BLOCKS. Both give
/// bitwise the same results (tests/solver/bond_runs_test.cpp).
inline bool bond_blocks_chosen() {
  const std::string v = env_choice("PDEM_BOND_LOOP", {"blocks", "exact"}, "the build's PDEM_BOND_BLOCKS");
  return v == "blocks" ? true : v == "exact" ? false : PDEM_BOND_BLOCKS != 0;
}

}  // namespace pdem::detail
