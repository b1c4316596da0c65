include(GoogleTest)

# dem_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable, registered with ctest.
function(dem_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main dem_options)
  target_compile_definitions(${name} PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             DEM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

include(${CMAKE_CURRENT_SOURCE_DIR}/engine_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/dumpfile_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/membrane_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/fcc_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/specimen_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/analysis_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/strain_tests.cmake OPTIONAL)
