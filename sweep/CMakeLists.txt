# The campaign sweep: campaign YAML -> hashed cases -> SQLite store -> scheduler (local pool or MPI).
add_library(rubble_sweep
  campaign.cpp
  sqlite_db.cpp
  store_schema.cpp
  store_lifecycle.cpp
  store_results.cpp
  child.cpp
  run_control.cpp
  runner.cpp
  views.cpp
  cost_model.cpp
  rerun.cpp
  search.cpp
)
target_include_directories(rubble_sweep PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rubble_sweep PUBLIC rubble_solver SQLite::SQLite3 fmt::fmt nlohmann_json::nlohmann_json
  PkgConfig::XXHASH)
# MPI is optional: without it `--backend mpi` reports that it is unavailable.
if(MPI_FOUND)
  target_sources(rubble_sweep PRIVATE mpi_backend.cpp)
  target_link_libraries(rubble_sweep PUBLIC MPI::MPI_C)
  # The C API only: keep OpenMPI's deprecated C++ bindings (and their library) out of a C++ unit.
  set_source_files_properties(mpi_backend.cpp PROPERTIES COMPILE_DEFINITIONS "OMPI_SKIP_MPICXX;MPICH_SKIP_MPICXX")
else()
  target_sources(rubble_sweep PRIVATE mpi_unavailable.cpp)
endif()
