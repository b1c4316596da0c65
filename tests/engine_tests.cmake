dem_add_test(test_contact_law SOURCES test_contact_law.cpp LIBS dem_engine)
dem_add_test(test_impacts SOURCES test_impacts.cpp LIBS dem_engine)
dem_add_test(test_neighbour SOURCES test_neighbour.cpp LIBS dem_engine)
dem_add_test(test_determinism SOURCES test_determinism.cpp LIBS dem_engine)
dem_add_test(test_toml SOURCES test_toml.cpp LIBS dem_toml)
dem_add_test(test_scene SOURCES test_scene.cpp LIBS dem_scene)

add_test(NAME cli_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh
         $<TARGET_FILE:dem> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_restart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_restart.sh
         $<TARGET_FILE:dem> ${PROJECT_SOURCE_DIR})
add_test(NAME bench_scripts COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bench_scripts.sh
         $<TARGET_FILE:dem> ${PROJECT_SOURCE_DIR})
add_test(NAME validation_report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_validation_report.sh
         $<TARGET_FILE:dem> ${PROJECT_SOURCE_DIR})
dem_add_test(test_wedge SOURCES test_wedge.cpp LIBS dem_boundaries)
dem_add_test(test_membrane SOURCES test_membrane.cpp LIBS dem_membrane dem_boundaries)
dem_add_test(test_stability SOURCES test_stability.cpp LIBS dem_engine)
dem_add_test(test_kernel_variants SOURCES test_kernel_variants.cpp LIBS dem_boundaries)
# Long runs (10^5 to 10^6 steps): label "long", skipped by the sanitizer build (tools/test.sh).
add_executable(test_long_run test_long_run.cpp)
target_link_libraries(test_long_run PRIVATE dem_engine GTest::gtest_main dem_options)
target_compile_definitions(test_long_run PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_long_run DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long)
