# Validation programs (docs/validation.md).

# Chung & Ooi (2011) impact benchmarks; shares the small scene helpers of the tests.
add_executable(chung_ooi chung_ooi.cpp)
target_link_libraries(chung_ooi PRIVATE dem_engine dem_options)
target_include_directories(chung_ooi PRIVATE ${PROJECT_SOURCE_DIR}/tests)
