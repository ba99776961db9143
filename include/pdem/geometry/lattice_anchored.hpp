#pragma once
/// A shape whose node lattice is centred so that an extent of n spacings
/// holds exactly n node layers, symmetric about the shape's centre, with no
/// node centre on the boundary (where the node count would depend on
/// round-off): the anchor of the lattice is moved by h/2 along each axis
/// whose extent is an odd number of spacings.

#include <pdem/errors.hpp>
#include <pdem/geometry/shapes.hpp>

#include <cmath>
#include <utility>

namespace pdem {

/// `shape` with its own lattice anchor: satisfies Shape, so
/// Scene::add_body() accepts it in place of the shape.
template <Shape Sh>
struct LatticeAnchored {
  Sh shape;              ///< the body's shape
  Vec3d lattice_anchor;  ///< the point the node lattice is centred on [m]

  bool contains(const Vec3d& p) const { return shape.contains(p); }
  Aabb bounds() const { return shape.bounds(); }
  Vec3d anchor() const { return lattice_anchor; }
};

/// `shape` on a lattice of spacing `h` [m] centred on `shape.anchor()`,
/// shifted by h/2 along each axis whose bounding-box extent rounds to an
/// odd number of spacings. E.g. a disc of diameter N h and thickness t gets
/// exactly N node layers across the diameter and round(t/h) across the
/// thickness for every N. Throws pdem::InvalidArgument unless h > 0.
template <Shape Sh>
LatticeAnchored<Sh> lattice_centred(Sh shape, double h) {
  detail::require_positive("lattice_centred.h", h);
  const Aabb b = shape.bounds();
  auto shift = [h](double extent) {
    const long n = std::lround(extent / h);
    return (n % 2 != 0) ? 0.5 * h : 0.0;
  };
  const Vec3d a = shape.anchor() + Vec3d(shift(b.hi.x() - b.lo.x()), shift(b.hi.y() - b.lo.y()),
                                         shift(b.hi.z() - b.lo.z()));
  return {std::move(shape), a};
}

static_assert(Shape<LatticeAnchored<Cylinder>>);

}  // namespace pdem
