#pragma once
/// A small command-line parser for the example drivers: `--name value` or
/// `--name=value` options, each bound to a variable, documented with its
/// default, and checked strictly (a number must be a whole, finite number;
/// an unknown option or a missing value is an error, never ignored).

#include <charconv>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace pdem::examples {

/// A command-line error: the driver prints it with the usage text and
/// exits with status 2.
class UsageError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Parses a whole string as a finite double; throws UsageError naming the
/// option otherwise.
inline double parse_double(std::string_view option, std::string_view text) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
    throw UsageError("option --" + std::string(option) + " needs a number, got '" + std::string(text) + "'");
  return v;
}

/// Parses a whole string as an int; throws UsageError naming the option otherwise.
inline int parse_int(std::string_view option, std::string_view text) {
  int v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end)
    throw UsageError("option --" + std::string(option) + " needs an integer, got '" + std::string(text) + "'");
  return v;
}

/// Shortest text that names a double (for defaults in --help and for JSON).
inline std::string format_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// The option table of one program.
class Cli {
public:
  Cli(std::string program, std::string description)
      : m_program(std::move(program)), m_description(std::move(description)) {}

  /// An option taking a value: `set(text)` parses and stores it (throwing
  /// UsageError when it is invalid).
  void add(std::string name, std::string metavar, std::string help, std::string default_text,
           std::function<void(std::string_view)> set) {
    m_options.push_back({std::move(name), std::move(metavar), std::move(help), std::move(default_text), std::move(set)});
  }

  /// A number option bound to `target`, accepted when `check(value)` holds
  /// (`what` says what is allowed, for the error message).
  void number(std::string name, double& target, std::string help, std::function<bool(double)> check = {},
              std::string what = "") {
    const std::string n = name;
    add(std::move(name), "X", std::move(help), format_number(target), [&target, n, check, what](std::string_view t) {
      const double v = parse_double(n, t);
      if (check && !check(v)) throw UsageError("option --" + n + " = " + std::string(t) + ": " + what);
      target = v;
    });
  }

  /// An integer option bound to `target`, accepted when `check(value)` holds.
  void integer(std::string name, int& target, std::string help, std::function<bool(int)> check = {},
               std::string what = "") {
    const std::string n = name;
    add(std::move(name), "N", std::move(help), std::to_string(target), [&target, n, check, what](std::string_view t) {
      const int v = parse_int(n, t);
      if (check && !check(v)) throw UsageError("option --" + n + " = " + std::string(t) + ": " + what);
      target = v;
    });
  }

  /// A string option restricted to `choices` (empty: anything non-empty).
  void choice(std::string name, std::string& target, std::string help, std::vector<std::string> choices) {
    const std::string n = name;
    std::string meta;
    for (const auto& c : choices) {
      if (!meta.empty()) meta += '|';
      meta += c;
    }
    add(std::move(name), meta.empty() ? "TEXT" : meta, std::move(help), target,
        [&target, n, choices](std::string_view t) {
          if (t.empty()) throw UsageError("option --" + n + " needs a value");
          if (!choices.empty()) {
            bool ok = false;
            for (const auto& c : choices) ok = ok || c == t;
            if (!ok) {
              std::string all;
              for (const auto& c : choices) {
                if (!all.empty()) all += ", ";
                all += c;
              }
              throw UsageError("option --" + n + " = " + std::string(t) + ": must be one of " + all);
            }
          }
          target = std::string(t);
        });
  }

  /// Parses argv. Returns false when --help was asked for (the caller
  /// prints usage() and exits 0). Throws UsageError on anything else wrong.
  bool parse(int argc, const char* const* argv) {
    for (int k = 1; k < argc; ++k) {
      std::string_view a = argv[k];
      if (a == "--help" || a == "-h") return false;
      if (!a.starts_with("--") || a.size() == 2)
        throw UsageError("unexpected argument '" + std::string(a) + "' (options start with --)");
      a.remove_prefix(2);
      std::string_view name = a, value;
      bool inline_value = false;
      if (const auto eq = a.find('='); eq != std::string_view::npos) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        inline_value = true;
      }
      const Option* opt = find(name);
      if (!opt) throw UsageError("unknown option --" + std::string(name));
      if (!inline_value) {
        if (k + 1 >= argc) throw UsageError("option --" + std::string(name) + " needs a value");
        value = argv[++k];
      }
      opt->set(value);
    }
    return true;
  }

  /// The --help text: every option with its value, meaning and default.
  std::string usage() const {
    std::ostringstream os;
    os << "usage: " << m_program << " [options]\n\n" << m_description << "\n\noptions:\n";
    std::size_t w = 0;
    for (const auto& o : m_options) w = std::max(w, o.name.size() + o.metavar.size() + 3);
    w = std::min<std::size_t>(w, 34);
    for (const auto& o : m_options) {
      const std::string lhs = "--" + o.name + " " + o.metavar;
      os << "  " << std::left << std::setw(int(w)) << lhs;
      if (lhs.size() > w) os << "\n  " << std::string(w, ' ');
      os << "  " << o.help;
      if (!o.default_text.empty()) os << " (default: " << o.default_text << ")";
      os << "\n";
    }
    os << "  " << std::left << std::setw(int(w)) << "--help" << "  this text\n";
    return os.str();
  }

  const std::string& program() const noexcept { return m_program; }

private:
  struct Option {
    std::string name, metavar, help, default_text;
    std::function<void(std::string_view)> set;
  };
  const Option* find(std::string_view name) const {
    for (const auto& o : m_options)
      if (o.name == name) return &o;
    return nullptr;
  }
  std::string m_program, m_description;
  std::vector<Option> m_options;
};

}  // namespace pdem::examples
