#pragma once
/// @file
/// VTK XML UnstructuredGrid (`.vtu`) writer for point clouds: one VTK_VERTEX
/// cell per point, point data fields attached, readable by ParaView and
/// VisIt. Independent of the solver: it takes plain arrays, structure of
/// arrays (SoA) first.
///
/// @code
/// pdem::io::PointData<double> frame;
/// frame.set_points(x, y, z)                        // three spans [m]
///      .add_scalar("damage", damage)               // [-]
///      .add_vector("velocity", vx, vy, vz)         // [m/s]
///      .add_tensor("stress", sxx, syy, szz, sxy, syz, sxz)  // [Pa], written as 9 components
///      .add_int("material", material_id);
/// pdem::io::write_vtu("out/frame_000010.vtu", frame);
/// @endcode
///
/// The file format is described in `docs/outputs.md`.

#include <pdem/errors.hpp>

#include <pdem/io/detail.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ranges>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace pdem::io {

/// How the arrays of a `.vtu` file are stored.
enum class VtuEncoding {
    /// `<AppendedData encoding="raw">`: native bytes, each array preceded by a
    /// UInt64 byte count. Compact and fast; the default.
    raw_binary,
    /// Inline decimal text, shortest round-trip (`std::to_chars`). For
    /// debugging and diffing; up to 3x larger and about 10x slower.
    ascii,
};

namespace detail {

/// One component of a field: `data[i * stride + offset]` for tuple `i`.
template <class T>
struct ComponentView {
    std::span<const T> data;
    std::size_t stride = 1;
    std::size_t offset = 0;
};

/// A field of one value type: the distinct input components and, for each
/// component written to the file, which input component it comes from (a
/// symmetric tensor has 6 inputs and 9 outputs).
template <class T>
struct TypedArray {
    using value_type_tag = T;
    std::vector<ComponentView<T>> inputs;
    std::vector<std::size_t> output_map;
};

using AnyArray = std::variant<TypedArray<float>, TypedArray<double>, TypedArray<std::int32_t>>;

/// What a field is, for error messages and for the component names.
enum class FieldKind { scalar, vector, tensor, integer };

/// A named point data array.
struct NamedArray {
    std::string name;
    FieldKind kind;
    bool interleaved;
    AnyArray array;
};

template <class T>
constexpr std::string_view vtk_type_name()
{
    if constexpr (std::same_as<T, float>) { return "Float32"; }
    else if constexpr (std::same_as<T, double>) { return "Float64"; }
    else if constexpr (std::same_as<T, std::int32_t>) { return "Int32"; }
    else if constexpr (std::same_as<T, std::int64_t>) { return "Int64"; }
    else if constexpr (std::same_as<T, std::uint8_t>) { return "UInt8"; }
    else { static_assert(sizeof(T) == 0, "no VTK type name for this type"); }
}

template <class R>
auto view_of(R&& range)
{
    using T = std::remove_cv_t<std::ranges::range_value_t<R>>;
    return std::span<const T>(std::ranges::data(range), std::ranges::size(range));
}

/// Input component order of a symmetric tensor is xx, yy, zz, xy, yz, xz;
/// output is the full 3x3 matrix row by row, as ParaView expects for a
/// 9-component "tensor".
inline constexpr std::array<std::size_t, 9> symmetric_to_full = {0, 3, 5, 3, 1, 4, 5, 4, 2};

}  // namespace detail

/// The points and point fields of one output frame, as non-owning views.
///
/// `Real` is the coordinate type (`float` or `double`); fields may be `float`
/// or `double` independently of it, and integer fields are `std::int32_t`.
/// Every array passed in is viewed, not copied: it must stay alive and
/// unchanged until `write_vtu` returns (rvalue containers are rejected at
/// compile time). Sizes are checked by `write_vtu`, not here, so points and
/// fields can be given in any order.
template <IoReal Real = double>
class PointData {
public:
    /// Points as three separate coordinate arrays (the solver's SoA layout),
    /// each of length n [m].
    template <ContiguousView<Real> X, ContiguousView<Real> Y, ContiguousView<Real> Z>
    PointData& set_points(X&& x, Y&& y, Z&& z)
    {
        using C = detail::ComponentView<Real>;
        m_points = {C{detail::view_of(x)}, C{detail::view_of(y)}, C{detail::view_of(z)}};
        m_points_interleaved = false;
        return *this;
    }

