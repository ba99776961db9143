#pragma once
/// A minimal JSON value for the drivers' summary.json: objects keep their
/// insertion order, numbers are written in shortest round-trip form, and
/// non-finite numbers become null (JSON has no NaN). Written atomically.

#include <pdem/io/detail.hpp>

#include <charconv>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace pdem::examples {

/// A JSON value: null, bool, number, string, array or object.
class Json {
public:
  using Array = std::vector<Json>;
  using Object = std::vector<std::pair<std::string, Json>>;

  Json() = default;
  Json(std::nullptr_t) {}
  Json(bool b) : m_v(b) {}
  Json(double d) : m_v(d) {}
  Json(int i) : m_v(double(i)) {}
  Json(long i) : m_v(double(i)) {}
  Json(long long i) : m_v(double(i)) {}
  Json(unsigned long i) : m_v(double(i)) {}
  Json(unsigned long long i) : m_v(double(i)) {}
  Json(const char* s) : m_v(std::string(s)) {}
  Json(std::string s) : m_v(std::move(s)) {}
  Json(Array a) : m_v(std::make_shared<Array>(std::move(a))) {}

  /// An empty object.
  static Json object() {
    Json j;
    j.m_v = std::make_shared<Object>();
    return j;
  }

  /// Sets `key` of an object (replacing an existing key, keeping its place)
  /// and returns the stored value, so nested objects can be filled in place.
  Json& set(const std::string& key, Json value) {
    auto& o = *std::get<std::shared_ptr<Object>>(m_v);
    for (auto& [k, v] : o)
      if (k == key) return v = std::move(value);
    o.emplace_back(key, std::move(value));
    return o.back().second;
  }

  /// Serialises with two-space indentation.
  std::string dump(int indent = 0) const {
    std::string s;
    write(s, indent);
    return s;
  }

  /// Writes the value to `path` atomically (via `<path>.tmp`).
  void save(const std::filesystem::path& path) const {
    const std::string text = dump() + "\n";
    io::detail::write_atomically("summary.json", path, [&](std::ofstream& out) {
      out.write(text.data(), std::streamsize(text.size()));
    });
  }

private:
  static void quote(std::string& s, const std::string& t) {
    s += '"';
    for (const unsigned char c : t) {
      switch (c) {
        case '"': s += "\\\""; break;
        case '\\': s += "\\\\"; break;
        case '\n': s += "\\n"; break;
        case '\t': s += "\\t"; break;
        case '\r': s += "\\r"; break;
        default:
          if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            s += buf;
          } else {
            s += char(c);
          }
      }
    }
    s += '"';
  }

  void write(std::string& s, int indent) const {
    const std::string pad(std::size_t(2 * (indent + 1)), ' '), end_pad(std::size_t(2 * indent), ' ');
    if (std::holds_alternative<std::monostate>(m_v)) {
      s += "null";
    } else if (const bool* b = std::get_if<bool>(&m_v)) {
      s += *b ? "true" : "false";
    } else if (const double* d = std::get_if<double>(&m_v)) {
      if (!std::isfinite(*d)) {
        s += "null";
      } else {
        char buf[64];
        const auto r = std::to_chars(buf, buf + sizeof buf, *d);
        s.append(buf, r.ptr);
      }
    } else if (const std::string* t = std::get_if<std::string>(&m_v)) {
      quote(s, *t);
    } else if (const auto* a = std::get_if<std::shared_ptr<Array>>(&m_v)) {
      if ((*a)->empty()) {
        s += "[]";
        return;
      }
      s += "[";
      for (std::size_t k = 0; k < (*a)->size(); ++k) {
        s += k ? ", " : "";
        (**a)[k].write(s, indent + 1);
      }
      s += "]";
    } else {
      const auto& o = *std::get<std::shared_ptr<Object>>(m_v);
      if (o.empty()) {
        s += "{}";
        return;
      }
      s += "{\n";
      for (std::size_t k = 0; k < o.size(); ++k) {
        s += pad;
        quote(s, o[k].first);
        s += ": ";
        o[k].second.write(s, indent + 1);
        s += k + 1 < o.size() ? ",\n" : "\n";
      }
      s += end_pad + "}";
    }
  }

  std::variant<std::monostate, bool, double, std::string, std::shared_ptr<Array>, std::shared_ptr<Object>> m_v;
};

}  // namespace pdem::examples
