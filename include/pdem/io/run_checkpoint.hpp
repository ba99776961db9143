#pragma once
/// A program's checkpoint and restart in one object: the solver state
/// (io::save_checkpoint), the program's own variables that its outputs
/// still depend on (a running peak, the index of the next snapshot, ...),
/// its options, and the size of the files it appends to, written on a
/// schedule (every N steps, every M minutes, at SIGINT/SIGTERM) and read
/// back by one call. A variable is named once with keep(); saving and
/// restoring it is then the object's job, so a program cannot save a
/// variable and forget to restore it.
///
/// @code
/// io::RunCheckpoint ck("my_scene", out / "checkpoint.pdem", {.every_minutes = 10}, resuming);
/// ck.track_file(out / "curve.csv");        // appended to: cut back on resume
/// double peak = 0.0;  long long next = 0;
/// ck.keep("peak", peak);
/// ck.keep("next_snapshot", next);
/// if (ck.resuming()) ck.resume(s);         // state, files and kept variables
/// for (long long k = s.step_count() + 1; k <= n; ++k) {
///   if (ck.before_step(s)) return ck.exit_status();   // SIGINT/SIGTERM
///   s.step();
///   peak = std::max(peak, load());
/// }
/// @endcode
///
/// The record is text (RunRecord: "key length\nvalue\n" per entry, numbers
/// in shortest round-trip form, so every double reads back bitwise, NaN and
/// infinities included) stored as the checkpoint's user bytes behind the
/// magic "PDEMRUN1"; the whole file is verified by its checksum before
/// anything is read (io::read_checkpoint_user).

#include <pdem/errors.hpp>
#include <pdem/io/checkpoint.hpp>
#include <pdem/io/checkpoint_schedule.hpp>
#include <pdem/io/detail.hpp>
#include <pdem/parallel/communicator.hpp>
#include <pdem/version.hpp>

#include <charconv>
#include <cmath>
#include <concepts>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace pdem::io {

/// `v` in the shortest text that reads back to the same bits (std::to_chars),
/// "nan", "inf" and "-inf" included.
inline std::string round_trip_text(double v) {
  std::string t;
  detail::append_number(t, v);
  return t;
}

