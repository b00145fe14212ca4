# The campaign sweep: campaign YAML -> hashed cases -> SQLite store -> scheduler (local pool or MPI).
add_library(rubble_sweep
  sweep.cpp
)
target_include_directories(rubble_sweep PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rubble_sweep PUBLIC rubble_solver SQLite::SQLite3 fmt::fmt nlohmann_json::nlohmann_json
  PkgConfig::XXHASH)
