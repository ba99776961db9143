// Tests of pdem::io::write_vtu. The expectation is independent of the writer:
// a minimal reader of the VTK XML appended-raw layout, written here from the
// VTK file-format specification, must get back every bit that went in.

#include <pdem/io/vtu.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

namespace fs = std::filesystem;

namespace {

/// A fresh empty directory under the system temp directory, removed at scope exit.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& name)
    {
        std::random_device rd;
        path = fs::temp_directory_path() / ("pdem_vtu_test_" + name + "_" + std::to_string(rd()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir()
    {
        std::error_code ec;
        fs::permissions(path, fs::perms::owner_all, fs::perm_options::add, ec);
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

/// The value of attribute `name` in the XML start tag `tag`.
std::string attribute(const std::string& tag, const std::string& name)
{
    const std::string key = " " + name + "=\"";
    const auto begin = tag.find(key);
    if (begin == std::string::npos) {
        return {};
    }
    const auto value = begin + key.size();
    return tag.substr(value, tag.find('"', value) - value);
}

/// One DataArray read back from a .vtu file.
struct ReadArray {
    std::string type;
    std::size_t components = 1;
    std::string format;
    std::string bytes;  // raw: the payload after the UInt64 header
    std::string text;   // ascii: the element's text
};

/// What the minimal reader gets from a file.
struct ReadVtu {
    std::size_t points = 0;
    std::size_t cells = 0;
    std::string header;  // the XML before the appended block
    std::map<std::string, ReadArray> arrays;
};

/// A reader written from the VTK XML format description, independent of the
/// writer: finds every DataArray start tag, and for format="appended" reads
/// a little-endian UInt64 byte count at `offset` past the '_' that opens the
/// raw block, then that many bytes.
ReadVtu read_vtu(const fs::path& path)
{
    ReadVtu result;
    const std::string file = slurp(path);
    const std::string opening = "<AppendedData encoding=\"raw\">";
    const auto appended = file.find(opening);
    std::size_t base = std::string::npos;
    if (appended != std::string::npos) {
        base = file.find('_', appended + opening.size()) + 1;
        result.header = file.substr(0, appended);
    }
    else {
        result.header = file;
    }
    const auto piece = result.header.find("<Piece ");
    REQUIRE(piece != std::string::npos);
    const std::string piece_tag = result.header.substr(piece, result.header.find('>', piece) - piece);
    result.points = std::stoull(attribute(piece_tag, "NumberOfPoints"));
    result.cells = std::stoull(attribute(piece_tag, "NumberOfCells"));
    for (auto at = result.header.find("<DataArray "); at != std::string::npos;
         at = result.header.find("<DataArray ", at + 1)) {
        const auto tag_end = result.header.find('>', at);
        const std::string tag = result.header.substr(at, tag_end - at);
        ReadArray array;
        array.type = attribute(tag, "type");
        array.components = std::stoull(attribute(tag, "NumberOfComponents"));
        array.format = attribute(tag, "format");
        if (array.format == "appended") {
            REQUIRE(base != std::string::npos);
            const std::size_t offset = base + std::stoull(attribute(tag, "offset"));
            REQUIRE(offset + 8 <= file.size());
            std::uint64_t count = 0;
            for (int b = 7; b >= 0; --b) {  // little-endian, whatever the host
                count = (count << 8) | static_cast<unsigned char>(file[offset + static_cast<std::size_t>(b)]);
            }
            REQUIRE(offset + 8 + count <= file.size());
            array.bytes = file.substr(offset + 8, count);
        }
        else {
            const auto close = result.header.find("</DataArray>", tag_end);
            array.text = result.header.substr(tag_end + 1, close - tag_end - 1);
        }
        result.arrays[attribute(tag, "Name")] = array;
    }
    return result;
}

/// The raw payload of `array` reinterpreted as values of T.
template <class T>
std::vector<T> values_of(const ReadArray& array)
{
    std::vector<T> values(array.bytes.size() / sizeof(T));
    std::memcpy(values.data(), array.bytes.data(), values.size() * sizeof(T));
    return values;
}

/// The ascii text of `array` parsed as values of T.
template <class T>
std::vector<T> parse_text(const ReadArray& array)
{
    std::vector<T> values;
    const char* p = array.text.data();
    const char* end = p + array.text.size();
    while (p < end) {
        while (p < end && (*p == ' ' || *p == '\n')) {
            ++p;
        }
        if (p == end) {
            break;
        }
        T value{};
        const auto r = std::from_chars(p, end, value);
        REQUIRE(r.ec == std::errc{});
        values.push_back(value);
        p = r.ptr;
    }
    return values;
}

template <class T>
bool same_bits(T a, T b)
{
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// Values that exercise every corner of the encoding: signed zero,
/// subnormals, extremes, infinities, a NaN with a payload, random bits.
template <class T>
std::vector<T> awkward_values(std::size_t n, unsigned seed)
{
    std::vector<T> v = {T(0),
                        -T(0),
                        T(1) / T(3),
                        std::numeric_limits<T>::denorm_min(),
                        std::numeric_limits<T>::max(),
                        std::numeric_limits<T>::lowest(),
                        std::numeric_limits<T>::infinity(),
                        -std::numeric_limits<T>::infinity(),
                        std::numeric_limits<T>::quiet_NaN()};
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uniform(-1e3, 1e3);
    while (v.size() < n) {
        v.push_back(static_cast<T>(uniform(rng)));
    }
    v.resize(n);
    return v;
}

/// Finite awkward values only (ascii text cannot carry a NaN payload).
template <class T>
std::vector<T> finite_values(std::size_t n, unsigned seed)
{
    std::vector<T> v = awkward_values<T>(n + 9, seed);
    std::erase_if(v, [](T x) { return !std::isfinite(x); });
    v.resize(n);
    return v;
}

bool have_python3()
{
    return std::system("python3 -c \"import xml.etree.ElementTree\" >/dev/null 2>&1") == 0;
}

std::string python_with_vtk()
{
    for (const std::string python : {"/usr/bin/python3", "python3"}) {
        const std::string command = python + " -c \"import vtk\" >/dev/null 2>&1";
        if (std::system(command.c_str()) == 0) {
            return python;
        }
    }
    return {};
}

template <class T>
void check_cells(const ReadVtu& file)
{
    const std::size_t n = file.points;
    CHECK(file.cells == n);
    const auto connectivity = values_of<T>(file.arrays.at("connectivity"));
    const auto offsets = values_of<T>(file.arrays.at("offsets"));
    const auto types = values_of<std::uint8_t>(file.arrays.at("types"));
    REQUIRE(connectivity.size() == n);
    REQUIRE(offsets.size() == n);
    REQUIRE(types.size() == n);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(connectivity[i] == static_cast<T>(i));
        CHECK(offsets[i] == static_cast<T>(i + 1));
        CHECK(types[i] == 1);  // VTK_VERTEX
    }
}

// The views are non-owning: a temporary container must not compile.
template <class F>
concept accepts_temporary = requires(F frame) { frame.add_scalar("x", std::vector<double>{}); };
static_assert(!accepts_temporary<pdem::io::PointData<double>>);
static_assert(pdem::io::RealView<std::vector<double>&>);
static_assert(pdem::io::RealView<std::span<const float>>);
static_assert(!pdem::io::RealView<std::vector<int>&>);

}  // namespace

TEST_CASE_TEMPLATE("write_vtu raw binary: an independent reader gets every bit back", Real, float, double)
{
    const TempDir dir("roundtrip");
    const std::size_t n = 1000;
    const auto x = awkward_values<Real>(n, 1);
    const auto y = awkward_values<Real>(n, 2);
    const auto z = awkward_values<Real>(n, 3);
    const auto damage = awkward_values<float>(n, 4);
    const auto energy = awkward_values<double>(n, 5);
    const auto vx = awkward_values<Real>(n, 6);
    const auto vy = awkward_values<Real>(n, 7);
    const auto vz = awkward_values<Real>(n, 8);
    std::vector<std::vector<double>> s;
    for (unsigned c = 0; c < 6; ++c) {
        s.push_back(awkward_values<double>(n, 10 + c));
    }
    std::vector<std::int32_t> grain(n);
    for (std::size_t i = 0; i < n; ++i) {
        grain[i] = static_cast<std::int32_t>(i * 2654435761u);  // both signs
    }

    pdem::io::PointData<Real> frame;
    frame.set_points(x, y, z)
        .add_scalar("damage", damage)
        .add_scalar("energy density", std::span<const double>(energy))
        .add_vector("velocity", vx, vy, vz)
        .add_tensor("stress", s[0], s[1], s[2], s[3], s[4], s[5])
        .add_int("grain", grain);
    CHECK(frame.size() == n);
    const fs::path path = dir.path / "frame.vtu";
    pdem::io::write_vtu(path, frame);
    CHECK_FALSE(fs::exists(dir.path / "frame.vtu.tmp"));

    const ReadVtu file = read_vtu(path);
    CHECK(file.points == n);
    CHECK(file.header.find("byte_order=\"LittleEndian\"") != std::string::npos);
    CHECK(file.header.find("header_type=\"UInt64\"") != std::string::npos);

    const ReadArray& points = file.arrays.at("Points");
    CHECK(points.type == (sizeof(Real) == 4 ? "Float32" : "Float64"));
    CHECK(points.components == 3);
    const auto p = values_of<Real>(points);
    REQUIRE(p.size() == 3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(same_bits(p[3 * i + 0], x[i]));
        CHECK(same_bits(p[3 * i + 1], y[i]));
        CHECK(same_bits(p[3 * i + 2], z[i]));
    }

    CHECK(file.arrays.at("damage").type == "Float32");
    CHECK(file.arrays.at("damage").bytes == std::string(reinterpret_cast<const char*>(damage.data()), n * 4));
    CHECK(file.arrays.at("energy density").type == "Float64");
    CHECK(file.arrays.at("energy density").bytes ==
          std::string(reinterpret_cast<const char*>(energy.data()), n * 8));

    const ReadArray& velocity = file.arrays.at("velocity");
    CHECK(velocity.components == 3);
    const auto v = values_of<Real>(velocity);
    REQUIRE(v.size() == 3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(same_bits(v[3 * i + 0], vx[i]));
        CHECK(same_bits(v[3 * i + 1], vy[i]));
        CHECK(same_bits(v[3 * i + 2], vz[i]));
    }

    // Symmetric input xx yy zz xy yz xz, full 3x3 row-major output.
    const ReadArray& stress = file.arrays.at("stress");
    CHECK(stress.components == 9);
    const auto t = values_of<double>(stress);
    REQUIRE(t.size() == 9 * n);
    const std::size_t expected_input[9] = {0, 3, 5, 3, 1, 4, 5, 4, 2};
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < 9; ++k) {
            CHECK(same_bits(t[9 * i + k], s[expected_input[k]][i]));
        }
    }

    CHECK(file.arrays.at("grain").type == "Int32");
    CHECK(values_of<std::int32_t>(file.arrays.at("grain")) == grain);

    check_cells<std::int32_t>(file);
}

TEST_CASE_TEMPLATE("write_vtu: interleaved input gives the same bytes as SoA input", Real, float, double)
{
    const TempDir dir("interleaved");
    const std::size_t n = 257;
    const auto x = awkward_values<Real>(n, 21);
    const auto y = awkward_values<Real>(n, 22);
    const auto z = awkward_values<Real>(n, 23);
    std::vector<Real> xyz;
    for (std::size_t i = 0; i < n; ++i) {
        xyz.insert(xyz.end(), {x[i], y[i], z[i]});
    }
    pdem::io::PointData<Real> soa;
    soa.set_points(x, y, z).add_vector("u", x, y, z);
    pdem::io::PointData<Real> aos;
    aos.set_points(xyz).add_vector("u", xyz);
    CHECK(aos.size() == n);
    pdem::io::write_vtu(dir.path / "soa.vtu", soa);
    pdem::io::write_vtu(dir.path / "aos.vtu", aos);
    CHECK(slurp(dir.path / "soa.vtu") == slurp(dir.path / "aos.vtu"));
}

TEST_CASE_TEMPLATE("write_vtu ascii: shortest round-trip text reads back exactly", Real, float, double)
{
    const TempDir dir("ascii");
    const std::size_t n = 300;
    const auto x = finite_values<Real>(n, 31);
    const auto y = finite_values<Real>(n, 32);
    const auto z = finite_values<Real>(n, 33);
    const auto d = finite_values<double>(n, 34);
    std::vector<std::int32_t> id(n);
    for (std::size_t i = 0; i < n; ++i) {
        id[i] = static_cast<std::int32_t>(i) - 150;
    }
    pdem::io::PointData<Real> frame;
    frame.set_points(x, y, z).add_scalar("d", d).add_int("id", id);
    const fs::path path = dir.path / "frame.vtu";
    pdem::io::write_vtu(path, frame, pdem::io::VtuEncoding::ascii);

    const ReadVtu file = read_vtu(path);
    CHECK(file.points == n);
    CHECK(file.arrays.at("Points").format == "ascii");
    const auto p = parse_text<Real>(file.arrays.at("Points"));
    REQUIRE(p.size() == 3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(same_bits(p[3 * i + 0], x[i]));
        CHECK(same_bits(p[3 * i + 1], y[i]));
        CHECK(same_bits(p[3 * i + 2], z[i]));
    }
    const auto dd = parse_text<double>(file.arrays.at("d"));
    REQUIRE(dd.size() == n);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(same_bits(dd[i], d[i]));
    }
    CHECK(parse_text<std::int32_t>(file.arrays.at("id")) == id);
    const auto connectivity = parse_text<std::int32_t>(file.arrays.at("connectivity"));
    REQUIRE(connectivity.size() == n);
    CHECK(connectivity.back() == static_cast<std::int32_t>(n - 1));
}

TEST_CASE("write_vtu: the XML is well formed (python3 ElementTree)")
{
    if (!have_python3()) {
        MESSAGE("python3 not found: XML well-formedness not checked");
        return;
    }
    const TempDir dir("xml");
    std::vector<double> x = {0, 1, 2}, y = {0, 0, 1}, z = {0, 0, 0};
    std::vector<float> d = {0.f, 0.5f, 1.f};
    pdem::io::PointData<double> frame;
    // Names that need escaping in an XML attribute.
    frame.set_points(x, y, z).add_scalar("a<b & \"c\" 'd'>", d).add_vector("u", x, y, z).add_tensor("s", x, y, z, x,
                                                                                                    y, z);
    const fs::path ascii = dir.path / "ascii.vtu";
    pdem::io::write_vtu(ascii, frame, pdem::io::VtuEncoding::ascii);
    const fs::path raw = dir.path / "raw.vtu";
    pdem::io::write_vtu(raw, frame);

    // Raw bytes are not XML text: check the markup before them, closed by hand.
    const std::string header = read_vtu(raw).header;
    const fs::path markup = dir.path / "raw_markup.xml";
    std::ofstream(markup) << header << "</VTKFile>\n";
    const fs::path script = dir.path / "check.py";
    std::ofstream(script) << "import sys, xml.etree.ElementTree as E\n"
                             "a = E.parse(sys.argv[1]).getroot()\n"
                             "assert a.find('.//DataArray').get('Name') == 'a<b & \"c\" \\'d\\'>'\n"
                             "assert len(a.findall('.//DataArray')) == 7\n"
                             "r = E.parse(sys.argv[2]).getroot()\n"
                             "assert len(r.findall('.//DataArray')) == 7\n";
    const std::string command = "python3 '" + script.string() + "' '" + ascii.string() + "' '" + markup.string() + "'";
    CHECK(std::system(command.c_str()) == 0);
}

TEST_CASE("write_vtu: VTK's own reader agrees (when python3-vtk is installed)")
{
    const std::string python = python_with_vtk();
    if (python.empty()) {
        MESSAGE("python3 vtk module not found: VTK reader cross-check skipped");
        return;
    }
    const TempDir dir("vtk");
    const std::size_t n = 100;
    std::vector<double> x(n), y(n), z(n), sxx(n), syy(n), szz(n), sxy(n), syz(n), sxz(n);
    std::vector<float> d(n);
    std::vector<std::int32_t> id(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i);
        x[i] = t;
        y[i] = 2 * t;
        z[i] = -t;
        d[i] = static_cast<float>(i) / 100.f;
        id[i] = static_cast<std::int32_t>(i);
        sxx[i] = 1;
        syy[i] = 2;
        szz[i] = 3;
        sxy[i] = 4;
        syz[i] = 5;
        sxz[i] = 6;
    }
    pdem::io::PointData<double> frame;
    frame.set_points(x, y, z).add_scalar("damage", d).add_vector("u", x, y, z).add_int("id", id).add_tensor(
        "stress", sxx, syy, szz, sxy, syz, sxz);
    const fs::path raw = dir.path / "raw.vtu";
    const fs::path ascii = dir.path / "ascii.vtu";
    pdem::io::write_vtu(raw, frame);
    pdem::io::write_vtu(ascii, frame, pdem::io::VtuEncoding::ascii);
    const std::string script =
        "import sys, vtk\n"
        "for f in sys.argv[1:]:\n"
        "    r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(f); r.Update()\n"
        "    g = r.GetOutput(); p = g.GetPointData()\n"
        "    assert g.GetNumberOfPoints() == 100 and g.GetNumberOfCells() == 100, f\n"
        "    assert all(g.GetCellType(i) == vtk.VTK_VERTEX for i in range(100)), f\n"
        "    assert g.GetPoint(7) == (7.0, 14.0, -7.0), f\n"
        "    assert abs(p.GetArray('damage').GetValue(50) - 0.5) < 1e-7, f\n"
        "    assert p.GetArray('u').GetTuple3(3) == (3.0, 6.0, -3.0), f\n"
        "    assert p.GetArray('id').GetValue(99) == 99, f\n"
        "    assert p.GetArray('stress').GetTuple9(0) == (1, 4, 6, 4, 2, 5, 6, 5, 3), f\n"
        "    assert p.GetScalars().GetName() == 'damage' and p.GetTensors().GetName() == 'stress', f\n";
    const fs::path script_path = dir.path / "check.py";
    std::ofstream(script_path) << script;
    const std::string command =
        python + " '" + script_path.string() + "' '" + raw.string() + "' '" + ascii.string() + "'";
    CHECK(std::system(command.c_str()) == 0);
}

