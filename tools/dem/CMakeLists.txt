add_executable(dem main.cpp cmd_info.cpp cmd_checkpoint.cpp cmd_export_vtk.cpp cmd_generate.cpp cmd_analyze.cpp
  cmd_analyze_micro.cpp cmd_analyze_strain.cpp)
target_link_libraries(dem PRIVATE dem_specimen dem_scene dem_dumpfile CLI11::CLI11 dem_options)
target_compile_definitions(dem PRIVATE DEM_VERSION="${PROJECT_VERSION}")
target_compile_definitions(dem PRIVATE DEM_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
# The analysis libraries, when they exist (analysis/CMakeLists.txt).
foreach(lib dem_analysis dem_analysis_strain)
  if(TARGET ${lib})
    target_link_libraries(dem PRIVATE ${lib})
  endif()
endforeach()
