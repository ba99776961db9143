#pragma once
// Sets an environment variable for the lifetime of the object (null:
// unset), and unsets it at the end: the tests that force a kernel variant
// (PDEM_CONTACT_LOADS, PDEM_BOND_LOOP) set it around one solver's set-up.

#include <cstdlib>

namespace pdem::test {

struct ScopedEnv {
  ScopedEnv(const char* name, const char* v) : m_name(name) { set(v); }
  ~ScopedEnv() { set(nullptr); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;
  void set(const char* v) const {
#if defined(_WIN32)
    _putenv_s(m_name, v ? v : "");
#else
    if (v) setenv(m_name, v, 1);
    else unsetenv(m_name);
#endif
  }
  const char* m_name;
};

}  // namespace pdem::test
