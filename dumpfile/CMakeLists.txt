# Binary dump files: the format, the writer and the streaming reader. Standalone on
# purpose (no engine dependency) so that the analysis tools and tests can use it alone.
add_library(dem_dumpfile src/dump.cpp src/writer.cpp src/reader.cpp)
target_include_directories(dem_dumpfile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_dumpfile PUBLIC dem_options PRIVATE ZLIB::ZLIB)
