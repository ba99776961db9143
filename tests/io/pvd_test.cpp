// Tests of pdem::io::PvdSeries: the index on disk is a valid collection
// after every add (checked by an XML parser independent of the writer when
// python3 exists, and by the class's own reader), names stay relative, and
// resume keeps exactly the entries up to the checkpoint time.

#include <pdem/io/pvd.hpp>
#include <pdem/io/vtu.hpp>

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& name)
    {
        std::random_device rd;
        path = fs::temp_directory_path() / ("pdem_pvd_test_" + name + "_" + std::to_string(rd()));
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

void touch(const fs::path& path)
{
    std::ofstream(path) << "placeholder";
}

bool have_python3()
{
    static const bool found = std::system("python3 -c \"import xml.etree.ElementTree\" >/dev/null 2>&1") == 0;
    return found;
}

/// Parses each .pvd with python's ElementTree (one interpreter for all) and
/// checks it lists the given number of DataSets, with relative names of
/// files that exist next to it.
bool python_accepts(const std::vector<std::pair<fs::path, std::size_t>>& expected)
{
    std::string command =
        "python3 -c \"import sys, os, xml.etree.ElementTree as E\n"
        "for f, n in zip(sys.argv[1::2], sys.argv[2::2]):\n"
        "    r = E.parse(f).getroot()\n"
        "    assert r.tag == 'VTKFile' and r.get('type') == 'Collection', f\n"
        "    d = r.findall('./Collection/DataSet')\n"
        "    assert len(d) == int(n), (f, len(d))\n"
        "    assert all(not os.path.isabs(x.get('file')) for x in d), f\n"
        "    assert all(os.path.isfile(os.path.join(os.path.dirname(f), x.get('file'))) for x in d), f\n"
        "\"";
    for (const auto& [file, count] : expected) {
        command += " '" + file.string() + "' " + std::to_string(count);
    }
    return std::system(command.c_str()) == 0;
}

bool python_accepts(const fs::path& pvd, std::size_t count)
{
    return python_accepts({{pvd, count}});
}

}  // namespace

TEST_CASE("PvdSeries: the index is a valid collection after construction and after every add")
{
    const TempDir dir("valid");
    const fs::path out = dir.path / "out";
    const bool python = have_python3();
    if (!python) {
        MESSAGE("python3 not found: independent XML check skipped, own reader only");
    }
    pdem::io::PvdSeries series(out, "run");  // creates out/
    CHECK(series.path() == out / "run.pvd");
    REQUIRE(fs::exists(series.path()));
    // Keep a copy of the index as it was after each step, checked by python at the end.
    std::vector<std::pair<fs::path, std::size_t>> snapshots;
    auto keep = [&](std::size_t count) {
        const fs::path copy = out / ("snapshot_" + std::to_string(count) + ".pvd");
        fs::copy_file(series.path(), copy);
        snapshots.emplace_back(copy, count);
    };
    keep(0);
    for (int k = 0; k < 5; ++k) {
        const fs::path file = out / ("run_" + std::to_string(k) + ".vtu");
        touch(file);
        series.add(0.1 * k, file);
        CHECK_FALSE(fs::exists(out / "run.pvd.tmp"));
        keep(static_cast<std::size_t>(k + 1));
        const auto reread = pdem::io::PvdSeries::resume(out, "run", 1e300);
        CHECK(reread.entries().size() == static_cast<std::size_t>(k + 1));
    }
    if (python) {
        CHECK(python_accepts(snapshots));
    }
    CHECK(series.entries().back().file == "run_4.vtu");
    const std::string text = slurp(series.path());
    CHECK(text.find("file=\"run_0.vtu\"") != std::string::npos);
    CHECK(text.find(dir.path.string()) == std::string::npos);  // no absolute paths
}

