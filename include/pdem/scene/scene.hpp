#pragma once
/// A scene: bodies discretised on a cubic lattice, plus pre-cracks.

#include <pdem/errors.hpp>
#include <pdem/geometry/polygon.hpp>
#include <pdem/geometry/shapes.hpp>
#include <pdem/scene/material.hpp>
#include <pdem/search/cell_grid.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace pdem {

namespace detail {

/// Node indices by cubic cell of a given edge, in a hash map, for the
/// scene's overlap checks against DEM spheres: one query costs the cells
/// within reach, whatever the number of nodes, so adding n spheres is O(n)
/// (it was O(n^2): 128,000 spheres took 94 s, now 0.14 s). Not CellGrid,
/// which is built once over a fixed set of points: add_sphere checks each
/// sphere against those before it, so this grid takes points one at a
/// time. Cells whose keys collide share a bucket, which only adds
/// candidates to a distance test.
class PointHash {
public:
  explicit PointHash(double edge = 1.0) : m_edge(edge) {}
  double edge() const noexcept { return m_edge; }
  bool empty() const noexcept { return m_cells.empty(); }
  /// Drops every entry and sets a new edge [m].
  void reset(double edge) {
    m_edge = edge;
    m_cells.clear();
  }
  void insert(const Vec3d& p, index_t i) { m_cells[key(cell(p[0]), cell(p[1]), cell(p[2]))].push_back(i); }
  /// Calls f(i) for every entry in a cell that meets the cube of half-edge
  /// `reach` [m] around p (possibly more than once after a key collision).
  template <class F>
  void visit(const Vec3d& p, double reach, F&& f) const {
    if (m_cells.empty()) return;
    std::int64_t lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = cell(p[k] - reach);
      hi[k] = cell(p[k] + reach);
    }
    for (std::int64_t cz = lo[2]; cz <= hi[2]; ++cz)
      for (std::int64_t cy = lo[1]; cy <= hi[1]; ++cy)
        for (std::int64_t cx = lo[0]; cx <= hi[0]; ++cx) {
          const auto it = m_cells.find(key(cx, cy, cz));
          if (it == m_cells.end()) continue;
          for (const index_t i : it->second) f(i);
        }
  }

private:
  std::int64_t cell(double v) const noexcept {
    return std::int64_t(std::clamp(std::floor(v / m_edge), -4.0e15, 4.0e15));
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) noexcept {
    return std::uint64_t(x) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(y) * 0xC2B2AE3D27D4EB4Full ^
           std::uint64_t(z) * 0x165667B19E3779F9ull;
  }
  double m_edge;
  std::unordered_map<std::uint64_t, std::vector<index_t>> m_cells;
};

}  // namespace detail

/// One body of a scene: a contiguous range of nodes with one material.
struct Body {
  int id = 0;               ///< body id (index in Scene::bodies())
  std::string name;         ///< user label
  Material material;        ///< material of every node of the body
  index_t first = 0;        ///< first node index
  index_t count = 0;        ///< number of nodes
  Aabb bounds;              ///< bounding box of the node centres [m]
  /// True for a DEM sphere (Scene::add_sphere): one node of its own
  /// radius, volume and mass, no bonds.
  bool sphere = false;
};

/// Geometry of a simulation before any physics: node reference positions on
/// a cell-centred cubic lattice of spacing `h` (docs/model.md 1), the body each
/// node belongs to, and the pre-crack polygons. Every lattice node owns the
/// volume h^3 and touches others as a sphere of diameter h; a DEM sphere
/// (add_sphere) is a node of its own radius and volume. Bodies never share
/// a node: two bodies whose node spheres would overlap are rejected.
class Scene {
public:
  /// @param h lattice spacing [m]
  explicit Scene(double h) : m_h(h), m_max_radius(0.5 * h), m_lattice(h) { detail::require_positive("Scene.h", h); }