    /// Points as one interleaved array x0 y0 z0 x1 y1 z1 ... of length 3n [m].
    template <ContiguousView<Real> XYZ>
    PointData& set_points(XYZ&& xyz)
    {
        const auto all = detail::view_of(xyz);
        m_points = {detail::ComponentView<Real>{all, 3, 0}, detail::ComponentView<Real>{all, 3, 1},
                    detail::ComponentView<Real>{all, 3, 2}};
        m_points_interleaved = true;
        return *this;
    }

    /// A scalar field, one value per point (e.g. damage [-]).
    template <RealView V>
    PointData& add_scalar(std::string name, V&& values)
    {
        using T = std::remove_cv_t<std::ranges::range_value_t<V>>;
        detail::TypedArray<T> array{{{detail::view_of(values)}}, {0}};
        return add(std::move(name), detail::FieldKind::scalar, false, std::move(array));
    }

    /// A 3-component vector field from three SoA arrays (e.g. velocity [m/s]).
    /// The three arrays must have the same value type.
    template <RealView X, RealView Y, RealView Z>
        requires(std::same_as<std::ranges::range_value_t<X>, std::ranges::range_value_t<Y>> &&
                 std::same_as<std::ranges::range_value_t<X>, std::ranges::range_value_t<Z>>)
    PointData& add_vector(std::string name, X&& x, Y&& y, Z&& z)
    {
        using T = std::remove_cv_t<std::ranges::range_value_t<X>>;
        detail::TypedArray<T> array{{{detail::view_of(x)}, {detail::view_of(y)}, {detail::view_of(z)}},
                                    {0, 1, 2}};
        return add(std::move(name), detail::FieldKind::vector, false, std::move(array));
    }

    /// A 3-component vector field from one interleaved array of length 3n.
    template <RealView XYZ>
    PointData& add_vector(std::string name, XYZ&& xyz)
    {
        using T = std::remove_cv_t<std::ranges::range_value_t<XYZ>>;
        const auto all = detail::view_of(xyz);
        detail::TypedArray<T> array{{{all, 3, 0}, {all, 3, 1}, {all, 3, 2}}, {0, 1, 2}};
        return add(std::move(name), detail::FieldKind::vector, true, std::move(array));
    }

    /// A symmetric tensor field from its six SoA components in the order
    /// xx, yy, zz, xy, yz, xz (e.g. stress [Pa]). Written as 9 components,
    /// the full matrix row by row (xx xy xz, xy yy yz, xz yz zz), which
    /// ParaView treats as a tensor (eigenvalues, von Mises via Calculator...).
    template <RealView XX, RealView YY, RealView ZZ, RealView XY, RealView YZ, RealView XZ>
        requires(std::same_as<std::ranges::range_value_t<XX>, std::ranges::range_value_t<YY>> &&
                 std::same_as<std::ranges::range_value_t<XX>, std::ranges::range_value_t<ZZ>> &&
                 std::same_as<std::ranges::range_value_t<XX>, std::ranges::range_value_t<XY>> &&
                 std::same_as<std::ranges::range_value_t<XX>, std::ranges::range_value_t<YZ>> &&
                 std::same_as<std::ranges::range_value_t<XX>, std::ranges::range_value_t<XZ>>)
    PointData& add_tensor(std::string name, XX&& xx, YY&& yy, ZZ&& zz, XY&& xy, YZ&& yz, XZ&& xz)
    {
        using T = std::remove_cv_t<std::ranges::range_value_t<XX>>;
        detail::TypedArray<T> array{{{detail::view_of(xx)},
                                     {detail::view_of(yy)},
                                     {detail::view_of(zz)},
                                     {detail::view_of(xy)},
                                     {detail::view_of(yz)},
                                     {detail::view_of(xz)}},
                                    std::vector<std::size_t>(detail::symmetric_to_full.begin(), detail::symmetric_to_full.end())};
        return add(std::move(name), detail::FieldKind::tensor, false, std::move(array));
    }

