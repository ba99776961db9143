#pragma once
/// Kernel variants forced from the environment (the PDEM_BOND_* and
/// PDEM_CONTACT_* variables): every variant gives bitwise the
/// same results, so the variable changes speed only.

#include <cstdlib>
#include <initializer_list>
#include <string>

#include <pdem/errors.hpp>

namespace pdem::detail {

/// The value of environment variable `name`: one of `allowed`, or "auto"
/// when it is unset, empty or "auto". Anything else throws InvalidArgument
/// naming the variable and its value; `unset` says what auto means.
inline std::string env_choice(const char* name, std::initializer_list<const char*> allowed, const char* unset) {
  const char* env = std::getenv(name);
  const std::string v = env ? env : "";
  if (v.empty() || v == "auto") return "auto";
  std::string why = "must be ";
  for (const char* a : allowed) {
    if (v == a) return v;
    why += a;
    why += ", ";
  }
  why += "or auto (unset: ";
  why += unset;
  why += ")";
  throw InvalidArgument(name, v, why.c_str());
}

}  // namespace pdem::detail
