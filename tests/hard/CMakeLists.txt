# Hard cases and bad input through the real `rubble` binary (docs/stability.md).
rubble_add_test(test_hard_cases SOURCES test_hard_cases.cpp LIBS rubble_solver LABELS hard)
add_dependencies(test_hard_cases rubble)
rubble_add_test(test_bad_input SOURCES test_bad_input.cpp LIBS rubble_solver SQLite::SQLite3 LABELS hard)
add_dependencies(test_bad_input rubble)
rubble_add_test(test_determinism SOURCES test_determinism.cpp LIBS rubble_solver LABELS hard)
add_dependencies(test_determinism rubble)
rubble_add_test(test_hostile SOURCES test_hostile.cpp LIBS rubble_solver LABELS hard)
add_dependencies(test_hostile rubble)
