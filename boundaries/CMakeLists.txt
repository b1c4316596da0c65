# Boundaries of the triaxial specimen: the circumferential periodic wedge, rigid radial walls
# and platen control (strain and stress).
add_library(dem_boundaries src/periodic_wedge.cpp src/platens.cpp)
target_include_directories(dem_boundaries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_boundaries PUBLIC dem_engine dem_options)