    /// An integer field, one `std::int32_t` per point (e.g. material or
    /// grain id, number of intact bonds).
    template <ContiguousView<std::int32_t> V>
    PointData& add_int(std::string name, V&& values)
    {
        detail::TypedArray<std::int32_t> array{{{detail::view_of(values)}}, {0}};
        return add(std::move(name), detail::FieldKind::integer, false, std::move(array));
    }

    /// The point count n implied by the points given so far (0 if none).
    [[nodiscard]] std::size_t size() const noexcept
    {
        return m_points_interleaved ? m_points[0].data.size() / 3 : m_points[0].data.size();
    }

    /// The point coordinates as components (implementation detail of
    /// `write_vtu`).
    [[nodiscard]] const std::array<detail::ComponentView<Real>, 3>& point_components() const noexcept
    {
        return m_points;
    }
    /// True when the points were given interleaved.
    [[nodiscard]] bool points_interleaved() const noexcept { return m_points_interleaved; }
    /// The fields in the order they were added (implementation detail of
    /// `write_vtu`).
    [[nodiscard]] const std::vector<detail::NamedArray>& fields() const noexcept { return m_fields; }

private:
    template <class T>
    PointData& add(std::string name, detail::FieldKind kind, bool interleaved, detail::TypedArray<T> array)
    {
        if (name.empty()) {
            throw InvalidArgument("pdem::io::PointData field name", "''", "must not be empty");
        }
        if (name == "Points" || std::ranges::any_of(m_fields, [&](const auto& f) { return f.name == name; })) {
            throw InvalidArgument("pdem::io::PointData field name", "'" + name + "'", "is given twice (or is the reserved 'Points')");
        }
        m_fields.push_back({std::move(name), kind, interleaved, detail::AnyArray(std::move(array))});
        return *this;
    }

    std::array<detail::ComponentView<Real>, 3> m_points{};
    bool m_points_interleaved = false;
    std::vector<detail::NamedArray> m_fields;
};

