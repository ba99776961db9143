// Tests of pdem::io::plot_png and write_field_png. The independent
// expectation is the PNG file signature (ISO/IEC 15948: 89 50 4E 47 0D 0A 1A
// 0A) and IHDR size of what gnuplot wrote; without gnuplot the functions
// must return false rather than throw, and the image tests are skipped.

#include <pdem/io/csv.hpp>
#include <pdem/io/plot.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& name)
    {
        std::random_device rd;
        path = fs::temp_directory_path() / ("pdem_plot_test_" + name + "_" + std::to_string(rd()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir()
    {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
};

std::string slurp(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool have_gnuplot()
{
    return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

/// Width and height from the IHDR chunk of a PNG, or {0, 0} when `bytes`
/// does not start with the PNG signature.
std::pair<std::uint32_t, std::uint32_t> png_size(const std::string& bytes)
{
    static const std::string signature = "\x89PNG\r\n\x1a\n";
    if (bytes.size() < 24 || bytes.compare(0, 8, signature) != 0 || bytes.compare(12, 4, "IHDR") != 0) {
        return {0, 0};
    }
    auto be32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (std::size_t i = 0; i < 4; ++i) {
            v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
        }
        return v;
    };
    return {be32(16), be32(20)};
}

/// A softening load-displacement curve and its CSV file.
fs::path write_force_csv(const fs::path& dir)
{
    const fs::path csv = dir / "force.csv";
    pdem::io::CsvSeries series(csv, {"time", "deflection", "force", "reference force"});
    for (int k = 0; k <= 100; ++k) {
        const double u = 1e-5 * k;
        const double f = 1.4e4 * (u / 5e-4) * std::exp(1.0 - u / 5e-4);
        series.row(1e-6 * k, u, f, 0.9 * f);
    }
    return csv;
}

}  // namespace

TEST_CASE("plot_png: an xy curve with a band gives a PNG of the requested size, and keeps its script")
{
    if (!have_gnuplot()) {
        MESSAGE("gnuplot not found: plot_png image test skipped");
        return;
    }
    const TempDir dir("curve");
    const fs::path csv = write_force_csv(dir.path);
    pdem::io::PlotOptions options;
    options.title = "Three-point bending: force vs deflection (it's a test)";
    options.x_label = "deflection [mm]";
    options.x_scale = 1e3;
    options.y_label = "force [kN]";
    options.y_scale = 1e-3;
    options.band = pdem::io::HorizontalBand{12.0, 15.0, "experiments (paper)"};
    options.width_px = 640;
    options.height_px = 480;
    const fs::path png = dir.path / "force.png";
    REQUIRE(pdem::io::plot_png(csv, "deflection", "force", png, options));
    const std::string bytes = slurp(png);
    CHECK(png_size(bytes) == std::pair<std::uint32_t, std::uint32_t>{640, 480});
    const std::string script = slurp(dir.path / "force.gp");
    CHECK(script.find("'force.csv'") != std::string::npos);  // relative, so the directory can move
    CHECK(script.find("experiments (paper)") != std::string::npos);
    CHECK(script.find(dir.path.string()) == std::string::npos);

    // The kept script reruns by itself, as a user restyling it would.
    fs::remove(png);
    const std::string rerun = "cd '" + dir.path.string() + "' && gnuplot force.gp";
    CHECK(std::system(rerun.c_str()) == 0);
    CHECK(png_size(slurp(png)).first == 640);
}

TEST_CASE("plot_png: several curves, quoted column names, a second CSV file")
{
    if (!have_gnuplot()) {
        MESSAGE("gnuplot not found: plot_png image test skipped");
        return;
    }
    const TempDir dir("curves");
    const fs::path csv = write_force_csv(dir.path);
    fs::create_directories(dir.path / "ref");
    {
        pdem::io::CsvSeries ref(dir.path / "ref" / "paper.csv", {"u, mm", "F"});
        ref.row(0.0, 0.0);
        ref.row(0.5, 14.0);
        ref.row(1.0, 10.0);
    }
    std::vector<pdem::io::CsvCurve> curves = {
        {"deflection", "force", "pdem"},
        {"deflection", "reference force", "", "linespoints"},
    };
    fs::create_directories(dir.path / "plots");
    const fs::path png = dir.path / "plots" / "both.png";
    REQUIRE(pdem::io::plot_png(csv, curves, png));
    CHECK(png_size(slurp(png)).first == 900);
    CHECK(slurp(dir.path / "plots" / "both.gp").find("'../force.csv'") != std::string::npos);

    pdem::io::CsvCurve paper{"u, mm", "F", "paper", "points", dir.path / "ref" / "paper.csv"};
    pdem::io::PlotOptions options;
    options.band = pdem::io::HorizontalBand{12e3, 15e3, "experiments (paper)"};
    CHECK(pdem::io::plot_png(csv, {curves[0], paper}, dir.path / "mixed.png", options));
    CHECK(png_size(slurp(dir.path / "mixed.png")).first == 900);
}

TEST_CASE("plot_png and write_field_png return false, not throw, when gnuplot is missing or input is wrong")
{
    const TempDir dir("failures");
    const fs::path csv = write_force_csv(dir.path);
    pdem::io::PlotOptions options;
    options.gnuplot = (dir.path / "no_gnuplot_here").string();
    CHECK_FALSE(pdem::io::plot_png(csv, "deflection", "force", dir.path / "a.png", options));
    CHECK_FALSE(fs::exists(dir.path / "a.png"));

    CHECK_FALSE(pdem::io::plot_png(csv, "deflection", "no such column", dir.path / "b.png"));
    CHECK_FALSE(pdem::io::plot_png(dir.path / "missing.csv", "x", "y", dir.path / "c.png"));
    CHECK_FALSE(pdem::io::plot_png(csv, std::vector<pdem::io::CsvCurve>{}, dir.path / "d.png"));

    std::vector<double> a = {0, 1}, b = {0, 1}, v = {0};
    pdem::io::FieldPlotOptions field;
    CHECK_FALSE(pdem::io::write_field_png(dir.path / "e.png", a, b, v, field));  // sizes differ
    std::vector<double> none;
    CHECK_FALSE(pdem::io::write_field_png(dir.path / "f.png", none, none, none, field));
    field.gnuplot = (dir.path / "no_gnuplot_here").string();
    std::vector<double> v2 = {0, 1};
    CHECK_FALSE(pdem::io::write_field_png(dir.path / "g.png", a, b, v2, field));
    // A section that misses every point.
    CHECK_FALSE(pdem::io::write_field_png(dir.path / "h.png", a, b, v2, v2,
                                          pdem::io::PlaneSection{pdem::io::Axis::z, 5.0, 0.1}));
}

TEST_CASE("write_field_png: a damage map on a plane section gives a PNG and keeps script and data")
{
    if (!have_gnuplot()) {
        MESSAGE("gnuplot not found: write_field_png image test skipped");
        return;
    }
    const TempDir dir("field");
    // A 3-D lattice 0.1 m x 0.05 m x 3 layers, spacing 1 mm, with a damaged band.
    const double dx = 1e-3;
    std::vector<float> x, y, z, damage;
    for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 50; ++j) {
            for (int i = 0; i < 100; ++i) {
                x.push_back(static_cast<float>(i * dx));
                y.push_back(static_cast<float>(j * dx));
                z.push_back(static_cast<float>(k * dx));
                const double from_crack = std::abs(i * dx - 0.05) / 5e-3;
                damage.push_back(j < 35 ? static_cast<float>(std::exp(-from_crack * from_crack)) : 0.f);
            }
        }
    }
    pdem::io::FieldPlotOptions options;
    options.title = "damage, mid-plane";
    options.value_label = "damage [-]";
    const fs::path png = dir.path / "damage.png";
    REQUIRE(pdem::io::write_field_png(png, x, y, z, damage, pdem::io::PlaneSection{pdem::io::Axis::z, dx, 0.5 * dx},
                                      options));
    CHECK(png_size(slurp(png)) == std::pair<std::uint32_t, std::uint32_t>{900, 700});
    CHECK(fs::file_size(dir.path / "damage.bin") == 100 * 50 * 3 * sizeof(float));  // one layer only
    const std::string script = slurp(dir.path / "damage.gp");
    CHECK(script.find("set cbrange [0:1]") != std::string::npos);
    CHECK(script.find("'damage.bin'") != std::string::npos);
    CHECK(script.find("set xlabel 'x [m]'") != std::string::npos);
    // 100 cells across ~700 px are big enough to draw as squares of the lattice spacing.
    CHECK(script.find("with boxxyerror") != std::string::npos);
    CHECK(script.find("square of side 0.00099999") != std::string::npos);

    options.point_size = 0.8;  // asked for gnuplot points
    REQUIRE(pdem::io::write_field_png(png, x, y, z, damage, pdem::io::PlaneSection{pdem::io::Axis::z, dx, 0.5 * dx},
                                      options));
    CHECK(slurp(dir.path / "damage.gp").find("with points pt 5 ps 0.8 palette") != std::string::npos);

    // The 2-D overload, on the (y, z) axes of a normal-x section.
    CHECK(pdem::io::write_field_png(dir.path / "side.png", x, y, z, damage,
                                    pdem::io::PlaneSection{pdem::io::Axis::x, 0.05, 0.5 * dx}));
    CHECK(slurp(dir.path / "side.gp").find("set xlabel 'y [m]'") != std::string::npos);
    CHECK(fs::file_size(dir.path / "side.bin") == 50 * 3 * 3 * sizeof(float));
    std::vector<double> a = {0, 1, 0, 1}, b = {0, 0, 1, 1}, v = {0, 0.25, 0.75, 1};
    CHECK(pdem::io::write_field_png(dir.path / "flat.png", a, b, v));
    CHECK(png_size(slurp(dir.path / "flat.png")).first == 900);

    // A fixed frame (a series whose specimen breaks up and leaves): the axes
    // keep the requested ranges, not the points' box, and the squares keep
    // the points' own spacing.
    pdem::io::FieldPlotOptions framed;
    framed.a_min = -0.5, framed.a_max = 2.0, framed.b_min = -1.0, framed.b_max = 3.0;
    CHECK(pdem::io::write_field_png(dir.path / "framed.png", a, b, v, framed));
    const std::string fs_ = slurp(dir.path / "framed.gp");
    CHECK(fs_.find("set xrange [-0.5:2]") != std::string::npos);
    CHECK(fs_.find("set yrange [-1:3]") != std::string::npos);
    CHECK(fs_.find("set autoscale fix") == std::string::npos);
    CHECK(fs_.find("square of side 1 m") != std::string::npos);
}
