#pragma once
/// @file
/// Quick-look PNG plots through gnuplot: xy curves from a CSV file by column
/// name (with an optional horizontal band, e.g. the range of published
/// experiments), and a scalar field on a plane section (e.g. damage 0..1).
///
/// Each call writes a gnuplot script next to the PNG (`force.png` gets
/// `force.gp`; a field plot also gets its data as `damage.bin`) and runs
/// `gnuplot` on it, so the plot can be restyled by editing the script and
/// running `gnuplot force.gp` in that directory. The script picks the
/// `pngcairo` terminal when gnuplot has it and falls back to `png` (libgd).
///
/// A plot is never a reason for a run to fail: every function here returns
/// false and prints the reason on stderr (no exception) when gnuplot is
/// missing, a column is not found, or gnuplot fails. Running gnuplot uses
/// `std::system` with a POSIX shell.
///
/// @code
/// pdem::io::PlotOptions options;
/// options.title = "Three-point bending";
/// options.x_label = "deflection [mm]";
/// options.x_scale = 1e3;                               // m -> mm
/// options.y_label = "force [kN]";
/// options.y_scale = 1e-3;                              // N -> kN
/// options.band = pdem::io::HorizontalBand{12.0, 15.0, "experiments (paper)"};
/// pdem::io::plot_png("out/force.csv", "deflection", "force", "out/force.png", options);
///
/// pdem::io::FieldPlotOptions field;
/// field.value_label = "damage [-]";                    // colour range 0..1 by default
/// pdem::io::write_field_png("out/damage.png", x, y, z, damage,
///                           pdem::io::PlaneSection{pdem::io::Axis::z, 0.0, 0.6 * dx}, field);
/// @endcode

#include <pdem/errors.hpp>

#include <pdem/io/detail.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <ranges>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace pdem::io {

/// One curve of an xy plot: two columns of a CSV file, by header name.
struct CsvCurve {
    std::string x_column;           ///< header name of the abscissa column
    std::string y_column;           ///< header name of the ordinate column
    std::string label = {};         ///< legend text; empty: the y column's name
    std::string style = "lines";    ///< gnuplot `with` style: lines, linespoints, points...
    std::filesystem::path file = {};  ///< CSV file of this curve; empty: the plot's CSV file
};

/// A horizontal band across the plot, from `y_low` to `y_high` in plotted
/// units (after `PlotOptions::y_scale`), drawn behind the curves and listed
/// in the legend, e.g. the scatter of published experiments.
struct HorizontalBand {
    double y_low;       ///< lower edge, plotted y units
    double y_high;      ///< upper edge, plotted y units
    std::string label;  ///< legend text, e.g. "experiments (paper)"
};

/// Appearance of an xy plot.
struct PlotOptions {
    std::string title = {};                 ///< plot title; empty: none
    std::string x_label = {};               ///< empty: the first curve's x column name
    std::string y_label = {};               ///< empty: the first curve's y column name
    double x_scale = 1.0;                   ///< plotted x = column value * x_scale (e.g. 1e3 for m -> mm)
    double y_scale = 1.0;                   ///< plotted y = column value * y_scale (e.g. 1e-3 for N -> kN)
    std::optional<HorizontalBand> band = {};  ///< optional band behind the curves
    int width_px = 900;                     ///< PNG width [px]
    int height_px = 600;                    ///< PNG height [px]
    std::string gnuplot = "gnuplot";        ///< gnuplot executable (name on PATH or path)
};

/// A coordinate axis.
enum class Axis { x, y, z };

/// The slab |coordinate along `normal` - `position`| <= `half_thickness` [m];
/// points in it are plotted on the two other axes: (y, z) for a normal x,
/// (x, z) for a normal y, (x, y) for a normal z.
struct PlaneSection {
    Axis normal = Axis::z;                                              ///< plane normal
    double position = 0.0;                                              ///< plane position along the normal [m]
    double half_thickness = std::numeric_limits<double>::infinity();  ///< slab half thickness [m]
};