  /// Adds a body made of every lattice node whose centre lies inside `shape`.
  /// The lattice is anchored at `shape.anchor()` and cell-centred: along each
  /// axis nodes sit at anchor + (k + 1/2) h when the bounding box spans an
  /// even number of spacings about the anchor and at anchor + k h when odd,
  /// so a box of n h gets n nodes whose cells tile it, none on a face.
  /// @return the body id
  template <Shape S>
  int add_body(const S& shape, const Material& material, std::string name = {}) {
    material.validate();
    const Aabb b = shape.bounds();
    const Vec3d a = shape.anchor();
    int lo[3], hi[3];
    double off[3];
    for (int k = 0; k < 3; ++k) {
      off[k] = std::llround(2.0 * (a[k] - b.lo[k]) / m_h) % 2 == 0 ? 0.5 : 0.0;
      lo[k] = int(std::floor((b.lo[k] - a[k]) / m_h - off[k]));
      hi[k] = int(std::ceil((b.hi[k] - a[k]) / m_h - off[k]));
    }
    Body body;
    body.id = int(m_bodies.size());
    body.name = name.empty() ? "body" + std::to_string(body.id) : std::move(name);
    body.material = material;
    body.first = index_t(m_x.size());
    body.bounds = {Vec3d::Constant(1e300), Vec3d::Constant(-1e300)};
    for (int kz = lo[2]; kz <= hi[2]; ++kz)
      for (int ky = lo[1]; ky <= hi[1]; ++ky)
        for (int kx = lo[0]; kx <= hi[0]; ++kx) {
          const Vec3d p = a + m_h * Vec3d(kx + off[0], ky + off[1], kz + off[2]);
          if (!shape.contains(p)) continue;
          m_x.push_back(p.x());
          m_y.push_back(p.y());
          m_z.push_back(p.z());
          m_body.push_back(body.id);
          m_radius.push_back(0.5 * m_h);
          m_volume.push_back(m_h * m_h * m_h);
          body.bounds.lo = body.bounds.lo.cwiseMin(p);
          body.bounds.hi = body.bounds.hi.cwiseMax(p);
        }
    body.count = index_t(m_x.size()) - body.first;
    detail::require(body.count > 0, ("Scene.add_body(" + body.name + ").nodes").c_str(), 0,
                    "the shape contains no lattice node: the body is empty (shape smaller than h?)");
    try {
      check_overlap(body);
    } catch (...) {
      // A rejected body leaves the scene as it was (no orphan nodes).
      m_x.resize(std::size_t(body.first));
      m_y.resize(std::size_t(body.first));
      m_z.resize(std::size_t(body.first));
      m_body.resize(std::size_t(body.first));
      m_radius.resize(std::size_t(body.first));
      m_volume.resize(std::size_t(body.first));
      throw;
    }
    m_bodies.push_back(std::move(body));
    return m_bodies.back().id;
  }

  /// Adds a DEM sphere: a body of one node at `centre` [m] with its own
  /// `radius` [m], the volume 4/3 pi r^3 (so the mass rho V and the moment
  /// of inertia 2/5 m r^2 of a solid sphere) and no bonds. It touches lattice
  /// nodes, other spheres and walls through the solver's contact law, with
  /// the effective radius and mass of the pair (docs/model.md 3). Throws
  /// pdem::InvalidArgument for a radius that is not positive and finite, or
  /// a sphere overlapping a node sphere of another body. The overlap check
  /// goes through hashed cells: its cost does not grow with the number of
  /// nodes (bench/bench_scene.cpp).
  /// @return the body id
  int add_sphere(const Vec3d& centre, double radius, const Material& material, std::string name = {}) {
    material.validate();
    detail::require(centre.allFinite(), "Scene.add_sphere.centre", centre.transpose(), "must be finite");
    detail::require_positive("Scene.add_sphere.radius", radius);
    Body body;
    body.id = int(m_bodies.size());
    body.name = name.empty() ? "sphere" + std::to_string(body.id) : std::move(name);
    body.material = material;
    body.first = index_t(m_x.size());
    body.count = 1;
    body.bounds = {centre, centre};
    body.sphere = true;
    check_new_sphere(body.name, centre, radius);
    m_x.push_back(centre.x());
    m_y.push_back(centre.y());
    m_z.push_back(centre.z());
    m_body.push_back(body.id);
    m_radius.push_back(radius);
    m_volume.push_back(4.0 / 3.0 * 3.14159265358979323846 * radius * radius * radius);
    m_max_radius = std::max(m_max_radius, radius);
    m_sphere_rmax = std::max(m_sphere_rmax, radius);
    m_spheres.insert(centre, body.first);
    m_bodies.push_back(std::move(body));
    return m_bodies.back().id;
  }

  /// Adds a pre-crack: every bond whose reference segment crosses `p` is
  /// broken before the first step (docs/model.md 2.4).
  void add_precrack(const Polygon& p) { m_cracks.push_back(p); }

