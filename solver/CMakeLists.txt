# The solver: soft-sphere DEM + self-gravity for one collision scene.

# The atomic file writer on its own: every file rubble writes goes through it, the analysis core included
# (which does not link the solver).
add_library(rubble_atomic_file io/atomic_file.cpp)
target_include_directories(rubble_atomic_file PUBLIC ${CMAKE_SOURCE_DIR})

add_library(rubble_solver
  # core: particle arrays, threads, SIMD dispatch, code version
  core/simd_target.cpp
  core/version.cpp
  # scene: keys and presets, rubble piles, the collision set-up
  scene/scene_values.cpp
  scene/scene_keys.cpp
  scene/scene_identity.cpp
  scene/scene_validate.cpp
  scene/scene_physics.cpp
  scene/pile_builder.cpp
  scene/pile_file.cpp
  scene/size_dist.cpp
  scene/replica.cpp
  scene/scene_setup.cpp
  scene/spin_relax.cpp
  scene/simulation_setup.cpp
  # contact: the material and its law, neighbour lists, soft-sphere forces
  contact/material.cpp
  contact/neighbours.cpp
  contact/contacts.cpp
  # gravity: direct sum, tree, SIMD kernels
  gravity/gravity_simd.cpp
  gravity/gravity_direct.cpp
  gravity/gravity_tree.cpp
  gravity/gravity_cost.cpp
  # integrate: the step loop, checkpoints, progress
  integrate/simulation.cpp
  integrate/far_debris.cpp
  integrate/checkpoint.cpp
  integrate/progress.cpp
  integrate/run_loop.cpp
  # outcome: remnants, bound material, shapes, provenance
  outcome/outcome.cpp
  outcome/outcome_clumps.cpp
  outcome/outcome_bound.cpp
  outcome/outcome_shape.cpp
  outcome/outcome_provenance.cpp
  outcome/outcome_seeds.cpp
  # io: HDF5, result.json, XDMF (atomic files: rubble_atomic_file above)
  io/hdf5_layer.cpp
  io/hdf5_io.cpp
  io/hdf5_snapshots.cpp
  io/result_io.cpp
  io/xdmf.cpp
  io/export_formats.cpp
  # the pipeline: scene -> integrate -> outcome -> io
  solve.cpp
  solve_result.cpp
)
target_link_libraries(rubble_solver PUBLIC Boost::headers)
target_include_directories(rubble_solver PUBLIC ${CMAKE_SOURCE_DIR})
# Only version.cpp sees the version, so a new commit recompiles one file, not the library.
# The version goes through a generated header (rewritten only when it changes), not a per-file definition: a
# definition changes the target's flags file, which recompiled the whole library after every commit.
# Written at configure time and refreshed at every build (cmake/git_version.cmake), so that a commit made
# after configuring is what the results record.
set(RUBBLE_GIT_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/solver/git_version.hpp)
configure_file(core/git_version.hpp.in ${RUBBLE_GIT_VERSION_HEADER} @ONLY)
add_custom_target(rubble_git_version
  COMMAND ${CMAKE_COMMAND} -DRUBBLE_GIT_DIR=${CMAKE_SOURCE_DIR} -DRUBBLE_RELEASE_VERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/core/git_version.hpp.in -DOUT=${RUBBLE_GIT_VERSION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${RUBBLE_GIT_VERSION_HEADER}
  COMMENT "Code version (git describe)")
add_dependencies(rubble_solver rubble_git_version)
target_include_directories(rubble_solver PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(rubble_solver PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX rubble_atomic_file PRIVATE hdf5::hdf5 PkgConfig::XXHASH hwy::hwy)
# Compile the SIMD kernels for every target Highway can reach on this architecture, including the scalar
# fallback, so tests can force each one (simd::target_force).
target_compile_definitions(rubble_solver PRIVATE HWY_COMPILE_ALL_ATTAINABLE)
