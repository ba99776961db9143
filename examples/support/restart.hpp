#pragma once
/// The drivers' restart options and messages (dc_test, crushable_stack).
/// The checkpoint itself, the variables a driver keeps in it, the files it
/// cuts back and the signal handlers are the library's: io::RunCheckpoint
/// (pdem/io/run_checkpoint.hpp). What is left here is option parsing:
///
///   --checkpoint-every N     a checkpoint every N steps (0: off)
///   --checkpoint-minutes M   a checkpoint every M minutes of wall time (0: off)
///   --resume DIR             continue the run whose outputs are in DIR
///   --stop-after-steps N     (testing) checkpoint and stop after N steps of
///                            this invocation, as SIGTERM would
///
/// SIGINT and SIGTERM (Ctrl-C, `kill`, a batch system's time limit) finish
/// the current step, write a checkpoint, and exit with 128 + the signal
/// number after saying how to resume; a second signal kills at once.
///
/// The checkpoint DIR/checkpoint.pdem stores every option's effective value
/// (so a resumed run uses the values it was started with even if the
/// defaults have changed since). On --resume the options are restored (an
/// option given again with another value is refused, naming it), the CSV
/// files are cut back to their size at the checkpoint, the Recorder drops
/// its rows and PVD entries after the checkpoint, and the run continues,
/// appending: the outputs equal those of the uninterrupted run, bitwise
/// (.ci/resume.sh checks it).
///
/// Driver side:
/// @code
/// Checkpointer ck("dc_test", o.restart, out, option_values(o), argv[0]);
/// ck.track_file(out / "stress_strain.csv");
/// if (ck.resuming()) ck.resume(s);
/// double peak = 0.0;
/// ck.keep("peak", peak);                       // restored here on --resume
/// for (long long k = s.step_count() + 1; k <= n_steps; ++k) {
///   if (ck.before_step(s)) return ck.stopped(s);
///   s.step();
///   ...
/// }
/// @endcode

#include "cli.hpp"
#include "driver.hpp"
#include "json.hpp"
#include "outputs.hpp"

#include <pdem/io/run_checkpoint.hpp>

#include <algorithm>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace pdem::examples {

/// The restart options of a driver.
struct RestartOptions {
  long long every = 0;        ///< --checkpoint-every: steps between checkpoints (0: off)
  double minutes = 10.0;      ///< --checkpoint-minutes: wall minutes between checkpoints (0: off)
  std::string resume;         ///< --resume: the output directory of the run to continue
  long long stop_after = 0;   ///< --stop-after-steps: checkpoint and stop after this many steps (0: off)
};

/// Registers the restart options on `cli`.
inline void add_restart_options(Cli& cli, RestartOptions& r) {
  auto count = [](const char* name, long long& target) {
    return [name, &target](std::string_view t) {
      long long v = 0;
      const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
      if (t.empty() || res.ec != std::errc() || res.ptr != t.data() + t.size() || v < 0)
        throw UsageError(std::string("option --") + name + " needs a whole number >= 0, got '" + std::string(t) + "'");
      target = v;
    };
  };
  cli.add("checkpoint-every", "N", "write a checkpoint (DIR/checkpoint.pdem) every N steps; 0: off", "0",
          count("checkpoint-every", r.every));
  cli.number("checkpoint-minutes", r.minutes, "write a checkpoint every M minutes of wall time; 0: off",
             non_negative, "must be >= 0");
  cli.add("resume", "DIR",
          "continue the run whose outputs and checkpoint are in DIR, with the options it was started with, "
          "appending to its outputs (SIGINT/SIGTERM write a checkpoint and stop)",
          "", [&r](std::string_view t) {
            if (t.empty()) throw UsageError("option --resume needs a directory");
            r.resume = std::string(t);
          });
  cli.add("stop-after-steps", "N", "(testing) write a checkpoint and stop after N steps, as SIGTERM would; 0: off",
          "0", count("stop-after-steps", r.stop_after));
}

/// The checkpoint file of the run whose outputs are in `dir`.
inline std::filesystem::path checkpoint_file(const std::filesystem::path& dir) { return dir / "checkpoint.pdem"; }

/// A driver's options as (name, value) pairs, each value a text its --name
/// option accepts: what a checkpoint stores and --resume restores.
using OptionValues = std::vector<std::pair<std::string, std::string>>;