TEST_CASE("write_vtu: an unwritable destination throws naming the path")
{
    const TempDir dir("unwritable");
    std::vector<double> x = {0, 1}, y = {0, 0}, z = {0, 0};
    pdem::io::PointData<double> frame;
    frame.set_points(x, y, z);

    auto message_of = [&](const fs::path& path) -> std::string {
        try {
            pdem::io::write_vtu(path, frame);
        }
        catch (const std::runtime_error& e) {
            return e.what();
        }
        return "(no exception)";
    };

    SUBCASE("missing directory")
    {
        const fs::path path = dir.path / "no_such_dir" / "frame.vtu";
        const std::string what = message_of(path);
        CHECK_MESSAGE(what.find(path.string()) != std::string::npos, what);
    }
    SUBCASE("parent is a regular file")
    {
        std::ofstream(dir.path / "a_file") << "x";
        const fs::path path = dir.path / "a_file" / "frame.vtu";
        const std::string what = message_of(path);
        CHECK_MESSAGE(what.find(path.string()) != std::string::npos, what);
    }
#if __has_include(<unistd.h>)
    SUBCASE("read-only directory")
    {
        if (::geteuid() == 0) {
            MESSAGE("running as root: permission bits do not stop writes, read-only case skipped");
            return;
        }
        const fs::path ro = dir.path / "read_only";
        fs::create_directories(ro);
        fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
        const fs::path path = ro / "frame.vtu";
        const std::string what = message_of(path);
        CHECK_MESSAGE(what.find(path.string()) != std::string::npos, what);
        fs::permissions(ro, fs::perms::owner_all);
    }
#endif
}

