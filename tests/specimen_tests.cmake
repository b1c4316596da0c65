dem_add_test(test_specimen SOURCES test_specimen.cpp LIBS dem_specimen)
dem_add_test(test_triaxial SOURCES test_triaxial.cpp LIBS dem_specimen)
