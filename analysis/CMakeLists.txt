# The analysis: results store -> groups -> fits (Q*_RD, K, c*, alpha/A) -> summary + figures.
add_library(rubble_analysis
  analysis.cpp
)
target_include_directories(rubble_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rubble_analysis PUBLIC rubble_sweep Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json)
