// Stop requests (SIGINT, SIGTERM) for a running campaign, and the MPI entry point.
#pragma once

namespace rubble::sweep {

struct Campaign;
struct RunOptions;

// Installs SIGINT/SIGTERM handlers that only set a flag: the runner then stops its children, marks their
// cases pending and exits cleanly.
void run_control_install();
bool run_control_interrupted();

// The MPI backend (sweep/mpi_backend.cpp); without MPI at build time it reports that and returns 2.
int campaign_run_mpi(const Campaign& c, const RunOptions& opt);
bool mpi_available();

} // namespace rubble::sweep