/// The common options' effective values (--dt and --dt-safety only when
/// given: either sets the step; --out is where the run is, not a parameter).
inline OptionValues common_option_values(const RunOptions& o) {
  OptionValues v = {{"resolution", std::to_string(o.resolution)}};
  if (o.dt_given) v.emplace_back("dt", format_number(o.dt));
  if (o.dt_safety_given) v.emplace_back("dt-safety", format_number(o.dt_safety));
  v.insert(v.end(), {{"rate", format_number(o.rate)},
                     {"precision", o.precision},
                     {"threads", std::to_string(o.threads)},
                     {"rebalance-every", std::to_string(o.rebalance_every)},
                     {"rebalance-escape", format_number(o.rebalance_escape)},
                     {"rebalance-ghost-weight", format_number(o.rebalance_ghost_weight)},
                     {"rebalance-cut", o.rebalance_cut},
                     {"contact-skin", format_number(o.skin)},
                     {"contact-updates", o.contact_updates},
                     {"E", format_number(o.mat.E)},
                     {"sigma-u", format_number(o.mat.sigma_u)},
                     {"Gf", format_number(o.mat.Gf)},
                     {"rho", format_number(o.mat.rho)},
                     {"nu", format_number(o.mat.nu)},
                     {"restitution", format_number(o.mat.restitution)},
                     {"friction", format_number(o.mat.friction)},
                     {"wall-friction", format_number(o.mat.wall_friction)},
                     {"calibration", o.mat.calibration},
                     {"softening-rule", o.mat.softening_rule}});
  return v;
}

namespace restart_detail {

inline std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=+,:@%") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace restart_detail

/// For --resume: replaces the options parsed from the command line by those
/// stored in DIR's checkpoint. An option given on the command line with
/// another value than the stored one is refused (UsageError naming it),
/// except those that do not change the results: --threads (bitwise only
/// with the same count), --checkpoint-every, --checkpoint-minutes,
/// --stop-after-steps and the --rebalance-* options. `out` becomes DIR.
/// `current()` lists the options' effective values after parsing. No-op
/// without --resume.
inline void resume_options(Cli& cli, const std::string& program, RestartOptions& r, std::string& out,
                           const std::function<OptionValues()>& current) {
  if (r.resume.empty()) return;
  const auto path = checkpoint_file(r.resume);
  std::error_code ec0;
  if (!std::filesystem::is_regular_file(path, ec0))
    throw IoError(path, "no checkpoint '" + path.string() + "' to resume from (the run wrote none yet, or "
                             "--resume names another directory than the run's --out)");
  const io::RunRecord rec = io::read_run_record(path);
  if (rec.text("program") != program)
    throw IoError(path, "'" + path.string() + "' is a checkpoint of " + rec.text("program") + ", not of " +
                             program);
  const std::vector<std::string> given = cli.given();  // on this command line
  auto is_given = [&](const std::string& n) { return std::find(given.begin(), given.end(), n) != given.end(); };
  auto changeable = [](const std::string& n) {
    return n == "threads" || n == "checkpoint-every" || n == "checkpoint-minutes" || n == "stop-after-steps" ||
           n == "resume" || n.starts_with("rebalance-");
  };
  OptionValues stored;
  for (const auto& [k, v] : rec.entries())
    if (k.starts_with("option:")) stored.emplace_back(k.substr(7), v);
  auto lookup = [](const OptionValues& ov, const std::string& n) -> const std::string* {
    for (const auto& [k, v] : ov)
      if (k == n) return &v;
    return nullptr;
  };
  const OptionValues now = current();
  for (const std::string& n : given) {
    if (changeable(n)) continue;
    if (n == "out") {
      std::error_code ec;
      if (!std::filesystem::equivalent(out, r.resume, ec))
        throw UsageError("option --out = " + out + " conflicts with --resume " + r.resume +
                         ": a resumed run writes into the directory it resumes (drop --out)");
      continue;
    }
    const std::string* s = lookup(stored, n);
    const std::string* c = lookup(now, n);
    if (!c || !s || *s != *c)
      throw UsageError("option --" + n + (c ? " = " + *c : std::string()) + " conflicts with the checkpoint in " +
                       r.resume + ", written with " + (s ? "--" + n + " " + *s : "--" + n + " not given") +
                       ": a resumed run keeps the options it was started with (drop --" + n +
                       ", or start a new run in another --out)");
  }
  std::vector<std::string> args = {program};
  for (const auto& [k, v] : stored)
    if (!(changeable(k) && is_given(k))) args.push_back("--" + k + "=" + v);
  std::vector<const char*> av;
  for (const auto& a : args) av.push_back(a.c_str());
  try {
    cli.parse(int(av.size()), av.data());
  } catch (const UsageError& e) {
    throw IoError(path, "the options stored in '" + path.string() + "' do not suit this build of " + program +
                             ": " + e.what());
  }
  out = r.resume;
}

/// Keeps a Json value (or list of them) in the driver's checkpoints, as its dump.
inline void keep_json(io::RunCheckpoint& ck, const std::string& key, Json& j) {
  ck.keep_with(
      key, [&j, key](io::RunRecord& r) { r.put_text(key, j.dump()); },
      [&j, key](const io::RunRecord& r) {
        try {
          j = Json::parse(r.text(key));
        } catch (const Json::exception&) {
          throw r.malformed(key);
        }
      });
}
inline void keep_jsons(io::RunCheckpoint& ck, const std::string& key, std::vector<Json>& v) {
  ck.keep_with(
      key, [&v, key](io::RunRecord& r) { r.put_text(key, Json(v).dump()); },
      [&v, key](const io::RunRecord& r) {
        try {
          const Json j = Json::parse(r.text(key));
          if (!j.is_array()) throw r.malformed(key);
          v = j.get<std::vector<Json>>();
        } catch (const Json::exception&) {
          throw r.malformed(key);
        }
      });
}
/// Keeps a mid-plane Section (its points, values and window).
inline void keep_section(io::RunCheckpoint& ck, const std::string& key, io::Section& s) {
  ck.keep_with(
      key,
      [&s, key](io::RunRecord& r) {
        r.put_numbers(key + ".x", s.x);
        r.put_numbers(key + ".z", s.z);
        r.put_numbers(key + ".value", s.value);
        r.put_number(key + ".y", s.y);
        r.put_numbers(key + ".window", {s.x0, s.x1, s.z0, s.z1});
      },
      [&s, key](const io::RunRecord& r) {
        s.x = r.numbers(key + ".x");
        s.z = r.numbers(key + ".z");
        s.value = r.numbers(key + ".value");
        s.y = r.number(key + ".y");
        const auto w = r.numbers(key + ".window");
        if (w.size() != 4 || s.z.size() != s.x.size() || s.value.size() != s.x.size()) throw r.malformed(key);
        s.x0 = w[0], s.x1 = w[1], s.z0 = w[2], s.z1 = w[3];
      });
}

/// A driver's checkpoints (io::RunCheckpoint: the state, the variables the
/// driver keeps, its options, the CSV files it appends to) with the
/// drivers' messages: what was resumed, where the state is and how to
/// resume after a stop.
class Checkpointer : public io::RunCheckpoint {
public:
  /// `options`: the run's effective options (after resume_options());
  /// `argv0`: the program as invoked, for the "resume with" hint.
  Checkpointer(const std::string& program, const RestartOptions& opt, std::filesystem::path dir, OptionValues options,
               std::string argv0)
      : io::RunCheckpoint(program, checkpoint_file(dir),
                          {.every_steps = opt.every, .every_minutes = opt.minutes, .stop_after_steps = opt.stop_after},
                          !opt.resume.empty()),
        m_dir(std::move(dir)), m_argv0(std::move(argv0)) {
    options.emplace_back("checkpoint-every", std::to_string(opt.every));
    options.emplace_back("checkpoint-minutes", format_number(opt.minutes));
    set_options(std::move(options));
  }

