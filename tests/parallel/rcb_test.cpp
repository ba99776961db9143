// parallel::rcb: every point in exactly one part; parts are boxes that do
// not overlap, cut between lattice layers; equal weights within one layer's
// weight per split on a box lattice (the bound of cutting between layers);
// a heavier region gets fewer points; the same parts whatever the input
// order; and bad input named.
#include <doctest/doctest.h>

#include <pdem/parallel/rcb.hpp>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <tuple>
#include <vector>

namespace {

struct Points {
  std::vector<double> x, y, z, w;
  void add(double a, double b, double c, double weight) {
    x.push_back(a);
    y.push_back(b);
    z.push_back(c);
    w.push_back(weight);
  }
};

// An nx x ny x nz lattice of spacing 1, weight `weight(i, j, k)`.
template <class F>
Points lattice(int nx, int ny, int nz, F&& weight) {
  Points p;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) p.add(i, j, k, weight(i, j, k));
  return p;
}

pdem::parallel::Partition split(const Points& p, int parts) { return pdem::parallel::rcb(p.x, p.y, p.z, p.w, parts); }

}  // namespace

TEST_CASE("rcb: a uniform box lattice splits into non-overlapping boxes of equal weight within one layer per split") {
  const Points p = lattice(40, 20, 10, [](int, int, int) { return 1.0; });
  for (int parts = 1; parts <= 8; ++parts) {
    CAPTURE(parts);
    const auto r = split(p, parts);
    REQUIRE(r.parts() == parts);
    std::vector<double> weight(std::size_t(parts), 0.0);
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      REQUIRE(r.owner[i] >= 0);
      REQUIRE(r.owner[i] < parts);
      weight[std::size_t(r.owner[i])] += p.w[i];
    }
    CHECK(weight == r.weight);
    // Boxes: each part's points inside its box, and no two boxes share a
    // point of the lattice (their interiors are disjoint, and a cut is
    // between layers, so they do not even touch).
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      const auto o = std::size_t(r.owner[i]);
      const double q[3] = {p.x[i], p.y[i], p.z[i]};
      for (int c = 0; c < 3; ++c) {
        CHECK(q[c] >= r.lo[o][std::size_t(c)]);
        CHECK(q[c] <= r.hi[o][std::size_t(c)]);
      }
      for (int other = 0; other < parts; ++other) {
        if (other == int(o)) continue;
        bool inside = true;
        for (int c = 0; c < 3; ++c)
          inside = inside && q[c] >= r.lo[std::size_t(other)][std::size_t(c)] &&
                   q[c] <= r.hi[std::size_t(other)][std::size_t(c)];
        CHECK_FALSE(inside);
      }
    }
    // Balance: the largest layer of this lattice holds 20 x 10 = 200 of its
    // 8,000 points; a part is cut out by at most ceil(log2 parts) splits,
    // each within one layer of its share.
    const double mean = 8000.0 / parts, layer = 200.0;
    const int depth = int(std::ceil(std::log2(double(parts))));
    for (double w : r.weight) CHECK(std::abs(w - mean) <= depth * layer);
  }
  // Powers of two on a lattice whose layers divide evenly: exact.
  CHECK(split(p, 2).imbalance() == 1.0);
  CHECK(split(p, 4).imbalance() == 1.0);
}

TEST_CASE("rcb: weights move the cut (a region of heavier nodes gets fewer of them)") {
  // The left half (x < 20) three times as heavy: the two-part cut puts
  // fewer points on the left.
  const Points p = lattice(40, 20, 10, [](int i, int, int) { return i < 20 ? 3.0 : 1.0; });
  const auto r = split(p, 2);
  std::size_t left = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i) left += r.owner[i] == 0 ? 1 : 0;
  // Total weight 16,000; L left layers of 200 nodes weigh 600 L, half the
  // total at L = 13.3: the nearest cut is 13 layers (7,800 against 8,200).
  CHECK(left == 13 * 200);
  CHECK(r.imbalance() == doctest::Approx(8200.0 / 8000.0));
}

