# The analysis: outcomes -> groups -> fits (Q*_RD, K, c*, alpha/A) -> summary + figures. Works on
# std::vector<sweep::OutcomeRow>; only the CLI touches the database.
add_library(rubble_analysis
  bodies.cpp
  groups.cpp
  qstar.cpp
  spin.cpp
  oblique.cpp
  summary.cpp
)
target_include_directories(rubble_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rubble_analysis PUBLIC rubble_sweep Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json)
