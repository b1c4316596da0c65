# The stress-controlled membrane (Cui, O'Sullivan & O'Neill 2007): Voronoi areas on the
# unrolled surface. CGAL is linked privately so that its flags (-frounding-math) and headers
# stay inside this library; its headers are system headers, so they add no warnings.
find_package(CGAL REQUIRED)
add_library(dem_membrane src/voronoi_areas.cpp src/membrane.cpp)
target_include_directories(dem_membrane PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_membrane PUBLIC dem_engine dem_options PRIVATE CGAL::CGAL)
