// Error types. InputError is anything the user can fix (a bad flag, config key, data file):
// the CLI prints its message on one line and exits with status 2. OutputError is a failure
// to write results while a run was under way (disk full, directory removed or read-only):
// the run stops, nothing is presented as complete, exit status 4 (docs/failures.md).
// Everything else that escapes is an internal error (exit status 3).
#pragma once
#include <stdexcept>
#include <string>

namespace roasweep {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace roasweep
