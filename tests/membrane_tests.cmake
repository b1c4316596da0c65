# Tests of the membrane library (membrane/).
dem_add_test(test_voronoi_areas SOURCES test_voronoi_areas.cpp LIBS dem_membrane)
