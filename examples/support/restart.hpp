#pragma once
/// Checkpoint and restart of the example drivers (issue 5, "long runs lose
/// nothing"): the options and the bookkeeping that dc_test and
/// crushable_stack share. When to checkpoint and the signal handlers are
/// the library's (pdem/io/checkpoint_schedule.hpp), and so is reading the
/// driver's record back (io::read_checkpoint_user).
///
///   --checkpoint-every N     a checkpoint every N steps (0: off)
///   --checkpoint-minutes M   a checkpoint every M minutes of wall time (0: off)
///   --resume DIR             continue the run whose outputs are in DIR
///   --stop-after-steps N     (testing) checkpoint and stop after N steps of
///                            this invocation, as SIGTERM would
///
/// SIGINT and SIGTERM (Ctrl-C, `kill`, a batch system's time limit) finish
/// the current step, write a checkpoint, and exit with 128 + the signal
/// number after saying how to resume; a second signal kills at once
/// (io::StopSignals).
///
/// The checkpoint is one file, DIR/checkpoint.pdem, replaced atomically
/// (pdem::io::save_checkpoint: the full solver state, verified by a
/// checksum on reading). Its `user` bytes hold a Record: the driver's name,
/// its full option set (every option's effective value, so a resumed run
/// uses the values it was started with even if the defaults have changed
/// since), its output counters (snapshot indices, running peak, ...) and
/// the size of each CSV file it writes itself. On --resume the options are
/// restored (an option given again with another value is refused, naming
/// it), the CSV files are cut back to their size at the checkpoint, the
/// Recorder drops its rows and PVD entries after the checkpoint, and the
/// run continues, appending: the outputs equal those of the uninterrupted
/// run, bitwise (.ci/resume.sh checks it).
///
/// Driver side:
/// @code
/// Checkpointer ck("dc_test", o.restart, out, option_values(o), argv[0]);
/// ck.track_file(out / "stress_strain.csv");
/// if (ck.resuming()) { const Record r = ck.resume(s); peak = r.number("peak"); ... }
/// for (long long k = s.step_count() + 1; k <= n_steps; ++k) {
///   if (ck.before_step(s, [&](Record& r) { r.put_number("peak", peak); ... })) return ck.stopped(s);
///   s.step();
///   ...
/// }
/// @endcode

#include "cli.hpp"
#include "driver.hpp"
#include "json.hpp"
#include "outputs.hpp"

#include <pdem/io/checkpoint.hpp>
#include <pdem/io/checkpoint_schedule.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>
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

