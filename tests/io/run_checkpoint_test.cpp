// io::RunCheckpoint: a program stopped by its schedule and resumed ends
// with the same state, the same kept variables and the same appended file
// as the uninterrupted run (bit for bit: a property of the restart, not a
// stored answer); a record's numbers read back to the same bits; and every
// checkpoint that does not fit is refused with a reason naming the key or
// file.
#include <doctest/doctest.h>

#include <pdem/io/run_checkpoint.hpp>
#include <pdem/pdem.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Law = pdem::BilinearSoftening<double>;
using S = pdem::Solver<Law>;
namespace fs = std::filesystem;

fs::path scratch_dir(const char* name) {
  const auto dir = fs::temp_directory_path() / "pdem_run_checkpoint_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A bar pulled apart from both ends, so bonds soften and break.
struct Bar {
  pdem::Scene scene;
  Law law;
  explicit Bar(double h)
      : scene(h), law(Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(h), pdem::SofteningRule::paper)) {
    scene.add_body(pdem::Box({0, 0, 0}, {0.05, 0.02, 0.02}), pdem::Material{}, "bar");
  }
  S make() const {
    S s(scene, law);
    s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() < 0.004; }), pdem::Vec3d(-2.0, 0, 0),
                         pdem::dof_x);
    s.prescribe_velocity(s.select([](const pdem::Vec3d& X) { return X.x() > 0.046; }), pdem::Vec3d(2.0, 0, 0),
                         pdem::dof_x);
    return s;
  }
};

// What a program carries from step to step: a running maximum, a counter,
// a flag, a fixed-length history, a text, and a file it appends to.
struct Program {
  double peak = -1.0;
  float last = 0.0f;
  long long events = 0;
  bool broke = false;
  std::vector<double> at_break = std::vector<double>(3, NAN);
  std::string phase = "intact";
  void keep(pdem::io::RunCheckpoint& ck) {
    ck.keep("peak", peak);
    ck.keep("last", last);
    ck.keep("events", events);
    ck.keep("broke", broke);
    ck.keep("at_break", at_break);
    ck.keep("phase", phase);
  }
  void after_step(const S& s, const fs::path& file) {
    const double u = double(s.state().u.x.back());
    peak = std::max(peak, u);
    last = float(u);
    const auto d = s.diagnostics();
    if (d.broken_bonds > 0 && !broke) {
      broke = true;
      at_break = {s.time(), u, double(d.broken_bonds)};
      phase = "cracking";
      ++events;
    }
    std::ofstream(file, std::ios::app) << s.step_count() << ' ' << pdem::io::round_trip_text(u) << '\n';
  }
};

}  // namespace

TEST_CASE("run checkpoint: stopped and resumed, state, kept variables and appended file equal the uninterrupted run") {
  const Bar bar(0.05 / 16);
  const long long n = 400, stop = 170;

  // Uninterrupted.
  const auto dir_a = scratch_dir("a");
  S a = bar.make();
  Program pa;
  for (long long k = 1; k <= n; ++k) {
    a.step();
    pa.after_step(a, dir_a / "series.txt");
  }
  REQUIRE(pa.broke);  // the run crosses fracture, so the history matters

  // Stopped after `stop` steps by the schedule, then resumed by a new
  // object (a new process) into a new solver.
  const auto dir_b = scratch_dir("b");
  const auto file = dir_b / "checkpoint.pdem";
  {
    S b = bar.make();
    Program pb;
    pdem::io::RunCheckpoint ck("bar", file, {.stop_after_steps = stop});
    ck.track_file(dir_b / "series.txt");
    pb.keep(ck);
    long long k = b.step_count() + 1;
    for (; k <= n; ++k) {
      if (ck.before_step(b)) break;
      b.step();
      pb.after_step(b, dir_b / "series.txt");
      // Steps after the checkpoint's file size that the resume must drop
      // (a crash after the checkpoint, not a clean stop, writes these).
    }
    CHECK(k == stop + 1);
    CHECK(ck.exit_status() == 0);
    CHECK(ck.written() == 1);
    std::ofstream(dir_b / "series.txt", std::ios::app) << "a row written after the checkpoint\n";
  }
  {
    S b = bar.make();
    Program pb;
    pb.peak = 123.0;  // overwritten by the resume
    pdem::io::RunCheckpoint ck("bar", file, {}, true);
    ck.track_file(dir_b / "series.txt");
    ck.keep("peak", pb.peak);
    const pdem::io::RunRecord rec = ck.resume(b);
    CHECK(pb.peak != 123.0);  // restored
    CHECK(rec.integer("step") == stop);
    CHECK(b.step_count() == stop);
    // Kept after resume(): restored at once.
    ck.keep("last", pb.last);
    ck.keep("events", pb.events);
    ck.keep("broke", pb.broke);
    ck.keep("at_break", pb.at_break);
    ck.keep("phase", pb.phase);
    for (long long k = b.step_count() + 1; k <= n; ++k) {
      REQUIRE_FALSE(ck.before_step(b));
      b.step();
      pb.after_step(b, dir_b / "series.txt");
    }
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < a.num_nodes(); ++i) REQUIRE(same_bits(a.state().u[c][i], b.state().u[c][i]));
    CHECK(a.bond_history() == b.bond_history());
    CHECK(same_bits(pa.peak, pb.peak));
    CHECK(pa.last == pb.last);
    CHECK(pa.events == pb.events);
    CHECK(pa.broke == pb.broke);
    for (int k = 0; k < 3; ++k) CHECK(same_bits(pa.at_break[k], pb.at_break[k]));
    CHECK(pa.phase == pb.phase);
    CHECK(read_all(dir_a / "series.txt") == read_all(dir_b / "series.txt"));
  }
}

