// Checkpoint scheduling: every N steps (at multiples of N, not at the step
// a run starts or resumes at), every M minutes of wall time since the last
// checkpoint, after N steps of this process, and at SIGINT/SIGTERM, with
// that order of precedence; a signal stops the run, a periodic checkpoint
// does not; the handlers are installed and removed by StopSignals.
#include <pdem/io/checkpoint_schedule.hpp>

#include <doctest/doctest.h>

#include <chrono>
#include <csignal>

using pdem::io::CheckpointReason;
using pdem::io::CheckpointSchedule;
using namespace std::chrono_literals;

TEST_CASE("checkpoint schedule: every N steps at multiples of N, counted from the start or the resume") {
  const auto t0 = CheckpointSchedule::clock::now();
  CheckpointSchedule s({.every_steps = 50}, 0, t0);
  CHECK(s.due(0, t0) == CheckpointReason::none);
  CHECK(s.due(49, t0) == CheckpointReason::none);
  CHECK(s.due(50, t0) == CheckpointReason::periodic);
  CHECK(s.due(100, t0) == CheckpointReason::periodic);
  CHECK(!CheckpointSchedule::stops(CheckpointReason::periodic));
  s.restart_at(100);  // resumed from the checkpoint at step 100: not written again
  CHECK(s.due(100, t0) == CheckpointReason::none);
  CHECK(s.due(150, t0) == CheckpointReason::periodic);
  CHECK(CheckpointSchedule({}, 0, t0).due(50, t0) == CheckpointReason::none);  // 0: off
}

TEST_CASE("checkpoint schedule: every M minutes of wall time since the last checkpoint") {
  const auto t0 = CheckpointSchedule::clock::now();
  CheckpointSchedule s({.every_minutes = 2.0}, 10, t0);
  CHECK(s.due(11, t0 + 119s) == CheckpointReason::none);
  CHECK(s.due(11, t0 + 120s) == CheckpointReason::timed);
  CHECK(s.due(10, t0 + 1h) == CheckpointReason::none);  // nothing done since the start
  s.written(t0 + 120s);
  CHECK(s.due(12, t0 + 200s) == CheckpointReason::none);
  CHECK(s.due(12, t0 + 240s) == CheckpointReason::timed);
}

TEST_CASE("checkpoint schedule: stop after N steps of this process, which stops the run and takes precedence") {
  const auto t0 = CheckpointSchedule::clock::now();
  CheckpointSchedule s({.every_steps = 10, .stop_after_steps = 30}, 20, t0);
  CHECK(s.due(40, t0) == CheckpointReason::periodic);
  CHECK(s.due(50, t0) == CheckpointReason::stop_after);
  CHECK(CheckpointSchedule::stops(CheckpointReason::stop_after));
}

TEST_CASE("checkpoint schedule: SIGTERM sets the stop flag (the process lives on), a checkpoint is due and the run stops") {
  const auto t0 = CheckpointSchedule::clock::now();
  CheckpointSchedule s({.every_steps = 10}, 0, t0);
  {
    const pdem::io::StopSignals handlers;
    REQUIRE(pdem::io::stop_requested() == 0);
    std::raise(SIGTERM);
    CHECK(pdem::io::stop_requested() == SIGTERM);
    CHECK(s.due(3, t0) == CheckpointReason::signal);
    CHECK(s.due(0, t0) == CheckpointReason::signal);  // even before the first step
    CHECK(CheckpointSchedule::stops(CheckpointReason::signal));
  }
  const bool restored = std::signal(SIGTERM, SIG_DFL) == SIG_DFL;  // StopSignals restored the default action
  CHECK(restored);
  pdem::io::detail::g_stop_signal = 0;
}
