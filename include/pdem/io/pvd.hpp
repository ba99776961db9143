#pragma once
/// @file
/// ParaView data collection (`.pvd`): the time series index that ties the
/// per-frame `.vtu` files together, so ParaView opens the whole run as one
/// time-dependent data set.
///
/// @code
/// pdem::io::PvdSeries series("out", "specimen");          // out/specimen.pvd
/// const auto file = std::filesystem::path("out") / "specimen_000010.vtu";
/// pdem::io::write_vtu(file, frame);
/// series.add(t, file);                                    // t [s]
/// // on restart from a checkpoint at time t_checkpoint:
/// auto resumed = pdem::io::PvdSeries::resume("out", "specimen", t_checkpoint);
/// @endcode

#include <pdem/errors.hpp>

#include <pdem/io/detail.hpp>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace pdem::io {

/// A `.pvd` file listing (time, file) pairs, rewritten whole after each
/// `add` to `<name>.pvd.tmp` and renamed over `<name>.pvd`, so the index on
/// disk is always a complete, valid collection, also after a killed run.
/// File names are stored relative to the `.pvd`'s directory, so the output
/// directory can be moved or copied as a whole.
class PvdSeries {
public:
    /// One data set of the series.
    struct Entry {
        double time;       ///< simulation time [s]
        std::string file;  ///< path relative to the .pvd's directory, '/' separated
    };

    /// Starts a new, empty series `directory/basename.pvd` (a trailing
    /// ".pvd" in `basename` is not doubled), creating `directory` if needed
    /// and replacing any existing index of that name at once. Throws
    /// `pdem::IoError` naming the path when the directory cannot be
    /// created or the file cannot be written.
    PvdSeries(std::filesystem::path directory, std::string basename)
        : m_directory(std::move(directory)), m_path(m_directory / pvd_name(basename))
    {
        std::error_code ec;
        std::filesystem::create_directories(m_directory, ec);
        if (ec) {
            throw IoError(m_directory, "pdem::io::PvdSeries: cannot create directory " + detail::quoted(m_directory) +
                                     ": " + ec.message());
        }
        write();
    }

    /// Reopens the series `directory/basename.pvd` written by an earlier run,
    /// keeps the entries with time <= `up_to_time` [s] (the checkpoint the
    /// run restarts from), drops later ones and rewrites the index at once.
    /// The dropped frames' `.vtu` files are left on disk; the resumed run
    /// overwrites them when it writes the same frame names.
    /// Throws `pdem::IoError` naming the path when the file is missing,
    /// cannot be read, or is not a collection this class wrote.
    [[nodiscard]] static PvdSeries resume(const std::filesystem::path& directory, const std::string& basename,
                                          double up_to_time)
    {
        PvdSeries series(Resumed{}, directory, basename);
        series.parse(detail::read_file("pdem::io::PvdSeries::resume", series.m_path), up_to_time);
        series.write();
        return series;
    }

    /// Appends the data set `vtu_file` at `time` [s] and rewrites the index.
    /// `vtu_file` is a path as given to `write_vtu` (absolute, or relative to
    /// the working directory); it is stored relative to the .pvd's directory.
    /// A `time` equal to the last entry's replaces that entry (e.g. a final
    /// snapshot written at the step of a periodic one): ParaView shows one
    /// data set per time.
    /// Throws `pdem::IoError` when `vtu_file` does not exist, when `time`
    /// is not finite or is before the last entry's time, or when the index
    /// cannot be written; the index is unchanged then.
    void add(double time, const std::filesystem::path& vtu_file)
    {
        if (!std::isfinite(time)) {
            throw IoError(m_path, "pdem::io::PvdSeries::add(" + detail::quoted(m_path) + "): time " +
                                     number(time) + " is not finite");
        }
        if (!m_entries.empty() && time < m_entries.back().time) {
            throw IoError(m_path, "pdem::io::PvdSeries::add(" + detail::quoted(m_path) + "): time " +
                                     number(time) + " is before the last entry's time " +
                                     number(m_entries.back().time));
        }
        std::error_code ec;
        if (!std::filesystem::is_regular_file(vtu_file, ec)) {
            throw IoError(m_path, "pdem::io::PvdSeries::add(" + detail::quoted(m_path) + "): data set " +
                                     detail::quoted(vtu_file) + " does not exist (write it before adding it)");
        }
        const std::vector<Entry> before = m_entries;
        if (!m_entries.empty() && time == m_entries.back().time) {
            m_entries.pop_back();
        }
        m_entries.push_back({time, relative_to_directory(vtu_file)});
        try {
            write();
        }
        catch (...) {
            m_entries = before;
            throw;
        }
    }

