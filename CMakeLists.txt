cmake_minimum_required(VERSION 3.25)
project(triaxdem VERSION 0.1.0 LANGUAGES CXX)

# Release is the default build: the engine is meant to be fast.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DEM_NATIVE "Tune for the build machine (-march=native)" ON)
option(DEM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DEM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DEM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DEM_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
option(DEM_TSAN "Build with ThreadSanitizer (clang, with the Archer OpenMP tool: tools/tsan.sh)" OFF)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)

# Warnings on everywhere; floating-point contraction off so that the scalar and
# the SIMD paths of a loop give the same bits (determinism across thread counts);
# no errno on sqrt, and no floating-point traps (nothing here unmasks them; clang's
# default), so that the contact and integration loops vectorise: under GCC's default
# -ftrapping-math a loop with a select around arithmetic (the Coulomb cap, 1/m where
# m > 0) vectorises only with masked vector division, i.e. AVX-512; on an AVX2 machine
# every such loop ran scalar, 5-6x slower (docs/performance.md, 17 December 2026).
# Neither flag changes a value: both only allow code to run that the scalar code skips.
add_library(dem_options INTERFACE)
target_compile_options(dem_options INTERFACE
  -Wall -Wextra -Wpedantic -ffp-contract=off -fno-math-errno -fno-trapping-math
  $<$<BOOL:${DEM_NATIVE}>:-march=native>)
if(DEM_SANITIZE OR DEM_FUZZ)
  target_compile_options(dem_options INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                         -fno-omit-frame-pointer -O1 -g)
  target_link_options(dem_options INTERFACE -fsanitize=address,undefined)
endif()
if(DEM_TSAN)
  target_compile_options(dem_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer -g)
  target_link_options(dem_options INTERFACE -fsanitize=thread)
endif()
if(DEM_FUZZ)
  # The libraries get the fuzzer's coverage instrumentation; fuzz/ links the driver.
  target_compile_options(dem_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND (DEM_TSAN OR DEM_FUZZ))
  # The `omp simd` loops are tuned for GCC, the release compiler; clang does not vectorise the
  # wall, kick and stability loops (even at -O3) nor, instrumented, the pair loop, and says so
  # per instance. These builds check correctness, not speed: the hint is left out of them.
  target_compile_options(dem_options INTERFACE -Wno-pass-failed)
endif()

add_subdirectory(toml)
add_subdirectory(dumpfile)
add_subdirectory(engine)
add_subdirectory(boundaries)
add_subdirectory(membrane)
add_subdirectory(analysis)
add_subdirectory(scene)
add_subdirectory(specimen)
add_subdirectory(tools)
if(DEM_FUZZ)
  add_subdirectory(fuzz)
endif()

if(DEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DEM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The long physics runs against the paper (not part of the test suite): README "Validation".
add_custom_target(validation
  COMMAND ${PROJECT_SOURCE_DIR}/tools/validation/run_triaxial.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  DEPENDS dem
  USES_TERMINAL)
