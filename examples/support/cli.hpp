#pragma once
/// The example drivers' options on CLI11 (Debian's libcli11-dev): `--name
/// value` or `--name=value`, each bound to a variable, documented with its
/// default, and checked strictly by the driver's own rule (a number must be
/// a whole, finite number within its range; an unknown option or a missing
/// value is an error, never ignored). CLI11 splits the command line and
/// writes --help; the checks here name the option, its value and the range
/// it must lie in.

#include <pdem/errors.hpp>
#include <pdem/io/run_checkpoint.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace pdem::examples {

/// Parses a whole string as a finite double; throws UsageError naming the
/// option otherwise.
inline double parse_double(std::string_view option, std::string_view text) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
    throw UsageError("option --" + std::string(option) + " needs a number, got '" + std::string(text) + "'", std::string(option));
  return v;
}

/// Parses a whole string as an int; throws UsageError naming the option otherwise.
inline int parse_int(std::string_view option, std::string_view text) {
  int v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end)
    throw UsageError("option --" + std::string(option) + " needs an integer, got '" + std::string(text) + "'", std::string(option));
  return v;
}

/// Shortest text that names a double (for defaults in --help and for JSON).
inline std::string format_number(double v) { return io::round_trip_text(v); }

/// The option table of one program.
class Cli {
public:
  Cli(std::string program, std::string description) : m_app(std::move(description), program), m_program(program) {
    m_app.set_help_flag("-h,--help", "this text");
    m_app.get_formatter()->column_width(34);
    m_app.get_formatter()->label("Usage", "usage");
  }
  Cli(const Cli&) = delete;
  Cli& operator=(const Cli&) = delete;

  /// An option taking a value: `set(text)` parses and stores it (throwing
  /// UsageError when it is invalid). Given twice, the last value counts.
  void add(std::string name, std::string metavar, std::string help, std::string default_text,
           std::function<void(std::string_view)> set) {
    if (!default_text.empty()) help += " (default: " + default_text + ")";
    m_app.add_option_function<std::string>("--" + name, [set](const std::string& t) { set(t); }, help)
        ->type_name(metavar)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    m_names.push_back(std::move(name));
  }

  /// A number option bound to `target`, accepted when `check(value)` holds
  /// (`what` says what is allowed, for the error message).
  void number(std::string name, double& target, std::string help, std::function<bool(double)> check = {},
              std::string what = "") {
    const std::string n = name;
    add(std::move(name), "X", std::move(help), format_number(target), [&target, n, check, what](std::string_view t) {
      const double v = parse_double(n, t);
      if (check && !check(v)) throw UsageError("option --" + n + " = " + std::string(t) + ": " + what, n);
      target = v;
    });
  }

  /// An integer option bound to `target`, accepted when `check(value)` holds.
  void integer(std::string name, int& target, std::string help, std::function<bool(int)> check = {},
               std::string what = "") {
    const std::string n = name;
    add(std::move(name), "N", std::move(help), std::to_string(target), [&target, n, check, what](std::string_view t) {
      const int v = parse_int(n, t);
      if (check && !check(v)) throw UsageError("option --" + n + " = " + std::string(t) + ": " + what, n);
      target = v;
    });
  }

  /// A string option restricted to `choices` (empty: anything non-empty).
  void choice(std::string name, std::string& target, std::string help, std::vector<std::string> choices) {
    const std::string n = name;
    std::string meta, all;
    for (const auto& c : choices) {
      meta += (meta.empty() ? "" : "|") + c;
      all += (all.empty() ? "" : ", ") + c;
    }
    add(std::move(name), meta.empty() ? "TEXT" : meta, std::move(help), target,
        [&target, n, choices, all](std::string_view t) {
          if (t.empty()) throw UsageError("option --" + n + " needs a value", n);
          if (!choices.empty() && std::find(choices.begin(), choices.end(), t) == choices.end())
            throw UsageError("option --" + n + " = " + std::string(t) + ": must be one of " + all, n);
          target = std::string(t);
        });
  }

  /// An on|off switch bound to `target`.
  void on_off(std::string name, bool& target, std::string help) {
    const std::string n = name;
    add(std::move(name), "on|off", std::move(help), target ? "on" : "off", [&target, n](std::string_view t) {
      if (t != "on" && t != "off") throw UsageError("option --" + n + " = " + std::string(t) + ": must be on or off", n);
      target = t == "on";
    });
  }

  /// Parses argv. Returns false when --help was asked for (the caller
  /// prints usage() and exits 0). Throws UsageError on anything else wrong:
  /// CLI11's own errors (an unknown option, a missing value) and the
  /// options' checks.
  bool parse(int argc, const char* const* argv) {
    try {
      m_app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      return false;
    } catch (const CLI::ParseError& e) {
      throw UsageError(e.what());
    }
    return true;
  }

  /// The names (without --) of the options given in the last parse().
  std::vector<std::string> given() const {
    std::vector<std::string> g;
    for (const auto& n : m_names)
      if (m_app.get_option("--" + n)->count() > 0) g.push_back(n);
    return g;
  }

  /// The --help text: every option with its value, meaning and default.
  std::string usage() const { return m_app.help(); }

  const std::string& program() const noexcept { return m_program; }

private:
  CLI::App m_app;
  std::string m_program;
  std::vector<std::string> m_names;
};

}  // namespace pdem::examples
