# The fits need no database: they link the core only.
rubble_add_test(test_fits SOURCES test_fits.cpp LIBS rubble_analysis_core LABELS analysis)
rubble_add_test(test_bootstrap SOURCES test_bootstrap.cpp LIBS rubble_analysis_core LABELS analysis)
rubble_add_test(test_one_target SOURCES test_one_target.cpp LIBS rubble_analysis_core LABELS analysis)
rubble_add_test(test_ladder SOURCES test_ladder.cpp LIBS rubble_analysis_core LABELS analysis)
rubble_add_test(test_oblique SOURCES test_oblique.cpp LIBS rubble_analysis_core LABELS analysis)
rubble_add_test(test_figures SOURCES test_figures.cpp LIBS rubble_analysis_core LABELS analysis)
rubble_add_test(test_import SOURCES test_import.cpp LIBS rubble_analysis_core LABELS analysis)
rubble_add_test(test_compare SOURCES test_compare.cpp LIBS rubble_analysis_core LABELS analysis)
# import/analyze against the real results database.
rubble_add_test(test_commands SOURCES test_commands.cpp LIBS rubble_analysis LABELS analysis)
rubble_add_test(test_accuracy SOURCES test_accuracy.cpp LIBS rubble_analysis LABELS analysis)
