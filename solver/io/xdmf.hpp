// XDMF 3 sidecars: small XML files beside final.h5 and snapshots.h5 that point into the HDF5 datasets, so
// ParaView, VisIt and meshio open a run's particles as point clouds (docs/result.md). The HDF5 files are not
// changed; the sidecar only describes their layout (solver/io/hdf5_io.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace rubble {

// One frame of a snapshot series as the sidecar lists it.
struct XdmfFrame {
  std::int64_t step = 0;
  double time_s = 0.0;
};

// The XDMF text for a particle file of n particles (the layout of particles_write_h5); h5_name is the file
// name as referenced from the sidecar's folder. has_in_lr / has_fragment: the file holds /in_LR / /fragment
// (listed as the attributes in_LR and fragment).
std::string xdmf_particles_text(const std::string& h5_name, std::size_t n, bool has_in_lr, bool has_fragment);
// The XDMF text for a snapshot series: a temporal collection, one grid per frame (1-based as in the file);
// has_fragment: every frame holds its fragment ids (the attribute fragment, snapshot_NNNNNN/fragment).
std::string xdmf_snapshots_text(const std::string& h5_name, std::size_t n,
                                const std::vector<XdmfFrame>& frames, bool has_fragment);

// Write the sidecar next to h5 (same stem, .xdmf), atomically.
void xdmf_particles_write(const std::filesystem::path& h5, std::size_t n, bool has_in_lr, bool has_fragment);
void xdmf_snapshots_write(const std::filesystem::path& h5, std::size_t n,
                          const std::vector<XdmfFrame>& frames, bool has_fragment);

} // namespace rubble
