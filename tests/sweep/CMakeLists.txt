rubble_add_test(test_campaign SOURCES test_campaign.cpp LIBS rubble_sweep LABELS sweep)
rubble_add_test(test_search SOURCES test_search.cpp LIBS rubble_sweep LABELS sweep)
rubble_add_test(test_store SOURCES test_store.cpp LIBS rubble_sweep LABELS sweep)
rubble_add_test(test_cost_model SOURCES test_cost_model.cpp LIBS rubble_sweep LABELS sweep)
target_compile_definitions(test_cost_model PRIVATE COST_RUNS="${CMAKE_CURRENT_SOURCE_DIR}/data/cost_runs.csv")
# The runner tests drive the real `rubble` binary (with a fake solver script, and once with the real one).
rubble_add_test(test_runner SOURCES test_runner.cpp LIBS rubble_sweep LABELS sweep)
add_dependencies(test_runner rubble)
target_compile_definitions(test_runner PRIVATE FAKE_SOLVE="${CMAKE_CURRENT_SOURCE_DIR}/fake_solve.sh"
  FAKE_SEARCH_SOLVE="${CMAKE_CURRENT_SOURCE_DIR}/fake_search_solve.sh")
if(MPI_FOUND)
  rubble_add_test(test_mpi SOURCES test_mpi.cpp LIBS rubble_sweep LABELS mpi) # one label: rubble_add_test passes a single one through
  add_dependencies(test_mpi rubble)
  target_compile_definitions(test_mpi PRIVATE FAKE_SEARCH_SOLVE="${CMAKE_CURRENT_SOURCE_DIR}/fake_search_solve.sh")
endif()
rubble_add_test(test_hostile_sweep SOURCES test_hostile_sweep.cpp LIBS rubble_sweep LABELS sweep)
add_dependencies(test_hostile_sweep rubble)
target_compile_definitions(test_hostile_sweep PRIVATE FAKE_SOLVE="${CMAKE_CURRENT_SOURCE_DIR}/fake_solve.sh")
