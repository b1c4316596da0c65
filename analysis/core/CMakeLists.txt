# dem_analysis: regions and the micro-scale measures of binary dumps (issue 6). It reads
# dumps through dem_dumpfile only and never links the engine or the scene.
add_library(dem_analysis STATIC
  src/region.cpp
  src/measures.cpp
  src/frames.cpp
  src/csv.cpp)
target_include_directories(dem_analysis PUBLIC include)
target_link_libraries(dem_analysis PUBLIC dem_dumpfile Eigen3::Eigen OpenMP::OpenMP_CXX
                                          dem_options PRIVATE dem_toml)
