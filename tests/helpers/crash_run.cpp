// Runs scenes::breaking_plate() with field output into the folder argv[1] and kills
// itself (SIGKILL: no destructor, no HDF5 close) at t = 1.5 us, after the snapshots at 0
// and 1 us. The physics tier then checks what a run that dies leaves behind.
#include <csignal>
#include <cstdio>

#include "orthopd/solvers/run.hpp"
#include "../common/test_scenes.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: crash_run OUT_DIR\n");
    return 2;
  }
  using namespace orthopd;
  Scene s = scenes::breaking_plate();
  s.output.displacement = s.output.damage = true;
  s.output.snapshot_at = {0.0, 1e-6, 2e-6};
  Model m = build_model(s);
  RunOptions opt;
  opt.out_dir = argv[1];
  opt.log = false;
  run_model(m, opt, [](double t, const Model&, const Fields&) {
    if (t > 1.5e-6) std::raise(SIGKILL);
  });
  return 0;  // not reached
}
