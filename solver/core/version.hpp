// Versions recorded in every result and in every case's identity.
#pragma once

namespace rubble {

// Bump when a change alters the physics a scene produces (the sweep then treats old results as other cases).
constexpr int kPhysicsVersion = 2;

// git describe --always --dirty of the build.
const char* code_version();

} // namespace rubble