/// Appearance of a field plot.
struct FieldPlotOptions {
    std::string title = {};        ///< plot title; empty: none
    std::string a_label = {};      ///< horizontal axis label; empty: from the section ("x [m]"...)
    std::string b_label = {};      ///< vertical axis label; empty: from the section
    std::string value_label = {};  ///< colour bar label, e.g. "damage [-]"
    double value_min = 0.0;        ///< colour range start, fixed so frames compare (damage 0..1)
    double value_max = 1.0;        ///< colour range end
    /// Side of the square drawn for each point [m]; 0: estimated from the
    /// bounding box and the point count (exact for a full lattice section).
    double cell_size = 0.0;
    /// 0 (default): draw each point as a filled square of `cell_size` in data
    /// units (`with boxxyerror`), so a lattice section tiles without gaps, or,
    /// when a square would span less than 2 pixels, as 1-pixel gnuplot points
    /// (much faster for 10^5 points); > 0: always gnuplot points (pt 5) of
    /// this point size.
    double point_size = 0.0;
    /// gnuplot palette; the default runs blue (intact) - grey - red (broken).
    std::string palette = "defined (0 '#3b4cc0', 0.5 '#dddddd', 1 '#b40426')";
    /// Fixed axis ranges [m] (`set xrange`/`set yrange`), so that the frames of
    /// a series compare; NaN (default): fitted to the points.
    double a_min = std::numeric_limits<double>::quiet_NaN(), a_max = std::numeric_limits<double>::quiet_NaN();
    double b_min = std::numeric_limits<double>::quiet_NaN(), b_max = std::numeric_limits<double>::quiet_NaN();
    bool equal_axes = true;        ///< same scale on both axes (`set size ratio -1`)
    int width_px = 900;            ///< PNG width [px]
    int height_px = 700;           ///< PNG height [px]
    std::string gnuplot = "gnuplot";  ///< gnuplot executable (name on PATH or path)
};

namespace detail {

/// `text` as a gnuplot single-quoted string ('' stands for ').
inline std::string gp_string(std::string_view text)
{
    std::string out = "'";
    for (const char c : text) {
        if (c == '\'') {
            out += "''";
        }
        else if (c == '\n' || c == '\r') {
            out += ' ';
        }
        else {
            out += c;
        }
    }
    out += '\'';
    return out;
}

/// `text` as a POSIX shell single-quoted word.
inline std::string shell_word(std::string_view text)
{
    std::string out = "'";
    for (const char c : text) {
        if (c == '\'') {
            out += "'\\''";
        }
        else {
            out += c;
        }
    }
    out += '\'';
    return out;
}

inline std::string gp_number(double value)
{
    std::string text;
    append_number(text, value);
    return text;
}

/// `file` relative to `directory` when possible (so the script and its data
/// can move together), else absolute; '/' separated.
inline std::string relative_name(const std::filesystem::path& file, const std::filesystem::path& directory)
{
    const auto target = std::filesystem::absolute(file).lexically_normal();
    const auto base = std::filesystem::absolute(directory).lexically_normal();
    const auto relative = target.lexically_relative(base);
    return (relative.empty() ? target : relative).generic_string();
}

/// The terminal selection and output lines shared by both plots.
inline std::string gp_preamble(std::string_view png_name, int width_px, int height_px)
{
    const std::string size = std::to_string(width_px) + "," + std::to_string(height_px);
    std::string gp;
    gp += "# Written by pdem::io; restyle and rerun with: gnuplot <this file> (in this directory)\n";
    gp += "if (strstrt(GPVAL_TERMINALS.' ', ' pngcairo ') > 0) {\n";
    gp += "    set terminal pngcairo size " + size + " noenhanced font 'sans,11'\n";
    gp += "} else {\n";
    gp += "    set terminal png size " + size + " noenhanced\n";
    gp += "}\n";
    gp += "set output " + gp_string(png_name) + "\n";
    return gp;
}

/// Writes `script` to `gp_file` and runs gnuplot on it from its directory.
/// Returns false (with the reason on stderr) unless gnuplot succeeded and
/// `png_file` is a non-empty file.
inline bool run_gnuplot(std::string_view who, const std::string& gnuplot, const std::filesystem::path& gp_file,
                        const std::string& script, const std::filesystem::path& png_file)
{
    if (std::system(nullptr) == 0) {
        std::fprintf(stderr, "%.*s: no shell to run gnuplot; %s not written\n", static_cast<int>(who.size()),
                     who.data(), png_file.string().c_str());
        return false;
    }
    const std::string probe = "command -v " + shell_word(gnuplot) + " >/dev/null 2>&1";
    if (std::system(probe.c_str()) != 0) {
        std::fprintf(stderr, "%.*s: gnuplot not found (\"%s\"); %s not written (install gnuplot-nox)\n",
                     static_cast<int>(who.size()), who.data(), gnuplot.c_str(), png_file.string().c_str());
        return false;
    }
    write_atomically(who, gp_file,
                     [&](std::ofstream& out) { out.write(script.data(), static_cast<std::streamsize>(script.size())); });
    std::error_code ec;
    std::filesystem::remove(png_file, ec);
    std::filesystem::path directory = std::filesystem::absolute(gp_file).parent_path();
    const std::string command = "cd " + shell_word(directory.string()) + " && " + shell_word(gnuplot) + " " +
                                shell_word(gp_file.filename().string()) + " </dev/null >/dev/null";
    const int status = std::system(command.c_str());
    if (status != 0) {
        std::fprintf(stderr, "%.*s: gnuplot failed on %s (status %d); %s not written\n", static_cast<int>(who.size()),
                     who.data(), gp_file.string().c_str(), status, png_file.string().c_str());
        return false;
    }
    if (!std::filesystem::is_regular_file(png_file, ec) || std::filesystem::file_size(png_file, ec) == 0) {
        std::fprintf(stderr, "%.*s: gnuplot ran %s but left no image at %s\n", static_cast<int>(who.size()),
                     who.data(), gp_file.string().c_str(), png_file.string().c_str());
        return false;
    }
    return true;
}

/// The names in the header line of a CSV file.
inline std::vector<std::string> csv_header(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        throw IoError(file, "cannot open " + quoted(file));
    }
    std::string line;
    std::getline(in, line);
    return split_csv_line(line);
}

