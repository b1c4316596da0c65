dem_add_test(test_contact_law SOURCES test_contact_law.cpp LIBS dem_engine)
dem_add_test(test_impacts SOURCES test_impacts.cpp LIBS dem_engine)
dem_add_test(test_neighbour SOURCES test_neighbour.cpp LIBS dem_engine)
dem_add_test(test_determinism SOURCES test_determinism.cpp LIBS dem_engine)
dem_add_test(test_scene SOURCES test_scene.cpp LIBS dem_scene)

add_test(NAME cli_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh
         $<TARGET_FILE:dem> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_restart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_restart.sh
         $<TARGET_FILE:dem> ${PROJECT_SOURCE_DIR})
dem_add_test(test_wedge SOURCES test_wedge.cpp LIBS dem_boundaries)
dem_add_test(test_membrane SOURCES test_membrane.cpp LIBS dem_membrane dem_boundaries)
dem_add_test(test_stability SOURCES test_stability.cpp LIBS dem_engine)
dem_add_test(test_kernel_variants SOURCES test_kernel_variants.cpp LIBS dem_engine)