TEST_CASE("run checkpoint: record numbers read back to the same bits") {
  const std::vector<double> v = {0.1,
                                 -0.0,
                                 1.0 / 3.0,
                                 std::numeric_limits<double>::denorm_min(),
                                 std::numeric_limits<double>::max(),
                                 std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::quiet_NaN()};
  pdem::io::RunRecord r;
  r.put_numbers("v", v);
  r.put_number("x", 2.5e-300);
  r.put_text("note", "a value\nover two lines, with spaces\n");
  const auto back = pdem::io::RunRecord::decode(r.encode(), "memory");
  const auto w = back.numbers("v");
  REQUIRE(w.size() == v.size());
  for (std::size_t k = 0; k + 1 < v.size(); ++k) CHECK(same_bits(v[k], w[k]));
  CHECK(std::isnan(w.back()));
  CHECK(same_bits(back.number("x"), 2.5e-300));
  CHECK(back.text("note") == "a value\nover two lines, with spaces\n");
  CHECK_THROWS_AS(r.put_text("two words", "x"), pdem::InvalidArgument);
  CHECK(back.numbers("v").size() == 8);
}

TEST_CASE("run checkpoint: what does not fit is refused, naming the key or file") {
  const Bar bar(0.05 / 8);
  const auto dir = scratch_dir("errors");
  const auto file = dir / "checkpoint.pdem";
  {
    S s = bar.make();
    pdem::io::RunCheckpoint ck("bar", file, {});
    double x = 1.0;
    std::vector<double> three(3, 0.0);
    ck.keep("x", x);
    ck.keep("three", three);
    ck.track_file(dir / "series.txt");
    std::ofstream(dir / "series.txt") << "0123456789\n";
    s.step();
    ck.save(s);
  }
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const pdem::IoError& e) {
      return std::string(e.what());
    }
    return std::string("no IoError");
  };

  SUBCASE("another program") {
    S s = bar.make();
    pdem::io::RunCheckpoint ck("other", file, {}, true);
    CHECK(message([&] { ck.resume(s); }).find("is a checkpoint of bar, not of other") != std::string::npos);
  }
  SUBCASE("a tracked file shorter than at the checkpoint") {
    std::ofstream(dir / "series.txt") << "01\n";
    S s = bar.make();
    pdem::io::RunCheckpoint ck("bar", file, {}, true);
    ck.track_file(dir / "series.txt");
    const auto m = message([&] { ck.resume(s); });
    CHECK(m.find("series.txt") != std::string::npos);
    CHECK(m.find("shorter than at the checkpoint (3 < 11 bytes)") != std::string::npos);
    CHECK(s.step_count() == 0);  // refused before the state was touched
  }
  SUBCASE("a kept vector of another length") {
    S s = bar.make();
    pdem::io::RunCheckpoint ck("bar", file, {}, true);
    std::vector<double> four(4, 0.0);
    ck.keep("three", four);
    CHECK(message([&] { ck.resume(s); }).find("the 'three' of checkpoint") != std::string::npos);
  }
  SUBCASE("a key the checkpoint does not hold") {
    S s = bar.make();
    pdem::io::RunCheckpoint ck("bar", file, {}, true);
    ck.resume(s);
    long long y = 0;
    CHECK(message([&] { ck.keep("y", y); }).find("has no 'y'") != std::string::npos);
  }
  SUBCASE("a checkpoint without a program record") {
    S s = bar.make();
    s.step();
    pdem::io::save_checkpoint(s, dir / "bare.pdem");
    CHECK(message([&] { pdem::io::read_run_record(dir / "bare.pdem"); }).find("holds no program record") !=
          std::string::npos);
  }
  SUBCASE("a missing checkpoint") {
    CHECK(message([&] { pdem::io::read_run_record(dir / "none.pdem"); }).find("none.pdem") != std::string::npos);
  }
  SUBCASE("keys kept twice or reserved") {
    pdem::io::RunCheckpoint ck("bar", dir / "unused.pdem", {});
    double x = 0.0, z = 0.0;
    ck.keep("x", x);
    CHECK_THROWS_AS(ck.keep("x", z), pdem::InvalidArgument);
    CHECK_THROWS_AS(ck.keep("step", z), pdem::InvalidArgument);
    CHECK_THROWS_AS(ck.keep("option:rate", z), pdem::InvalidArgument);
    CHECK_THROWS_AS(ck.keep("two words", z), pdem::InvalidArgument);
  }
  SUBCASE("a malformed record") {
    CHECK_THROWS_AS(pdem::io::RunRecord::decode("key 99\nshort\n", "memory"), pdem::IoError);
    CHECK_THROWS_AS(pdem::io::RunRecord::decode("key x\nv\n", "memory"), pdem::IoError);
    CHECK_THROWS_AS(pdem::io::RunRecord::decode("key 1\nvv", "memory"), pdem::IoError);
  }
}