TEST_CASE("write_vtu: a size mismatch throws naming the field and both sizes, and writes nothing")
{
    const TempDir dir("mismatch");
    const fs::path path = dir.path / "frame.vtu";
    std::vector<double> x(100, 0.0), y(100, 0.0), z(100, 0.0), short_(99, 0.0), long_(101, 0.0);
    std::vector<std::int32_t> ids(7, 0);

    auto message_of = [&](const pdem::io::PointData<double>& frame) -> std::string {
        try {
            pdem::io::write_vtu(path, frame);
        }
        catch (const std::runtime_error& e) {
            return e.what();
        }
        return "(no exception)";
    };
    auto mentions = [](const std::string& what, std::initializer_list<std::string> words) {
        return std::ranges::all_of(words, [&](const std::string& w) { return what.find(w) != std::string::npos; });
    };

    pdem::io::PointData<double> frame;
    frame.set_points(x, y, z);
    std::string what;
    SUBCASE("scalar")
    {
        frame.add_scalar("damage", short_);
        what = message_of(frame);
        CHECK_MESSAGE(mentions(what, {"'damage'", "99", "100", path.string()}), what);
    }
    SUBCASE("vector component")
    {
        frame.add_vector("velocity", x, long_, z);
        what = message_of(frame);
        CHECK_MESSAGE(mentions(what, {"'velocity'", "component y", "101", "100"}), what);
    }
    SUBCASE("tensor component")
    {
        frame.add_tensor("stress", x, y, z, x, y, short_);
        what = message_of(frame);
        CHECK_MESSAGE(mentions(what, {"'stress'", "component xz", "99", "100"}), what);
    }
    SUBCASE("interleaved vector")
    {
        frame.add_vector("u", x);
        what = message_of(frame);
        CHECK_MESSAGE(mentions(what, {"'u'", "100", "300"}), what);
    }
    SUBCASE("integer")
    {
        frame.add_int("grain", ids);
        what = message_of(frame);
        CHECK_MESSAGE(mentions(what, {"'grain'", "7", "100"}), what);
    }
    SUBCASE("points")
    {
        frame.set_points(x, short_, z);
        what = message_of(frame);
        CHECK_MESSAGE(mentions(what, {"points y", "99", "100"}), what);
    }
    SUBCASE("interleaved points")
    {
        frame.set_points(long_);
        what = message_of(frame);
        CHECK_MESSAGE(mentions(what, {"interleaved points", "101"}), what);
    }
    CHECK_FALSE(fs::exists(path));
    CHECK_FALSE(fs::exists(dir.path / "frame.vtu.tmp"));
}

