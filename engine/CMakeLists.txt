add_library(dem_engine
  src/particles.cpp src/material.cpp src/restitution.cpp src/images.cpp src/wall.cpp
  src/timer.cpp src/simulation.cpp src/simulation_state.cpp src/neighbour.cpp src/kernels.cpp src/partition.cpp src/stability.cpp)
target_include_directories(dem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX dem_options)
