#pragma once
/// The energy account (pdem::EnergyAccount, Solver::energy_account(); its
/// columns pdem::energy_columns and values EnergyAccount::values) in the
/// drivers' CSV and summary.json (docs/outputs.md, "Energy columns").

#include "json.hpp"

#include <pdem/pdem.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace pdem::examples {

/// `cols` followed by energy_columns(s).
template <class S>
std::vector<std::string> with_energy_columns(const S& s, std::vector<std::string> cols) {
  const auto e = energy_columns(s);
  cols.insert(cols.end(), e.begin(), e.end());
  return cols;
}

/// Rows with the account: one CSV row in `energy_row_stride`.
inline constexpr long long energy_row_stride = 10;

/// The largest |residual| of the rows written (kept across --resume with
/// the driver's counters) and the summary.json block of the account.
struct EnergyWatch {
  double max_abs_residual = 0.0;  ///< [J]
  double at_time = 0.0;           ///< when it was reached [s]
  std::vector<double> last;       ///< the last computed row's values

  void update(const EnergyAccount& a) {
    if (std::abs(a.residual()) > max_abs_residual) {
      max_abs_residual = std::abs(a.residual());
      at_time = a.time;
    }
  }
  /// A CSV row: `row` followed by the account's values, computed now when
  /// `compute` is true, else those of the last computed row (the account
  /// costs about two steps' time, so the drivers compute it on one row in
  /// energy_row_stride; `energy_time_s` says when it was computed).
  template <class S>
  std::vector<double> row(const S& s, std::vector<double> row, bool compute) {
    if (compute || last.empty()) {
      const EnergyAccount a = s.energy_account();
      update(a);
      last = a.values();
    }
    row.insert(row.end(), last.begin(), last.end());
    return row;
  }
  /// What a checkpoint must keep (io::RunCheckpoint::keep), and its inverse.
  std::vector<double> numbers() const {
    std::vector<double> v = {max_abs_residual, at_time};
    v.insert(v.end(), last.begin(), last.end());
    return v;
  }
  void restore(const std::vector<double>& v) {
    if (v.size() < 2) return;
    max_abs_residual = v[0];
    at_time = v[1];
    last.assign(v.begin() + 2, v.end());
  }

  /// Final values of every column, the max |residual| and its ratio to the
  /// total work put in.
  template <class S>
  Json json(const S& s, const EnergyAccount& a) const {
    Json j = Json::object();
    const auto names = energy_columns(s);
    const auto values = a.values();
    for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = values[k];
    j["stored_initial_J"] = a.stored_initial;
    j["max_abs_residual_J"] = max_abs_residual;
    j["max_abs_residual_time_s"] = at_time;
    j["max_abs_residual_over_work_in"] = a.work_in() != 0.0 ? max_abs_residual / std::abs(a.work_in()) : NAN;
    j["final_residual_over_work_in"] = a.work_in() != 0.0 ? a.residual() / std::abs(a.work_in()) : NAN;
    return j;
  }
};

}  // namespace pdem::examples