TEST_CASE("PointData: duplicate and empty field names are rejected")
{
    std::vector<double> v(3, 0.0);
    pdem::io::PointData<double> frame;
    frame.add_scalar("damage", v);
    CHECK_THROWS_WITH_AS(frame.add_scalar("damage", v), doctest::Contains("'damage'"), pdem::InvalidArgument);
    CHECK_THROWS_AS(frame.add_vector("damage", v, v, v), pdem::InvalidArgument);
    CHECK_THROWS_AS(frame.add_scalar("Points", v), pdem::InvalidArgument);
    CHECK_THROWS_AS(frame.add_scalar("", v), pdem::InvalidArgument);
}

TEST_CASE("write_vtu: rewriting replaces the file whole and leaves no temporary")
{
    const TempDir dir("replace");
    const fs::path path = dir.path / "frame.vtu";
    std::ofstream(path) << "stale content that is longer than nothing";
    std::vector<float> x = {1.f}, y = {2.f}, z = {3.f};
    pdem::io::PointData<float> frame;
    frame.set_points(x, y, z);
    pdem::io::write_vtu(path, frame);
    const ReadVtu file = read_vtu(path);
    CHECK(file.points == 1);
    CHECK(values_of<float>(file.arrays.at("Points")) == std::vector<float>{1.f, 2.f, 3.f});
    CHECK(slurp(path).find("stale") == std::string::npos);
    CHECK_FALSE(fs::exists(dir.path / "frame.vtu.tmp"));
}