/// Named text values: what a driver stores in a checkpoint besides the
/// solver state. Numbers are kept in shortest round-trip form, so every
/// double reads back bitwise (NaN and infinities included).
class Record {
public:
  void put_text(const std::string& key, std::string value) {
    for (auto& [k, v] : m_entries)
      if (k == key) {
        v = std::move(value);
        return;
      }
    m_entries.emplace_back(key, std::move(value));
  }
  void put_number(const std::string& key, double v) { put_text(key, format_number(v)); }
  void put_int(const std::string& key, long long v) { put_text(key, std::to_string(v)); }
  void put_bool(const std::string& key, bool v) { put_text(key, v ? "1" : "0"); }
  void put_numbers(const std::string& key, const std::vector<double>& v) {
    std::string t;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k > 0) t += ' ';
      t += format_number(v[k]);
    }
    put_text(key, std::move(t));
  }
  void put_json(const std::string& key, const Json& j) { put_text(key, j.dump()); }
  void put_jsons(const std::string& key, const std::vector<Json>& v) { put_json(key, Json(v)); }
  void put_section(const std::string& key, const Section& s) {
    put_numbers(key + ".x", s.x);
    put_numbers(key + ".z", s.z);
    put_numbers(key + ".value", s.value);
    put_number(key + ".y", s.y);
    if (std::isfinite(s.x0)) put_numbers(key + ".window", {s.x0, s.x1, s.z0, s.z1});
  }

  bool has(const std::string& key) const { return find(key) != nullptr; }
  const std::string& text(const std::string& key) const {
    if (const std::string* v = find(key)) return *v;
    throw IoError(m_where, "the checkpoint " + m_where + " has no '" + key + "' (written by another version of the driver?)");
  }
  double number(const std::string& key) const { return to_double(key, text(key)); }
  long long integer(const std::string& key) const {
    const std::string& t = text(key);
    long long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) throw bad(key);
    return v;
  }
  bool boolean(const std::string& key) const { return integer(key) != 0; }
  std::vector<double> numbers(const std::string& key) const {
    const std::string& t = text(key);
    std::vector<double> v;
    for (std::size_t a = 0; a < t.size();) {
      std::size_t b = t.find(' ', a);
      if (b == std::string::npos) b = t.size();
      v.push_back(to_double(key, t.substr(a, b - a)));
      a = b + 1;
    }
    return v;
  }
  Json json(const std::string& key) const {
    try {
      return Json::parse(text(key));
    } catch (const Json::exception&) {
      throw bad(key);
    }
  }
  std::vector<Json> jsons(const std::string& key) const {
    const Json j = json(key);
    if (!j.is_array()) throw bad(key);
    return j.get<std::vector<Json>>();
  }
  Section section(const std::string& key) const {
    Section s;
    s.x = numbers(key + ".x");
    s.z = numbers(key + ".z");
    s.value = numbers(key + ".value");
    s.y = number(key + ".y");
    if (has(key + ".window")) {
      const auto w = numbers(key + ".window");
      if (w.size() != 4) throw bad(key + ".window");
      s.x0 = w[0], s.x1 = w[1], s.z0 = w[2], s.z1 = w[3];
    }
    return s;
  }

  const std::vector<std::pair<std::string, std::string>>& entries() const noexcept { return m_entries; }

  /// "key length\nvalue\n" per entry.
  std::string encode() const {
    std::string s;
    for (const auto& [k, v] : m_entries) {
      s += k;
      s += ' ';
      s += std::to_string(v.size());
      s += '\n';
      s += v;
      s += '\n';
    }
    return s;
  }
  static Record decode(std::string_view s, const std::string& where) {
    Record r;
    r.m_where = where;
    auto fail = [&] { return IoError(where, "the driver record of checkpoint '" + where + "' is malformed"); };
    for (std::size_t at = 0; at < s.size();) {
      const std::size_t sp = s.find(' ', at), nl = s.find('\n', at);
      if (sp == std::string_view::npos || nl == std::string_view::npos || sp > nl) throw fail();
      std::size_t len = 0;
      const auto res = std::from_chars(s.data() + sp + 1, s.data() + nl, len);
      if (res.ec != std::errc() || res.ptr != s.data() + nl || nl + 1 + len + 1 > s.size() || s[nl + 1 + len] != '\n')
        throw fail();
      r.m_entries.emplace_back(std::string(s.substr(at, sp - at)), std::string(s.substr(nl + 1, len)));
      at = nl + 1 + len + 1;
    }
    return r;
  }

private:
  const std::string* find(const std::string& key) const {
    for (const auto& [k, v] : m_entries)
      if (k == key) return &v;
    return nullptr;
  }
  IoError bad(const std::string& key) const {
    return IoError(m_where, "the '" + key + "' of checkpoint '" + m_where + "' is malformed");
  }
  double to_double(const std::string& key, std::string_view t) const {
    double v = 0.0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) throw bad(key);
    return v;
  }
  std::vector<std::pair<std::string, std::string>> m_entries;
  std::string m_where;  // the checkpoint it was read from, for messages
};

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

inline constexpr char record_magic[8] = {'P', 'D', 'E', 'M', 'R', 'U', 'N', '1'};

/// The user bytes of a driver checkpoint: the encoded record and a magic
/// that says a pdem example driver wrote it.
inline std::string wrap_record(const Record& r) { return r.encode() + std::string(record_magic, sizeof record_magic); }

inline Record unwrap_record(std::string_view user, const std::string& where) {
  if (user.size() < 8 || std::memcmp(user.data() + user.size() - 8, record_magic, 8) != 0)
    throw IoError(where, "checkpoint '" + where + "' was not written by a pdem example driver (no driver record)");
  return Record::decode(user.substr(0, user.size() - 8), where);
}

