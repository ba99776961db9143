// Pre-cracks (docs/model.md 2.4): exactly the bonds whose reference segment
// crosses the polygon are cut, both directions of each pair, checked against
// a segment-polygon intersection written independently here (plane from
// three vertices, winding angle in 3-D).
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace {

using pdem::Vec3d;

// Independent segment-polygon test. Returns +1 when the open segment a-b
// meets the polygon's interior, 0 when it does not, -1 when the answer is
// ambiguous (an end within `tol` of the plane).
int crosses(const std::vector<Vec3d>& poly, const Vec3d& a, const Vec3d& b, double tol) {
  const Vec3d n = (poly[1] - poly[0]).cross(poly[2] - poly[0]).normalized();
  const double da = n.dot(a - poly[0]), db = n.dot(b - poly[0]);
  if (std::abs(da) < tol || std::abs(db) < tol) return -1;
  if ((da > 0) == (db > 0)) return 0;
  const Vec3d q = a + (da / (da - db)) * (b - a);
  // Winding angle of the polygon seen from q, in its plane: 2 pi inside, 0 outside.
  double w = 0.0;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec3d e0 = poly[k] - q, e1 = poly[(k + 1) % poly.size()] - q;
    w += std::atan2(n.dot(e0.cross(e1)), e0.dot(e1));
  }
  return std::abs(w) > std::numbers::pi ? 1 : 0;
}

struct Count {
  long long cut = 0, expected = 0, mismatched = 0, asymmetric = 0, ambiguous = 0;
};

// Compares the solver's pre-cracked bonds with the independent test.
template <class S>
Count compare(const S& solver, const pdem::Scene& scene, const std::vector<std::vector<Vec3d>>& polys, double tol) {
  Count c;
  const auto& f = solver.families();
  const auto& hist = solver.bond_history();
  for (std::size_t i = 0; i < f.num_nodes(); ++i) {
    for (pdem::offset_t k = f.offsets[i]; k < f.offsets[i + 1]; ++k) {
      const auto j = std::size_t(f.neighbors[std::size_t(k)]);
      const bool cut = hist[std::size_t(k)] != 0;
      // The reverse bond j -> i.
      const auto rj = f.row(j);
      const auto kk = f.offsets[j] + (std::lower_bound(rj.begin(), rj.end(), pdem::index_t(i)) - rj.begin());
      c.asymmetric += (cut != (hist[std::size_t(kk)] != 0)) ? 1 : 0;
      int expect = 0;
      bool amb = false;
      for (const auto& p : polys) {
        const int r = crosses(p, scene.position(i), scene.position(j), tol);
        if (r < 0) amb = true;
        if (r > 0) expect = 1;
      }
      c.cut += cut;
      if (amb && !expect) {
        ++c.ambiguous;
        continue;
      }
      c.expected += expect;
      c.mismatched += (cut != bool(expect)) ? 1 : 0;
    }
  }
  return c;
}

using Law = pdem::Pmb<double>;

Law law_for(double h) { return Law(1e17, 0.01, 3 * h); }

}  // namespace

TEST_CASE("pre-crack: exactly the bonds crossing a tilted rectangle are cut, both directions (independent "
          "segment-polygon test)") {
  const double h = 1e-3;
  pdem::Scene s(h);
  s.add_body(pdem::Box(Vec3d(-8 * h, -5 * h, -8 * h), Vec3d(8 * h, 5 * h, 8 * h)), pdem::Material{});
  // 45 degrees in x-z, through the whole thickness (y), offset from the
  // lattice so no node lies on its plane and no bond grazes an edge.
  const Vec3d c(0.137 * h, 0.0, 0.0), a = Vec3d(1, 0, 1).normalized() * 4.31 * h, b(0, 6 * h, 0);
  const std::vector<Vec3d> poly{c - a - b, c + a - b, c + a + b, c - a + b};
  s.add_precrack(pdem::Polygon(poly));
  pdem::Solver<Law> solver(s, law_for(h), pdem::SolverConfig{});
  const Count r = compare(solver, s, {poly}, 1e-12);
  MESSAGE(r.cut << " directed bonds cut, " << r.expected << " expected, " << r.mismatched << " mismatched");
  CHECK(r.expected > 0);
  CHECK(r.ambiguous == 0);
  CHECK(r.mismatched == 0);
  CHECK(r.asymmetric == 0);
  CHECK(r.cut == r.expected);
}