/// Named text values: what a program stores in a checkpoint besides the
/// solver state. A missing or malformed entry is a pdem::IoError naming the
/// key and the checkpoint it was read from.
class RunRecord {
public:
  /// Stores `value` (any bytes) under `key` (not empty, no space or newline).
  void put_text(const std::string& key, std::string value) {
    if (key.empty() || key.find_first_of(" \n") != std::string::npos)
      throw InvalidArgument("RunRecord key", "'" + key + "'", "must be non-empty, without spaces or newlines");
    for (auto& [k, v] : m_entries)
      if (k == key) {
        v = std::move(value);
        return;
      }
    m_entries.emplace_back(key, std::move(value));
  }
  void put_number(const std::string& key, double v) { put_text(key, round_trip_text(v)); }
  void put_int(const std::string& key, long long v) { put_text(key, std::to_string(v)); }
  void put_bool(const std::string& key, bool v) { put_text(key, v ? "1" : "0"); }
  void put_numbers(const std::string& key, const std::vector<double>& v) {
    std::string t;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k > 0) t += ' ';
      t += round_trip_text(v[k]);
    }
    put_text(key, std::move(t));
  }

  bool has(const std::string& key) const { return find(key) != nullptr; }
  const std::string& text(const std::string& key) const {
    if (const std::string* v = find(key)) return *v;
    throw IoError(m_where, "the checkpoint " + m_where + " has no '" + key + "' (written by another version of the program?)");
  }
  double number(const std::string& key) const { return to_double(key, text(key)); }
  long long integer(const std::string& key) const {
    const std::string& t = text(key);
    long long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) throw malformed(key);
    return v;
  }
  bool boolean(const std::string& key) const {
    const std::string& t = text(key);
    if (t != "0" && t != "1") throw malformed(key);
    return t == "1";
  }
  std::vector<double> numbers(const std::string& key) const {
    const std::string& t = text(key);
    std::vector<double> v;
    for (std::size_t a = 0; a < t.size();) {
      std::size_t b = t.find(' ', a);
      if (b == std::string::npos) b = t.size();
      v.push_back(to_double(key, std::string_view(t).substr(a, b - a)));
      a = b + 1;
    }
    return v;
  }

  const std::vector<std::pair<std::string, std::string>>& entries() const noexcept { return m_entries; }
  /// The checkpoint this record was read from ("" for a new record).
  const std::string& where() const noexcept { return m_where; }
  /// The error for a malformed entry `key` (for a caller's own checks).
  IoError malformed(const std::string& key) const {
    return IoError(m_where, "the '" + key + "' of checkpoint '" + m_where + "' is malformed");
  }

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
  /// Reads encode()'s text; `where` names the source in error messages.
  static RunRecord decode(std::string_view s, const std::string& where) {
    RunRecord r;
    r.m_where = where;
    auto fail = [&] { return IoError(where, "the program record of checkpoint '" + where + "' is malformed"); };
    for (std::size_t at = 0; at < s.size();) {
      const std::size_t sp = s.find(' ', at), nl = s.find('\n', at);
      if (sp == std::string_view::npos || nl == std::string_view::npos || sp > nl) throw fail();
      std::size_t len = 0;
      const auto res = std::from_chars(s.data() + sp + 1, s.data() + nl, len);
      if (res.ec != std::errc() || res.ptr != s.data() + nl || len > s.size() - nl - 1 ||
          nl + 1 + len >= s.size() || s[nl + 1 + len] != '\n')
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
  double to_double(const std::string& key, std::string_view t) const {
    double v = 0.0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) throw malformed(key);
    return v;
  }
  std::vector<std::pair<std::string, std::string>> m_entries;
  std::string m_where;
};

namespace detail {
inline constexpr char run_record_magic[8] = {'P', 'D', 'E', 'M', 'R', 'U', 'N', '1'};

inline std::string wrap_run_record(const RunRecord& r) {
  return r.encode() + std::string(run_record_magic, sizeof run_record_magic);
}
inline RunRecord unwrap_run_record(std::string_view user, const std::string& where) {
  if (user.size() < 8 || std::memcmp(user.data() + user.size() - 8, run_record_magic, 8) != 0)
    throw IoError(where, "checkpoint '" + where + "' holds no program record (it was written by io::save_checkpoint "
                         "alone, not by io::RunCheckpoint)");
  return RunRecord::decode(user.substr(0, user.size() - 8), where);
}
}  // namespace detail

/// The program record of the checkpoint `path`, read without a solver
/// after the whole file is verified (a corrupt or truncated checkpoint is
/// refused before any output is touched). Throws pdem::IoError naming the
/// file: missing, corrupt, or written without a record.
inline RunRecord read_run_record(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(path, "no checkpoint '" + path.string() + "' to resume from");
  return detail::unwrap_run_record(read_checkpoint_user(path), path.string());
}

/// A type whose state is a list of numbers: `numbers()` to save it,
/// `restore(numbers)` to put it back (e.g. a running energy account).
template <class T>
concept NumberState = requires(T& t, const T& c, const std::vector<double>& v) {
  { c.numbers() } -> std::convertible_to<std::vector<double>>;
  t.restore(v);
};

/// A program's checkpoints and their resumption (see the file comment).
/// Installs the SIGINT/SIGTERM stop handlers for its lifetime.
class RunCheckpoint {
public:
  /// `program` is stored and checked on resume (a checkpoint of another
  /// program is refused); `file` is the checkpoint, replaced atomically at
  /// each write; `resuming`: resume() will be called before the first step.
  RunCheckpoint(std::string program, std::filesystem::path file, CheckpointPolicy when, bool resuming = false)
      : m_program(std::move(program)), m_file(std::move(file)), m_when(when), m_resuming(resuming) {}
  RunCheckpoint(const RunCheckpoint&) = delete;
  RunCheckpoint& operator=(const RunCheckpoint&) = delete;

