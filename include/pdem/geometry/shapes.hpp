#pragma once
/// Shapes that define which lattice nodes belong to a body.
///
/// A shape is anything that satisfies `pdem::Shape`: it answers whether a
/// point [m] lies inside it and gives an axis-aligned bounding box [m] that
/// encloses it. Node centres sit on a cell-centred cubic lattice anchored at
/// the shape's `anchor()` (docs/model.md 1), so a symmetric shape gets a
/// symmetric set of nodes.

#include <pdem/errors.hpp>
#include <pdem/types.hpp>

#include <concepts>
#include <utility>

namespace pdem {

/// Axis-aligned bounding box [m].
struct Aabb {
  Vec3d lo = Vec3d::Zero();
  Vec3d hi = Vec3d::Zero();
  bool contains(const Vec3d& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  bool overlaps(const Aabb& o) const {
    return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
  }
};

/// A region of space: `s.contains(p)`, `s.bounds()` and `s.anchor()` (the
/// point the node lattice is centred on, usually the shape's centre).
template <class S>
concept Shape = requires(const S& s, const Vec3d& p) {
  { s.contains(p) } -> std::convertible_to<bool>;
  { s.bounds() } -> std::convertible_to<Aabb>;
  { s.anchor() } -> std::convertible_to<Vec3d>;
};

/// Circular cylinder of any axis.
struct Cylinder {
  Vec3d center;       ///< centre of the cylinder [m]
  Vec3d axis;         ///< axis direction (normalised on construction)
  double radius;      ///< radius [m]
  double length;      ///< length along the axis [m]

  Cylinder(const Vec3d& c, const Vec3d& a, double r, double l) : center(c), axis(a), radius(r), length(l) {
    detail::require(a.norm() > 0.0, "Cylinder.axis", a.norm(), "must be a non-zero vector");
    detail::require_positive("Cylinder.radius", r);
    detail::require_positive("Cylinder.length", l);
    axis.normalize();
  }
  bool contains(const Vec3d& p) const {
    const Vec3d d = p - center;
    const double a = d.dot(axis);
    return std::abs(a) <= 0.5 * length && (d - a * axis).squaredNorm() <= radius * radius;
  }
  Aabb bounds() const {
    // Exact box of a cylinder: half-extent per axis e = |a_k| L/2 + R sqrt(1 - a_k^2).
    Vec3d e;
    for (int k = 0; k < 3; ++k)
      e[k] = std::abs(axis[k]) * 0.5 * length + radius * std::sqrt(std::max(0.0, 1.0 - axis[k] * axis[k]));
    return {center - e, center + e};
  }
  Vec3d anchor() const { return center; }
};

/// Axis-aligned box.
struct Box {
  Vec3d lo;  ///< lower corner [m]
  Vec3d hi;  ///< upper corner [m]
  Box(const Vec3d& l, const Vec3d& h) : lo(l), hi(h) {
    for (int k = 0; k < 3; ++k)
      detail::require(h[k] > l[k], "Box.hi - Box.lo", h[k] - l[k], "every extent must be > 0");
  }
  bool contains(const Vec3d& p) const { return Aabb{lo, hi}.contains(p); }
  Aabb bounds() const { return {lo, hi}; }
  Vec3d anchor() const { return 0.5 * (lo + hi); }
};

/// Sphere.
struct Sphere {
  Vec3d center;   ///< centre [m]
  double radius;  ///< radius [m]
  Sphere(const Vec3d& c, double r) : center(c), radius(r) { detail::require_positive("Sphere.radius", r); }
  bool contains(const Vec3d& p) const { return (p - center).squaredNorm() <= radius * radius; }
  Aabb bounds() const { return {center - Vec3d::Constant(radius), center + Vec3d::Constant(radius)}; }
  Vec3d anchor() const { return center; }
};

/// A user predicate `bool(const Vec3d&)` restricted to a bounding box.
template <class F>
  requires std::predicate<const F&, const Vec3d&>
struct PredicateShape {
  F inside;     ///< the predicate
  Aabb box;     ///< a box that encloses every point where `inside` is true [m]
  Vec3d centre; ///< lattice anchor [m]
  PredicateShape(F f, const Aabb& b) : inside(std::move(f)), box(b), centre(0.5 * (b.lo + b.hi)) {}
  bool contains(const Vec3d& p) const { return box.contains(p) && inside(p); }
  Aabb bounds() const { return box; }
  Vec3d anchor() const { return centre; }
};

static_assert(Shape<Cylinder>);
static_assert(Shape<Box>);
static_assert(Shape<Sphere>);

}  // namespace pdem
