# Scene assembly: reads a scene file and puts together the engine with only the parts it
# names (walls, later the wedge, membrane and controllers), its outputs, and the run loop.
add_library(dem_scene src/toml_reader.cpp src/particle_file.cpp src/scene.cpp src/outputs.cpp
  src/runner.cpp src/checkpoint.cpp
  src/specimen_state.cpp src/triaxial.cpp)
target_include_directories(dem_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_scene PUBLIC dem_engine dem_boundaries dem_membrane dem_dumpfile dem_options PRIVATE dem_toml)
