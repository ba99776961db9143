#pragma once
/// Exceptions thrown by pdem. Every message names the offending parameter (or
/// step and node) and its value, so a user can fix the input without reading
/// the source.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace pdem {

/// Invalid input: a parameter outside its physical or numerical range.
class InvalidArgument : public std::invalid_argument {
public:
  InvalidArgument(const std::string& parameter, const std::string& value, const std::string& why)
      : std::invalid_argument("pdem: invalid " + parameter + " = " + value + ": " + why),
        m_parameter(parameter) {}
  /// Name of the parameter that was rejected.
  const std::string& parameter() const noexcept { return m_parameter; }

private:
  std::string m_parameter;
};

/// The state went non-finite or exploded during a run.
class NonFiniteError : public std::runtime_error {
public:
  NonFiniteError(long long step, long long node, const std::string& what)
      : std::runtime_error(what), m_step(step), m_node(node) {}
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
