#pragma once
/// @file
/// Time-series CSV output (load-displacement curves, energies, crack length):
/// one header line, one row per sample, every double written as the shortest
/// text that reads back to the same bits, flushed after each row so a killed
/// run leaves a valid file up to its last complete row.
///
/// @code
/// pdem::io::CsvSeries curve("out/force.csv", {"time", "displacement", "force"});
/// curve.row(t, u, f);                                  // [s], [m], [N]
/// // on restart from a checkpoint at time t_checkpoint:
/// pdem::io::truncate_after("out/force.csv", t_checkpoint);
/// pdem::io::CsvSeries resumed("out/force.csv", {"time", "displacement", "force"},
///                             pdem::io::CsvSeries::Mode::append);
/// @endcode

#include <pdem/errors.hpp>

#include <pdem/io/detail.hpp>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace pdem::io {

/// A CSV file written one row at a time: RFC 4180 quoting for column names,
/// ',' separators, '\n' line ends, numbers in shortest round-trip form
/// (`std::to_chars`; non-finite values as `nan`, `inf`, `-inf`).
class CsvSeries {
public:
    /// What to do with an existing file.
    enum class Mode {
        /// Start afresh: replace any existing file and write the header.
        truncate,
        /// Continue an existing file whose header is the same (a restarted
        /// run); a missing or empty file is started with the header. A last
        /// line without its line break (a run killed mid-row) is dropped.
        append,
    };

    /// Opens `path` and writes the header `columns` unless appending to a
    /// file that already has it. Throws `pdem::IoError` when the file
    /// cannot be opened or written (naming the path), when `columns` is
    /// empty or has a name twice, and in append mode when the existing
    /// header differs (naming both headers).
    CsvSeries(std::filesystem::path path, std::vector<std::string> columns, Mode mode = Mode::truncate)
        : m_path(std::move(path)), m_columns(std::move(columns))
    {
        if (m_columns.empty()) {
            throw IoError(m_path, "pdem::io::CsvSeries(" + detail::quoted(m_path) + "): no columns given");
        }
        for (std::size_t i = 0; i < m_columns.size(); ++i) {
            if (std::find(m_columns.begin() + static_cast<std::ptrdiff_t>(i) + 1, m_columns.end(), m_columns[i]) !=
                m_columns.end()) {
                throw IoError(m_path, "pdem::io::CsvSeries(" + detail::quoted(m_path) + "): column '" +
                                         m_columns[i] + "' is given twice");
            }
        }
        std::string header;
        for (std::size_t i = 0; i < m_columns.size(); ++i) {
            if (i > 0) {
                header += ',';
            }
            detail::append_csv_field(header, m_columns[i]);
        }

        bool write_header = true;
        if (mode == Mode::append) {
            write_header = prepare_append(header);
        }
        errno = 0;
        m_out.open(m_path, std::ios::binary | (mode == Mode::append && !write_header ? std::ios::app : std::ios::trunc));
        if (!m_out) {
            throw IoError(m_path, "pdem::io::CsvSeries: cannot open " + detail::quoted(m_path) + " for writing" +
                                     detail::errno_reason(errno));
        }
        if (write_header) {
            header += '\n';
            put(header);
        }
    }

    /// Appends one row of `values.size()` numbers and flushes it to the
    /// operating system. Throws `pdem::IoError` naming the expected and
    /// given counts when they differ, or naming the path when writing fails.
    void row(std::span<const double> values)
    {
        if (values.size() != m_columns.size()) {
            throw IoError(m_path, "pdem::io::CsvSeries::row(" + detail::quoted(m_path) + "): expected " +
                                     std::to_string(m_columns.size()) + " values, given " +
                                     std::to_string(values.size()));
        }
        m_line.clear();
        for (std::size_t i = 0; i < values.size(); ++i) {
            if (i > 0) {
                m_line += ',';
            }
            detail::append_number(m_line, values[i]);
        }
        m_line += '\n';
        put(m_line);
    }

    /// `row({a, b, c})`.
    void row(std::initializer_list<double> values) { row(std::span<const double>(values.begin(), values.size())); }

    /// `row(a, b, c)`: each argument converted to double.
    template <class... Ts>
        requires(sizeof...(Ts) > 0 && (std::is_arithmetic_v<Ts> && ...))
    void row(Ts... values)
    {
        const double array[] = {static_cast<double>(values)...};
        row(std::span<const double>(array));
    }

