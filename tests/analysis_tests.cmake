# Tests of the dump analyses (analysis/core): frames built in memory, no simulation.
set(_analysis_tests ${CMAKE_CURRENT_LIST_DIR})
if(TARGET dem_analysis)
  dem_add_test(test_analysis SOURCES ${_analysis_tests}/test_analysis.cpp LIBS dem_analysis)
endif()
