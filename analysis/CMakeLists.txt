# The analysis: outcomes -> groups -> fits (Q*_RD, K, c*, alpha/A) -> summary + figures. Works on
# std::vector<sweep::OutcomeRow>; only the CLI touches the database.
add_library(rubble_analysis
  bodies.cpp
  groups.cpp
  qstar.cpp
  spin.cpp
  oblique.cpp
  summary.cpp
  outcome_table.cpp
  figures.cpp
  commands.cpp
)
target_include_directories(rubble_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rubble_analysis PUBLIC rubble_sweep Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json)

# The matplotlib scripts: found at run time next to the source, or under the install prefix.
set(RUBBLE_PLOT_SCRIPTS plots/plot_outcomes.py plots/plot_provenance.py plots/plot_universal.py
  plots/plot_chi2.py plots/plot_spin.py plots/plot_common.py)
target_compile_definitions(rubble_analysis PRIVATE
  RUBBLE_PLOTS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots"
  RUBBLE_PLOTS_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/share/rubble/plots")
install(FILES ${RUBBLE_PLOT_SCRIPTS} DESTINATION share/rubble/plots)