    /// The file written.
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return m_path; }
    /// The column names, in order.
    [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return m_columns; }

private:
    /// Checks an existing file for append. Returns true when the header must
    /// be written (no file, an empty one, or one killed inside its header).
    bool prepare_append(const std::string& header)
    {
        std::error_code ec;
        if (!std::filesystem::exists(m_path, ec) || std::filesystem::file_size(m_path, ec) == 0) {
            return true;
        }
        const std::string text = detail::read_file("pdem::io::CsvSeries", m_path);
        const std::size_t first_break = text.find('\n');
        if (first_break == std::string::npos) {
            if (std::string_view(header).starts_with(text)) {
                return true;  // the previous run died while writing the header
            }
            throw header_mismatch(text, header);
        }
        std::string existing = text.substr(0, first_break);
        if (!existing.empty() && existing.back() == '\r') {
            existing.pop_back();
        }
        if (existing != header) {
            throw header_mismatch(existing, header);
        }
        const std::size_t last_break = text.rfind('\n');
        if (last_break + 1 != text.size()) {
            std::filesystem::resize_file(m_path, last_break + 1, ec);  // drop a torn last row
            if (ec) {
                throw IoError(m_path, "pdem::io::CsvSeries: cannot drop the incomplete last row of " +
                                         detail::quoted(m_path) + ": " + ec.message());
            }
        }
        return false;
    }

    IoError header_mismatch(const std::string& existing, const std::string& wanted) const
    {
        return IoError(m_path, "pdem::io::CsvSeries: cannot append to " + detail::quoted(m_path) +
                                  ": its header \"" + existing + "\" differs from the requested \"" + wanted + "\"");
    }

    void put(const std::string& text)
    {
        errno = 0;
        m_out.write(text.data(), static_cast<std::streamsize>(text.size()));
        m_out.flush();
        if (!m_out) {
            throw IoError(m_path, "pdem::io::CsvSeries: writing " + detail::quoted(m_path) + " failed" +
                                     detail::errno_reason(errno));
        }
    }

    std::filesystem::path m_path;
    std::vector<std::string> m_columns;
    std::ofstream m_out;
    std::string m_line;
};

/// For a restart from a checkpoint: rewrites the CSV file `path` (atomically,
/// via `<path>.tmp`) without the rows whose first column is greater than
/// `column0_value` (e.g. the checkpoint time [s]); the header, the other
/// rows and their text are kept as they are. A last line without its line
/// break is dropped too. Returns the number of rows dropped.
/// Throws `pdem::IoError` naming the path when the file cannot be read
/// or written, or naming the line when a first column is not a number.
inline std::size_t truncate_after(const std::filesystem::path& path, double column0_value)
{
    const std::string text = detail::read_file("pdem::io::truncate_after", path);
    std::string kept;
    kept.reserve(text.size());
    std::size_t dropped = 0;
    std::size_t line_number = 0;
    for (std::size_t begin = 0; begin < text.size();) {
        const std::size_t end = text.find('\n', begin);
        ++line_number;
        if (end == std::string::npos) {
            if (line_number > 1) {
                ++dropped;  // a torn last row
            }
            else {
                kept.append(text, begin);  // a header alone, without its line break
                kept += '\n';
            }
            break;
        }
        const std::string_view line(text.data() + begin, end - begin);
        begin = end + 1;
        if (line_number == 1) {
            kept += line;
            kept += '\n';
            continue;
        }
        if (line.empty() || line == "\r") {
            continue;
        }
        const std::string_view first = line.substr(0, line.find(','));
        double value = 0.0;
        if (!detail::parse_double(first, value)) {
            throw IoError(path, "pdem::io::truncate_after: " + detail::quoted(path) + " line " +
                                     std::to_string(line_number) + ": first column \"" + std::string(first) +
                                     "\" is not a number");
        }
        if (value > column0_value) {
            ++dropped;
            continue;
        }
        kept += line;
        kept += '\n';
    }
    detail::write_atomically("pdem::io::truncate_after", path, [&](std::ofstream& out) {
        out.write(kept.data(), static_cast<std::streamsize>(kept.size()));
    });
    return dropped;
}

}  // namespace pdem::io
