# Specimen generation: Jodrey–Tory placement and radius expansion to a target void ratio
# under membrane and platen pressure (`dem generate`).
add_library(dem_specimen src/packing.cpp src/generate.cpp src/spec.cpp)
target_include_directories(dem_specimen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_specimen PUBLIC dem_scene dem_options)
