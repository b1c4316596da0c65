# dem_analysis_strain: local strains between two frames of a dump (issue 6): moving least
# squares and a Delaunay (CGAL) tessellation. Reads dumps through dem_dumpfile only, never the
# engine or the scene. CGAL is private (its -frounding-math stays in this library); the region
# type comes from dem_analysis (analysis/core), without which this library is not built (and
# `dem analyze strain` is not registered).
if(NOT TARGET dem_analysis)
  message(WARNING "dem_analysis (analysis/core) is missing: dem_analysis_strain is not built")
  return()
endif()
find_package(CGAL REQUIRED)
add_library(dem_analysis_strain STATIC
  src/displacements.cpp
  src/field.cpp
  src/grid.cpp
  src/io.cpp)
target_include_directories(dem_analysis_strain PUBLIC include)
target_link_libraries(dem_analysis_strain PUBLIC dem_analysis dem_dumpfile Eigen3::Eigen
                                                 OpenMP::OpenMP_CXX dem_options
                                          PRIVATE CGAL::CGAL)
