# Tests of the dump library (dumpfile/), the Python reader and the `dem` I/O commands.
# Paths are relative to this file so that it does not depend on who includes it.
set(_dump_tests ${CMAKE_CURRENT_LIST_DIR})
dem_add_test(test_dumpfile SOURCES ${_dump_tests}/test_dumpfile.cpp LIBS dem_dumpfile)

# Not a gtest: writes the dump the Python reader's test checks (tests/python).
add_executable(dump_fixture ${_dump_tests}/dump_fixture.cpp)
target_link_libraries(dump_fixture PRIVATE dem_dumpfile dem_options)

add_test(NAME python_demdump
         COMMAND /usr/bin/python3 -m unittest discover -s ${_dump_tests}/python -v)
set_tests_properties(python_demdump PROPERTIES ENVIRONMENT "DEM_BUILD_DIR=${CMAKE_BINARY_DIR}")

# `dem info` and `dem export-vtk`, built here against dem_dumpfile alone (no engine).
dem_add_test(test_dem_io
             SOURCES ${_dump_tests}/test_dem_io.cpp ${_dump_tests}/../tools/dem/cmd_info.cpp
                     ${_dump_tests}/../tools/dem/cmd_export_vtk.cpp
             LIBS dem_dumpfile)
target_include_directories(test_dem_io PRIVATE ${_dump_tests}/../tools/dem)
