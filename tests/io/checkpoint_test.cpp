// Checkpoint/restart: a resumed run is bitwise identical to an
// uninterrupted one (determinism of the state, not a stored answer), and
// corrupt or mismatched checkpoints are rejected with a reason.
#include <doctest/doctest.h>

#include <pdem/io/checkpoint.hpp>
#include <pdem/pdem.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace {

using Law = pdem::BilinearSoftening<double>;
using S = pdem::Solver<Law>;

pdem::Scene bar_scene(double h) {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box({0, 0, 0}, {0.05, 0.02, 0.02}), pdem::Material{}, "bar");
  return scene;
}

// A bar pulled apart from both ends: bonds soften and break during the run,
// so the bond history is exercised, not only positions.
template <class Solver>
void load_bar(Solver& s) {
  s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() < 0.004; }), pdem::Vec3d(-0.5, 0, 0),
                       pdem::dof_x);
  s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() > 0.046; }), pdem::Vec3d(0.5, 0, 0),
                       pdem::dof_x);
}

std::filesystem::path scratch(const char* name) {
  auto dir = std::filesystem::temp_directory_path() / "pdem_checkpoint_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// The resumed run `b` holds the uninterrupted run `a`'s state, bit for bit.
template <class Solver>
void check_same_state(const Solver& a, const Solver& b) {
  for (int c = 0; c < 3; ++c) {
    CHECK(same_bits(a.state().u[c], b.state().u[c]));
    CHECK(same_bits(a.state().v[c], b.state().v[c]));
  }
  CHECK(a.bond_history() == b.bond_history());
}

}  // namespace

TEST_CASE("checkpoint: resumed run is bitwise identical to the uninterrupted run") {
  const double h = 0.05 / 16;
  const auto scene = bar_scene(h);
  const auto law = Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper);
  S a(scene, law);
  load_bar(a);
  a.run(300);
  const auto file = scratch("resume.ckpt");
  pdem::io::save_checkpoint(a, file, "counters");
  a.run(400);
  REQUIRE(a.diagnostics().broken_bonds > 0);  // damage happened after the checkpoint

  S b(scene, law);
  load_bar(b);
  CHECK(pdem::io::load_checkpoint(b, file) == "counters");
  CHECK(b.step_count() == 300);
  b.run(400);
  CHECK(b.step_count() == a.step_count());
  CHECK(b.time() == a.time());
  check_same_state(a, b);
}

TEST_CASE("checkpoint: a corrupt, truncated or foreign checkpoint is rejected with its reason") {
  const double h = 0.05 / 12;
  const auto scene = bar_scene(h);
  const auto law = Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper);
  S a(scene, law);
  a.run(10);
  const auto file = scratch("corrupt.ckpt");
  pdem::io::save_checkpoint(a, file);

  auto expect = [&](const std::filesystem::path& p, const char* word) {
    S b(scene, law);
    try {
      pdem::io::load_checkpoint(b, p);
      FAIL("no exception for ", word);
    } catch (const std::runtime_error& e) {
      CHECK_MESSAGE(std::string(e.what()).find(word) != std::string::npos, e.what());
    }
  };

  SUBCASE("flipped byte") {
    const auto bad = scratch("flipped.ckpt");
    std::filesystem::copy_file(file, bad, std::filesystem::copy_options::overwrite_existing);
    std::FILE* f = std::fopen(bad.string().c_str(), "r+b");
    REQUIRE(f);
    std::fseek(f, 200, SEEK_SET);
    const int c = std::fgetc(f);
    std::fseek(f, 200, SEEK_SET);
    std::fputc(c ^ 0x5a, f);
    std::fclose(f);
    expect(bad, "corrupt");
  }
  SUBCASE("truncated") {
    const auto bad = scratch("truncated.ckpt");
    std::filesystem::copy_file(file, bad, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(bad, std::filesystem::file_size(file) / 2);
    expect(bad, "corrupt");
  }
  SUBCASE("not a checkpoint") {
    const auto bad = scratch("text.ckpt");
    std::FILE* f = std::fopen(bad.string().c_str(), "w");
    std::fputs("hello, this is not a checkpoint at all", f);
    std::fclose(f);
    expect(bad, "not a pdem checkpoint");
  }
  SUBCASE("another scene") {
    const auto other = bar_scene(0.05 / 13);
    const auto law13 = Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(0.05 / 13), pdem::SofteningRule::paper);
    S c(other, law13);
    const auto f13 = scratch("other.ckpt");
    pdem::io::save_checkpoint(c, f13);
    expect(f13, "another scene");
  }
  SUBCASE("another precision") {
    using F = pdem::Solver<pdem::BilinearSoftening<float>>;
    F c(scene, pdem::BilinearSoftening<float>::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper));
    const auto ff = scratch("float.ckpt");
    pdem::io::save_checkpoint(c, ff);
    expect(ff, "precision");
  }
  SUBCASE("missing file") { expect(scratch("does-not-exist.ckpt"), "cannot open"); }
  SUBCASE("other law constants") {
    // The same scene under a bond law of another strength.
    S c(scene, Law::from_material(4.5e6, 20e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper));
    const auto fl = scratch("other_law.ckpt");
    pdem::io::save_checkpoint(c, fl);
    expect(fl, "other physics");
  }
  SUBCASE("another density") {
    pdem::Scene dense(h);
    pdem::Material m;
    m.rho = 2000.0;
    dense.add_body(pdem::Box({0, 0, 0}, {0.05, 0.02, 0.02}), m, "bar");
    S c(dense, law);
    const auto fd = scratch("dense.ckpt");
    pdem::io::save_checkpoint(c, fd);
    expect(fd, "other physics");
  }
}

