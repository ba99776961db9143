#pragma once
/// The drivers' JSON (summary.json, the checkpoint's driver record) on
/// nlohmann-json (Debian's nlohmann-json3-dev): objects keep their insertion
/// order, numbers are written in shortest round-trip form (a double read
/// back is the same double), non-finite numbers become null (JSON has no
/// NaN).

#include <pdem/io/detail.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace pdem::examples {

/// A JSON value whose objects keep their keys in insertion order.
using Json = nlohmann::ordered_json;

/// Writes `j` to `path` atomically (via `<path>.tmp`), two-space indented.
inline void save_json(const Json& j, const std::filesystem::path& path) {
  const std::string text = j.dump(2) + "\n";
  io::detail::write_atomically(path.filename().string(), path, [&](std::ofstream& out) {
    out.write(text.data(), std::streamsize(text.size()));
  });
}

}  // namespace pdem::examples
