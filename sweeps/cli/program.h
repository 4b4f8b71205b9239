// The whole roasweep command line: parses argv (argv[0] the program's name), runs the
// subcommand and returns the process's exit status (0 completed, 1 a point without a valid
// result or drift, 2 bad input, 3 internal error, 4 output failure; README.md). main() is
// this call alone; the readers' fuzz test (tests/test_fuzz_readers.cpp) calls it in forked
// children, so that each of its cases does not pay for starting a process.
#pragma once

namespace roasweep::cli {

int run_program(int argc, char** argv);

}  // namespace roasweep::cli