TEST_CASE("PvdSeries: file names are relative to the .pvd's directory, from relative or absolute input")
{
    const TempDir dir("relative");
    fs::create_directories(dir.path / "series" / "frames");
    touch(dir.path / "series" / "frames" / "a.vtu");
    touch(dir.path / "series" / "b.vtu");
    touch(dir.path / "elsewhere.vtu");
    pdem::io::PvdSeries series(dir.path / "series", "s.pvd");  // ".pvd" not doubled
    CHECK(series.path().filename() == "s.pvd");
    series.add(0.0, dir.path / "series" / "frames" / "a.vtu");
    series.add(1.0, dir.path / "series" / "." / "b.vtu");
    series.add(2.0, dir.path / "elsewhere.vtu");
    const auto cwd = fs::current_path();
    fs::current_path(dir.path);
    series.add(3.0, fs::path("series") / "frames" / "a.vtu");  // relative to the working directory
    fs::current_path(cwd);
    REQUIRE(series.entries().size() == 4);
    CHECK(series.entries()[0].file == "frames/a.vtu");
    CHECK(series.entries()[1].file == "b.vtu");
    CHECK(series.entries()[2].file == "../elsewhere.vtu");
    CHECK(series.entries()[3].file == "frames/a.vtu");
}

TEST_CASE("PvdSeries::resume keeps entries with time <= the checkpoint and drops later ones")
{
    const TempDir dir("resume");
    // Times that are not exact in binary must survive the text round trip bit for bit.
    const std::vector<double> times = {0.0, 0.1, 0.1 + 0.2, 1.0 / 3.0, 0.5, 0.7};
    {
        pdem::io::PvdSeries series(dir.path, "run");
        for (std::size_t k = 0; k < times.size(); ++k) {
            const fs::path file = dir.path / ("f" + std::to_string(k) + ".vtu");
            touch(file);
            series.add(times[k], file);
        }
    }
    auto resumed = pdem::io::PvdSeries::resume(dir.path, "run", 1.0 / 3.0);
    REQUIRE(resumed.entries().size() == 4);
    for (std::size_t k = 0; k < 4; ++k) {
        CHECK(resumed.entries()[k].time == times[k]);
        CHECK(resumed.entries()[k].file == "f" + std::to_string(k) + ".vtu");
    }
    // The index on disk was rewritten at once, before any new add.
    CHECK(pdem::io::PvdSeries::resume(dir.path, "run", 1e300).entries().size() == 4);
    if (have_python3()) {
        CHECK(python_accepts(resumed.path(), 4));
    }
    // The resumed run continues the series.
    touch(dir.path / "g.vtu");
    resumed.add(0.4, dir.path / "g.vtu");
    const auto again = pdem::io::PvdSeries::resume(dir.path, "run", 1e300);
    REQUIRE(again.entries().size() == 5);
    CHECK(again.entries().back().time == 0.4);
    CHECK(again.entries().back().file == "g.vtu");

    SUBCASE("before the first entry, nothing is kept")
    {
        CHECK(pdem::io::PvdSeries::resume(dir.path, "run", -1.0).entries().empty());
    }
}

TEST_CASE("PvdSeries: file names with XML special characters survive resume")
{
    const TempDir dir("escape");
    const std::string name = "a&b <c> \"d\" 'e'.vtu";
    touch(dir.path / name);
    {
        pdem::io::PvdSeries series(dir.path, "run");
        series.add(1.0, dir.path / name);
    }
    const auto resumed = pdem::io::PvdSeries::resume(dir.path, "run", 2.0);
    REQUIRE(resumed.entries().size() == 1);
    CHECK(resumed.entries()[0].file == name);
    if (have_python3()) {
        CHECK(python_accepts(resumed.path(), 1));
    }
}

TEST_CASE("PvdSeries: a data set at the last entry's time replaces that entry")
{
    const TempDir dir("same_time");
    pdem::io::PvdSeries series(dir.path, "run");
    touch(dir.path / "a.vtu");
    touch(dir.path / "final.vtu");
    series.add(1.0, dir.path / "a.vtu");
    series.add(2.0, dir.path / "a.vtu");
    series.add(2.0, dir.path / "final.vtu");
    REQUIRE(series.entries().size() == 2);
    CHECK(series.entries()[1].file == "final.vtu");
    const auto reread = pdem::io::PvdSeries::resume(dir.path, "run", 1e300);
    REQUIRE(reread.entries().size() == 2);
    CHECK(reread.entries()[1].file == "final.vtu");
}