  /// io::RunCheckpoint::resume, and says so.
  template <class S>
  io::RunRecord resume(S& s) {
    io::RunRecord rec = io::RunCheckpoint::resume(s);
    if (rec.text("pdem_version") != version_string)
      std::printf("%s: note: the checkpoint was written by pdem %s, this is %s: the continuation may differ from an "
                  "uninterrupted run\n",
                  program().c_str(), rec.text("pdem_version").c_str(), version_string);
    std::printf("%s: resuming %s from step %lld (t = %.6g s), checkpoint written %s\n", program().c_str(),
                m_dir.string().c_str(), s.step_count(), s.time(), rec.text("written").c_str());
    std::fflush(stdout);
    return rec;
  }

  /// After before_step() returned true: says where the state is and how to
  /// resume. Returns the exit status: 128 + the signal, or 0 after
  /// --stop-after-steps.
  template <class S>
  int stopped(const S& s) const {
    const int sig = stop_signal();
    std::fflush(stdout);
    std::printf("%s: %s at step %lld (t = %.6g s): state saved in %s, outputs complete up to this step\n",
                program().c_str(),
                sig == SIGINT ? "stopped by SIGINT" : sig == SIGTERM ? "stopped by SIGTERM" : sig ? "stopped by a signal"
                                                                                                : "stopped by --stop-after-steps",
                s.step_count(), s.time(), path().string().c_str());
    std::printf("%s: resume with: %s --resume %s\n", program().c_str(), restart_detail::shell_quote(m_argv0).c_str(),
                restart_detail::shell_quote(m_dir.string()).c_str());
    std::fflush(stdout);
    return exit_status();
  }

private:
  std::filesystem::path m_dir;
  std::string m_argv0;
};

}  // namespace pdem::examples
