#pragma once
/// The drivers' progress line: one line every few percent of the run (and
/// at least every `max_silence` seconds), with elapsed time, an ETA and the
/// scene's own figures (strain, stress, ...). Never a flood.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace pdem::examples {

/// "1h02m", "3m07s", "12.3s".
inline std::string format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.1fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), (int(s) % 3600) / 60);
  return buf;
}

/// Prints "[ 35%] elapsed 1m02s  ETA 1m55s  <extra>" to `out` whenever the
/// fraction done passes the next multiple of `every_percent`, or when
/// `max_silence` seconds have passed since the last line.
class Progress {
public:
  using clock = std::chrono::steady_clock;

  explicit Progress(double every_percent = 5.0, double max_silence = 60.0, std::FILE* out = stdout)
      : m_every(every_percent), m_silence(max_silence), m_out(out), m_t0(clock::now()), m_last(m_t0) {}

  /// Seconds since construction (or restart()).
  double elapsed() const { return std::chrono::duration<double>(clock::now() - m_t0).count(); }
  /// Restarts the clock (after set-up, so the ETA measures the stepping)
  /// at `from` (0..1) done: a resumed run's ETA is the rate since the
  /// resume over what is left.
  void restart(double from = 0.0) {
    m_t0 = m_last = clock::now();
    m_from = from;
  }

  /// True when a line is due at `fraction` (0..1) done.
  bool due(double fraction) const {
    return fraction * 100.0 >= m_next || std::chrono::duration<double>(clock::now() - m_last).count() >= m_silence;
  }

  /// Prints the line if due (or always with `force`); `extra` is appended.
  void update(double fraction, const std::string& extra, bool force = false) {
    if (!force && !due(fraction)) return;
    const double e = elapsed();
    const double done = fraction - m_from;
    const double eta = done > 1e-9 ? e * (1.0 - fraction) / done : NAN;
    std::fprintf(m_out, "[%3.0f%%] elapsed %-7s ETA %-7s %s\n", std::floor(100.0 * fraction), format_duration(e).c_str(),
                 fraction >= 1.0 ? "-" : format_duration(eta).c_str(), extra.c_str());
    std::fflush(m_out);
    m_last = clock::now();
    while (m_next <= fraction * 100.0) m_next += m_every;
  }

private:
  double m_every, m_silence;
  std::FILE* m_out;
  clock::time_point m_t0, m_last;
  double m_next = 0.0, m_from = 0.0;
};

}  // namespace pdem::examples
