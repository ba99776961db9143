// Downstream smoke test: the umbrella header compiles and links against the
// installed package, and, once the library defines pdem::version_string, it
// agrees with the version of the CMake package that was found.
#include <pdem/pdem.hpp>

#include <cstddef>
#include <cstdio>
#include <string>
#include <type_traits>

// Fallback found by `pdem::version_string` only while pdem declares none of
// its own: qualified lookup consults using-directives only when the name is
// not declared in the namespace itself.
namespace pdem_consumer_fallback {
inline constexpr std::nullptr_t version_string = nullptr;
}
namespace pdem {
using namespace ::pdem_consumer_fallback;
}

namespace {

template <class T>
std::string as_string(const T& v) {
  if constexpr (std::is_invocable_v<const T&>) {
    return std::string(v());  // a function returning the version
  } else {
    return std::string(v);  // const char*, char[], std::string_view, std::string
  }
}

}  // namespace

int main() {
  using Version = std::remove_cvref_t<decltype(pdem::version_string)>;
  if constexpr (std::is_same_v<Version, std::nullptr_t>) {
    std::printf("pdem consumer: <pdem/pdem.hpp> OK (package %s; no pdem::version_string yet)\n",
                PDEM_CONSUMER_PACKAGE_VERSION);
    return 0;
  } else {
    const std::string version = as_string(pdem::version_string);
    std::printf("pdem consumer: <pdem/pdem.hpp> OK, pdem::version_string = \"%s\" (package %s)\n",
                version.c_str(), PDEM_CONSUMER_PACKAGE_VERSION);
    if (version.find(PDEM_CONSUMER_PACKAGE_VERSION) == std::string::npos) {
      std::fprintf(stderr, "pdem consumer: pdem::version_string does not contain the package version %s\n",
                   PDEM_CONSUMER_PACKAGE_VERSION);
      return 1;
    }
    return 0;
  }
}
