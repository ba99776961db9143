#pragma once
/// Planar polygons: pre-cracks that cut every bond crossing them
/// (docs/model.md 2.4).

#include <pdem/errors.hpp>
#include <pdem/types.hpp>

#include <vector>

namespace pdem {

/// A planar, simple polygon in 3-D given by its vertices [m] in order.
class Polygon {
public:
  explicit Polygon(std::vector<Vec3d> vertices) : m_v(std::move(vertices)) {
    detail::require(m_v.size() >= 3, "Polygon.vertices.size()", m_v.size(), "a polygon needs at least 3 vertices");
    // Newell's normal: robust for any planar simple polygon.
    Vec3d n = Vec3d::Zero();
    for (std::size_t k = 0; k < m_v.size(); ++k) n += m_v[k].cross(m_v[(k + 1) % m_v.size()]);
    detail::require(n.norm() > 0.0, "Polygon.area", n.norm() / 2, "the polygon is degenerate");
    m_area = 0.5 * n.norm();
    m_n = n.normalized();
    m_p0 = m_v[0];
    double scale = 0.0;
    for (const auto& v : m_v) scale = std::max(scale, (v - m_p0).norm());
    for (const auto& v : m_v)
      detail::require(std::abs(m_n.dot(v - m_p0)) <= 1e-9 * scale, "Polygon.vertices", m_n.dot(v - m_p0),
                      "all vertices must lie in one plane (distance from the plane shown)");
    m_e1 = (std::abs(m_n.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY()).cross(m_n).normalized();
    m_e2 = m_n.cross(m_e1);
    for (const auto& v : m_v) m_uv.emplace_back((v - m_p0).dot(m_e1), (v - m_p0).dot(m_e2));
    m_box = {m_v[0], m_v[0]};
    for (const auto& v : m_v) {
      m_box.first = m_box.first.cwiseMin(v);
      m_box.second = m_box.second.cwiseMax(v);
    }
  }

  /// A rectangle centred at `c` spanned by the half-edge vectors `a` and `b`
  /// (vertices c±a±b) [m].
  static Polygon rectangle(const Vec3d& c, const Vec3d& a, const Vec3d& b) {
    return Polygon({c - a - b, c + a - b, c + a + b, c - a + b});
  }

  const Vec3d& normal() const noexcept { return m_n; }
  double area() const noexcept { return m_area; }
  const std::vector<Vec3d>& vertices() const noexcept { return m_v; }
  /// Bounding box of the vertices [m].
  const std::pair<Vec3d, Vec3d>& box() const noexcept { return m_box; }

  /// Signed distance of `p` from the polygon's plane [m].
  double signed_distance(const Vec3d& p) const { return m_n.dot(p - m_p0); }

  /// Does the segment a-b cross the polygon? A point on the plane counts as
  /// being on its positive side, so a segment with an end exactly on the plane
  /// is cut on one side only and the rule is deterministic.
  bool crosses(const Vec3d& a, const Vec3d& b) const {
    const double da = signed_distance(a), db = signed_distance(b);
    if ((da >= 0.0) == (db >= 0.0)) return false;
    const Vec3d p = a + (da / (da - db)) * (b - a);
    return inside_2d((p - m_p0).dot(m_e1), (p - m_p0).dot(m_e2));
  }

private:
  // Crossing-number test in the polygon's plane.
  bool inside_2d(double u, double v) const {
    bool in = false;
    for (std::size_t k = 0, l = m_uv.size() - 1; k < m_uv.size(); l = k++) {
      const auto& [uk, vk] = m_uv[k];
      const auto& [ul, vl] = m_uv[l];
      if ((vk > v) != (vl > v) && u < (ul - uk) * (v - vk) / (vl - vk) + uk) in = !in;
    }
    return in;
  }

  std::vector<Vec3d> m_v;
  std::vector<std::pair<double, double>> m_uv;
  Vec3d m_n, m_p0, m_e1, m_e2;
  double m_area = 0.0;
  std::pair<Vec3d, Vec3d> m_box;
};

}  // namespace pdem