  bool resuming() const noexcept { return m_resuming; }
  const std::filesystem::path& path() const noexcept { return m_file; }
  const std::string& program() const noexcept { return m_program; }
  const CheckpointPolicy& policy() const noexcept { return m_when.policy(); }

  /// The program's options as (name, value) texts, stored as "option:name".
  void set_options(std::vector<std::pair<std::string, std::string>> options) { m_options = std::move(options); }

  /// A file the program appends to: its size is stored with each
  /// checkpoint, and resume() cuts it back to that size, dropping what was
  /// written after the checkpoint.
  void track_file(const std::filesystem::path& file) { m_files.push_back(file); }

  /// Saves `var` with every checkpoint under `key` and restores it in
  /// resume(), or at once when resume() has already run (so a variable can
  /// be kept where it is declared and initialised): any arithmetic type (bitwise for floating point), std::string,
  /// a std::vector of doubles or integers (when it holds n > 0 values when
  /// kept, the stored one must hold n too), or a NumberState.
  template <class T>
  void keep(const std::string& key, T& var) {
    check_key(key);
    if constexpr (std::is_same_v<T, bool>) {
      add(key, [&var, key](RunRecord& r) { r.put_bool(key, var); },
          [&var, key](const RunRecord& r) { var = r.boolean(key); });
    } else if constexpr (std::is_integral_v<T>) {
      add(key, [&var, key](RunRecord& r) { r.put_int(key, (long long)var); },
          [&var, key](const RunRecord& r) {
            const long long v = r.integer(key);
            if (!std::in_range<T>(v)) throw r.malformed(key);
            var = T(v);
          });
    } else if constexpr (std::is_floating_point_v<T>) {
      add(key, [&var, key](RunRecord& r) { r.put_number(key, double(var)); },
          [&var, key](const RunRecord& r) { var = T(r.number(key)); });
    } else if constexpr (std::is_same_v<T, std::string>) {
      add(key, [&var, key](RunRecord& r) { r.put_text(key, var); },
          [&var, key](const RunRecord& r) { var = r.text(key); });
    } else if constexpr (NumberState<T>) {
      add(key, [&var, key](RunRecord& r) { r.put_numbers(key, var.numbers()); },
          [&var, key](const RunRecord& r) { var.restore(r.numbers(key)); });
    } else if constexpr (requires { typename T::value_type; } &&
                         std::is_same_v<T, std::vector<typename T::value_type>> &&
                         std::is_arithmetic_v<typename T::value_type>) {
      using V = typename T::value_type;
      const std::size_t n = var.size();
      add(key,
          [&var, key](RunRecord& r) { r.put_numbers(key, std::vector<double>(var.begin(), var.end())); },
          [&var, key, n](const RunRecord& r) {
            const std::vector<double> v = r.numbers(key);
            if (n > 0 && v.size() != n) throw r.malformed(key);
            var.assign(v.size(), V{});
            for (std::size_t k = 0; k < v.size(); ++k) {
              if constexpr (std::is_integral_v<V>) {
                if (!(v[k] == std::floor(v[k])) || !std::in_range<V>((long long)v[k])) throw r.malformed(key);
              }
              var[k] = V(v[k]);
            }
          });
    } else {
      static_assert(sizeof(T) == 0,
                    "RunCheckpoint::keep: no built-in text form for this type; use keep_with(key, save, load)");
    }
  }

  /// Saves and restores under `key` by the caller's own functions:
  /// `save(RunRecord&)` puts one or more entries (their keys should start
  /// with `key`), `load(const RunRecord&)` reads them back.
  void keep_with(const std::string& key, std::function<void(RunRecord&)> save,
                 std::function<void(const RunRecord&)> load) {
    check_key(key);
    add(key, std::move(save), std::move(load));
  }

