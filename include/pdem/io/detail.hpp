#pragma once
/// @file
/// Internals shared by the output writers in `pdem/io/`: atomic file
/// replacement, shortest round-trip number formatting, XML and CSV quoting.
/// Nothing here is public API; it lives in `pdem::io::detail`.

#include <pdem/errors.hpp>

#include <cerrno>
#include <charconv>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ranges>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace pdem::io {

/// A contiguous range of `T` that may be viewed without owning it: a
/// `std::span<const T>`, an lvalue `std::vector<T>`, a `std::array<T, N>`...
/// Rvalue containers are rejected at compile time, because the writers keep
/// only a view until the file is written and a temporary would dangle.
template <class R, class T>
concept ContiguousView = std::ranges::contiguous_range<R> && std::ranges::sized_range<R> &&
                         std::ranges::borrowed_range<R> &&
                         std::same_as<std::remove_cv_t<std::ranges::range_value_t<R>>, T>;

/// A `ContiguousView` of `float` or of `double`.
template <class R>
concept RealView = ContiguousView<R, float> || ContiguousView<R, double>;

/// The floating-point types the writers accept: IEEE-754 `float` and `double`.
template <class T>
concept IoReal = (std::same_as<T, float> || std::same_as<T, double>) && std::numeric_limits<T>::is_iec559;

namespace detail {

/// The sibling used while a file is being written: `<path>.tmp`.
inline std::filesystem::path tmp_path(const std::filesystem::path& path)
{
    std::filesystem::path tmp = path;
    tmp += ".tmp";
    return tmp;
}

/// `'path'` for error messages.
inline std::string quoted(const std::filesystem::path& path)
{
    // Appended, not "'" + path.string(): GCC 12 at -O3 warns that the
    // prepend's memcpy bound may exceed the largest object (a false
    // -Wstringop-overflow), which -Werror builds turn into an error.
    std::string q(1, '\'');
    q += path.string();
    q += '\'';
    return q;
}

/// The current errno as " (reason)", or nothing when errno is not set.
inline std::string errno_reason(int saved_errno)
{
    if (saved_errno == 0) {
        return {};
    }
    return std::string(" (") + std::strerror(saved_errno) + ")";
}

/// Writes `path` by calling `write(std::ofstream&)` on `<path>.tmp` and then
/// renaming it over `path`, so that a reader (or a run killed half-way) sees
/// either the old complete file or the new complete file, never a torn one.
/// Throws `pdem::IoError` naming `who` and `path` when the temporary
/// cannot be opened, written or closed, or the rename fails; the temporary is
/// removed in that case. Exceptions thrown by `write` propagate after the
/// same clean-up.
template <class Writer>
void write_atomically(std::string_view who, const std::filesystem::path& path, Writer&& write)
{
    const std::filesystem::path tmp = tmp_path(path);
    auto fail = [&](const std::string& what, int saved_errno) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw IoError(path, std::string(who) + ": cannot write " + quoted(path) + ": " + what +
                                 errno_reason(saved_errno));
    };
    {
        errno = 0;
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) {
            fail("cannot open temporary file " + quoted(tmp), errno);
        }
        try {
            std::forward<Writer>(write)(out);
        }
        catch (...) {
            out.close();
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            throw;
        }
        errno = 0;
        out.flush();
        if (!out) {
            fail("writing temporary file " + quoted(tmp) + " failed", errno);
        }
        out.close();
        if (!out) {
            fail("closing temporary file " + quoted(tmp) + " failed", errno);
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        fail("renaming " + quoted(tmp) + " failed: " + ec.message(), 0);
    }
}

/// Appends the shortest decimal text that reads back to exactly `value`
/// (`std::to_chars` without precision); `nan`, `inf` and `-inf` for
/// non-finite values.
template <class T>
    requires(std::is_arithmetic_v<T>)
void append_number(std::string& out, T value)
{
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, result.ptr);
}

/// Parses the whole of `text` as a double (shortest round-trip text written by
/// `append_number` reads back bit for bit). Returns false on any junk.
inline bool parse_double(std::string_view text, double& value)
{
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
        text.remove_prefix(1);
    }
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
        text.remove_suffix(1);
    }
    if (!text.empty() && text.front() == '+') {
        text.remove_prefix(1);
    }
    if (text.empty()) {
        return false;
    }
    const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
    return result.ec == std::errc{} && result.ptr == text.data() + text.size();
}

/// Appends `text` with the five XML special characters escaped, for use in
/// an attribute value.
inline void append_xml_escaped(std::string& out, std::string_view text)
{
    for (const char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default: out += c; break;
        }
    }
}

/// Inverse of `append_xml_escaped` for the entities it writes (and numeric
/// character references below 128). Returns false on an unknown entity.
inline bool xml_unescape(std::string_view text, std::string& out)
{
    out.clear();
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '&') {
            out += text[i];
            continue;
        }
        const std::size_t end = text.find(';', i);
        if (end == std::string_view::npos) {
            return false;
        }
        const std::string_view entity = text.substr(i + 1, end - i - 1);
        if (entity == "amp") { out += '&'; }
        else if (entity == "lt") { out += '<'; }
        else if (entity == "gt") { out += '>'; }
        else if (entity == "quot") { out += '"'; }
        else if (entity == "apos") { out += '\''; }
        else if (entity.size() > 1 && entity[0] == '#') {
            unsigned code = 0;
            const bool hex = entity[1] == 'x';
            const std::string_view digits = entity.substr(hex ? 2 : 1);
            const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), code, hex ? 16 : 10);
            if (r.ec != std::errc{} || r.ptr != digits.data() + digits.size() || code >= 128) {
                return false;
            }
            out += static_cast<char>(code);
        }
        else {
            return false;
        }
        i = end;
    }
    return true;
}

/// Appends one CSV field, quoted as RFC 4180 asks when it holds a comma, a
/// quote, a line break or leading/trailing blanks.
inline void append_csv_field(std::string& out, std::string_view field)
{
    const bool needs_quotes = field.find_first_of(",\"\r\n") != std::string_view::npos ||
                              (!field.empty() && (field.front() == ' ' || field.back() == ' '));
    if (!needs_quotes) {
        out += field;
        return;
    }
    out += '"';
    for (const char c : field) {
        if (c == '"') {
            out += '"';
        }
        out += c;
    }
    out += '"';
}

/// Splits one CSV line (no line break) into fields, undoing RFC 4180 quoting.
inline std::vector<std::string> split_csv_line(std::string_view line)
{
    std::vector<std::string> fields(1);
    bool in_quotes = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (in_quotes) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                fields.back() += '"';
                ++i;
            }
            else if (c == '"') {
                in_quotes = false;
            }
            else {
                fields.back() += c;
            }
        }
        else if (c == '"') {
            in_quotes = true;
        }
        else if (c == ',') {
            fields.emplace_back();
        }
        else if (c != '\r') {
            fields.back() += c;
        }
    }
    return fields;
}

/// The whole of a file as bytes. Throws `pdem::IoError` naming `who` and
/// `path` when it cannot be read.
inline std::string read_file(std::string_view who, const std::filesystem::path& path)
{
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw IoError(path, std::string(who) + ": cannot open " + quoted(path) + " for reading" +
                                 errno_reason(errno));
    }
    std::string text;
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (size > 0) {
        text.resize(static_cast<std::size_t>(size));
        in.read(text.data(), size);
    }
    if (in.bad() || (size > 0 && in.gcount() != size)) {
        throw IoError(path, std::string(who) + ": reading " + quoted(path) + " failed" + errno_reason(errno));
    }
    return text;
}

}  // namespace detail
}  // namespace pdem::io
