// roasweep: region-of-attraction estimates and parameter sweeps for magnetic levitation
// control systems. See README.md.
#include "sweeps/cli/program.h"

int main(int argc, char** argv) { return roasweep::cli::run_program(argc, argv); }
