// Versions recorded in every result and in every case's identity.
#pragma once

namespace rubble {

// Bump when a change alters the physics a scene produces (the sweep then treats old results as other cases).
// 2: the largest-remnant seed. 3: the study's contact law (static friction reset on slip, the published
// normal force, the spring turned with the pair) as the default.
constexpr int kPhysicsVersion = 3;
// The Coulomb law (slip_reset_b 1, normal_clamp, no spring rotation) computes version 2's physics bit for
// bit: its cases keep the ids they had (scene_physics_version).
constexpr int kPhysicsVersionCoulomb = 2;

// git describe --always --dirty of the build.
const char* code_version();
// The release (CMake's project VERSION; CITATION.cff and python/pyproject.toml give the same, a test checks).
const char* release_version();

} // namespace rubble
