rubble_add_test(test_fits SOURCES test_fits.cpp LIBS rubble_analysis LABELS analysis)
rubble_add_test(test_oblique SOURCES test_oblique.cpp LIBS rubble_analysis LABELS analysis)
rubble_add_test(test_figures SOURCES test_figures.cpp LIBS rubble_analysis LABELS analysis)
rubble_add_test(test_import SOURCES test_import.cpp LIBS rubble_analysis LABELS analysis)