    /// The index file, `directory/basename.pvd`.
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return m_path; }
    /// The directory the file names are relative to.
    [[nodiscard]] const std::filesystem::path& directory() const noexcept { return m_directory; }
    /// The entries, in time order.
    [[nodiscard]] const std::vector<Entry>& entries() const noexcept { return m_entries; }

private:
    struct Resumed {};

    PvdSeries(Resumed, const std::filesystem::path& directory, const std::string& basename)
        : m_directory(directory), m_path(m_directory / pvd_name(basename))
    {
    }

    static std::string pvd_name(std::string basename)
    {
        if (basename.empty()) {
            throw InvalidArgument("pdem::io::PvdSeries name", "''", "must not be empty");
        }
        if (!std::string_view(basename).ends_with(".pvd")) {
            basename += ".pvd";
        }
        return basename;
    }

    static std::string number(double value)
    {
        std::string text;
        detail::append_number(text, value);
        return text;
    }

    std::string relative_to_directory(const std::filesystem::path& file) const
    {
        const auto target = std::filesystem::absolute(file).lexically_normal();
        const auto base = std::filesystem::absolute(m_directory).lexically_normal();
        const auto relative = target.lexically_relative(base);
        return (relative.empty() ? target : relative).generic_string();
    }

    void write() const
    {
        std::string xml;
        xml += "<?xml version=\"1.0\"?>\n";
        xml += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
        xml += "  <Collection>\n";
        for (const Entry& e : m_entries) {
            xml += "    <DataSet timestep=\"";
            detail::append_number(xml, e.time);  // shortest round-trip, so resume reads the same double
            xml += "\" group=\"\" part=\"0\" file=\"";
            detail::append_xml_escaped(xml, e.file);
            xml += "\"/>\n";
        }
        xml += "  </Collection>\n";
        xml += "</VTKFile>\n";
        detail::write_atomically("pdem::io::PvdSeries", m_path,
                                 [&](std::ofstream& out) { out.write(xml.data(), static_cast<std::streamsize>(xml.size())); });
    }

    /// Reads the DataSet elements of a collection in the layout `write`
    /// produces (attribute order is not assumed).
    void parse(const std::string& xml, double up_to_time)
    {
        auto malformed = [&](const std::string& why) {
            return IoError(m_path, "pdem::io::PvdSeries::resume: " + detail::quoted(m_path) +
                                      " is not a pdem .pvd collection: " + why);
        };
        if (xml.find("<VTKFile") == std::string::npos || xml.find("type=\"Collection\"") == std::string::npos ||
            xml.find("</Collection>") == std::string::npos) {
            throw malformed("no <VTKFile type=\"Collection\"> ... </Collection>");
        }
        auto attribute = [&](std::string_view tag, std::string_view name) {
            const std::string key = " " + std::string(name) + "=\"";
            const auto begin = tag.find(key);
            if (begin == std::string_view::npos) {
                throw malformed("a DataSet has no " + std::string(name) + " attribute");
            }
            const auto value = begin + key.size();
            const auto end = tag.find('"', value);
            if (end == std::string_view::npos) {
                throw malformed("unterminated " + std::string(name) + " attribute");
            }
            return tag.substr(value, end - value);
        };
        for (auto at = xml.find("<DataSet"); at != std::string::npos; at = xml.find("<DataSet", at + 1)) {
            const auto end = xml.find("/>", at);
            if (end == std::string::npos) {
                throw malformed("unterminated DataSet element");
            }
            const std::string_view tag(xml.data() + at, end - at);
            Entry entry{};
            if (!detail::parse_double(attribute(tag, "timestep"), entry.time)) {
                throw malformed("timestep \"" + std::string(attribute(tag, "timestep")) + "\" is not a number");
            }
            if (!detail::xml_unescape(attribute(tag, "file"), entry.file)) {
                throw malformed("bad character entity in file \"" + std::string(attribute(tag, "file")) + "\"");
            }
            if (!(entry.time <= up_to_time)) {
                continue;
            }
            if (!m_entries.empty() && !(entry.time > m_entries.back().time)) {
                throw malformed("times are not increasing at timestep " + number(entry.time));
            }
            m_entries.push_back(std::move(entry));
        }
    }

    std::filesystem::path m_directory;
    std::filesystem::path m_path;
    std::vector<Entry> m_entries;
};

}  // namespace pdem::io
