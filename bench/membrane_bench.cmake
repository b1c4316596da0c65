# Voronoi areas of the membrane points (membrane/), the per-update cost of the membrane.
add_executable(bench_membrane bench_membrane.cpp)
target_link_libraries(bench_membrane PRIVATE dem_membrane benchmark::benchmark dem_options)
