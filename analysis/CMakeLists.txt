# The analysis: outcomes -> groups -> fits (Q*_RD, K, c*, alpha/A) -> summary + figures.
# rubble_analysis_core works on std::vector<sweep::OutcomeRow> (the store's header only, no database; files go
# through rubble_atomic_file);
# rubble_analysis adds the analyze/import commands, which open the results database, and the accuracy study,
# which reads scene keys and presets (solver/scene/scene_config.hpp, via rubble_sweep).
add_library(rubble_analysis_core
  bodies.cpp
  groups.cpp
  qstar.cpp
  spin.cpp
  oblique.cpp
  summary.cpp
  outcome_table.cpp
  figures.cpp
  bootstrap.cpp
  ladder.cpp
  one_target.cpp
  compare.cpp
)
target_include_directories(rubble_analysis_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rubble_analysis_core PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
  rubble_atomic_file Boost::headers)

add_library(rubble_analysis commands.cpp compare_command.cpp accuracy.cpp)
target_link_libraries(rubble_analysis PUBLIC rubble_analysis_core rubble_sweep)

# The matplotlib scripts: found at run time next to the source, or under the install prefix.
set(RUBBLE_PLOT_SCRIPTS plots/plot_outcomes.py plots/plot_provenance.py plots/plot_universal.py
  plots/plot_chi2.py plots/plot_oblique_qstar.py plots/plot_spin.py plots/plot_ladder.py plots/plot_accuracy.py plots/plot_common.py plots/plot_show.py
  plots/report_html.py plots/plot_compare.py)
target_compile_definitions(rubble_analysis_core PRIVATE
  RUBBLE_PLOTS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots"
  RUBBLE_PLOTS_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/share/rubble/plots")
install(FILES ${RUBBLE_PLOT_SCRIPTS} DESTINATION share/rubble/plots)
