// A run that goes non-finite stops at the next sample, names the step, the point and its
// coordinates, and leaves a run folder whose metrics.json says it is partial.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

TEST(NumericalFailure, NonFiniteFieldStopsTheRunWithPartialResults) {
  Scene s = scenes::elastic_plate(10e-3, 10e-3, 0.5e-3);
  s.time.dt = 2e-8;
  s.time.end = 2e-6;
  Model m = build_model(s);
  const std::int32_t victim = m.lattice.find(4, 7);
  RunOptions opt;
  opt.log = false;
  opt.out_dir = (fs::temp_directory_path() / ("orthopd-nan-" + std::to_string(::getpid()))).string();
  fs::remove_all(opt.out_dir);
  // Poison one point at t = 1 us, as an overflow would.
  auto poison = [&](double t, const Model&, const Fields& f) {
    if (std::abs(t - 1e-6) < 1e-12) const_cast<Fields&>(f).ux[victim] = NAN;
  };
  try {
    run_model(m, opt, poison);
    FAIL() << "a non-finite field must stop the run";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("step 51"), std::string::npos) << msg;  // the step after the poisoned sample
    EXPECT_NE(msg.find("point " + std::to_string(victim)), std::string::npos) << msg;
    EXPECT_NE(msg.find("dt/dt_crit"), std::string::npos) << msg;
  }
  std::ifstream in(fs::path(opt.out_dir) / "metrics.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["status"], "partial");
  EXPECT_NE(j["error"].get<std::string>().find("non-finite"), std::string::npos);
  EXPECT_EQ(j["steps"], 51);
  EXPECT_TRUE(fs::exists(fs::path(opt.out_dir) / "series.csv"));
  fs::remove_all(opt.out_dir);
}