namespace detail {

/// Checks that every input component of `array` covers n tuples.
template <class T>
void check_size(const std::filesystem::path& path, const std::string& name, bool interleaved,
                const TypedArray<T>& array, std::size_t n)
{
    static constexpr std::array<std::string_view, 6> vector_names = {"x", "y", "z", "", "", ""};
    static constexpr std::array<std::string_view, 6> tensor_names = {"xx", "yy", "zz", "xy", "yz", "xz"};
    if (interleaved) {
        const std::size_t size = array.inputs[0].data.size();
        if (size != 3 * n) {
            throw IoError(path, "pdem::io::write_vtu(" + quoted(path) + "): field '" + name +
                                     "' (interleaved xyz) has " + std::to_string(size) +
                                     " values but 3 x " + std::to_string(n) + " points need " +
                                     std::to_string(3 * n));
        }
        return;
    }
    for (std::size_t c = 0; c < array.inputs.size(); ++c) {
        const std::size_t size = array.inputs[c].data.size();
        if (size == n) {
            continue;
        }
        std::string which;
        if (array.inputs.size() == 3) {
            which = std::string(" component ") + std::string(vector_names[c]);
        }
        else if (array.inputs.size() == 6) {
            which = std::string(" component ") + std::string(tensor_names[c]);
        }
        throw IoError(path, "pdem::io::write_vtu(" + quoted(path) + "): field '" + name + "'" + which +
                                 " has " + std::to_string(size) + " values but there are " + std::to_string(n) +
                                 " points");
    }
}

/// Writes tuples [0, n) of `array` as raw native bytes, gathering SoA
/// components into a bounded buffer so memory stays O(1) in n.
template <class T>
void write_raw(std::ofstream& out, const TypedArray<T>& array, std::size_t n)
{
    const std::size_t comps = array.output_map.size();
    if (comps == 1 && array.inputs[0].stride == 1) {
        out.write(reinterpret_cast<const char*>(array.inputs[0].data.data()),
                  static_cast<std::streamsize>(n * sizeof(T)));
        return;
    }
    if (comps == 3 && array.inputs.size() == 3 && array.inputs[0].stride == 3 &&
        array.inputs[0].data.data() == array.inputs[1].data.data()) {
        // Interleaved xyz is already the file layout.
        out.write(reinterpret_cast<const char*>(array.inputs[0].data.data()),
                  static_cast<std::streamsize>(3 * n * sizeof(T)));
        return;
    }
    constexpr std::size_t chunk_tuples = 4096;
    std::vector<T> buffer(chunk_tuples * comps);
    for (std::size_t begin = 0; begin < n; begin += chunk_tuples) {
        const std::size_t end = std::min(n, begin + chunk_tuples);
        std::size_t k = 0;
        for (std::size_t i = begin; i < end; ++i) {
            for (const std::size_t input : array.output_map) {
                const ComponentView<T>& c = array.inputs[input];
                buffer[k++] = c.data[i * c.stride + c.offset];
            }
        }
        out.write(reinterpret_cast<const char*>(buffer.data()), static_cast<std::streamsize>(k * sizeof(T)));
    }
}

/// Writes tuples [0, n) of `array` as text, one tuple a line.
template <class T>
void write_ascii(std::ofstream& out, const TypedArray<T>& array, std::size_t n)
{
    std::string text;
    for (std::size_t i = 0; i < n; ++i) {
        text += "          ";
        bool first = true;
        for (const std::size_t input : array.output_map) {
            if (!first) {
                text += ' ';
            }
            first = false;
            const ComponentView<T>& c = array.inputs[input];
            append_number(text, c.data[i * c.stride + c.offset]);
        }
        text += '\n';
        if (text.size() > (1u << 16)) {
            out.write(text.data(), static_cast<std::streamsize>(text.size()));
            text.clear();
        }
    }
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

/// The cell arrays of n vertex cells: connectivity 0..n-1, offsets 1..n,
/// types all VTK_VERTEX (1). `Index` is Int32 when n fits, else Int64.
template <class Index>
struct VertexCells {
    std::vector<Index> iota;  // 0..n; connectivity is [0,n), offsets is [1,n]
    std::vector<std::uint8_t> types;

    explicit VertexCells(std::size_t n) : iota(n + 1), types(n, std::uint8_t{1})
    {
        for (std::size_t i = 0; i <= n; ++i) {
            iota[i] = static_cast<Index>(i);
        }
    }
};

template <class T>
TypedArray<T> plain_array(std::span<const T> data)
{
    return TypedArray<T>{{{data}}, {0}};
}

// The XML declaration and the <VTKFile> start tag of a file of `type`.
inline std::string vtk_file_header(const char* type)
{
    std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"";
    xml += type;
    xml += "\" version=\"1.0\" byte_order=\"";
    xml += std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
    xml += "\" header_type=\"UInt64\">\n";
    return xml;
}

template <class Real, class Index>
void write_vtu_body(std::ofstream& out, const PointData<Real>& data, VtuEncoding encoding, std::size_t n)
{
    const VertexCells<Index> cells(n);
    const std::span<const Index> all(cells.iota);
    const TypedArray<Index> connectivity = plain_array(all.first(n));
    const TypedArray<Index> offsets = plain_array(all.subspan(1, n));
    const TypedArray<std::uint8_t> types = plain_array(std::span<const std::uint8_t>(cells.types));
    const TypedArray<Real> points{
        std::vector<ComponentView<Real>>(data.point_components().begin(), data.point_components().end()), {0, 1, 2}};

    const bool raw = encoding == VtuEncoding::raw_binary;
    std::uint64_t offset = 0;
    std::string xml = vtk_file_header("UnstructuredGrid");
    xml += "  <UnstructuredGrid>\n";
    xml += "    <Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfCells=\"" + std::to_string(n) + "\">\n";

    // Opens a DataArray element; for raw binary it is self-closing and its
    // bytes go to the appended block, for ascii the values follow inline.
    auto open_array = [&](std::string_view name, std::string_view type, std::size_t components,
                          std::size_t value_size, std::span<const std::string_view> component_names) {
        xml += "        <DataArray type=\"";
        xml += type;
        xml += "\" Name=\"";
        append_xml_escaped(xml, name);
        xml += "\" NumberOfComponents=\"" + std::to_string(components) + "\"";
        for (std::size_t c = 0; c < component_names.size(); ++c) {
            xml += " ComponentName" + std::to_string(c) + "=\"";
            xml += component_names[c];
            xml += "\"";
        }
        if (raw) {
            xml += " format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
            offset += sizeof(std::uint64_t) + static_cast<std::uint64_t>(n) * components * value_size;
        }
        else {
            xml += " format=\"ascii\">\n";
        }
    };
    auto flush_xml = [&] {
        out.write(xml.data(), static_cast<std::streamsize>(xml.size()));
        xml.clear();
    };
    auto put_array = [&](const auto& array) {
        if (!raw) {
            flush_xml();
            write_ascii(out, array, n);
            xml += "        </DataArray>\n";
        }
    };

    static constexpr std::array<std::string_view, 9> tensor_components = {"XX", "XY", "XZ", "YX", "YY",
                                                                          "YZ", "ZX", "ZY", "ZZ"};
    // Name the first field of each kind as the active one so ParaView colours
    // and glyphs by something sensible on open.
    std::string active;
    auto activate = [&](std::string_view attribute, detail::FieldKind kind) {
        for (const auto& f : data.fields()) {
            if (f.kind == kind) {
                active += " ";
                active += attribute;
                active += "=\"";
                append_xml_escaped(active, f.name);
                active += "\"";
                return;
            }
        }
    };
    activate("Scalars", detail::FieldKind::scalar);
    activate("Vectors", detail::FieldKind::vector);
    activate("Tensors", detail::FieldKind::tensor);
    xml += "      <PointData" + active + ">\n";
    for (const auto& field : data.fields()) {
        std::visit(
            [&](const auto& array) {
                using T = typename std::remove_cvref_t<decltype(array)>::value_type_tag;
                const std::size_t comps = array.output_map.size();
                const std::span<const std::string_view> names =
                    comps == 9 ? std::span<const std::string_view>(tensor_components)
                               : std::span<const std::string_view>();
                open_array(field.name, vtk_type_name<T>(), comps, sizeof(T), names);
                put_array(array);
            },
            field.array);
    }
    xml += "      </PointData>\n";
    xml += "      <Points>\n";
    open_array("Points", vtk_type_name<Real>(), 3, sizeof(Real), {});
    put_array(points);
    xml += "      </Points>\n";
    xml += "      <Cells>\n";
    open_array("connectivity", vtk_type_name<Index>(), 1, sizeof(Index), {});
    put_array(connectivity);
    open_array("offsets", vtk_type_name<Index>(), 1, sizeof(Index), {});
    put_array(offsets);
    open_array("types", vtk_type_name<std::uint8_t>(), 1, sizeof(std::uint8_t), {});
    put_array(types);
    xml += "      </Cells>\n";
    xml += "    </Piece>\n";
    xml += "  </UnstructuredGrid>\n";
    if (!raw) {
        xml += "</VTKFile>\n";
        flush_xml();
        return;
    }
    xml += "  <AppendedData encoding=\"raw\">\n   _";
    flush_xml();

    // The appended block, in the order of the offsets above.
    auto put_raw = [&](const auto& array) {
        using T = typename std::remove_cvref_t<decltype(array)>::value_type_tag;
        const std::uint64_t bytes = static_cast<std::uint64_t>(n) * array.output_map.size() * sizeof(T);
        out.write(reinterpret_cast<const char*>(&bytes), sizeof bytes);
        write_raw(out, array, n);
    };
    for (const auto& field : data.fields()) {
        std::visit(put_raw, field.array);
    }
    put_raw(points);
    put_raw(connectivity);
    put_raw(offsets);
    put_raw(types);
    xml += "\n  </AppendedData>\n</VTKFile>\n";
    flush_xml();
}

}  // namespace detail

/// Writes `data` to `path` as a VTK XML UnstructuredGrid file with one
/// VTK_VERTEX cell per point.
///
/// The file is written to `<path>.tmp` and renamed over `path`, so a reader
/// or a killed run never sees a partial file. The parent directory must
/// exist (it is not created).
///
/// Throws `pdem::IoError`
/// - naming `path` when it cannot be opened, written or renamed;
/// - naming the field and both sizes when a field's length disagrees with
///   the point count (or the SoA coordinate arrays disagree with each
///   other); nothing is written then.
template <IoReal Real>
void write_vtu(const std::filesystem::path& path, const PointData<Real>& data,
               VtuEncoding encoding = VtuEncoding::raw_binary)
{
    const auto& points = data.point_components();
    const std::size_t n = data.size();
    if (data.points_interleaved()) {
        if (points[0].data.size() % 3 != 0) {
            throw IoError(path, "pdem::io::write_vtu(" + detail::quoted(path) +
                                     "): interleaved points have " + std::to_string(points[0].data.size()) +
                                     " values, not a multiple of 3");
        }
    }
    else {
        static constexpr std::array<std::string_view, 3> axis = {"x", "y", "z"};
        for (std::size_t c = 1; c < 3; ++c) {
            if (points[c].data.size() != n) {
                throw IoError(path, "pdem::io::write_vtu(" + detail::quoted(path) + "): points " +
                                         std::string(axis[c]) + " has " + std::to_string(points[c].data.size()) +
                                         " values but points x has " + std::to_string(n));
            }
        }
    }
    for (const auto& field : data.fields()) {
        std::visit([&](const auto& array) { detail::check_size(path, field.name, field.interleaved, array, n); },
                   field.array);
    }
    detail::write_atomically("pdem::io::write_vtu", path, [&](std::ofstream& out) {
        if (n <= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() - 1)) {
            detail::write_vtu_body<Real, std::int32_t>(out, data, encoding, n);
        }
        else {
            detail::write_vtu_body<Real, std::int64_t>(out, data, encoding, n);
        }
    });
}