TEST_CASE("PvdSeries: errors name the file and leave the index valid")
{
    const TempDir dir("errors");
    pdem::io::PvdSeries series(dir.path, "run");
    touch(dir.path / "a.vtu");
    series.add(1.0, dir.path / "a.vtu");

    CHECK_THROWS_WITH_AS(series.add(2.0, dir.path / "missing.vtu"), doctest::Contains("missing.vtu"),
                         std::runtime_error);
    CHECK_THROWS_WITH_AS(series.add(0.5, dir.path / "a.vtu"), doctest::Contains("0.5 is before the last entry's time 1"),
                         std::runtime_error);
    CHECK_THROWS_AS(series.add(std::numeric_limits<double>::quiet_NaN(), dir.path / "a.vtu"), std::runtime_error);
    CHECK(series.entries().size() == 1);
    CHECK(pdem::io::PvdSeries::resume(dir.path, "run", 1e300).entries().size() == 1);

    const fs::path missing = dir.path / "nothing.pvd";
    CHECK_THROWS_WITH_AS((void)pdem::io::PvdSeries::resume(dir.path, "nothing", 1.0),
                         doctest::Contains(missing.string().c_str()), std::runtime_error);
    std::ofstream(dir.path / "junk.pvd") << "not xml at all";
    CHECK_THROWS_WITH_AS((void)pdem::io::PvdSeries::resume(dir.path, "junk", 1.0), doctest::Contains("junk.pvd"),
                         std::runtime_error);
    // A directory that cannot be created (its parent is a regular file).
    CHECK_THROWS_WITH_AS(pdem::io::PvdSeries(dir.path / "a.vtu" / "sub", "run"), doctest::Contains("a.vtu"),
                         std::runtime_error);
}

TEST_CASE("PvdSeries + write_vtu: ParaView's own PVD reader sees the times, points and fields (when pvbatch exists)")
{
    if (std::system("command -v pvbatch >/dev/null 2>&1") != 0) {
        MESSAGE("pvbatch (ParaView) not found: ParaView cross-check skipped");
        return;
    }
    const TempDir dir("paraview");
    const std::size_t n = 64;
    pdem::io::PvdSeries series(dir.path, "run");
    const std::vector<double> times = {0.0, 1e-4, 2.5e-4};
    for (std::size_t f = 0; f < times.size(); ++f) {
        std::vector<float> x(n), y(n), z(n), damage(n);
        std::vector<double> sxx(n, 1e6), syy(n, 2e6), szz(n, 3e6 + static_cast<double>(f) * 1e6), zero(n, 0.0);
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = static_cast<float>(i % 8);
            y[i] = static_cast<float>(i / 8);
            damage[i] = static_cast<float>(f) / 2.f;
        }
        pdem::io::PointData<float> frame;
        frame.set_points(x, y, z).add_scalar("damage", damage).add_tensor("stress", sxx, syy, szz, zero, zero, zero);
        const fs::path file = dir.path / ("run_" + std::to_string(f) + ".vtu");
        pdem::io::write_vtu(file, frame);
        series.add(times[f], file);
    }
    const fs::path script = dir.path / "check.py";
    std::ofstream(script) << "import sys\n"
                             "from paraview.simple import *\n"
                             "r = PVDReader(FileName=sys.argv[1])\n"
                             "assert list(r.TimestepValues) == [0.0, 1e-4, 2.5e-4], r.TimestepValues\n"
                             "r.UpdatePipeline(2.5e-4)\n"
                             "i = r.GetDataInformation()\n"
                             "assert i.GetNumberOfPoints() == 64 and i.GetNumberOfCells() == 64\n"
                             "assert r.PointData['damage'].GetRange() == (1.0, 1.0)\n"
                             "c = Calculator(Input=r, ResultArrayName='szz', Function='stress_ZZ')\n"
                             "c.UpdatePipeline(2.5e-4)\n"
                             "assert c.PointData['szz'].GetRange() == (5e6, 5e6), c.PointData['szz'].GetRange()\n"
                             "print('paraview ok')\n";
    const std::string command = "pvbatch --force-offscreen-rendering '" + script.string() + "' '" +
                                series.path().string() + "' >/dev/null";
    CHECK(std::system(command.c_str()) == 0);
}
