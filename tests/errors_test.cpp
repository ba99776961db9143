// One exception family: what pdem throws is a pdem::Error and the standard
// exception that fits (std::invalid_argument for bad input, std::runtime_error
// for files and runs), and names what was wrong: the parameter, the option or
// the file (IoError::path()).
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <string>

TEST_CASE("errors: a bad parameter is a pdem::InvalidArgument, a pdem::Error and a std::invalid_argument naming it") {
  try {
    pdem::Scene bad(-1.0);
    FAIL("accepted h = -1");
  } catch (const pdem::Error& e) {
    const auto* ia = dynamic_cast<const pdem::InvalidArgument*>(&e);
    REQUIRE(ia != nullptr);
    CHECK(ia->parameter() == "Scene.h");
    CHECK(dynamic_cast<const std::invalid_argument*>(&e) != nullptr);
    CHECK(std::string(e.what()).find("Scene.h = -1") != std::string::npos);
  }
}

TEST_CASE("errors: a file that cannot be written or read is a pdem::IoError naming it (CSV, checkpoint, output directory)") {
  const std::filesystem::path nowhere = "/proc/pdem_no_such_dir/x.csv";
  try {
    pdem::io::CsvSeries csv(nowhere, {"t"});
    FAIL("wrote into /proc");
  } catch (const pdem::IoError& e) {
    CHECK(e.path() == nowhere);
    CHECK(std::string(e.what()).find(nowhere.string()) != std::string::npos);
  }
  pdem::Scene scene(0.01);
  scene.add_body(pdem::Box({0, 0, 0}, {0.04, 0.02, 0.02}), pdem::Material{});
  pdem::Solver<pdem::Pmb<double>> s(scene, pdem::Pmb<double>::from_material(4.5e6, 12.0, pdem::Horizon(0.01)));
  const std::filesystem::path missing = std::filesystem::temp_directory_path() / "pdem_errors_test_missing.ckpt";
  std::filesystem::remove(missing);
  CHECK_THROWS_AS(pdem::io::load_checkpoint(s, missing), pdem::IoError);
  try {
    (void)pdem::io::read_checkpoint_user(missing);
  } catch (const pdem::IoError& e) {
    CHECK(e.path() == missing);
  }
  try {
    pdem::io::Recorder rec(s, "/proc/pdem_no_such_dir", "run");
    FAIL("recorded into /proc");
  } catch (const pdem::Error& e) {
    CHECK(dynamic_cast<const pdem::IoError*>(&e) != nullptr);
  }
}

TEST_CASE("errors: a usage error names its option and is caught as std::invalid_argument") {
  try {
    throw pdem::UsageError("option --rate = -1: must be > 0", "rate");
  } catch (const std::invalid_argument& e) {
    const auto* u = dynamic_cast<const pdem::UsageError*>(&e);
    REQUIRE(u != nullptr);
    CHECK(u->option() == "rate");
    CHECK(std::string(e.what()) == "option --rate = -1: must be > 0");
  }
}

TEST_CASE("errors: a Recorder column added after the first record is a pdem::InvalidArgument naming the column") {
  pdem::Scene scene(1e-3);
  scene.add_body(pdem::Box(pdem::Vec3d::Zero(), pdem::Vec3d::Constant(4e-3)), pdem::Material{}, "block");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Solver<pdem::Pmb<double>> s(scene, pdem::Pmb<double>::from_material(4.5e6, 1.0, pdem::Horizon(1e-3)),
                                          cfg);
  const auto dir = std::filesystem::temp_directory_path() / "pdem_errors_recorder";
  pdem::io::Recorder rec(s, dir, "run");
  rec.add_column("before", [] { return 1.0; });
  rec.record();
  try {
    rec.add_column("late", [] { return 2.0; });
    FAIL("accepted a column after the first record");
  } catch (const pdem::InvalidArgument& e) {
    CHECK(e.parameter() == "io::Recorder.add_column");
    CHECK(std::string(e.what()).find("late") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}
