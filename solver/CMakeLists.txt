# The solver: soft-sphere DEM + self-gravity for one collision scene.
add_library(rubble_solver
  scene_config.cpp
  atomic_file.cpp
  hdf5_io.cpp
  simd_target.cpp
  gravity_simd.cpp
  gravity_direct.cpp
  gravity_tree.cpp
  material.cpp
  neighbours.cpp
  contacts.cpp
  simulation.cpp
  checkpoint.cpp
  pile_builder.cpp
  scene_setup.cpp
  outcome.cpp
  outcome_clumps.cpp
  outcome_bound.cpp
  outcome_shape.cpp
  outcome_provenance.cpp
  result_io.cpp
  solve.cpp
  xdmf.cpp
  replica.cpp
  version.cpp
  progress.cpp
)
target_include_directories(rubble_solver PUBLIC ${CMAKE_SOURCE_DIR})
# Only version.cpp sees the version, so a new commit recompiles one file, not the library.
# The version goes through a generated header (rewritten only when it changes), not a per-file definition: a
# definition changes the target's flags file, which recompiled the whole library after every commit.
configure_file(git_version.hpp.in ${CMAKE_BINARY_DIR}/generated/solver/git_version.hpp @ONLY)
target_include_directories(rubble_solver PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(rubble_solver PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX PRIVATE hdf5::hdf5 PkgConfig::XXHASH hwy::hwy)
# Compile the SIMD kernels for every target Highway can reach on this architecture, including the scalar
# fallback, so tests can force each one (simd::target_force).
target_compile_definitions(rubble_solver PRIVATE HWY_COMPILE_ALL_ATTAINABLE)
