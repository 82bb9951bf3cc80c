#pragma once
// Peridynamic waves have dispersive tails that decay through the subnormal range ahead
// of the front; arithmetic on subnormals is far slower on x86. Every thread that runs
// a kernel flushes them to zero (FTZ/DAZ), always, so results stay reproducible.

namespace orthopd {

// Sets flush-to-zero and denormals-are-zero on every OpenMP thread (no-op elsewhere).
void flush_subnormals_to_zero();

}  // namespace orthopd
