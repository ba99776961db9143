// parallel::bond_halo and contact_halo: on a box lattice split in two
// across x, each side's bond ghosts are the 3 layers of the other side
// within the horizon (3 h: 600 nodes) and its contact ghosts the layer
// within reach (200); on any split, every neighbour of an owned node is
// owned or a ghost, every ghost is such a neighbour, lists ascend, and the
// send lists are the ghosts' transpose.
#include <doctest/doctest.h>

#include <pdem/parallel/halo.hpp>
#include <pdem/search/cell_list.hpp>

#include <algorithm>
#include <set>
#include <vector>

namespace {

struct Lattice {
  std::vector<double> x, y, z, w;
  std::vector<int> body;
  pdem::Families fam;
  Lattice(int nx, int ny, int nz, double delta) {
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          x.push_back(i);
          y.push_back(j);
          z.push_back(k);
          w.push_back(1.0 + double((i * 5 + j * 3 + k) % 4));
          body.push_back(0);
        }
    fam = pdem::CellListSearch{}.build(pdem::PointSet{x, y, z, body}, delta);
  }
};

}  // namespace

TEST_CASE("halo: a two-way split of a box lattice: 3 layers of bond ghosts, 1 layer of contact ghosts") {
  const Lattice L(40, 20, 10, 3.0);
  std::vector<double> ones(L.x.size(), 1.0);
  const auto part = pdem::parallel::rcb(L.x, L.y, L.z, ones, 2);
  REQUIRE(part.hi[0][0] == 19.0);  // the cut between x = 19 and 20
  const auto h = pdem::parallel::bond_halo(L.fam, part.owner, 2);
  REQUIRE(h.ghosts[0].size() == 600);
  REQUIRE(h.ghosts[1].size() == 600);
  for (auto g : h.ghosts[0]) CHECK((L.x[std::size_t(g)] >= 20.0 && L.x[std::size_t(g)] <= 22.0));
  for (auto g : h.ghosts[1]) CHECK((L.x[std::size_t(g)] >= 17.0 && L.x[std::size_t(g)] <= 19.0));
  CHECK(h.send[1][0] == h.ghosts[0]);
  CHECK(h.send[0][1] == h.ghosts[1]);
  CHECK(h.send[0][0].empty());
  CHECK(h.total_ghosts() == 1200);

  const auto c = pdem::parallel::contact_halo(L.x, L.y, L.z, part, 1.5);
  CHECK(c.ghosts[0].size() == 200);  // x = 20 only: 21 is 2 from the box
  for (auto g : c.ghosts[0]) CHECK(L.x[std::size_t(g)] == 20.0);
  CHECK(c.ghosts[1].size() == 200);
  CHECK(c.send[1][0] == c.ghosts[0]);
}

TEST_CASE("halo: on any split, owned rows read only owned nodes and ghosts, and every ghost is read") {
  const Lattice L(23, 13, 9, 3.0);
  for (int parts : {3, 5, 7}) {
    CAPTURE(parts);
    const auto part = pdem::parallel::rcb(L.x, L.y, L.z, L.w, parts);
    const auto h = pdem::parallel::bond_halo(L.fam, part.owner, parts);
    for (int r = 0; r < parts; ++r) {
      const auto& g = h.ghosts[std::size_t(r)];
      CHECK(std::is_sorted(g.begin(), g.end()));
      CHECK(std::adjacent_find(g.begin(), g.end()) == g.end());
      const std::set<pdem::index_t> ghost(g.begin(), g.end());
      std::set<pdem::index_t> read;
      for (std::size_t i = 0; i < L.x.size(); ++i) {
        if (part.owner[i] != r) continue;
        for (auto j : L.fam.row(i)) {
          const bool ok = part.owner[std::size_t(j)] == r || ghost.count(j) == 1;
          CHECK(ok);
          if (part.owner[std::size_t(j)] != r) read.insert(j);
        }
      }
      CHECK(read == ghost);  // no ghost that no owned row reads
      for (auto j : g) CHECK(part.owner[std::size_t(j)] != r);
      // send is the transpose of ghosts
      for (int q = 0; q < parts; ++q) {
        const auto& s = h.send[std::size_t(r)][std::size_t(q)];
        CHECK(std::is_sorted(s.begin(), s.end()));
        std::vector<pdem::index_t> want;
        for (auto j : h.ghosts[std::size_t(q)])
          if (part.owner[std::size_t(j)] == r) want.push_back(j);
        CHECK(s == want);
      }
    }
  }
}

TEST_CASE("halo: bad input is named") {
  const Lattice L(4, 3, 2, 1.5);
  std::vector<int> owner(L.x.size(), 0);
  CHECK_THROWS_WITH_AS(pdem::parallel::bond_halo(L.fam, std::span<const int>(owner).first(3), 1),
                       doctest::Contains("one rank per node"), pdem::InvalidArgument);
  owner[5] = 2;
  CHECK_THROWS_WITH_AS(pdem::parallel::bond_halo(L.fam, owner, 2), doctest::Contains("owner[5] = 2"),
                       pdem::InvalidArgument);
  owner[5] = 0;
  std::vector<double> ones(L.x.size(), 1.0);
  const auto part = pdem::parallel::rcb(L.x, L.y, L.z, ones, 2);
  CHECK_THROWS_WITH_AS(pdem::parallel::contact_halo(L.x, L.y, L.z, part, -1.0), doctest::Contains("reach"),
                       pdem::InvalidArgument);
}
