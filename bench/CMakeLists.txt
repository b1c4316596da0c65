# Google Benchmark kernels and the peer-scene throughput driver (docs/performance.md).
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE dem_scene benchmark::benchmark dem_options)
target_compile_definitions(bench_kernels PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(${CMAKE_CURRENT_SOURCE_DIR}/membrane_bench.cmake OPTIONAL)

# Run time against error for the accuracy knobs (issue 8 §1; bench/time_vs_error.sh).
add_executable(time_vs_error time_vs_error.cpp)
target_link_libraries(time_vs_error PRIVATE dem_scene dem_options)
target_compile_definitions(time_vs_error PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(time_vs_error PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # materials.hpp

# The host's two vCPUs: a cache line's round trip, OpenMP fork and barrier, shared FP
# throughput (bench/scorecard.sh prints it with target 2).
find_package(Threads REQUIRED)
add_executable(host_check host_check.cpp)
target_link_libraries(host_check PRIVATE OpenMP::OpenMP_CXX Threads::Threads dem_options)