  /// Loads the checkpoint into `s` (built from the same scene and options,
  /// walls added), cuts the tracked files back, restores every kept
  /// variable, and returns the whole record. Throws pdem::IoError saying
  /// why a checkpoint does not fit (another program, another scene, a
  /// tracked file shorter than at the checkpoint, a missing entry).
  template <class S>
  RunRecord resume(S& s) {
    const std::string p = m_file.string();
    // The record is read and checked before the state is touched.
    RunRecord rec = read_run_record(m_file);
    if (rec.text("program") != m_program)
      throw IoError(m_file, "'" + p + "' is a checkpoint of " + rec.text("program") + ", not of " + m_program);
    std::vector<std::uintmax_t> sizes;
    for (const auto& f : m_files) {
      const auto size = std::uintmax_t(rec.integer("file:" + f.filename().string()));
      std::error_code ec;
      const bool exists = std::filesystem::exists(f, ec);
      const auto have = exists ? std::filesystem::file_size(f, ec) : 0;
      if ((size > 0 && !exists) || ec || have < size)
        throw IoError(f, "cannot resume: '" + f.string() + "' is " +
                             (!exists || ec ? std::string("missing")
                                            : "shorter than at the checkpoint (" + std::to_string(have) + " < " +
                                                  std::to_string(size) + " bytes)"));
      sizes.push_back(exists ? size : std::uintmax_t(-1));
    }
    load_checkpoint(s, m_file);
    for (const auto& k : m_kept) k.load(rec);
    for (std::size_t k = 0; k < m_files.size(); ++k) {
      if (sizes[k] == std::uintmax_t(-1)) continue;  // not written yet at the checkpoint
      std::error_code ec;
      std::filesystem::resize_file(m_files[k], sizes[k], ec);
      if (ec) throw IoError(m_files[k], "cannot cut '" + m_files[k].string() + "' back to the checkpoint: " + ec.message());
    }
    m_when.restart_at(s.step_count());
    m_resuming = m_resumed = true;
    m_record = rec;
    return rec;
  }

  /// Call before each step, once the outputs of the previous step are
  /// written. Writes a checkpoint when one is due (every N steps, every M
  /// minutes, at a signal, at the policy's stop_after_steps). Returns true
  /// when the program must stop now (a signal, or stop_after_steps): it
  /// then writes what it writes at the end and returns exit_status().
  /// In a distributed run (Solver::distribute) the ranks decide together
  /// (one integer reduction a step: a signal or a timer on any rank is
  /// every rank's), the state is gathered to rank 0 (Solver::gather_state
  /// with root 0: the other ranks only send), and rank 0 alone writes its
  /// file: the serial run's checkpoint, which resumes on any number of
  /// ranks. When rank 0 cannot write it, every rank throws
  /// (pdem::IoError naming the file), none waits.
  template <class S>
  bool before_step(S& s) {
    CheckpointReason why = m_when.due(s.step_count());
    int sig = why == CheckpointReason::signal ? stop_requested() : 0;
    if constexpr (requires { s.communicator()->allreduce_sum(std::span<std::int64_t>{}); }) {
      if (auto* comm = s.communicator()) {
        // Per reason, in due()'s order of precedence, how many ranks have
        // it; then the signals.
        std::int64_t v[7] = {};
        v[int(why)] = 1;
        v[5] = sig == SIGINT ? 1 : 0;
        v[6] = sig != 0 && sig != SIGINT ? 1 : 0;
        comm->allreduce_sum(v);
        why = CheckpointReason::none;
        for (int r = 1; r <= 4 && why == CheckpointReason::none; ++r)
          if (v[r] > 0) why = CheckpointReason(r);
        sig = v[6] > 0 ? SIGTERM : v[5] > 0 ? SIGINT : 0;
      }
    }
    if (why == CheckpointReason::none) return false;
    if constexpr (requires { s.gather_state(true, 0); }) {
      if (auto* comm = s.communicator()) {
        s.gather_state(true, 0);
        save_on_rank0(s, *comm);
        if (why == CheckpointReason::signal) m_stop_signal = sig;
        return CheckpointSchedule::stops(why);
      }
    }
    save(s);
    if (why == CheckpointReason::signal) m_stop_signal = sig;
    return CheckpointSchedule::stops(why);
  }

