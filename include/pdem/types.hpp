#pragma once
/// Basic types: indices, small vectors and structure-of-arrays fields.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace pdem {

/// Local node index (into the solver's arrays) and bond index type.
using index_t = std::int32_t;
/// Global node id: unique across bodies and, later, across MPI ranks.
using gid_t = std::int64_t;
/// Offset into compressed bond rows.
using offset_t = std::int64_t;

/// Geometry is always described in double precision [m].
using Vec3d = Eigen::Vector3d;

/// Structure-of-arrays 3-vector field: one contiguous array per component,
/// so the node and bond loops vectorise.
template <class T>
struct Field3 {
  std::vector<T> x, y, z;

  void resize(std::size_t n, T value = T(0)) {
    x.assign(n, value);
    y.assign(n, value);
    z.assign(n, value);
  }
  std::size_t size() const noexcept { return x.size(); }
  Vec3d get(std::size_t i) const { return {double(x[i]), double(y[i]), double(z[i])}; }
  void set(std::size_t i, const Vec3d& v) {
    x[i] = T(v.x());
    y[i] = T(v.y());
    z[i] = T(v.z());
  }
  std::vector<T>& operator[](int c) { return c == 0 ? x : (c == 1 ? y : z); }
  const std::vector<T>& operator[](int c) const { return c == 0 ? x : (c == 1 ? y : z); }
};

}  // namespace pdem