inline std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=+,:@%") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace restart_detail

/// Reads the driver record of the checkpoint `path` without a solver
/// (io::read_checkpoint_user: the whole file is verified first, so a
/// corrupt or truncated checkpoint is refused before any output is touched).
inline Record read_checkpoint_record(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(path, "no checkpoint '" + path.string() + "' to resume from (the run wrote none yet, or "
                             "--resume names another directory than the run's --out)");
  return restart_detail::unwrap_record(io::read_checkpoint_user(path), path.string());
}

/// For --resume: replaces the options parsed from the command line by those
/// stored in DIR's checkpoint. An option given on the command line with
/// another value than the stored one is refused (UsageError naming it),
/// except those that do not change the results: --threads (bitwise only
/// with the same count), --checkpoint-every, --checkpoint-minutes,
/// --stop-after-steps. `out` becomes DIR. `current()` lists the options'
/// effective values after parsing. No-op without --resume.
inline void resume_options(Cli& cli, const std::string& program, RestartOptions& r, std::string& out,
                           const std::function<OptionValues()>& current) {
  if (r.resume.empty()) return;
  const auto path = checkpoint_file(r.resume);
  const Record rec = read_checkpoint_record(path);
  if (rec.text("program") != program)
    throw IoError(path, "'" + path.string() + "' is a checkpoint of " + rec.text("program") + ", not of " +
                             program);
  const std::vector<std::string> given = cli.given();  // on this command line
  auto is_given = [&](const std::string& n) { return std::find(given.begin(), given.end(), n) != given.end(); };
  auto changeable = [](const std::string& n) {
    return n == "threads" || n == "checkpoint-every" || n == "checkpoint-minutes" || n == "stop-after-steps" ||
           n == "resume";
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

/// Writes a driver's checkpoints and resumes from them (see the file comment).
class Checkpointer {
public:
  /// `options`: the run's effective options (after resume_options());
  /// `argv0`: the program as invoked, for the "resume with" hint.
  /// Installs the SIGINT/SIGTERM handlers.
  Checkpointer(std::string program, const RestartOptions& opt, std::filesystem::path dir, OptionValues options,
               std::string argv0)
      : m_program(std::move(program)), m_opt(opt), m_dir(std::move(dir)), m_options(std::move(options)),
        m_argv0(std::move(argv0)),
        m_when({.every_steps = opt.every, .every_minutes = opt.minutes, .stop_after_steps = opt.stop_after}) {}
  Checkpointer(const Checkpointer&) = delete;
  Checkpointer& operator=(const Checkpointer&) = delete;

  bool resuming() const noexcept { return !m_opt.resume.empty(); }
  std::filesystem::path path() const { return checkpoint_file(m_dir); }

  /// A CSV file the driver writes itself (append mode on resume): its size
  /// is stored with each checkpoint and it is cut back to it by resume().
  void track_file(const std::filesystem::path& file) { m_files.push_back(file); }

  /// Loads the checkpoint into `s` (built from the restored options, walls
  /// added), cuts the tracked files back, and returns the record with the
  /// driver's counters. Throws pdem::IoError saying why a checkpoint
  /// does not fit.
  template <class S>
  Record resume(S& s) {
    const auto p = path();
    const Record rec = restart_detail::unwrap_record(io::load_checkpoint(s, p), p.string());
    for (const auto& f : m_files) {
      const std::string key = "file:" + f.filename().string();
      const auto size = std::uintmax_t(rec.integer(key));
      std::error_code ec;
      if (size == 0 && !std::filesystem::exists(f, ec)) continue;  // not written yet at the checkpoint
      const auto have = std::filesystem::file_size(f, ec);
      if (ec || have < size)
        throw IoError(f, "cannot resume: '" + f.string() + "' is " +
                                 (ec ? std::string("missing") : "shorter than at the checkpoint (" +
                                                                    std::to_string(have) + " < " +
                                                                    std::to_string(size) + " bytes)"));
      std::filesystem::resize_file(f, size, ec);  // drop the rows after the checkpoint
      if (ec) throw IoError(f, "cannot cut '" + f.string() + "' back to the checkpoint: " + ec.message());
    }
    m_when.restart_at(s.step_count());
    if (rec.text("pdem_version") != version_string)
      std::printf("%s: note: the checkpoint was written by pdem %s, this is %s: the continuation may differ from an "
                  "uninterrupted run\n",
                  m_program.c_str(), rec.text("pdem_version").c_str(), version_string);
    std::printf("%s: resuming %s from step %lld (t = %.6g s), checkpoint written %s\n", m_program.c_str(),
                m_dir.string().c_str(), s.step_count(), s.time(), rec.text("written").c_str());
    std::fflush(stdout);
    return rec;
  }

  /// Call before each step, once the outputs of the previous step are all
  /// written. Writes a checkpoint of the state reached so far when one is
  /// due (every N steps, every M minutes, at a signal, at --stop-after-steps),
  /// filling in the driver's counters with `counters(Record&)`. Returns true
  /// when the driver must stop now: it writes its summary and returns
  /// stopped().
  template <class S, class F>
  bool before_step(const S& s, F&& counters) {
    const io::CheckpointReason why = m_when.due(s.step_count());
    if (why == io::CheckpointReason::none) return false;
    save(s, counters);
    m_stop = why == io::CheckpointReason::signal ? io::stop_requested() : why == io::CheckpointReason::stop_after ? -1 : 0;
    return m_stop != 0;
  }

  /// Writes the checkpoint now.
  template <class S, class F>
  void save(const S& s, F&& counters) {
    Record r;
    r.put_text("program", m_program);
    r.put_text("pdem_version", version_string);
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    r.put_text("written", date);
    r.put_int("step", s.step_count());
    for (const auto& [k, v] : m_options) r.put_text("option:" + k, v);
    r.put_int("option:checkpoint-every", m_opt.every);
    r.put_text("option:checkpoint-minutes", format_number(m_opt.minutes));
    for (const auto& f : m_files) {
      std::error_code ec;
      const auto size = std::filesystem::exists(f, ec) ? std::filesystem::file_size(f, ec) : 0;
      if (ec) throw IoError(f, "cannot read the size of '" + f.string() + "': " + ec.message());
      r.put_int("file:" + f.filename().string(), (long long)size);
    }
    counters(r);
    io::save_checkpoint(s, path(), restart_detail::wrap_record(r));
    m_when.written();
    ++m_written;
  }

  /// After before_step() returned true: says where the state is and how to
  /// resume. Returns the exit status: 128 + the signal, or 0 after
  /// --stop-after-steps.
  template <class S>
  int stopped(const S& s) const {
    const int sig = m_stop > 0 ? m_stop : 0;
    std::fflush(stdout);
    std::printf("%s: %s at step %lld (t = %.6g s): state saved in %s, outputs complete up to this step\n",
                m_program.c_str(),
                sig == SIGINT ? "stopped by SIGINT" : sig == SIGTERM ? "stopped by SIGTERM" : sig ? "stopped by a signal"
                                                                                                : "stopped by --stop-after-steps",
                s.step_count(), s.time(), path().string().c_str());
    std::printf("%s: resume with: %s --resume %s\n", m_program.c_str(), restart_detail::shell_quote(m_argv0).c_str(),
                restart_detail::shell_quote(m_dir.string()).c_str());
    std::fflush(stdout);
    return sig ? 128 + sig : 0;
  }

  /// Checkpoints written by this invocation.
  long long written() const noexcept { return m_written; }

private:
  io::StopSignals m_signals;  // SIGINT/SIGTERM stop the run while the Checkpointer lives
  std::string m_program;
  RestartOptions m_opt;
  std::filesystem::path m_dir;
  OptionValues m_options;
  std::string m_argv0;
  std::vector<std::filesystem::path> m_files;
  io::CheckpointSchedule m_when;
  long long m_written = 0;
  int m_stop = 0;
};

}  // namespace pdem::examples
