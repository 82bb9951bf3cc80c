#pragma once
// What a run says on standard output when it ends: its size, the phase table, its memory
// and throughput.

#include "orthopd/model/model.hpp"
#include "orthopd/solvers/run.hpp"

namespace orthopd {

void print_run_summary(const Model& m, const RunResult& r);

}  // namespace orthopd