TEST_CASE("checkpoint: format 2 (no model fingerprint) is still read, and resumes bitwise") {
  const double h = 0.05 / 12;
  const auto scene = bar_scene(h);
  const auto law = Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper);
  S a(scene, law);
  load_bar(a);
  a.run(50);
  const auto file3 = scratch("format3.ckpt");
  pdem::io::save_checkpoint(a, file3, "user");
  // Format 2 is format 3 without the model fingerprint (8 bytes after the
  // magic, the scalar size and the scene fingerprint), under its own magic
  // and checksum.
  std::vector<char> buf;
  {
    std::ifstream in(file3, std::ios::binary);
    buf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  REQUIRE(std::memcmp(buf.data(), "PDEMCKP3", 8) == 0);
  buf.erase(buf.begin() + 8 + 4 + 8, buf.begin() + 8 + 4 + 8 + 8);
  buf[7] = '2';
  pdem::io::detail::Fnv1a sum;
  sum.add(buf.data(), buf.size() - 8);
  std::memcpy(buf.data() + buf.size() - 8, &sum.h, 8);
  const auto file2 = scratch("format2.ckpt");
  std::ofstream(file2, std::ios::binary).write(buf.data(), std::streamsize(buf.size()));

  a.run(100);
  S b(scene, law);
  load_bar(b);
  CHECK(pdem::io::load_checkpoint(b, file2) == "user");
  CHECK(b.step_count() == 50);
  b.run(100);
  check_same_state(a, b);
}

TEST_CASE("checkpoint: an adaptive dynamic relaxation run resumes bitwise (the fictitious dynamics is saved)") {
  using A = pdem::Solver<Law, pdem::NoContact, pdem::CellListSearch, pdem::AdaptiveDynamicRelaxation>;
  const double h = 0.05 / 16;
  const auto scene = bar_scene(h);
  const auto law = Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper);
  pdem::SolverConfig cfg;
  cfg.dt = 1e-6;  // ADR: any dt; the wall increment per iteration is 0.5 m/s x dt
  cfg.quiet = true;
  A a(scene, law, cfg);
  load_bar(a);
  a.run(200);
  REQUIRE(a.integrator().iterations() == 200);
  const auto file = scratch("resume_adr.ckpt");
  pdem::io::save_checkpoint(a, file);
  a.run(300);
  REQUIRE(a.integrator().damping() > 0.0);  // the relaxation's own state is not trivial

  A b(scene, law, cfg);
  load_bar(b);
  pdem::io::load_checkpoint(b, file);
  CHECK(b.integrator().iterations() == 200);
  b.run(300);
  CHECK(b.integrator().damping() == a.integrator().damping());
  CHECK(b.integrator().residual() == a.integrator().residual());
  check_same_state(a, b);
}

TEST_CASE("checkpoint: read_checkpoint_user returns the user bytes without a solver, after the same verification as load_checkpoint") {
  const double h = 0.05 / 12;
  const auto scene = bar_scene(h);
  const auto law = Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper);
  S a(scene, law);
  a.run(5);
  const auto file = scratch("user.ckpt");
  const std::string user("driver record\n\0with a NUL", 25);
  pdem::io::save_checkpoint(a, file, user);
  CHECK(pdem::io::read_checkpoint_user(file) == user);
  S b(scene, law);
  CHECK(pdem::io::load_checkpoint(b, file) == user);
  pdem::io::save_checkpoint(a, file);
  CHECK(pdem::io::read_checkpoint_user(file).empty());

  // One flipped byte anywhere: refused by the checksum, as by load_checkpoint.
  pdem::io::save_checkpoint(a, file, user);
  std::FILE* f = std::fopen(file.string().c_str(), "r+b");
  REQUIRE(f);
  std::fseek(f, -20, SEEK_END);
  const int c = std::fgetc(f);
  std::fseek(f, -20, SEEK_END);
  std::fputc(c ^ 0x01, f);
  std::fclose(f);
  CHECK_THROWS_WITH(pdem::io::read_checkpoint_user(file), doctest::Contains("corrupt (checksum mismatch)"));

  // A format-1 file (the length before the user bytes) is named as such.
  const auto old = scratch("v1.ckpt");
  std::FILE* g = std::fopen(old.string().c_str(), "wb");
  REQUIRE(g);
  std::fwrite("PDEMCKP1 and the rest of an old checkpoint", 1, 42, g);
  std::fclose(g);
  CHECK_THROWS_WITH(pdem::io::read_checkpoint_user(old), doctest::Contains("format 1"));
}
