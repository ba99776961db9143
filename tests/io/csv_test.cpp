// Tests of pdem::io::CsvSeries and truncate_after. Expectations: the text
// read back (by std::from_chars, independent of the writer) gives the same
// bits; rows are on disk before the writer is destroyed; header and count
// mismatches are refused with both sides named.

#include <pdem/io/csv.hpp>

#include <doctest/doctest.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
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
        path = fs::temp_directory_path() / ("pdem_csv_test_" + name + "_" + std::to_string(rd()));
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

std::vector<std::string> lines_of(const std::string& text)
{
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        lines.push_back(line);
    }
    return lines;
}

std::vector<double> parse_row(const std::string& line)
{
    std::vector<double> values;
    const char* p = line.data();
    const char* end = p + line.size();
    while (p <= end) {
        const char* comma = std::find(p, end, ',');
        double v = 0.0;
        const auto r = std::from_chars(p, comma, v);
        REQUIRE(r.ec == std::errc{});
        REQUIRE(r.ptr == comma);
        values.push_back(v);
        p = comma + 1;
    }
    return values;
}

bool same_bits(double a, double b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

std::string message_of(auto&& action)
{
    try {
        action();
    }
    catch (const std::runtime_error& e) {
        return e.what();
    }
    return "(no exception)";
}

}  // namespace

TEST_CASE("CsvSeries: each row is on disk before the writer is destroyed (flush per row)")
{
    const TempDir dir("flush");
    const fs::path path = dir.path / "force.csv";
    pdem::io::CsvSeries csv(path, {"time", "displacement", "force"});
    CHECK(slurp(path) == "time,displacement,force\n");
    csv.row(0.0, 0.0, 0.0);
    CHECK(slurp(path) == "time,displacement,force\n0,0,0\n");
    csv.row({1e-6, 2.5e-9, 12.5});
    const std::vector<double> third = {2e-6, 5e-9, -3};
    csv.row(third);
    csv.row(3, 4.0f, 5);  // integers and floats converted to double
    CHECK(slurp(path) == "time,displacement,force\n0,0,0\n1e-06,2.5e-09,12.5\n2e-06,5e-09,-3\n3,4,5\n");
}

TEST_CASE("CsvSeries: doubles round-trip bit for bit through the text")
{
    const TempDir dir("precision");
    const fs::path path = dir.path / "values.csv";
    std::vector<std::array<double, 3>> rows = {
        {0.1, 0.1 + 0.2, 1.0 / 3.0},
        {-0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min()},
        {std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(), 1e-300},
        {std::numeric_limits<double>::epsilon(), 1.0 + std::numeric_limits<double>::epsilon(), 12e3},
    };
    std::mt19937_64 rng(7);
    for (int i = 0; i < 2000; ++i) {
        std::array<double, 3> r{};
        for (double& v : r) {
            // Random bit patterns cover all exponents; skip non-finite ones here.
            do {
                const std::uint64_t bits = rng();
                std::memcpy(&v, &bits, sizeof v);
            } while (!std::isfinite(v));
        }
        rows.push_back(r);
    }
    {
        pdem::io::CsvSeries csv(path, {"a", "b", "c"});
        for (const auto& r : rows) {
            csv.row(r);
        }
    }
    const auto lines = lines_of(slurp(path));
    REQUIRE(lines.size() == rows.size() + 1);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto values = parse_row(lines[i + 1]);
        REQUIRE(values.size() == 3);
        for (std::size_t k = 0; k < 3; ++k) {
            CHECK(same_bits(values[k], rows[i][k]));
        }
    }
}

TEST_CASE("CsvSeries: non-finite values are written as nan, inf, -inf")
{
    const TempDir dir("nonfinite");
    const fs::path path = dir.path / "v.csv";
    pdem::io::CsvSeries csv(path, {"a", "b", "c"});
    csv.row(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity());
    CHECK(lines_of(slurp(path)).at(1) == "nan,inf,-inf");
}

TEST_CASE("CsvSeries::row: a wrong count throws naming expected and given, and writes nothing")
{
    const TempDir dir("count");
    const fs::path path = dir.path / "c.csv";
    pdem::io::CsvSeries csv(path, {"time", "force"});
    const std::string what = message_of([&] { csv.row(1.0, 2.0, 3.0); });
    CHECK_MESSAGE(what.find("expected 2") != std::string::npos, what);
    CHECK_MESSAGE(what.find("given 3") != std::string::npos, what);
    const std::vector<double> one = {1.0};
    CHECK_THROWS_WITH_AS(csv.row(one), doctest::Contains("given 1"), std::runtime_error);
    CHECK(slurp(path) == "time,force\n");
}

