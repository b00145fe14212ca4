rubble_add_test(test_fits SOURCES test_fits.cpp LIBS rubble_analysis LABELS analysis)
