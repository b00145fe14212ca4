// Bodies taken from files instead of built (scene key pile_file, docs/scene.md "Bodies from files"): an HDF5
// particle file in this project's layout (a cached pile-*.h5, or a run's final.h5, whose largest remnant is
// taken) or a LAMMPS data file, atom_style sphere (what `rubble export --format lammps-data` writes; SI).
// The file's particles give positions (recentred on their centre of mass), radii and masses; the body starts
// at rest (velocities and spins zeroed).
#pragma once

#include "solver/core/particles.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/scene_params.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>

namespace rubble {

// A file that cannot serve as a body: missing, unreadable, of another format, empty, or with particles that
// are not finite, not positive or overlap. The message starts with the file's path.
struct PileFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Two grains of a file overlapping by more than this fraction of the smaller radius are refused: a settled
// pile's contacts overlap ~1e-4 r, a run's remnant a few per cent at most, the solver fails at 0.5.
inline constexpr double kPileFileOverlapMax = 0.1;

// The particles the file gives: read, selected (a final.h5's largest remnant), checked, recentred on their
// centre of mass (left as they are when it lies within 1e-10 of the bulk radius of the origin already, as a
// built pile's does, so that a cached pile runs bit-identically to the run that built it), at rest, body 0,
// origin the index among them. Throws PileFileError.
Particles pile_file_particles(const std::filesystem::path& path);

// XXH3-64 (16 hex digits) of the particles as a body takes them (count, positions, radii, masses): the
// content a case id hashes, whatever the file's name, format details or bytes that do not reach the run.
std::string pile_particles_xxh3(const Particles& p);

// The file read and measured for the scene: its absolute path, hash, particle count and bulk measures.
PileFileBody pile_file_inspect(const std::filesystem::path& path);

// The body for the run: the file read again, its particles' hash checked against body.xxh3 (a file changed
// since the scene was made is refused, PileFileError), measured; key = the hash, cache_file = the path.
Pile pile_file_load(const PileFileBody& body);

} // namespace rubble