/// Writes the index `.pvtu` (VTK XML PUnstructuredGrid) of a frame whose
/// points are split into the `.vtu` files `pieces` (written by write_vtu,
/// one per rank of a distributed run), so that ParaView opens them as one
/// data set. `data` declares the fields (names, types, components): any
/// piece's PointData, with the same fields in the same order. Piece file
/// names are written relative to the index's directory. Atomic like
/// write_vtu; throws pdem::IoError naming `path`.
template <IoReal Real>
void write_pvtu(const std::filesystem::path& path, const PointData<Real>& data,
                std::span<const std::filesystem::path> pieces)
{
    std::string xml = detail::vtk_file_header("PUnstructuredGrid");
    xml += "  <PUnstructuredGrid GhostLevel=\"0\">\n";
    xml += "    <PPointData>\n";
    for (const auto& field : data.fields()) {
        std::visit(
            [&](const auto& array) {
                using T = typename std::remove_cvref_t<decltype(array)>::value_type_tag;
                xml += "      <PDataArray type=\"";
                xml += detail::vtk_type_name<T>();
                xml += "\" Name=\"";
                detail::append_xml_escaped(xml, field.name);
                xml += "\" NumberOfComponents=\"" + std::to_string(array.output_map.size()) + "\"/>\n";
            },
            field.array);
    }
    xml += "    </PPointData>\n";
    xml += "    <PPoints>\n      <PDataArray type=\"";
    xml += detail::vtk_type_name<Real>();
    xml += "\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
    for (const auto& piece : pieces) {
        xml += "    <Piece Source=\"";
        detail::append_xml_escaped(xml, piece.filename().string());
        xml += "\"/>\n";
    }
    xml += "  </PUnstructuredGrid>\n</VTKFile>\n";
    detail::write_atomically("pdem::io::write_pvtu", path,
                             [&](std::ofstream& out) { out.write(xml.data(), std::streamsize(xml.size())); });
}

}  // namespace pdem::io
