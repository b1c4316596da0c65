dem_add_test(test_specimen SOURCES test_specimen.cpp LIBS dem_specimen)
