// Built without MPI: `--backend mpi` explains itself instead of failing at link time.
#include <iostream>

#include "sweep/run_control.hpp"
#include "sweep/runner.hpp"

namespace rubble::sweep {

bool mpi_available() { return false; }

int campaign_run_mpi(const Campaign&, const RunOptions&) {
  std::cerr << "error: this rubble was built without MPI (install OpenMPI and reconfigure)\n";
  return kRunBadInput;
}

} // namespace rubble::sweep