TEST_CASE("write_vtu: zero points give a valid empty grid")
{
    const TempDir dir("empty");
    const fs::path path = dir.path / "empty.vtu";
    std::vector<double> none;
    pdem::io::PointData<double> frame;
    frame.set_points(none, none, none).add_scalar("damage", none);
    pdem::io::write_vtu(path, frame);
    const ReadVtu file = read_vtu(path);
    CHECK(file.points == 0);
    CHECK(file.arrays.at("Points").bytes.empty());
    CHECK(file.arrays.at("damage").bytes.empty());
}

TEST_CASE("write_vtu: 300k points, the file size is exactly header + arrays + trailer")
{
    const TempDir dir("large");
    const std::size_t n = 300'000;
    std::vector<double> x(n), y(n), z(n), d(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = static_cast<double>(i) * 1e-3;
        y[i] = -x[i];
        z[i] = 0.5;
        d[i] = static_cast<double>(i % 101) / 100.0;
    }
    pdem::io::PointData<double> frame;
    frame.set_points(x, y, z).add_scalar("damage", d).add_vector("u", x, y, z);
    const fs::path path = dir.path / "large.vtu";
    pdem::io::write_vtu(path, frame);
    const ReadVtu file = read_vtu(path);
    CHECK(file.points == n);
    // damage + u + Points (8 bytes/value) + connectivity + offsets (Int32) + types (UInt8), each with an 8-byte count.
    const std::size_t payload = (8 + n * 8) + (8 + n * 24) + (8 + n * 24) + 2 * (8 + n * 4) + (8 + n);
    const std::string trailer = "\n  </AppendedData>\n</VTKFile>\n";
    const std::string text = slurp(path);
    const std::size_t base = text.find('_', text.find("<AppendedData")) + 1;
    CHECK(fs::file_size(path) == base + payload + trailer.size());
    CHECK(text.substr(text.size() - trailer.size()) == trailer);
    const auto u = values_of<double>(file.arrays.at("u"));
    CHECK(u[3 * (n - 1) + 1] == y[n - 1]);
    check_cells<std::int32_t>(file);
}
