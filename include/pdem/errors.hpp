#pragma once
/// Exceptions thrown by pdem. Every message names the offending parameter (or
/// step and node, or file) and its value, so a user can fix the input without
/// reading the source.
///
/// One family: every exception pdem throws derives from pdem::Error (catch
/// them all with `catch (const pdem::Error& e)`, e.what() is the message) and
/// from the standard exception that fits, so existing `catch
/// (std::invalid_argument&)` / `(std::runtime_error&)` keep working:
///
///   InvalidArgument   std::invalid_argument   a parameter out of range; parameter()
///   UsageError        std::invalid_argument   a bad command-line option; option()
///   IoError           std::runtime_error      a file that cannot be read or written,
///                                             or is not what it should be; path()
///   NonFiniteError    std::runtime_error      the run went non-finite; step(), node()

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace pdem {

/// Base of every exception pdem throws.
class Error {
public:
  virtual ~Error() = default;
  /// The message, naming what was wrong.
  virtual const char* what() const noexcept = 0;

protected:
  Error() = default;
  Error(const Error&) = default;
  Error& operator=(const Error&) = default;
};

/// Invalid input: a parameter outside its physical or numerical range.
class InvalidArgument : public std::invalid_argument, public Error {
public:
  InvalidArgument(const std::string& parameter, const std::string& value, const std::string& why)
      : std::invalid_argument("pdem: invalid " + parameter + " = " + value + ": " + why),
        m_parameter(parameter) {}
  /// Name of the parameter that was rejected.
  const std::string& parameter() const noexcept { return m_parameter; }
  const char* what() const noexcept override { return std::invalid_argument::what(); }

private:
  std::string m_parameter;
};

/// A bad command-line option or combination of options (a program's
/// parser: the example drivers); the message names the option and what it
/// must be. A driver prints it with its usage text and exits with status 2.
class UsageError : public std::invalid_argument, public Error {
public:
  explicit UsageError(const std::string& message, std::string option = {})
      : std::invalid_argument(message), m_option(std::move(option)) {}
  /// The option (without --) when one is to blame, else empty.
  const std::string& option() const noexcept { return m_option; }
  const char* what() const noexcept override { return std::invalid_argument::what(); }

private:
  std::string m_option;
};

/// An input/output failure: a file or directory that cannot be opened,
/// created, read, written or renamed, or whose content is not what it must
/// be (a corrupt checkpoint, a CSV with another header). The message names
/// the file.
class IoError : public std::runtime_error, public Error {
public:
  IoError(std::filesystem::path path, const std::string& message)
      : std::runtime_error(message), m_path(std::move(path)) {}
  /// The file (or directory) concerned.
  const std::filesystem::path& path() const noexcept { return m_path; }
  const char* what() const noexcept override { return std::runtime_error::what(); }

private:
  std::filesystem::path m_path;
};

/// The state went non-finite or exploded during a run.
class NonFiniteError : public std::runtime_error, public Error {
public:
  NonFiniteError(long long step, long long node, const std::string& what)
      : std::runtime_error(what), m_step(step), m_node(node) {}
  const char* what() const noexcept override { return std::runtime_error::what(); }
  /// Step at which the watchdog stopped the run.
  long long step() const noexcept { return m_step; }
  /// Global id of the first offending node.
  long long node() const noexcept { return m_node; }

private:
  long long m_step;
  long long m_node;
};

namespace detail {

template <class V>
std::string to_text(const V& v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// Throws InvalidArgument unless `ok`.
template <class V>
void require(bool ok, const char* parameter, const V& value, const char* why) {
  if (!ok) throw InvalidArgument(parameter, to_text(value), why);
}

/// Throws unless value is finite and > 0.
inline void require_positive(const char* parameter, double value) {
  require(std::isfinite(value) && value > 0.0, parameter, value, "must be finite and > 0");
}

}  // namespace detail
}  // namespace pdem