/// 1-based gnuplot column of `name` in `header`.
inline std::size_t column_of(const std::vector<std::string>& header, const std::string& name,
                             const std::filesystem::path& file)
{
    for (std::size_t i = 0; i < header.size(); ++i) {
        if (header[i] == name) {
            return i + 1;
        }
    }
    std::string known;
    for (const auto& h : header) {
        known += (known.empty() ? "" : ", ") + h;
    }
    throw IoError(file, "column '" + name + "' not in " + quoted(file) + " (columns: " + known + ")");
}

/// A gnuplot `using` term for column `index` times `scale`.
inline std::string gp_column(std::size_t index, double scale)
{
    if (scale == 1.0) {
        return std::to_string(index);
    }
    return "($" + std::to_string(index) + "*" + gp_number(scale) + ")";
}

inline bool plot_failed(std::string_view who, const std::filesystem::path& png_file, const char* what)
{
    std::fprintf(stderr, "%.*s: %s; %s not written\n", static_cast<int>(who.size()), who.data(), what,
                 png_file.string().c_str());
    return false;
}

template <class T>
void append_bytes(std::string& out, const T& value)
{
    out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

/// Writes the (a, b, value) triples as float32 and plots them.
inline bool field_png(const std::filesystem::path& png_file, std::span<const float> triples, std::size_t count,
                      const FieldPlotOptions& options, const std::string& a_label, const std::string& b_label)
{
    constexpr std::string_view who = "pdem::io::write_field_png";
    std::filesystem::path data_file = png_file;
    data_file.replace_extension(".bin");
    std::filesystem::path gp_file = png_file;
    gp_file.replace_extension(".gp");
    const std::filesystem::path directory = std::filesystem::absolute(gp_file).parent_path();

    write_atomically(who, data_file, [&](std::ofstream& out) {
        out.write(reinterpret_cast<const char*>(triples.data()),
                  static_cast<std::streamsize>(triples.size() * sizeof(float)));
    });

    std::string gp = gp_preamble(png_file.filename().string(), options.width_px, options.height_px);
    gp += "# " + std::to_string(count) + " points, native-endian float32 triples (a, b, value) in " +
          data_file.filename().string() + "\n";
    if (!options.title.empty()) {
        gp += "set title " + gp_string(options.title) + "\n";
    }
    gp += "set xlabel " + gp_string(a_label) + "\n";
    gp += "set ylabel " + gp_string(b_label) + "\n";
    gp += "set cblabel " + gp_string(options.value_label) + "\n";
    gp += "set cbrange [" + gp_number(options.value_min) + ":" + gp_number(options.value_max) + "]\n";
    gp += "set palette " + options.palette + "\n";
    if (options.equal_axes) {
        gp += "set size ratio -1\n";
    }
    gp += "unset key\n";

    // Choose squares in data units when they are big enough to see.
    float a_min = std::numeric_limits<float>::infinity(), a_max = -a_min, b_min = a_min, b_max = -a_min;
    for (std::size_t i = 0; i + 2 < triples.size(); i += 3) {
        a_min = std::min(a_min, triples[i]);
        a_max = std::max(a_max, triples[i]);
        b_min = std::min(b_min, triples[i + 1]);
        b_max = std::max(b_max, triples[i + 1]);
    }
    const bool fixed_a = std::isfinite(options.a_min) && std::isfinite(options.a_max) && options.a_max > options.a_min;
    const bool fixed_b = std::isfinite(options.b_min) && std::isfinite(options.b_max) && options.b_max > options.b_min;
    if (fixed_a) gp += "set xrange [" + gp_number(options.a_min) + ":" + gp_number(options.a_max) + "]\n";
    if (fixed_b) gp += "set yrange [" + gp_number(options.b_min) + ":" + gp_number(options.b_max) + "]\n";
    // The point-count estimate of the cell below needs the points' own box.
    const double pa_range = static_cast<double>(a_max) - static_cast<double>(a_min);
    const double pb_range = static_cast<double>(b_max) - static_cast<double>(b_min);
    const double a_range = fixed_a ? options.a_max - options.a_min : pa_range;
    const double b_range = fixed_b ? options.b_max - options.b_min : pb_range;
    double cell = options.cell_size;
    if (!(cell > 0.0) && count > 1) {
        // Spacing c of a full lattice section: its cells tile the bounding box
        // grown by c/2 on each side, (a + c)(b + c) = count c^2.
        const double m = static_cast<double>(count) - 1.0;
        const double sum = pa_range + pb_range;
        cell = (sum + std::sqrt(sum * sum + 4.0 * m * pa_range * pb_range)) / (2.0 * m);
    }
    // Approximate plot area: the canvas less margins, tics and colour box.
    const double plot_w = std::max(100.0, options.width_px - 220.0);
    const double plot_h = std::max(100.0, options.height_px - 140.0);
    const double px_per_m = std::min(a_range > 0.0 ? plot_w / a_range : std::numeric_limits<double>::infinity(),
                                     b_range > 0.0 ? plot_h / b_range : std::numeric_limits<double>::infinity());
    const bool squares = options.point_size <= 0.0 && cell > 0.0 && std::isfinite(px_per_m) &&
                         cell * px_per_m >= 2.0;
    const std::string data = gp_string(relative_name(data_file, directory)) +
                             " binary format='%float32%float32%float32'";
    if (squares) {
        // Squares overlap by about a pixel so antialiased edges leave no seams.
        const std::string half = gp_number(0.5 * cell + 0.6 / px_per_m);
        if (!fixed_a || !fixed_b) gp += "set autoscale fix\n";
        gp += "# each point a square of side " + gp_number(cell) + " m; for a faster look use:\n";
        gp += "# plot " + data + " using 1:2:3 with points pt 5 ps 0.3 palette\n";
        gp += "plot " + data + " using 1:2:(" + half + "):(" + half +
              "):3 with boxxyerror fillstyle solid 1.0 noborder fillcolor palette\n";
    }
    else {
        const double ps = options.point_size > 0.0 ? options.point_size : 0.3;
        gp += "plot " + data + " using 1:2:3 with points pt 5 ps " + gp_number(ps) + " palette\n";
    }
    return run_gnuplot(who, options.gnuplot, gp_file, gp, png_file);
}

inline const char* axis_label(Axis axis)
{
    switch (axis) {
    case Axis::x: return "x [m]";
    case Axis::y: return "y [m]";
    case Axis::z: return "z [m]";
    }
    return "";
}

}  // namespace detail

