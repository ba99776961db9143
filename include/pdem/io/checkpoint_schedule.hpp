#pragma once
/// When a long run writes a checkpoint, and how it stops cleanly: every N
/// steps, every M minutes of wall time, at SIGINT or SIGTERM (Ctrl-C,
/// `kill`, a batch system's time limit) and, for tests, after N steps of
/// this process. The signal handlers only set a flag, so the run finishes
/// its step, writes a checkpoint (io::save_checkpoint) and exits; a second
/// signal kills at once (e.g. when the checkpoint hangs on a full disk).
///
/// @code
/// io::StopSignals signals;                       // handlers for this scope
/// io::CheckpointSchedule when({.every_steps = 1000, .every_minutes = 10});
/// for (...) {
///   if (const auto r = when.due(s.step_count()); r != io::CheckpointReason::none) {
///     io::save_checkpoint(s, file);
///     when.written();
///     if (io::CheckpointSchedule::stops(r)) return 128 + io::stop_requested();
///   }
///   s.step();
/// }
/// @endcode

#include <chrono>
#include <csignal>

namespace pdem::io {

namespace detail {
inline volatile std::sig_atomic_t g_stop_signal = 0;
/// The first SIGINT/SIGTERM sets the stop flag; the second restores the
/// default action and re-raises, killing the process.
extern "C" inline void pdem_stop_handler(int sig) {
  if (g_stop_signal != 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal = sig;
}
}  // namespace detail

/// Installs SIGINT and SIGTERM handlers that only set a flag (the second
/// signal kills), so a driver can finish its step, write a checkpoint and
/// exit cleanly.
inline void install_stop_handlers() {
  std::signal(SIGINT, detail::pdem_stop_handler);
  std::signal(SIGTERM, detail::pdem_stop_handler);
}
/// Restores the default actions of SIGINT and SIGTERM (a signal kills).
inline void remove_stop_handlers() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}
/// The signal received since install_stop_handlers() (0 = none).
inline int stop_requested() noexcept { return int(detail::g_stop_signal); }

/// The stop handlers for the lifetime of the object: installed on
/// construction, the default actions restored on destruction (so a signal
/// during the final plots kills again).
class StopSignals {
public:
  StopSignals() { install_stop_handlers(); }
  ~StopSignals() { remove_stop_handlers(); }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

/// How often a run writes a checkpoint (0: never for that trigger).
struct CheckpointPolicy {
  long long every_steps = 0;       ///< a checkpoint at every multiple of this step count [-]
  double every_minutes = 0.0;      ///< a checkpoint when this much wall time passed since the last [min]
  long long stop_after_steps = 0;  ///< checkpoint and stop after this many steps of this process [-]
};

/// Why a checkpoint is due, in order of precedence.
enum class CheckpointReason { none, signal, stop_after, periodic, timed };

/// Decides before each step whether a checkpoint is due (CheckpointPolicy
/// and the stop signal). Steps are counted from `first_step`, the step this
/// process started (or resumed) at: no trigger but a signal fires there.
class CheckpointSchedule {
public:
  using clock = std::chrono::steady_clock;

  explicit CheckpointSchedule(CheckpointPolicy policy, long long first_step = 0, clock::time_point now = clock::now())
      : m_policy(policy), m_first(first_step), m_last(now) {}

  /// Counts steps from `first_step` (after a resume).
  void restart_at(long long first_step) noexcept { m_first = first_step; }

  /// What is due before step `step + 1`, `step` steps having been completed.
  CheckpointReason due(long long step, clock::time_point now = clock::now()) const {
    const long long done = step - m_first;
    if (stop_requested() != 0) return CheckpointReason::signal;
    if (m_policy.stop_after_steps > 0 && done >= m_policy.stop_after_steps) return CheckpointReason::stop_after;
    if (done > 0 && m_policy.every_steps > 0 && step % m_policy.every_steps == 0) return CheckpointReason::periodic;
    if (done > 0 && m_policy.every_minutes > 0.0 &&
        std::chrono::duration<double>(now - m_last).count() >= 60.0 * m_policy.every_minutes)
      return CheckpointReason::timed;
    return CheckpointReason::none;
  }

  /// Call when a checkpoint has been written: the wall-time trigger counts
  /// from `now`.
  void written(clock::time_point now = clock::now()) noexcept { m_last = now; }

  /// True for the reasons after which the run stops (a signal, stop_after).
  static bool stops(CheckpointReason r) noexcept {
    return r == CheckpointReason::signal || r == CheckpointReason::stop_after;
  }

  const CheckpointPolicy& policy() const noexcept { return m_policy; }

private:
  CheckpointPolicy m_policy;
  long long m_first;
  clock::time_point m_last;
};

}  // namespace pdem::io