TEST_CASE("rcb: the same parts whatever the input order") {
  const Points p = lattice(17, 11, 7, [](int i, int j, int k) { return 1.0 + double((i * 7 + j * 3 + k) % 5); });
  std::vector<std::size_t> perm(p.x.size());
  std::iota(perm.begin(), perm.end(), std::size_t(0));
  std::mt19937 rng(42);
  std::shuffle(perm.begin(), perm.end(), rng);
  Points q;
  for (auto i : perm) q.add(p.x[i], p.y[i], p.z[i], p.w[i]);
  for (int parts : {2, 3, 5, 7}) {
    CAPTURE(parts);
    const auto a = split(p, parts), b = split(q, parts);
    for (std::size_t k = 0; k < perm.size(); ++k) CHECK(b.owner[k] == a.owner[perm[k]]);
    CHECK(a.weight == b.weight);  // integer weights: exact sums in any order
  }
}

TEST_CASE("rcb: with trim, a few points far out do not turn the cut across the body (the balancer's debris)") {
  // A 2 x 2 x 20 column (a stack, 19 tall) and two points 100 out to the
  // sides (debris): the whole box is longest in y, the central 90 % of the
  // weight is longest in z.
  Points p = lattice(2, 2, 20, [](int, int, int) { return 1.0; });
  p.add(0, -100, 3, 1.0);
  p.add(0, 100, 15, 1.0);
  const auto whole = pdem::parallel::rcb(p.x, p.y, p.z, p.w, 2);
  const auto central = pdem::parallel::rcb(p.x, p.y, p.z, p.w, 2, 0.05);
  // Across y (the bounding box): the parts overlap in z, apart in y.
  CHECK(whole.hi[0][1] < whole.lo[1][1]);
  CHECK(whole.lo[0][2] <= whole.hi[1][2]);
  // Across z with trim, at the column's middle: 10 layers of 4 and the
  // lower debris point below, half of the 82.
  CHECK(central.hi[0][2] < central.lo[1][2]);
  CHECK(central.hi[0][2] == 9.0);
  CHECK(central.weight[0] == 41.0);
  // trim 0 is the whole box.
  CHECK(pdem::parallel::rcb(p.x, p.y, p.z, p.w, 2, 0.0).owner == whole.owner);
  CHECK_THROWS_WITH_AS(pdem::parallel::rcb(p.x, p.y, p.z, p.w, 2, 0.5), doctest::Contains("trim = 0.5"),
                       pdem::InvalidArgument);
  CHECK_THROWS_WITH_AS(pdem::parallel::rcb(p.x, p.y, p.z, p.w, 2, -0.1), doctest::Contains("trim"),
                       pdem::InvalidArgument);
}

TEST_CASE("rcb: bad input is named") {
  Points p = lattice(3, 1, 1, [](int, int, int) { return 1.0; });
  CHECK_THROWS_WITH_AS(split(p, 0), doctest::Contains("parts = 0"), pdem::InvalidArgument);
  CHECK_THROWS_WITH_AS(split(p, 4), doctest::Contains("more parts than points (3)"), pdem::InvalidArgument);
  Points same;  // two points at one position: no plane between them
  same.add(0, 0, 0, 1);
  same.add(0, 0, 0, 1);
  CHECK_THROWS_WITH_AS(split(same, 2), doctest::Contains("distinct positions"), pdem::InvalidArgument);
  p.w[1] = 0.0;
  CHECK_THROWS_WITH_AS(split(p, 2), doctest::Contains("weight 1"), pdem::InvalidArgument);
  p.w[1] = 1.0;
  p.y.pop_back();
  CHECK_THROWS_WITH_AS(split(p, 2), doctest::Contains("one entry per point"), pdem::InvalidArgument);
}