/// Plots `curves` from CSV files to `png_file` via gnuplot; see the file
/// comment. Writes the script as `png_file` with extension `.gp`.
/// Returns true when the PNG was written; false, with the reason on stderr,
/// when gnuplot is missing or fails, a file or column is not found, or
/// `curves` is empty. Never throws.
inline bool plot_png(const std::filesystem::path& csv_file, const std::vector<CsvCurve>& curves,
                     const std::filesystem::path& png_file, const PlotOptions& options = {}) noexcept
{
    constexpr std::string_view who = "pdem::io::plot_png";
    try {
        if (curves.empty()) {
            return detail::plot_failed(who, png_file, "no curves given");
        }
        std::filesystem::path gp_file = png_file;
        gp_file.replace_extension(".gp");
        const std::filesystem::path directory = std::filesystem::absolute(gp_file).parent_path();

        struct Resolved {
            std::string file;
            std::size_t x;
            std::size_t y;
        };
        std::vector<Resolved> resolved;
        for (const CsvCurve& c : curves) {
            const std::filesystem::path& file = c.file.empty() ? csv_file : c.file;
            const auto header = detail::csv_header(file);
            resolved.push_back({detail::relative_name(file, directory), detail::column_of(header, c.x_column, file),
                                detail::column_of(header, c.y_column, file)});
        }

        std::string gp = detail::gp_preamble(png_file.filename().string(), options.width_px, options.height_px);
        gp += "set datafile separator ','\n";
        if (!options.title.empty()) {
            gp += "set title " + detail::gp_string(options.title) + "\n";
        }
        gp += "set xlabel " + detail::gp_string(options.x_label.empty() ? curves[0].x_column : options.x_label) + "\n";
        gp += "set ylabel " + detail::gp_string(options.y_label.empty() ? curves[0].y_column : options.y_label) + "\n";
        gp += "set grid\n";
        gp += "set key outside top center horizontal\n";
        std::vector<std::string> elements;
        if (options.band) {
            // The band spans the data's x range: sample the '+' pseudo-file
            // over the smallest and largest abscissa of all curves.
            for (std::size_t i = 0; i < resolved.size(); ++i) {
                gp += "stats " + detail::gp_string(resolved[i].file) + " skip 1 using " +
                      detail::gp_column(resolved[i].x, options.x_scale) + " nooutput name 'C" + std::to_string(i) +
                      "'\n";
            }
            gp += "band_x0 = C0_min; band_x1 = C0_max\n";
            for (std::size_t i = 1; i < resolved.size(); ++i) {
                const std::string c = "C" + std::to_string(i);
                gp += "band_x0 = " + c + "_min < band_x0 ? " + c + "_min : band_x0; band_x1 = " + c +
                      "_max > band_x1 ? " + c + "_max : band_x1\n";
            }
            gp += "set samples 2\n";
            elements.push_back("sample [band_x0:band_x1] '+' using 1:(" + detail::gp_number(options.band->y_low) +
                               "):(" + detail::gp_number(options.band->y_high) +
                               ") with filledcurves fillcolor rgb '#c6dbef' fillstyle solid 1.0 noborder title " +
                               detail::gp_string(options.band->label));
        }
        for (std::size_t i = 0; i < curves.size(); ++i) {
            const std::string& label = curves[i].label.empty() ? curves[i].y_column : curves[i].label;
            elements.push_back(detail::gp_string(resolved[i].file) + " skip 1 using " +
                               detail::gp_column(resolved[i].x, options.x_scale) + ":" +
                               detail::gp_column(resolved[i].y, options.y_scale) + " with " + curves[i].style +
                               " lw 2 title " + detail::gp_string(label));
        }
        gp += "plot ";
        for (std::size_t i = 0; i < elements.size(); ++i) {
            gp += (i == 0 ? "" : ", \\\n     ") + elements[i];
        }
        gp += "\n";
        return detail::run_gnuplot(who, options.gnuplot, gp_file, gp, png_file);
    }
    catch (const std::exception& e) {
        return detail::plot_failed(who, png_file, e.what());
    }
    catch (...) {
        return detail::plot_failed(who, png_file, "unknown error");
    }
}

