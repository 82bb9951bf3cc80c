#pragma once
// The error kinds a run can end with; each maps to one process exit code.

#include <stdexcept>
#include <string>

namespace orthopd {

enum ExitCode : int {
  exit_ok = 0,
  exit_internal = 1,   // a bug: an exception nobody expected
  exit_bad_input = 2,  // scene file, key, value or command line rejected
  exit_numerical = 3,  // the run went non-finite
  exit_io = 4,         // a file could not be read or written
  exit_stopped = 5,    // stopped by SIGINT, SIGTERM or SIGHUP: final checkpoint written, metrics partial
};

// Bad input: the message names the file, the key, the value and the allowed range.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// NaN or Inf in a field: the message names the step, the point and its coordinates.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A file or folder that cannot be read or written.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A run stopped on request (SIGINT, SIGTERM, SIGHUP) at the end of a step, after writing its
// checkpoint: `orthopd run --resume DIR` continues it.
struct Stopped : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace orthopd
