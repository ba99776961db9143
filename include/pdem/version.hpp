#pragma once

namespace pdem {

/// Library version (semantic versioning).
inline constexpr int version_major = 0;
inline constexpr int version_minor = 1;
inline constexpr int version_patch = 0;
/// Library version as text, e.g. "0.1.0".
inline constexpr const char* version_string = "0.1.0";

}  // namespace pdem