/// `plot_png` of one curve: column `y_column` against `x_column` of `csv_file`.
inline bool plot_png(const std::filesystem::path& csv_file, const std::string& x_column, const std::string& y_column,
                     const std::filesystem::path& png_file, const PlotOptions& options = {}) noexcept
{
    try {
        return plot_png(csv_file, std::vector<CsvCurve>{CsvCurve{x_column, y_column}}, png_file, options);
    }
    catch (...) {
        return detail::plot_failed("pdem::io::plot_png", png_file, "out of memory");
    }
}

/// Renders a scalar field given on 2-D coordinates (a, b) [m] as filled
/// squares coloured by `value` over the fixed range
/// [`value_min`, `value_max`] to `png_file` via gnuplot. Writes the data as
/// `png_file` with extension `.bin` (float32 triples) and the script as
/// `.gp`. Returns false, with the reason on stderr, when the sizes differ,
/// there are no points, or gnuplot is missing or fails. Never throws.
template <RealView A, RealView B, RealView V>
bool write_field_png(const std::filesystem::path& png_file, A&& a, B&& b, V&& value,
                     const FieldPlotOptions& options = {}) noexcept
{
    constexpr std::string_view who = "pdem::io::write_field_png";
    try {
        const std::size_t n = std::ranges::size(a);
        if (std::ranges::size(b) != n || std::ranges::size(value) != n) {
            const std::string what = "sizes differ: a has " + std::to_string(n) + ", b " +
                                     std::to_string(std::ranges::size(b)) + ", value " +
                                     std::to_string(std::ranges::size(value));
            return detail::plot_failed(who, png_file, what.c_str());
        }
        if (n == 0) {
            return detail::plot_failed(who, png_file, "no points");
        }
        std::vector<float> triples;
        triples.reserve(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            triples.push_back(static_cast<float>(std::ranges::data(a)[i]));
            triples.push_back(static_cast<float>(std::ranges::data(b)[i]));
            triples.push_back(static_cast<float>(std::ranges::data(value)[i]));
        }
        return detail::field_png(png_file, triples, n, options, options.a_label.empty() ? "x [m]" : options.a_label,
                                 options.b_label.empty() ? "y [m]" : options.b_label);
    }
    catch (const std::exception& e) {
        return detail::plot_failed(who, png_file, e.what());
    }
    catch (...) {
        return detail::plot_failed(who, png_file, "unknown error");
    }
}