TEST_CASE("pre-crack: a non-convex (L-shaped) polygon and a second crack in one body: exactly the crossing bonds") {
  const double h = 1e-3;
  pdem::Scene s(h);
  s.add_body(pdem::Box(Vec3d::Constant(-8 * h), Vec3d::Constant(8 * h)), pdem::Material{});
  // An L in a plane tilted about x, vertices listed so the first three span it.
  const Vec3d u = Vec3d(1, 0, 0), v = Vec3d(0, 1, 0.3).normalized(), o(0.21 * h, -0.33 * h, 0.41 * h);
  auto P = [&](double x, double y) { return Vec3d(o + x * h * u + y * h * v); };
  const std::vector<Vec3d> L{P(-5, -5), P(5, -5), P(5, -1), P(-1, -1), P(-1, 5), P(-5, 5)};
  const std::vector<Vec3d> tri{Vec3d(3.3, 2.1, -6) * h, Vec3d(3.3, 7.2, -6) * h, Vec3d(3.3, 2.1, 6) * h};
  s.add_precrack(pdem::Polygon(L));
  s.add_precrack(pdem::Polygon(tri));
  pdem::Solver<Law> solver(s, law_for(h), pdem::SolverConfig{});
  const Count r = compare(solver, s, {L, tri}, 1e-12);
  MESSAGE(r.cut << " directed bonds cut, " << r.expected << " expected");
  CHECK(r.expected > 0);
  CHECK(r.mismatched == 0);
  CHECK(r.asymmetric == 0);
  CHECK(r.cut == r.expected);
  // The notch of the L is not cut: a bond through the polygon's missing
  // quadrant stays intact (checked above by the winding test too).
  CHECK(crosses(L, P(2, 2) - 0.7 * h * u.cross(v), P(2, 2) + 0.7 * h * u.cross(v), 1e-12) == 0);
}

TEST_CASE("pre-crack: the paper's flaw through the DC specimen's centre: nodes lying on its plane are cut on one "
          "side only, every other bond exactly when it crosses") {
  // The 45 degree flaw through the centre contains lattice nodes (x = z): the
  // segments ending there are the ambiguous ones; each such node must be
  // attached to exactly one side of the crack.
  const double D = 0.05, t = 0.025, h = D / 20;
  pdem::Scene s(h);
  s.add_body(pdem::Cylinder(Vec3d::Zero(), Vec3d::UnitY(), 0.5 * D, t), pdem::Material{});
  const Vec3d a = Vec3d(1, 0, 1).normalized() * 0.0075, b(0, 0.5 * t + h, 0);
  const std::vector<Vec3d> poly{-a - b, a - b, a + b, -a + b};
  s.add_precrack(pdem::Polygon(poly));
  pdem::Solver<Law> solver(s, law_for(h), pdem::SolverConfig{});
  const double tol = 1e-9 * h;
  const Count r = compare(solver, s, {poly}, tol);
  MESSAGE(r.cut << " directed bonds cut, " << r.expected << " unambiguous expected, " << r.ambiguous
                << " ambiguous (an end on the plane)");
  CHECK(r.ambiguous > 0);
  CHECK(r.mismatched == 0);
  CHECK(r.asymmetric == 0);
  // Per on-plane node within the flaw: its cut bonds all go to one side.
  const Vec3d n = (poly[1] - poly[0]).cross(poly[2] - poly[0]).normalized();
  const auto& f = solver.families();
  int on_plane = 0;
  for (std::size_t i = 0; i < f.num_nodes(); ++i) {
    const Vec3d p = s.position(i);
    if (std::abs(n.dot(p)) > tol || std::abs(p.x()) > 0.0075 / std::sqrt(2.0) - 0.5 * h) continue;
    ++on_plane;
    int cut_pos = 0, cut_neg = 0, intact_pos = 0, intact_neg = 0;
    for (pdem::offset_t k = f.offsets[i]; k < f.offsets[i + 1]; ++k) {
      const double dj = n.dot(s.position(std::size_t(f.neighbors[std::size_t(k)])));
      if (std::abs(dj) <= tol) continue;
      const bool cut = solver.bond_history()[std::size_t(k)] != 0;
      (dj > 0 ? (cut ? cut_pos : intact_pos) : (cut ? cut_neg : intact_neg))++;
    }
    CHECK(((cut_pos == 0 && intact_neg == 0) || (cut_neg == 0 && intact_pos == 0)));
    CHECK(cut_pos + cut_neg > 0);
  }
  CHECK(on_plane > 0);
}

TEST_CASE("Polygon::crosses agrees with the independent test on random segments") {
  // Random segments around a tilted convex pentagon (a deterministic LCG), excluding ends
  // within 1e-9 of its plane.
  const Vec3d u = Vec3d(1, 0, 0.25).normalized(), v = Vec3d(0, 1, 0.3).normalized();
  auto Q = [&](double a, double b) { return Vec3d(a * u + b * v); };
  const std::vector<Vec3d> pent{Q(0, 0), Q(2, 0), Q(2.6, 1.5), Q(1, 2.5), Q(-0.5, 1.2)};
  const pdem::Polygon P(pent);
  unsigned long long x = 12345;
  auto rnd = [&] {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(x >> 11) / double(1ULL << 53) * 4.0 - 1.0;
  };
  int hits = 0, n = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3d a(rnd() + 1, rnd() + 1, rnd()), b(rnd() + 1, rnd() + 1, rnd());
    const int r = crosses(pent, a, b, 1e-9);
    if (r < 0) continue;
    ++n;
    hits += r;
    CHECK(P.crosses(a, b) == bool(r));
    CHECK(P.crosses(b, a) == bool(r));
  }
  MESSAGE(hits << " of " << n << " random segments cross");
  CHECK(hits > 500);
  CHECK(P.area() > 0);
}