  /// Writes a checkpoint of `s` and the kept variables now.
  template <class S>
  void save(const S& s) {
    RunRecord r;
    r.put_text("program", m_program);
    r.put_text("pdem_version", version_string);
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    r.put_text("written", date);
    r.put_int("step", s.step_count());
    for (const auto& [k, v] : m_options) r.put_text("option:" + k, v);
    for (const auto& f : m_files) {
      std::error_code ec;
      const auto size = std::filesystem::exists(f, ec) ? std::filesystem::file_size(f, ec) : 0;
      if (ec) throw IoError(f, "cannot read the size of '" + f.string() + "': " + ec.message());
      r.put_int("file:" + f.filename().string(), (long long)size);
    }
    for (const auto& k : m_kept) k.save(r);
    save_checkpoint(s, m_file, detail::wrap_run_record(r));
    count_written();
  }

private:
  void count_written() {
    m_when.written();
    ++m_written;
  }

  // A distributed run's save(): rank 0 writes, and tells the others
  // whether it could (one integer reduction).
  template <class S>
  void save_on_rank0(const S& s, parallel::Communicator& comm) {
    std::int64_t failed[1] = {0};
    std::exception_ptr error;
    if (comm.rank() == 0) {
      try {
        save(s);
      } catch (...) {
        error = std::current_exception();
        failed[0] = 1;
      }
    } else {
      count_written();  // (rank 0's save() counted its own)
    }
    comm.allreduce_sum(failed);
    if (error) std::rethrow_exception(error);
    if (failed[0] != 0)
      throw IoError(m_file, "pdem: rank 0 could not write the checkpoint '" + m_file.string() +
                                "' (its message there says why); this rank stops too");
  }

public:
  /// After before_step() returned true: 128 + the signal that stopped the
  /// run, or 0 when it stopped at stop_after_steps.
  int exit_status() const noexcept { return m_stop_signal ? 128 + m_stop_signal : 0; }
  /// The signal that stopped the run (0: none, or stop_after_steps).
  int stop_signal() const noexcept { return m_stop_signal; }
  /// Checkpoints written by this process.
  long long written() const noexcept { return m_written; }

private:
  struct Kept {
    std::string key;
    std::function<void(RunRecord&)> save;
    std::function<void(const RunRecord&)> load;
  };
  void add(const std::string& key, std::function<void(RunRecord&)> save, std::function<void(const RunRecord&)> load) {
    if (m_resumed) load(m_record);  // kept after resume(): restored now
    m_kept.push_back({key, std::move(save), std::move(load)});
  }
  void check_key(const std::string& key) const {
    if (key.empty() || key.find_first_of(" \n") != std::string::npos || key == "program" || key == "pdem_version" ||
        key == "written" || key == "step" || key.starts_with("option:") || key.starts_with("file:"))
      throw InvalidArgument("RunCheckpoint::keep key", "'" + key + "'",
                            "empty, holds a space or newline, or is one of the record's own "
                            "(program, pdem_version, written, step, option:*, file:*)");
    for (const auto& k : m_kept)
      if (k.key == key) throw InvalidArgument("RunCheckpoint::keep key", "'" + key + "'", "kept twice");
  }

  StopSignals m_signals;
  std::string m_program;
  std::filesystem::path m_file;
  CheckpointSchedule m_when;
  bool m_resuming;
  bool m_resumed = false;
  RunRecord m_record;  // the record resume() read, for variables kept after it
  std::vector<std::pair<std::string, std::string>> m_options;
  std::vector<std::filesystem::path> m_files;
  std::vector<Kept> m_kept;
  long long m_written = 0;
  int m_stop_signal = 0;
};

}  // namespace pdem::io