/// Renders `value` at the points (x, y, z) [m] that lie in the slab
/// `section`, on the two in-plane axes (see `PlaneSection`); otherwise as
/// the 2-D overload. Returns false, with the reason on stderr, when the
/// sizes differ, no point lies in the slab, or gnuplot is missing or fails.
/// Never throws.
template <RealView X, RealView Y, RealView Z, RealView V>
bool write_field_png(const std::filesystem::path& png_file, X&& x, Y&& y, Z&& z, V&& value, PlaneSection section,
                     const FieldPlotOptions& options = {}) noexcept
{
    constexpr std::string_view who = "pdem::io::write_field_png";
    try {
        const std::size_t n = std::ranges::size(x);
        if (std::ranges::size(y) != n || std::ranges::size(z) != n || std::ranges::size(value) != n) {
            const std::string what = "sizes differ: x has " + std::to_string(n) + ", y " +
                                     std::to_string(std::ranges::size(y)) + ", z " +
                                     std::to_string(std::ranges::size(z)) + ", value " +
                                     std::to_string(std::ranges::size(value));
            return detail::plot_failed(who, png_file, what.c_str());
        }
        const auto* px = std::ranges::data(x);
        const auto* py = std::ranges::data(y);
        const auto* pz = std::ranges::data(z);
        const auto* pv = std::ranges::data(value);
        Axis a_axis = Axis::x;
        Axis b_axis = Axis::y;
        if (section.normal == Axis::x) {
            a_axis = Axis::y;
            b_axis = Axis::z;
        }
        else if (section.normal == Axis::y) {
            a_axis = Axis::x;
            b_axis = Axis::z;
        }
        auto coordinate = [&](Axis axis, std::size_t i) -> double {
            switch (axis) {
            case Axis::x: return static_cast<double>(px[i]);
            case Axis::y: return static_cast<double>(py[i]);
            case Axis::z: return static_cast<double>(pz[i]);
            }
            return 0.0;
        };
        std::vector<float> triples;
        std::size_t count = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!(std::abs(coordinate(section.normal, i) - section.position) <= section.half_thickness)) {
                continue;
            }
            triples.push_back(static_cast<float>(coordinate(a_axis, i)));
            triples.push_back(static_cast<float>(coordinate(b_axis, i)));
            triples.push_back(static_cast<float>(pv[i]));
            ++count;
        }
        if (count == 0) {
            const std::string what = "no point lies within " + detail::gp_number(section.half_thickness) +
                                     " of the plane " + std::string(1, "xyz"[static_cast<int>(section.normal)]) +
                                     " = " + detail::gp_number(section.position);
            return detail::plot_failed(who, png_file, what.c_str());
        }
        return detail::field_png(png_file, triples, count, options,
                                 options.a_label.empty() ? detail::axis_label(a_axis) : options.a_label,
                                 options.b_label.empty() ? detail::axis_label(b_axis) : options.b_label);
    }
    catch (const std::exception& e) {
        return detail::plot_failed(who, png_file, e.what());
    }
    catch (...) {
        return detail::plot_failed(who, png_file, "unknown error");
    }
}

}  // namespace pdem::io
