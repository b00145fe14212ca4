find_package(GTest REQUIRED)
include(GoogleTest)

set(RUBBLE_TEST_TMPDIR ${CMAKE_BINARY_DIR}/tests/tmp) # TMPDIR of every test (below)
file(MAKE_DIRECTORY ${RUBBLE_TEST_TMPDIR})
# rubble_add_test(NAME SOURCES... LIBS... [LABELS...]): one GoogleTest executable registered with ctest.
function(rubble_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  add_dependencies(${name} rubble) # tests that run the program need it current
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE RUBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RUBBLE_BINARY="$<TARGET_FILE:rubble>")
  # The cost model's per-machine file goes to the build tree, not the user's cache (the fake solver is fast);
  # TMPDIR too: tests name their folders in temp_directory_path() without a pid, so two build trees testing
  # at once on one machine removed each other's files.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "RUBBLE_COST_MODEL=${CMAKE_BINARY_DIR}/tests/cost_model.json"
    ENVIRONMENT_MODIFICATION "TMPDIR=set:${RUBBLE_TEST_TMPDIR}") # one value each: gtest_discover_tests splits lists
endfunction()

add_subdirectory(solver)
add_subdirectory(sweep)
add_subdirectory(analysis)
add_subdirectory(hard)
add_subdirectory(python)
