// Provenance of the target's material (METHOD 6): original longitude and |latitude| bins, and how much of
// each ended in the largest remnant.
#pragma once

#include "solver/outcome/outcome.hpp"

namespace rubble {

// Fills out.lon_* and out.lat_* from the target particles (body == 0) of p and out.in_LR.
// Longitude: 12 bins of 30 deg from -180 (180 itself falls in the last bin). |Latitude|: the target's
// particles sorted by |latitude| (ties by index) and cut by cumulative mass, a particle going to bin
// floor(6 c / M_t) with c the target mass before it, so each bin holds M_t / 6 to within one particle's
// mass; edges are midpoints between the neighbours across each cut, first 0, last 90.
void outcome_provenance_fill(const Particles& p, const TargetOrigins& origins, Outcome& out);

} // namespace rubble