TEST_CASE("CsvSeries append: same header continues the file, a different one throws naming both")
{
    const TempDir dir("append");
    const fs::path path = dir.path / "energy.csv";
    {
        pdem::io::CsvSeries csv(path, {"time", "kinetic", "strain"});
        csv.row(0.0, 1.0, 2.0);
    }
    {
        pdem::io::CsvSeries csv(path, {"time", "kinetic", "strain"}, pdem::io::CsvSeries::Mode::append);
        csv.row(1.0, 3.0, 4.0);
    }
    CHECK(slurp(path) == "time,kinetic,strain\n0,1,2\n1,3,4\n");

    const std::string what = message_of([&] {
        pdem::io::CsvSeries csv(path, {"time", "kinetic", "damage"}, pdem::io::CsvSeries::Mode::append);
    });
    CHECK_MESSAGE(what.find("time,kinetic,strain") != std::string::npos, what);
    CHECK_MESSAGE(what.find("time,kinetic,damage") != std::string::npos, what);
    CHECK_MESSAGE(what.find(path.string()) != std::string::npos, what);
    CHECK(slurp(path) == "time,kinetic,strain\n0,1,2\n1,3,4\n");  // untouched

    SUBCASE("truncate mode starts afresh")
    {
        pdem::io::CsvSeries csv(path, {"x"});
        CHECK(slurp(path) == "x\n");
    }
    SUBCASE("append to a missing file writes the header")
    {
        const fs::path fresh = dir.path / "fresh.csv";
        pdem::io::CsvSeries csv(fresh, {"x"}, pdem::io::CsvSeries::Mode::append);
        csv.row(1.0);
        CHECK(slurp(fresh) == "x\n1\n");
    }
    SUBCASE("a torn last row from a killed run is dropped on append")
    {
        std::ofstream(path, std::ios::app) << "2,5";  // no line break: the run died mid-row
        pdem::io::CsvSeries csv(path, {"time", "kinetic", "strain"}, pdem::io::CsvSeries::Mode::append);
        csv.row(2.0, 5.0, 6.0);
        CHECK(slurp(path) == "time,kinetic,strain\n0,1,2\n1,3,4\n2,5,6\n");
    }
}

TEST_CASE("CsvSeries: column names with commas or quotes are quoted (RFC 4180), and append still matches")
{
    const TempDir dir("quote");
    const fs::path path = dir.path / "q.csv";
    const std::vector<std::string> columns = {"time [s]", "F, reaction [N]", "say \"hi\""};
    {
        pdem::io::CsvSeries csv(path, columns);
        csv.row(1, 2, 3);
    }
    CHECK(lines_of(slurp(path)).at(0) == "time [s],\"F, reaction [N]\",\"say \"\"hi\"\"\"");
    CHECK(pdem::io::detail::split_csv_line(lines_of(slurp(path)).at(0)) == columns);
    pdem::io::CsvSeries again(path, columns, pdem::io::CsvSeries::Mode::append);
    again.row(4, 5, 6);
    CHECK(lines_of(slurp(path)).size() == 3);
}

TEST_CASE("CsvSeries: bad columns and unwritable paths throw naming the path")
{
    const TempDir dir("bad");
    CHECK_THROWS_AS(pdem::io::CsvSeries(dir.path / "a.csv", {}), std::runtime_error);
    CHECK_THROWS_WITH_AS(pdem::io::CsvSeries(dir.path / "a.csv", {"t", "f", "t"}), doctest::Contains("'t'"),
                         std::runtime_error);
    const fs::path unwritable = dir.path / "no_such_dir" / "a.csv";
    const std::string what = message_of([&] { pdem::io::CsvSeries csv(unwritable, {"t"}); });
    CHECK_MESSAGE(what.find(unwritable.string()) != std::string::npos, what);
}

TEST_CASE("truncate_after drops exactly the rows whose first column is greater than the checkpoint")
{
    const TempDir dir("truncate");
    const fs::path path = dir.path / "force.csv";
    {
        pdem::io::CsvSeries csv(path, {"time", "force"});
        for (int k = 0; k <= 10; ++k) {
            csv.row(0.1 * k, 1.0 / (k + 1));
        }
    }
    const std::string before = slurp(path);
    CHECK(pdem::io::truncate_after(path, 0.1 * 5) == 5);  // keeps 0.1*0 .. 0.1*5 exactly (same double)
    const auto lines = lines_of(slurp(path));
    REQUIRE(lines.size() == 7);
    CHECK(lines[0] == "time,force");
    CHECK(parse_row(lines[6])[0] == 0.1 * 5);
    CHECK(before.starts_with(slurp(path)));  // kept rows are byte-identical
    CHECK_FALSE(fs::exists(dir.path / "force.csv.tmp"));

    // The resume sequence: truncate, then append with the same header.
    {
        pdem::io::CsvSeries csv(path, {"time", "force"}, pdem::io::CsvSeries::Mode::append);
        csv.row(0.1 * 6, -1.0);
    }
    CHECK(lines_of(slurp(path)).size() == 8);
    CHECK(pdem::io::truncate_after(path, 100.0) == 0);
    CHECK(pdem::io::truncate_after(path, -1.0) == 7);
    CHECK(slurp(path) == "time,force\n");

    SUBCASE("a torn last row is dropped too")
    {
        std::ofstream(path, std::ios::app) << "0,1\n0.5,2\n0.7,";
        CHECK(pdem::io::truncate_after(path, 0.6) == 1);
        CHECK(slurp(path) == "time,force\n0,1\n0.5,2\n");
    }
    SUBCASE("a first column that is not a number names the line")
    {
        std::ofstream(path, std::ios::app) << "0,1\nabc,2\n";
        CHECK_THROWS_WITH_AS(pdem::io::truncate_after(path, 1.0), doctest::Contains("line 3"), std::runtime_error);
    }
    SUBCASE("a missing file names the path")
    {
        const fs::path missing = dir.path / "missing.csv";
        const std::string what = message_of([&] { pdem::io::truncate_after(missing, 1.0); });
        CHECK_MESSAGE(what.find(missing.string()) != std::string::npos, what);
    }
}
