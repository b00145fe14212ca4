rubble_add_test(test_campaign SOURCES test_campaign.cpp LIBS rubble_sweep LABELS sweep)
