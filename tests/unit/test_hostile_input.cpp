// Hostile input beyond the bad-scene corpus: a scene file of a gigabyte, lattices too large
// for the machine or for 32-bit point indices: each refused with exit code 2 and a message
// naming the file and the key, before anything is read or allocated for it.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <omp.h>
#include <unistd.h>

#include "orthopd/model/model.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/run_cli.hpp"
#include "../common/test_files.hpp"

namespace fs = std::filesystem;
using namespace orthopd;
using test_cli::Outcome;
using test_cli::run_cli;
using test_files::fresh_dir;

namespace {

const std::string fixture = std::string(ORTHOPD_SOURCE_DIR) + "/tests/fixtures/small-crack.toml";

double machine_memory() { return double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE)); }

}  // namespace

TEST(HostileInput, GigabyteSceneFileIsRefusedBeforeReading) {
  const fs::path dir = fresh_dir("huge-file");
  fs::create_directories(dir);
  const fs::path file = dir / "huge.toml";
  { std::ofstream(file) << "name = \"huge\"\n"; }
  fs::resize_file(file, std::uintmax_t{1} << 30);  // sparse: takes no disk space
  const Outcome r = run_cli("run " + file.string() + " --out " + (dir / "run").string());
  EXPECT_EQ(r.code, exit_bad_input) << r.output;
  EXPECT_NE(r.output.find(file.string() + ": the scene file is 1073741824 bytes, more than the 16777216 (16 MiB)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
  fs::remove_all(dir);
}

TEST(HostileInput, LatticeNeedingMoreMemoryThanTheMachineIsRefusedWithTheEstimate) {
  // 40,000 x 24,000 sites of 28 bond slots: about 230 GB.
  const Scene s = load_scene(fixture, {{"lattice.dx", "5e-7"}});
  const double sites = 40000.0 * 24000.0, estimate = sites * estimated_bytes_per_point(s, 28);
  if (estimate <= machine_memory()) GTEST_SKIP() << "this machine has " << machine_memory() << " bytes";
  const Outcome r = run_cli("info " + fixture + " --set lattice.dx=5e-7");
  EXPECT_EQ(r.code, exit_bad_input) << r.output;
  for (const std::string& part :
       {fixture + ": lattice.dx = 5e-07 m gives 9.6e+08 lattice sites with 28 bond slots",
        std::string("the run needs about 2"), std::string("at its peak (writing a checkpoint included)"),
        std::string("more than this machine's")})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << "\n" << r.output;
}

TEST(HostileInput, LatticeBeyond32BitPointIndicesIsRefused) {
  for (const char* set : {"--set lattice.dx=1e-7", "--set plate.width=1e300"}) {
    SCOPED_TRACE(set);
    const Outcome r = run_cli("info " + fixture + " " + set);
    EXPECT_EQ(r.code, exit_bad_input) << r.output;
    EXPECT_NE(r.output.find("at most 2147483647 points"), std::string::npos) << r.output;
  }
}

TEST(HostileInput, AbsurdLatticeSpacingIsCountedInFloatingPoint) {
  // The loader refuses it (tests/bad_scenes/dx_absurdly_small.toml); a scene built in code
  // reaches the model's own check, which must count 2e+298 x 1.2e+298 sites without an
  // integer conversion and print the spacing with its digits.
  Scene s = load_scene(fixture);
  s.lattice.dx = 1e-300;
  try {
    build_model(s);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fixture + ": lattice.dx = 1e-300 m gives inf lattice sites"), std::string::npos) << what;
    EXPECT_NE(what.find("at most 2147483647 points"), std::string::npos) << what;
  }
}

TEST(HostileInput, MemoryEstimateIsCloseToWhatAModelTakes) {
  // The paper's 70k concrete plate with Weibull stretches (68,024 points): the peak estimated
  // from the lattice sites before the model is built against the one counted from the
  // model, which adds the kernel's scratch per thread and counts only the points the hole
  // leaves. (tests/physics/test_memory.cpp compares the peak with a measured one.)
  const Model m = build_model(load_scene(std::string(ORTHOPD_SOURCE_DIR) + "/scenes/concrete-iso-m10.toml"));
  const double sites = double(m.lattice.nx) * double(m.lattice.ny);
  const double ratio = estimated_peak_bytes(m.scene, sites, m.stencil.size()) / double(m.peak_bytes());
  std::printf("estimate / Model::peak_bytes = %.4f (%zu bytes, %d threads)\n", ratio, m.peak_bytes(),
              omp_get_max_threads());
  EXPECT_GT(ratio, 0.99);
  EXPECT_LT(ratio, 1.05);
}
