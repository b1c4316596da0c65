# Local strain (analysis/strain): MLS and Delaunay gradients against known fields.
if(TARGET dem_analysis_strain)
  dem_add_test(test_strain SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_strain.cpp
               LIBS dem_analysis_strain)
endif()