  double h() const noexcept { return m_h; }
  /// Volume owned by every lattice node, h^3 [m^3].
  double node_volume() const noexcept { return m_h * m_h * m_h; }
  /// Volume of each node [m^3]: h^3 on the lattice, 4/3 pi r^3 for a sphere.
  const std::vector<double>& volume() const noexcept { return m_volume; }
  /// Contact radius of each node [m]: h/2 on the lattice, its own for a sphere.
  const std::vector<double>& radius() const noexcept { return m_radius; }
  /// Largest contact radius [m] (h/2 without spheres larger than that).
  double max_radius() const noexcept { return m_max_radius; }
  std::size_t num_nodes() const noexcept { return m_x.size(); }
  const std::vector<Body>& bodies() const noexcept { return m_bodies; }
  const std::vector<Polygon>& precracks() const noexcept { return m_cracks; }
  /// Reference positions [m], structure of arrays.
  const std::vector<double>& x() const noexcept { return m_x; }
  const std::vector<double>& y() const noexcept { return m_y; }
  const std::vector<double>& z() const noexcept { return m_z; }
  Vec3d position(std::size_t i) const { return {m_x[i], m_y[i], m_z[i]}; }
  /// Body id of each node.
  const std::vector<int>& body_of() const noexcept { return m_body; }

private:
  // Two nodes of different bodies closer than the sum of their radii (h on
  // the lattice) would be overlapping spheres at t = 0: a geometry error,
  // not a contact.
  void check_overlap(const Body& nb) const {
    if (!m_spheres.empty()) {  // its nodes against the spheres (hashed)
      const std::string where = "Scene.add_body(" + nb.name + ")";
      for (index_t i = nb.first; i < nb.first + nb.count; ++i)
        check_against(m_spheres, where, position(std::size_t(i)), 0.5 * m_h, m_sphere_rmax);
    }
    for (const Body& ob : m_bodies) {
      if (ob.sphere) continue;
      const Aabb grown{ob.bounds.lo - Vec3d::Constant(m_h), ob.bounds.hi + Vec3d::Constant(m_h)};
      if (!grown.overlaps(nb.bounds)) continue;
      std::vector<index_t> ids(std::size_t(ob.count));
      for (index_t k = 0; k < ob.count; ++k) ids[std::size_t(k)] = ob.first + k;
      auto x = [this](index_t i) {
        const std::size_t k = std::size_t(i);
        return std::array<double, 3>{m_x[k], m_y[k], m_z[k]};
      };
      CellGrid grid;
      grid.build(ids, x, m_h, false, nullptr);
      const double tol = m_h * (1.0 - 1e-9);
      for (index_t i = nb.first; i < nb.first + nb.count; ++i) {
        const Vec3d p = position(std::size_t(i));
        if (!grown.contains(p)) continue;
        const double pd[3] = {p.x(), p.y(), p.z()};
        grid.visit(pd, [&](index_t j) {
          const double d = (position(std::size_t(j)) - p).norm();
          if (d < tol)
            throw InvalidArgument("Scene.add_body(" + nb.name + ")", "overlaps body '" + ob.name + "'",
                                  "node spheres at distance " + detail::to_text(d) + " m < h = " +
                                      detail::to_text(m_h) + " m; bodies must not overlap (move them apart by at least h)");
        });
      }
    }
  }

  // A new sphere against the spheres and the lattice nodes already in the
  // scene, through the two hashes: the spheres' (edge at least twice the
  // largest radius, rebuilt when a larger sphere comes) and the lattice
  // nodes' (edge h, filled with the bodies added since the last sphere).
  void check_new_sphere(const std::string& name, const Vec3d& c, double r) {
    if (2.0 * r > m_spheres.edge() || m_spheres.empty()) {
      const double edge = std::max(4.0 * r, m_spheres.empty() ? 0.0 : 2.0 * m_spheres.edge());
      if (edge != m_spheres.edge()) {
        m_spheres.reset(edge);
        for (const Body& b : m_bodies)
          if (b.sphere) m_spheres.insert(position(std::size_t(b.first)), b.first);
      }
    }
    for (; m_lattice_hashed < m_bodies.size(); ++m_lattice_hashed) {
      const Body& b = m_bodies[m_lattice_hashed];
      if (b.sphere) continue;
      for (index_t i = b.first; i < b.first + b.count; ++i) m_lattice.insert(position(std::size_t(i)), i);
    }
    const std::string where = "Scene.add_sphere(" + name + ")";
    check_against(m_lattice, where, c, r, 0.5 * m_h);
    check_against(m_spheres, where, c, r, m_sphere_rmax);
  }

  // A node sphere at c of radius r against the entries of `hash`, whose
  // radii are at most rmax: two closer than the sum of their radii are
  // overlapping bodies.
  void check_against(const detail::PointHash& hash, const std::string& where, const Vec3d& c, double r,
                     double rmax) const {
    hash.visit(c, r + rmax, [&](index_t j) {
      const std::size_t k = std::size_t(j);
      const double d = (position(k) - c).norm(), lim = r + m_radius[k];
      if (d < lim * (1.0 - 1e-9))
        throw InvalidArgument(where, "overlaps body '" + m_bodies[std::size_t(m_body[k])].name + "'",
                              "node spheres at distance " + detail::to_text(d) + " m < the sum of their radii " +
                                  detail::to_text(lim) + " m; bodies must not overlap");
    });
  }

  double m_h;
  double m_max_radius;
  std::vector<double> m_radius, m_volume;
  std::vector<double> m_x, m_y, m_z;
  std::vector<int> m_body;
  std::vector<Body> m_bodies;
  std::vector<Polygon> m_cracks;
  // Overlap checks against DEM spheres (check_new_sphere, check_overlap).
  detail::PointHash m_spheres;               // sphere nodes
  double m_sphere_rmax = 0.0;                // largest sphere radius [m]
  detail::PointHash m_lattice{1.0};          // lattice nodes of m_bodies[0, m_lattice_hashed)
  std::size_t m_lattice_hashed = 0;
};

}  // namespace pdem
