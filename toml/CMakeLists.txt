# dem_toml: the TOML parser of every input file (toml++ 3, guarded; see include/dem/toml.hpp).
# toml++'s implementation is compiled here, once, with the project's flags, so that the
# sanitizer and fuzzer builds instrument it too (Debian's shared library is not).
find_package(tomlplusplus 3 REQUIRED)
add_library(dem_toml STATIC src/toml.cpp)
target_include_directories(dem_toml PUBLIC include)
get_target_property(tomlplusplus_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(dem_toml SYSTEM PUBLIC ${tomlplusplus_include})
target_compile_definitions(dem_toml PUBLIC TOML_HEADER_ONLY=0 TOML_ENABLE_FORMATTERS=0)
target_link_libraries(dem_toml PRIVATE dem_options)
