# The micro-scale analysis of binary dumps (issue 6): links the dump reader only, never the
# simulation code. core/: regions, stress, fabric, coordination, forces, rotations, shape;
# strain/: local strain (moving least squares and Delaunay).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/CMakeLists.txt)
  add_subdirectory(core)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/strain/CMakeLists.txt)
  add_subdirectory(strain)
endif()
